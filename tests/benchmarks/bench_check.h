// Benchmarks set up their data with library calls that return a Status; a failure there is
// a broken set-up, not a figure: stop with its message.
#pragma once

#include <cstdio>
#include <cstdlib>

#include "gausshand/core/status.h"

namespace gausshand::bench {

inline void RequireOk(const Status& s) {
  if (s.ok()) return;
  std::fprintf(stderr, "benchmark set-up failed: %s\n", s.message().c_str());
  std::abort();
}

}  // namespace gausshand::bench
