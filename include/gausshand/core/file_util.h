// Small file helpers shared by every module that reads or writes files: whole-file reads
// with a clear error, and atomic writes (temporary file in the same folder, then rename) so
// that a failure never leaves a half-written file in place of an earlier good one.
#pragma once

#include <string>

#include "gausshand/core/status.h"

namespace gausshand {

// Reads the whole file at `path` into `*content` (binary). Error names the file.
Status ReadFile(const std::string& path, std::string* content);

// Whether an atomic write also waits for the data to reach the disk (fsync). Without it the
// write is still atomic for readers and against a crash of the process (rename), but not
// against power loss; per-frame images of a sequence use it, since fsync per file
// dominates the cost of writing tens of thousands of frames.
enum class Durability { kFsync, kNoFsync };

// Writes `content` to `path` atomically: to `path.tmp.<pid>` first, fsync (by default),
// then rename. On failure the temporary is removed and any existing `path` is untouched.
Status WriteFileAtomically(const std::string& path, const std::string& content,
                           Durability durability = Durability::kFsync);

// The last step of an atomic write by hand (a writer that streams into the temporary file
// `tmp`, like PosesWriter): `flushed` says whether `tmp` was flushed to disk and closed
// without error. Then renames `tmp` to `path`; otherwise, or when the rename fails, removes
// `tmp` and returns an error naming `path`.
Status FinishAtomicWrite(bool flushed, const std::string& tmp, const std::string& path);

// Creates `path` and its parents if missing; error when it exists and is not a folder.
Status CreateDirectories(const std::string& path);

}  // namespace gausshand
