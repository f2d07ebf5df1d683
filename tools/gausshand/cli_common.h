// Shared helpers of the gausshand subcommands: locating shipped defaults, progress bars,
// uniform error reporting.
#pragma once

#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/io/groundtruth.h"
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

// Sets `hand`'s DOFs, joints, rotations (unit quaternions) and radii from a pose in the
// depth camera's frame (the tracker's), moved into the sequence's world frame by the depth
// camera's world_from_camera, as poses.jsonl stores them (skeleton/frames.h).
void SetTrackedPose(const Dofs& dofs_in_camera, const HandJoints& joints_in_camera,
                    const Camera& depth_camera, TrackedHand* hand);

// Ground truth as read (the sequence's world frame) moved into the depth camera's frame, to
// start or score the tracker, detections and fits: joints and DOFs of every hand.
void GroundTruthToDepthCamera(const Camera& depth_camera, std::vector<GroundTruthFrame>* frames);

// Comma-separated finite numbers ("0.1,2,-3") of the option `flag`; an error naming the
// flag and the item that is not a number.
Status ParseNumberList(const std::string& flag, const std::string& text, std::vector<double>* values);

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
