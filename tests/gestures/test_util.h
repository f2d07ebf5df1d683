// Helpers shared by the gesture tests.
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include "gausshand/core/rotation.h"
#include "gausshand/gestures/features.h"
#include "gausshand/gestures/synthetic.h"
#include "support/test_paths.h"

namespace gausshand::testing_util {

// Joints of a named synthetic pose, palm towards the camera with the fingers up, for a
// right or left hand, rolled by `roll_rad` about the camera's optical axis (positive: the
// fingers turn towards the image's left for a right hand; mirrored for a left hand).
// "thumbs_up" is shown as people show it: rolled by 1.3 rad so that the thumb points up
// (as in the synth gestures motion), unless `roll_rad` is given.
inline HandJoints PoseJoints(const std::string& pose, Handedness h, double scale = 1.0,
                             double roll_rad = std::numeric_limits<double>::quiet_NaN()) {
  SkeletonDefinition def = ScaleDefinition(DefaultRightHandDefinition(), scale);
  if (h == Handedness::kLeft) def = MirrorDefinition(def);
  const Skeleton skeleton(def);
  if (std::isnan(roll_rad)) roll_rad = pose == "thumbs_up" ? 1.3 : 0.0;
  // The right hand's rotation; the mirror below turns it into the left hand's.
  Eigen::Vector3d r = LogSO3(ExpSO3(Eigen::Vector3d(0, 0, -roll_rad)) *
                             ExpSO3(PalmTowardsCameraRotation()));
  if (h == Handedness::kLeft) r = Eigen::Vector3d(r.x(), -r.y(), -r.z());
  return ComputeJoints(skeleton, MakeHandDofs(Eigen::Vector3d(0.0, 0.08, 0.45), r,
                                              SyntheticPoseFingerDofs(pose)));
}

inline std::string TempPath(const std::string& name) {
  return testing_support::BinaryDir() + "/gestures_test_" + name;
}

}  // namespace gausshand::testing_util
