#include "gausshand/core/status.h"

#include <cstdio>
#include <cstdlib>

namespace gausshand {

void CheckFailed(const char* file, int line, const char* condition, const std::string& message) {
  std::fprintf(stderr, "gausshand: check failed at %s:%d: %s: %s\n", file, line, condition,
               message.c_str());
  std::abort();
}

}  // namespace gausshand
