#include "cli_common.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "gausshand/skeleton/frames.h"

#include "gausshand/core/shipped_models.h"

namespace gausshand::cli {

std::string ModelsDir() { return ShippedModelsDir(); }

std::string DefaultModelPath(const std::string& file) { return ShippedModelPath(file); }

void SetTrackedPose(const Dofs& dofs_in_camera, const HandJoints& joints_in_camera,
                    const Camera& depth_camera, TrackedHand* hand) {
  const Eigen::Isometry3d& world_from_camera = depth_camera.world_from_camera;
  hand->dofs = DofsToWorld(world_from_camera, dofs_in_camera);
  const HandJoints joints = HandJointsToWorld(world_from_camera, joints_in_camera);
  for (int j = 0; j < kNumJoints; ++j) {
    hand->joints[j] = joints.positions[j];
    hand->joint_rotations[j] = joints.orientations[j].normalized();
    hand->joint_radii[j] = joints.radii[j];
  }
}

void GroundTruthToDepthCamera(const Camera& depth_camera, std::vector<GroundTruthFrame>* frames) {
  const Eigen::Isometry3d& world_from_camera = depth_camera.world_from_camera;
  for (GroundTruthFrame& frame : *frames)
    for (GroundTruthHand& hand : frame.hands) {
      hand.joints = JointPositionsToCamera(world_from_camera, hand.joints);
      if (hand.has_dofs) hand.dofs = DofsToCamera(world_from_camera, hand.dofs);
    }
}

Status ParseNumberList(const std::string& flag, const std::string& text, std::vector<double>* values) {
  values->clear();
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x))
      return Status::Error(flag + ": '" + item + "' is not a number");
    values->push_back(x);
  }
  return Status::Ok();
}

int Fail(const std::string& command, const Status& status) {
  std::fprintf(stderr, "gausshand %s: %s\n", command.c_str(), status.message().c_str());
  return 1;
}

Progress::Progress(const std::string& label, int total, bool quiet)
    : label_(label), total_(total), enabled_(!quiet && total > 0 && ::isatty(2)) {}

Progress::~Progress() {
  if (enabled_) std::fprintf(stderr, "\n");
}

void Progress::Update(int done) {
  if (!enabled_) return;
  const int width = 40;
  const int filled = total_ > 0 ? width * done / total_ : width;
  std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d", label_.c_str(), filled,
               "########################################", width - filled, "", done, total_);
  std::fflush(stderr);
}

}  // namespace gausshand::cli
