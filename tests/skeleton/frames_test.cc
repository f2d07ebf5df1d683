#include "gausshand/skeleton/frames.h"

#include <gtest/gtest.h>

#include "gausshand/core/rotation.h"

namespace gausshand {
namespace {

Eigen::Isometry3d CameraPose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(Eigen::Vector3d(0.3, -1.1, 0.4));
  T.translation() = Eigen::Vector3d(0.4, -0.2, 1.3);
  return T;
}

Dofs SomePose() {
  Dofs d = Dofs::Zero();
  d.head<3>() = Eigen::Vector3d(0.03, -0.02, 0.45);
  d.segment<3>(3) = Eigen::Vector3d(0.2, 2.5, -0.7);
  for (int k = 6; k < kNumDofs; ++k) d[k] = 0.05 * (k % 5) - 0.05;
  return d;
}

// The root transform of the DOFs and the transform of the joints agree: posing the moved
// DOFs gives the moved joints (positions and orientations).
TEST(Frames, DofsAndJointsMoveTogether) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  const Eigen::Isometry3d T = CameraPose();
  const Dofs d = SomePose();
  const HandJoints in_camera = ComputeJoints(skeleton, d);
  const HandJoints moved = HandJointsToWorld(T, in_camera);
  const HandJoints posed = ComputeJoints(skeleton, DofsToWorld(T, d));
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_LT((moved.positions[j] - posed.positions[j]).norm(), 1e-12) << j;
    EXPECT_LT(moved.orientations[j].angularDistance(posed.orientations[j]), 1e-9) << j;
    EXPECT_LT((moved.positions[j] - T * in_camera.positions[j]).norm(), 1e-12) << j;
    EXPECT_EQ(moved.radii[j], in_camera.radii[j]);
  }
  const JointPositions p = JointPositionsToWorld(T, in_camera.positions);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_LT((p[j] - moved.positions[j]).norm(), 1e-15);
  EXPECT_EQ(DofsToWorld(T, d).tail<20>(), d.tail<20>());
}

TEST(Frames, ToCameraUndoesToWorld) {
  const Eigen::Isometry3d T = CameraPose();
  const Dofs d = SomePose();
  const Dofs back = DofsToCamera(T, DofsToWorld(T, d));
  EXPECT_LT((back - d).norm(), 1e-12);
  const HandJoints j = ComputeJoints(Skeleton(DefaultRightHandDefinition()), d);
  const HandJoints jb = HandJointsToCamera(T, HandJointsToWorld(T, j));
  const JointPositions pb = JointPositionsToCamera(T, JointPositionsToWorld(T, j.positions));
  for (int k = 0; k < kNumJoints; ++k) {
    EXPECT_LT((jb.positions[k] - j.positions[k]).norm(), 1e-12);
    EXPECT_LT((pb[k] - j.positions[k]).norm(), 1e-12);
    EXPECT_LT(jb.orientations[k].angularDistance(j.orientations[k]), 1e-9);
  }
}

// The identity camera of every sequence synth writes by default: outputs are the inputs,
// bit for bit (no rounding through exp/log).
TEST(Frames, IdentityIsExact) {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const Dofs d = SomePose();
  EXPECT_EQ(DofsToWorld(I, d), d);
  EXPECT_EQ(DofsToCamera(I, d), d);
  const HandJoints j = ComputeJoints(Skeleton(DefaultRightHandDefinition()), d);
  const HandJoints w = HandJointsToWorld(I, j);
  for (int k = 0; k < kNumJoints; ++k) {
    EXPECT_EQ(w.positions[k], j.positions[k]);
    EXPECT_EQ(w.orientations[k].coeffs(), j.orientations[k].coeffs());
  }
}

}  // namespace
}  // namespace gausshand
