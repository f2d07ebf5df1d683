#include "gausshand/skeleton/joints.h"

#include <set>

#include <gtest/gtest.h>

namespace gausshand {
namespace {

HandJoints RestJoints() { return ComputeJoints(Skeleton(DefaultRightHandDefinition()), Dofs::Zero()); }

TEST(JointsTest, NamesFollowOpenXrOrder) {
  const auto& n = JointNames();
  EXPECT_EQ(n[0], "palm");
  EXPECT_EQ(n[1], "wrist");
  EXPECT_EQ(n[5], "thumb_tip");
  EXPECT_EQ(n[6], "index_metacarpal");
  EXPECT_EQ(n[13], "middle_intermediate");
  EXPECT_EQ(n[25], "little_tip");
  const std::set<std::string> unique(n.begin(), n.end());
  EXPECT_EQ(unique.size(), static_cast<size_t>(kNumJoints));
  EXPECT_EQ(FingertipJoints()[0], kThumbTip);
  EXPECT_EQ(FingertipJoints()[4], kLittleTip);
}

TEST(JointsTest, RestJointsMatchWebXrMeshAndPalmIsMidMetacarpal) {
  const HandJoints j = RestJoints();
  EXPECT_LT(j.positions[kWrist].norm(), 1e-12);
  EXPECT_LT((j.positions[kPalm] - 0.5 * (j.positions[kMiddleMetacarpal] + j.positions[kMiddleProximal]))
                .norm(), 1e-12);
  // Index proximal joint to the end of the index finger of the WebXR hand: 92.1 mm (to
  // the mesh's own tip joint, which lies inside the finger, 81.1 mm).
  EXPECT_NEAR((j.positions[kIndexTip] - j.positions[kIndexProximal]).norm(), 0.0921, 0.0005);
  for (int k = 0; k < kNumJoints; ++k) EXPECT_NEAR(j.orientations[k].norm(), 1.0, 1e-12);
}

TEST(JointsTest, WebXrIsOpenXrWithoutPalm) {
  const auto& m = WebXrFromOpenXr();
  ASSERT_EQ(m.size(), 25u);
  for (int i = 0; i < 25; ++i) EXPECT_EQ(m[i], i + 1);
  EXPECT_EQ(WebXrJointNames()[0], "wrist");
  EXPECT_EQ(WebXrJointNames()[24], "pinky-finger-tip");
}

TEST(JointsTest, MediaPipeOrder) {
  const auto& m = MediaPipeFromOpenXr();
  ASSERT_EQ(m.size(), 21u);
  EXPECT_EQ(m[0], kWrist);
  EXPECT_EQ(m[1], kThumbMetacarpal);  // THUMB_CMC
  EXPECT_EQ(m[4], kThumbTip);
  EXPECT_EQ(m[5], kIndexProximal);  // INDEX_FINGER_MCP
  EXPECT_EQ(m[8], kIndexTip);
  EXPECT_EQ(m[12], kMiddleTip);
  EXPECT_EQ(m[16], kRingTip);
  EXPECT_EQ(m[17], kLittleProximal);  // PINKY_MCP
  EXPECT_EQ(m[20], kLittleTip);
}

TEST(JointsTest, Mano21OrderHasPinkyBeforeRingAndTipsAppended) {
  const auto& m = Mano21FromOpenXr();
  ASSERT_EQ(m.size(), 21u);
  EXPECT_EQ(m[0], kWrist);
  EXPECT_EQ(m[1], kIndexProximal);
  EXPECT_EQ(m[4], kMiddleProximal);
  EXPECT_EQ(m[7], kLittleProximal);
  EXPECT_EQ(m[10], kRingProximal);
  EXPECT_EQ(m[13], kThumbMetacarpal);
  EXPECT_EQ(m[15], kThumbDistal);
  const std::vector<int> tips(m.begin() + 16, m.end());
  EXPECT_EQ(tips, std::vector<int>({kThumbTip, kIndexTip, kMiddleTip, kRingTip, kLittleTip}));
}

TEST(JointsTest, UnityXrHandsOrderHasWristThenPalm) {
  const auto& m = UnityXrHandsFromOpenXr();
  ASSERT_EQ(m.size(), 26u);
  EXPECT_EQ(m[0], kWrist);
  EXPECT_EQ(m[1], kPalm);
  EXPECT_EQ(m[2], kThumbMetacarpal);
  EXPECT_EQ(m[25], kLittleTip);
}

TEST(JointsTest, ConvertJointsPicksPositions) {
  const HandJoints j = RestJoints();
  const auto mp = ConvertJoints(j.positions, MediaPipeFromOpenXr());
  ASSERT_EQ(mp.size(), 21u);
  EXPECT_EQ(mp[8], j.positions[kIndexTip]);
  const auto mano = ConvertJoints(j.positions, Mano21FromOpenXr());
  EXPECT_EQ(mano[7], j.positions[kLittleProximal]);
}

TEST(JointsTest, JointOfBoneIsTheJointOfTheSameName) {
  for (int b = 0; b < kNumBones; ++b) {
    const int j = JointOfBone(b);
    ASSERT_GE(j, 0);
    ASSERT_LT(j, kNumJoints);
    EXPECT_EQ(JointNames()[j], BoneNames()[b]);
    EXPECT_EQ(BoneOfJoint(j), b);
  }
}

}  // namespace
}  // namespace gausshand
