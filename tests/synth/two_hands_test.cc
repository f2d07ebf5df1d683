#include "gausshand/synth/two_hands.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "gausshand/skeleton/joints.h"

namespace gausshand {
namespace {

TEST(TwoHands, ChoreographyIsContinuousAndVisitsEveryPhase) {
  std::set<std::string> phases;
  TwoHandPlacement last = TwoHandChoreography(0.0);
  EXPECT_EQ(last.phase, "side");
  EXPECT_NEAR(last.separation_m, 0.24, 1e-12);
  double min_separation = 1.0;
  for (int i = 1; i <= 2 * 270; ++i) {  // two cycles at 30 fps
    const TwoHandPlacement p = TwoHandChoreography(i / 30.0);
    phases.insert(p.phase);
    EXPECT_LT(std::abs(p.separation_m - last.separation_m), 0.025) << "frame " << i;
    EXPECT_LT(std::abs(p.yaw_rad - last.yaw_rad), 0.1) << "frame " << i;
    EXPECT_LT(std::abs(p.right_dz_m - last.right_dz_m), 0.01) << "frame " << i;
    min_separation = std::min(min_separation, p.separation_m);
    last = p;
  }
  EXPECT_EQ(phases.size(), 6u);
  EXPECT_LT(min_separation, -0.1);  // crossed
}

TEST(TwoHands, TheLeftHandIsTheMirrorImageOfTheRight) {
  const Skeleton right(DefaultRightHandDefinition());
  const Skeleton left(MirrorDefinition(DefaultRightHandDefinition()));
  Dofs dofs = Dofs::Zero();
  dofs.head<3>() = Eigen::Vector3d(0.01, 0.08, 0.46);
  dofs.segment<3>(3) = Eigen::Vector3d(0.3, -0.4, 0.2);
  dofs(10) = 0.5, dofs(12) = 0.7, dofs(7) = 0.2;
  const Eigen::Vector3d centre(0.0, 0.03, 0.45);
  TwoHandPlacement p = TwoHandChoreography(2.0);
  p.yaw_rad = 0.6;
  const HandJoints r = ComputeJoints(right, PlaceHandInPair(dofs, centre, p, false));
  const HandJoints l = ComputeJoints(left, PlaceHandInPair(dofs, centre, p, true));
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector3d mirrored(2 * centre.x() - r.positions[j].x(), r.positions[j].y(), r.positions[j].z());
    EXPECT_LT((l.positions[j] - mirrored).norm(), 1e-9) << "joint " << j;
  }
  // The right hand is on the image's left of the pair's middle.
  EXPECT_LT(r.positions[kPalm].x(), centre.x());
}

}  // namespace
}  // namespace gausshand
