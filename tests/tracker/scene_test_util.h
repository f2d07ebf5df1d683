// GoogleTest checks on the scenes of tracker/testing.h (which stays free of GoogleTest: the
// benchmarks include it too).
#pragma once

#include <gtest/gtest.h>

#include "tracker/testing.h"

namespace gausshand::testing {

// MakeRenderedScene, with a test failure when the segmentation finds no hand in it.
inline RenderedScene MakeCheckedScene(bool iso) {
  RenderedScene s = MakeRenderedScene(iso);
  EXPECT_TRUE(s.ok) << "no hand segmented in the rendered " << (iso ? "SoG" : "SAG") << " scene";
  return s;
}

}  // namespace gausshand::testing
