// Small file helpers shared by every module that reads or writes files: whole-file reads
// with a clear error, and atomic writes (temporary file in the same folder, then rename) so
// that a failure never leaves a half-written file in place of an earlier good one.
#pragma once

#include <string>

#include "gausshand/core/status.h"

namespace gausshand {

// Reads the whole file at `path` into `*content` (binary). Error names the file.
Status ReadFile(const std::string& path, std::string* content);

// Writes `content` to `path` atomically: to `path.tmp.<pid>` first, fsync, then rename.
// On failure the temporary is removed and any existing `path` is untouched.
Status WriteFileAtomically(const std::string& path, const std::string& content);

// Creates `path` and its parents if missing; error when it exists and is not a folder.
Status CreateDirectories(const std::string& path);

}  // namespace gausshand
