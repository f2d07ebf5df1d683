// Helpers shared by the gesture tests.
#pragma once

#include <string>

#include "gausshand/gestures/features.h"
#include "gausshand/gestures/synthetic.h"

namespace gausshand::testing_util {

// Joints of a named synthetic pose, palm towards the camera, for a right or left hand.
inline HandJoints PoseJoints(const std::string& pose, Handedness h, double scale = 1.0) {
  SkeletonDefinition def = ScaleDefinition(DefaultRightHandDefinition(), scale);
  if (h == Handedness::kLeft) def = MirrorDefinition(def);
  const Skeleton skeleton(def);
  Eigen::Vector3d r = PalmTowardsCameraRotation();
  if (h == Handedness::kLeft) r = Eigen::Vector3d(r.x(), -r.y(), -r.z());
  return ComputeJoints(skeleton, MakeHandDofs(Eigen::Vector3d(0.0, 0.08, 0.45), r,
                                              SyntheticPoseFingerDofs(pose)));
}

inline std::string TempPath(const std::string& name) {
  return std::string(GAUSSHAND_BINARY_DIR) + "/gestures_test_" + name;
}

}  // namespace gausshand::testing_util
