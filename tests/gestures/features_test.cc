#include "gausshand/gestures/features.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "gestures/test_util.h"

namespace gausshand {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Feature(const PoseFeatures& f, const std::string& name) {
  const int i = FeatureIndex(name);
  EXPECT_GE(i, 0) << name;
  return i >= 0 ? f.values[i] : NAN;
}

// A hand laid out by hand: wrist at the origin, fingers straight along +y, palm facing -z,
// thumb towards +x (a right hand seen from the palm side has its thumb at the camera's +x
// when the palm faces the camera).
HandJoints FlatHand() {
  HandJoints j;
  j.positions[kWrist] = Eigen::Vector3d(0, 0, 0);
  const double xs[5] = {0.04, 0.025, 0.0, -0.02, -0.04};
  for (int f = 1; f < 5; ++f) {
    const int base = FingertipJoints()[f] - 4;
    for (int k = 0; k < 5; ++k)
      j.positions[base + k] = Eigen::Vector3d(xs[f], 0.01 + 0.08 * (k > 0) + 0.03 * std::max(0, k - 1), 0);
  }
  // Thumb: metacarpal base near the wrist, straight chain out to +x+y.
  for (int k = 0; k < 4; ++k)
    j.positions[kThumbMetacarpal + k] = Eigen::Vector3d(0.02 + 0.03 * k, 0.01 + 0.02 * k, 0);
  j.positions[kPalm] = 0.5 * (j.positions[kMiddleMetacarpal] + j.positions[kMiddleProximal]);
  return j;
}

TEST(FeaturesTest, NamesAreUniqueAndIndexed) {
  const auto& names = FeatureNames();
  std::set<std::string> unique(names.begin(), names.end());
  EXPECT_EQ(unique.size(), names.size());
  for (size_t i = 0; i < names.size(); ++i) EXPECT_EQ(FeatureIndex(names[i]), static_cast<int>(i));
  EXPECT_EQ(FeatureIndex("extension.pinky"), -1);
}

TEST(FeaturesTest, KnownAnswerOnAHandMadeHand) {
  HandJoints j = FlatHand();
  // Bend the index by exactly 90 degrees at the PIP joint: intermediate, distal and tip go
  // along -z (towards the palm side, which for this layout and a right hand is -z... the
  // curl angle does not depend on the side).
  const Eigen::Vector3d pip = j.positions[kIndexIntermediate];
  j.positions[kIndexDistal] = pip + Eigen::Vector3d(0, 0, -0.03);
  j.positions[kIndexTip] = pip + Eigen::Vector3d(0, 0, -0.06);
  PoseFeatures f;
  ASSERT_TRUE(ComputePoseFeatures(j, Handedness::kRight, FeatureOptions(), &f).ok());
  EXPECT_NEAR(f.curl_rad[2], 0.0, 1e-12);
  EXPECT_NEAR(f.extension[2], 1.0, 1e-12);
  EXPECT_NEAR(f.curl_rad[1], kPi / 2, 1e-12);
  // Bend: metacarpal (+y) against knuckle -> tip = (0, 0.03, -0.06).
  EXPECT_NEAR(f.bend_rad[1], std::atan2(0.06, 0.03), 1e-12);
  EXPECT_NEAR(f.extension[1], 1.0 - std::atan2(0.06, 0.03) / FeatureOptions().finger_max_bend_rad,
              1e-12);
  EXPECT_NEAR(f.bend_rad[2], 0.0, 1e-12);
  EXPECT_NEAR(f.palm.palm_length_m, 0.09, 1e-12);
  // Palm frame: forward +y, lateral towards the index (+x), normal = lateral x forward = +z.
  EXPECT_NEAR((f.palm.camera_from_palm.col(1) - Eigen::Vector3d(0, 1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((f.palm.camera_from_palm.col(0) - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((f.palm.camera_from_palm.col(2) - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR(Feature(f, "palm.facing_camera"), -1.0, 1e-12);
  // Middle points straight forward.
  EXPECT_NEAR(Feature(f, "direction.middle.forward"), 1.0, 1e-12);
  // Thumb tip to middle tip distance.
  EXPECT_NEAR(f.tip_distance_m[2],
              (j.positions[kThumbTip] - j.positions[kMiddleTip]).norm(), 1e-12);
}

TEST(FeaturesTest, PalmNormalLeavesThePalmForBothHands) {
  for (Handedness h : {Handedness::kRight, Handedness::kLeft}) {
    const HandJoints j = testing_util::PoseJoints("open", h);
    PoseFeatures f;
    ASSERT_TRUE(ComputePoseFeatures(j, h, FeatureOptions(), &f).ok());
    // OpenXR +Y of the palm joint points out of the back of the hand.
    const Eigen::Vector3d back = j.orientations[kPalm].toRotationMatrix().col(1);
    EXPECT_LT(f.palm.camera_from_palm.col(2).dot(back), -0.95) << HandednessName(h);
    EXPECT_GT(Feature(f, "palm.facing_camera"), 0.95) << HandednessName(h);
  }
}

TEST(FeaturesTest, FistAndOpenDifferAndCountsAreRight) {
  const std::pair<const char*, int> expected[] = {{"open", 5}, {"fist", 0}, {"point", 1},
                                                  {"v_sign", 2}, {"three", 3}, {"four", 4},
                                                  {"thumbs_up", 1}};
  for (const auto& [pose, count] : expected) {
    PoseFeatures f;
    ASSERT_TRUE(ComputePoseFeatures(testing_util::PoseJoints(pose, Handedness::kRight),
                                    Handedness::kRight, FeatureOptions(), &f)
                    .ok());
    EXPECT_EQ(f.extended_count, count) << pose;
  }
}

TEST(FeaturesTest, NormalizedFeaturesDoNotDependOnHandSize) {
  PoseFeatures small, large;
  ASSERT_TRUE(ComputePoseFeatures(testing_util::PoseJoints("ok", Handedness::kRight, 0.8),
                                  Handedness::kRight, FeatureOptions(), &small).ok());
  ASSERT_TRUE(ComputePoseFeatures(testing_util::PoseJoints("ok", Handedness::kRight, 1.25),
                                  Handedness::kRight, FeatureOptions(), &large).ok());
  for (const char* name : {"extension.index", "tip_distance_norm.middle", "thumb_tip.lateral",
                           "spread.index_middle", "openness"})
    EXPECT_NEAR(Feature(small, name), Feature(large, name), 1e-9) << name;
  EXPECT_NEAR(Feature(large, "tip_distance.middle") / Feature(small, "tip_distance.middle"),
              1.25 / 0.8, 1e-9);
}

TEST(FeaturesTest, CurlingAFingerLowersItsExtension) {
  double previous = 2.0;
  for (double pip_deg : {0.0, 30.0, 60.0, 90.0}) {
    FingerDofs fingers = SyntheticPoseFingerDofs("open");
    fingers[4 + 2] = pip_deg * kPi / 180;  // index PIP (DOF 12)
    const Skeleton skeleton(DefaultRightHandDefinition());
    const HandJoints j = ComputeJoints(
        skeleton, MakeHandDofs(Eigen::Vector3d(0, 0, 0.4), PalmTowardsCameraRotation(), fingers));
    PoseFeatures f;
    ASSERT_TRUE(ComputePoseFeatures(j, Handedness::kRight, FeatureOptions(), &f).ok());
    EXPECT_LT(f.extension[1], previous);
    previous = f.extension[1];
  }
}

TEST(FeaturesTest, BadInputIsAnError) {
  HandJoints j = testing_util::PoseJoints("open", Handedness::kRight);
  j.positions[kIndexTip].x() = NAN;
  PoseFeatures f;
  const Status s = ComputePoseFeatures(j, Handedness::kRight, FeatureOptions(), &f);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("index_tip"), std::string::npos) << s.message();
  HandJoints degenerate;
  for (auto& p : degenerate.positions) p.setZero();
  EXPECT_FALSE(ComputePoseFeatures(degenerate, Handedness::kRight, FeatureOptions(), &f).ok());
  FeatureOptions bad;
  bad.extended_threshold = 1.5;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace gausshand
