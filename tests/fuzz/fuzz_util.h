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
#include <cstring>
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

// `stem`.glb when the input starts with the GLB magic, else `stem`.gltf (JSON), so that a
// glTF loader reads it as what it is.
inline std::string GltfFileName(const std::string& stem, const uint8_t* data, size_t size) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  return stem + (binary ? ".glb" : ".gltf");
}

// The body of a file loader's harness: writes the input to ScratchDir()/name and reads it
// with `load(path, value)`, checking the error's message. True when *value was loaded.
template <typename T, typename Load>
bool LoadScratchFile(const std::string& name, const uint8_t* data, size_t size, const Load& load,
                     T* value) {
  const std::string path = WriteScratchFile(name, data, size);
  const Status status = load(path, value);
  CheckStatus(status, path);
  return status.ok();
}

// The body of a text parser's harness: parses the input as `source` with
// `parse(text, source, value)`, checking the error's message. True when *value was parsed.
template <typename T, typename Parse>
bool ParseInput(const uint8_t* data, size_t size, const std::string& source, const Parse& parse,
                T* value) {
  const Status status = parse(ToString(data, size), source, value);
  CheckStatus(status, source);
  return status.ok();
}

// What a parsed value serialized to `text` parses back to; a failure breaks the contract.
template <typename T, typename Parse>
T ParseAgain(const std::string& text, const std::string& source, const Parse& parse) {
  T again;
  const Status status = parse(text, source, &again);
  if (!status.ok()) FuzzFail("round trip failed: " + status.message());
  return again;
}

}  // namespace fuzz
}  // namespace gausshand
