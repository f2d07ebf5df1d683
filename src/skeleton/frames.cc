#include "gausshand/skeleton/frames.h"

#include "gausshand/core/rotation.h"

namespace gausshand {
namespace {

// Exactly the identity: the conversions then return their input (so outputs of sequences
// with an identity camera do not depend on rounding in a no-op transform).
bool IsIdentity(const Eigen::Isometry3d& T) { return T.matrix().isIdentity(0.0); }

JointPositions MovePositions(const Eigen::Isometry3d& b_from_a, const JointPositions& in_a) {
  if (IsIdentity(b_from_a)) return in_a;
  JointPositions out;
  for (int j = 0; j < kNumJoints; ++j) out[j] = b_from_a * in_a[j];
  return out;
}

HandJoints MoveJoints(const Eigen::Isometry3d& b_from_a, const HandJoints& in_a) {
  if (IsIdentity(b_from_a)) return in_a;
  HandJoints out = in_a;
  out.positions = MovePositions(b_from_a, in_a.positions);
  const Eigen::Quaterniond q(b_from_a.linear());
  for (int j = 0; j < kNumJoints; ++j) out.orientations[j] = (q * in_a.orientations[j]).normalized();
  return out;
}

Dofs MoveRoot(const Eigen::Isometry3d& b_from_a, const Dofs& in_a) {
  if (IsIdentity(b_from_a)) return in_a;
  Dofs out = in_a;
  out.head<3>() = b_from_a * Eigen::Vector3d(in_a.head<3>());
  out.segment<3>(3) = LogSO3(b_from_a.linear() * ExpSO3(in_a.segment<3>(3)));
  return out;
}

}  // namespace

// The inverse of an exact identity is an exact identity (translation -0.0), so the
// *ToCamera conversions also return their input for an identity camera.
JointPositions JointPositionsToWorld(const Eigen::Isometry3d& world_from_camera,
                                     const JointPositions& positions_in_camera) {
  return MovePositions(world_from_camera, positions_in_camera);
}

JointPositions JointPositionsToCamera(const Eigen::Isometry3d& world_from_camera,
                                      const JointPositions& positions_in_world) {
  return MovePositions(world_from_camera.inverse(), positions_in_world);
}

HandJoints HandJointsToWorld(const Eigen::Isometry3d& world_from_camera,
                             const HandJoints& in_camera) {
  return MoveJoints(world_from_camera, in_camera);
}

HandJoints HandJointsToCamera(const Eigen::Isometry3d& world_from_camera,
                              const HandJoints& in_world) {
  return MoveJoints(world_from_camera.inverse(), in_world);
}

Dofs DofsToWorld(const Eigen::Isometry3d& world_from_camera, const Dofs& dofs_in_camera) {
  return MoveRoot(world_from_camera, dofs_in_camera);
}

Dofs DofsToCamera(const Eigen::Isometry3d& world_from_camera, const Dofs& dofs_in_world) {
  return MoveRoot(world_from_camera.inverse(), dofs_in_world);
}

}  // namespace gausshand
