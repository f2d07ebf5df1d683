#include "cli_common.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "gausshand/core/shipped_models.h"

namespace gausshand::cli {

std::string ModelsDir() { return ShippedModelsDir(); }

std::string DefaultModelPath(const std::string& file) { return ShippedModelPath(file); }

void SetTrackedJoints(const HandJoints& joints, const Camera& depth_camera, TrackedHand* hand) {
  const Eigen::Quaterniond world_from_camera(depth_camera.world_from_camera.linear());
  for (int j = 0; j < kNumJoints; ++j) {
    hand->joints[j] = depth_camera.world_from_camera * joints.positions[j];
    hand->joint_rotations[j] = (world_from_camera * joints.orientations[j]).normalized();
    hand->joint_radii[j] = joints.radii[j];
  }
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
