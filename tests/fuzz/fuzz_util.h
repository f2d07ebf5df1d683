// Helpers shared by the libFuzzer harnesses (tests/fuzz/fuzz_*.cc).
//
// Every harness feeds one input to one gausshand loader and checks the loader's contract:
// it returns (never crashes, hangs or leaks - the sanitizers watch that), a failure carries
// a message that names the source, and a success yields a value that passes the type's own
// validation and contains no NaN/Inf. A broken contract calls FuzzFail, which aborts so
// that libFuzzer saves the input as a crash.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "gausshand/core/status.h"

namespace gausshand {
namespace fuzz {

[[noreturn]] inline void FuzzFail(const std::string& what) {
  std::fprintf(stderr, "fuzz contract violated: %s\n", what.c_str());
  std::abort();
}

inline std::string ToString(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A failed load must say so and name `source`; a successful one must not carry an error.
inline void CheckStatus(const Status& status, const std::string& source) {
  if (!status.ok() && status.message().find(source) == std::string::npos)
    FuzzFail("error message does not name '" + source + "': " + status.message());
}

// A per-process scratch folder (/tmp/gausshand_fuzz_<pid>) for loaders that read files.
inline const std::string& ScratchDir() {
  static const std::string dir = [] {
    // tools/fuzz.sh gives each harness its own folder by a path relative to the clone, so
    // that the paths in error messages, and with them what libFuzzer learns from the
    // comparisons, are the same on every run; by hand, a folder per process.
    const char* given = std::getenv("GAUSSHAND_FUZZ_SCRATCH");
    std::string d = given != nullptr && *given ? std::string(given)
                                               : "/tmp/gausshand_fuzz_" + std::to_string(static_cast<long>(getpid()));
    std::string cmd = "mkdir -p '" + d + "'";
    if (std::system(cmd.c_str()) != 0) FuzzFail("cannot create " + d);
    return d;
  }();
  return dir;
}

// Writes `bytes` to ScratchDir()/name (plain write: the harness owns the folder).
inline std::string WriteScratchFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = ScratchDir() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) FuzzFail("cannot write " + path);
  if (size > 0 && std::fwrite(data, 1, size, f) != size) FuzzFail("short write " + path);
  std::fclose(f);
  return path;
}

}  // namespace fuzz
}  // namespace gausshand
