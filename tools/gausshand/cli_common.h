// Shared helpers of the gausshand subcommands: locating shipped defaults, progress bars,
// uniform error reporting.
#pragma once

#include <string>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/io/poses.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand::cli {

// Folder of shipped defaults: $GAUSSHAND_MODELS_DIR, else the source tree's models/ (when
// built from source), else the installed share/gausshand/models.
std::string ModelsDir();
// Path of a shipped default file, e.g. DefaultModelPath("hand_sog.json").
std::string DefaultModelPath(const std::string& file);

// Prints "gausshand <command>: <message>" to stderr and returns exit code 1.
int Fail(const std::string& command, const Status& status);

// Sets `hand`'s joints, rotations and radii from a pose's joints in the depth camera's frame,
// moved into the world frame by the camera's pose, as poses.jsonl stores them.
void SetTrackedJoints(const HandJoints& joints, const Camera& depth_camera, TrackedHand* hand);

// A one-line progress bar on stderr, drawn only when stderr is a terminal and not quiet.
class Progress {
 public:
  Progress(const std::string& label, int total, bool quiet);
  ~Progress();
  void Update(int done);

 private:
  std::string label_;
  int total_;
  bool enabled_;
};

}  // namespace gausshand::cli
