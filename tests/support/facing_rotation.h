// Test support: the rotation that turns a hand skeleton's rest pose to face the camera, the
// start of the tests' known poses (tests/tracker/testing.h FacingPose, the fit-quality
// test's open hand).
#pragma once

#include <Eigen/Core>

#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

// camera_from_rest for `definition`'s rest pose (wrist at the origin): the middle finger
// points to image -y (up) and the back of the hand (+Y of the middle metacarpal, bone 8)
// away from the camera (+z).
inline Eigen::Matrix3d FacingRotation(const SkeletonDefinition& definition) {
  const Skeleton sk(definition);
  PoseKinematics kin;
  sk.Compute(Dofs::Zero(), &kin);
  const Eigen::Vector3d fingers = sk.Fingertip(kin, 2).normalized();  // wrist at origin
  Eigen::Vector3d back = kin.world_from_bone[8].linear().col(1);      // +Y of middle metacarpal
  back = (back - back.dot(fingers) * fingers).normalized();
  Eigen::Matrix3d from, to;
  from.col(0) = fingers;
  from.col(1) = back;
  from.col(2) = fingers.cross(back);
  to.col(0) = Eigen::Vector3d(0, -1, 0);
  to.col(1) = Eigen::Vector3d(0, 0, 1);
  to.col(2) = to.col(0).cross(to.col(1));
  return to * from.transpose();
}

}  // namespace gausshand
