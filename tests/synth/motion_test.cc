#include "gausshand/synth/motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "gausshand/skeleton/joints.h"
#include "support/test_paths.h"
#include "support/options_test_util.h"

namespace gausshand {
namespace {

TEST(MotionTest, EveryMotionIsFiniteInLimitsAndSmooth) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  const DofLimits& limits = skeleton.definition().limits;
  for (const std::string& name : MotionNames()) {
    MotionOptions o;
    o.motion = name;
    o.seed = 9;
    MotionGenerator g;
    ASSERT_TRUE(MotionGenerator::Create(skeleton, o, &g).ok()) << name;
    Dofs prev;
    HandJoints prev_joints;
    double worst_step = 0;
    for (int f = 0; f < 450; ++f) {
      const MotionSample s = g.Sample(f);
      ASSERT_TRUE(s.dofs.allFinite()) << name << " frame " << f;
      for (int k = 6; k < kNumDofs; ++k) {
        EXPECT_GE(s.dofs[k], limits.lower[k] - 1e-9) << name << " " << DofNames()[k];
        EXPECT_LE(s.dofs[k], limits.upper[k] + 1e-9) << name << " " << DofNames()[k];
      }
      const HandJoints joints = ComputeJoints(skeleton, s.dofs);
      // In front of the camera at 0.25..0.8 m.
      EXPECT_GT(joints.positions[kPalm].z(), 0.25) << name;
      EXPECT_LT(joints.positions[kPalm].z(), 0.8) << name;
      if (f > 0)
        for (int j = 0; j < kNumJoints; ++j)
          worst_step = std::max(worst_step, (joints.positions[j] - prev_joints.positions[j]).norm());
      EXPECT_EQ(s.gesture.has_value(), name == "gestures");
      prev = s.dofs;
      prev_joints = joints;
    }
    // No teleports: at 30 fps no joint moves more than 6 cm between frames (fast: 12 cm).
    EXPECT_LT(worst_step, name == "fast" || name == "poses" ? 0.12 : 0.06) << name;
    EXPECT_GT(worst_step, 1e-4) << name << " does not move";
  }
}

TEST(MotionTest, SameSeedSameMotionOtherSeedOther) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  for (const std::string& name : {std::string("random"), std::string("fast"), std::string("pinch")}) {
    MotionOptions o;
    o.motion = name;
    o.seed = 5;
    MotionGenerator a, b, c;
    ASSERT_TRUE(MotionGenerator::Create(skeleton, o, &a).ok());
    ASSERT_TRUE(MotionGenerator::Create(skeleton, o, &b).ok());
    o.seed = 6;
    ASSERT_TRUE(MotionGenerator::Create(skeleton, o, &c).ok());
    EXPECT_EQ(a.Sample(77).dofs, b.Sample(77).dofs);
    EXPECT_NE(a.Sample(77).dofs, c.Sample(77).dofs);
  }
}

TEST(MotionTest, GesturesAreHeldInTurnWithNullTransitions) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  MotionOptions o;
  o.motion = "gestures";
  MotionGenerator g;
  ASSERT_TRUE(MotionGenerator::Create(skeleton, o, &g).ok());
  std::vector<std::string> order;
  int nulls = 0;
  for (int f = 0; f < 30 * 40; ++f) {
    const std::string label = *g.Sample(f).gesture;
    if (label.empty()) {
      ++nulls;
      continue;
    }
    if (order.empty() || order.back() != label) order.push_back(label);
  }
  ASSERT_GE(order.size(), StaticGestureNames().size());
  for (size_t i = 0; i < StaticGestureNames().size(); ++i) EXPECT_EQ(order[i], StaticGestureNames()[i]);
  EXPECT_GT(nulls, 100);
}

TEST(MotionTest, GestureHoldsFollowTheOptions) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  MotionOptions o;
  o.motion = "gestures";
  o.gesture_hold_min_s = 3.0;
  o.gesture_hold_max_s = 3.5;
  MotionGenerator g;
  ASSERT_TRUE(MotionGenerator::Create(skeleton, o, &g).ok());
  std::string current;
  int run = 0;
  std::vector<int> runs;
  for (int f = 0; f < 30 * 30; ++f) {
    const std::string label = *g.Sample(f).gesture;
    if (label == current) {
      ++run;
      continue;
    }
    if (!current.empty()) runs.push_back(run);
    current = label;
    run = 1;
  }
  ASSERT_GE(runs.size(), 5u);
  for (int r : runs) {
    EXPECT_GE(r, 89);
    EXPECT_LE(r, 106);
  }
  o.gesture_hold_max_s = 1.0;
  EXPECT_FALSE(MotionGenerator::Create(skeleton, o, &g).ok());
}

TEST(MotionTest, GesturePosesHaveTheirContacts) {
  for (double scale : {0.85, 1.0, 1.2}) {
    const Skeleton skeleton(ScaleDefinition(DefaultRightHandDefinition(), scale));
    Dofs d;
    for (const std::string& name : {std::string("pinch"), std::string("ok")}) {
      ASSERT_TRUE(GestureDofs(skeleton, name, &d).ok());
      const HandJoints j = ComputeJoints(skeleton, d);
      EXPECT_LT((j.positions[kThumbTip] - j.positions[kIndexTip]).norm(), 0.006 * scale) << name;
    }
    ASSERT_TRUE(GestureDofs(skeleton, "open", &d).ok());
    HandJoints j = ComputeJoints(skeleton, d);
    EXPECT_GT((j.positions[kThumbTip] - j.positions[kIndexTip]).norm(), 0.06 * scale);
    ASSERT_TRUE(GestureDofs(skeleton, "fist", &d).ok());
    j = ComputeJoints(skeleton, d);
    // Fingertips curled back close to the palm.
    for (int f = 1; f < kNumFingers; ++f)
      EXPECT_LT((j.positions[FingertipJoints()[f]] - j.positions[kPalm]).norm(), 0.06 * scale);
  }
  const Skeleton skeleton(DefaultRightHandDefinition());
  Dofs d;
  EXPECT_FALSE(GestureDofs(skeleton, "wave", &d).ok());
}

TEST(MotionTest, AnimbankRetargetsToInLimitPoses) {
  const std::string dir = testing_support::SharedDataDir() + "/poses/intel-animbank";
  if (!std::filesystem::exists(dir + "/animbank.pose")) GTEST_SKIP() << "animbank missing: " << dir;
  std::vector<Dofs> poses;
  ASSERT_TRUE(LoadAnimbankPoses(dir + "/animbank.pose", dir + "/model_hand.json", &poses).ok());
  EXPECT_EQ(poses.size(), 2336u);
  const Skeleton skeleton(DefaultRightHandDefinition());
  double mean_index_pip = 0;
  for (const Dofs& d : poses) {
    EXPECT_EQ(skeleton.Clamp(d), d);
    mean_index_pip += d[12];
  }
  mean_index_pip /= poses.size();
  EXPECT_GT(mean_index_pip, 0.3);  // the bank is full of bent fingers
  std::vector<Dofs> none;
  const Status s = LoadAnimbankPoses(dir + "/missing.pose", dir + "/model_hand.json", &none);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("missing.pose"), std::string::npos);
}

TEST(MotionTest, RejectsUnknownMotion) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  MotionOptions o;
  o.motion = "juggle";
  MotionGenerator g;
  const Status s = MotionGenerator::Create(skeleton, o, &g);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("juggle"), std::string::npos);
}

TEST(MotionTest, OptionsValidity) {
  const MotionOptions valid;
  ExpectInvalidField(valid, [](MotionOptions& o) { o.motion = "no_such_motion"; }, "no_such_motion");
  ExpectInvalidField(valid, [](MotionOptions& o) { o.fps = 0; }, "fps");
  // Below the minimum hold.
  ExpectInvalidField(valid, [](MotionOptions& o) { o.gesture_hold_max_s = 0.5; }, "gesture holds");
  ExpectInvalidField(valid, [](MotionOptions& o) { o.centre_m.z() = 0.1; }, "centre_m");
  ExpectInvalidField(valid, [](MotionOptions& o) { o.pose_bank.push_back(Dofs::Constant(std::nan(""))); },
                     "pose bank");
}

}  // namespace
}  // namespace gausshand
