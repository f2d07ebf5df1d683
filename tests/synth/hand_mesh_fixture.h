// Test support of the synth tests: a fixture holding the shipped right-hand mesh; its tests
// skip when the mesh is missing.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "gausshand/mesh/hand_mesh.h"
#include "support/test_paths.h"

namespace gausshand {

class HandMeshTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight);
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "hand mesh missing: " << path;
    ASSERT_TRUE(LoadHandMesh(path, &mesh_).ok());
  }
  HandMesh mesh_;
};

}  // namespace gausshand
