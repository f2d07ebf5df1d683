#include "gausshand/hands/identity.h"

#include <gtest/gtest.h>

namespace gausshand {
namespace {

HandObservation At(double x, double y, double z, double right_log_odds = 0.0) {
  HandObservation o;
  o.centroid_m = Eigen::Vector3d(x, y, z);
  o.right_log_odds = right_log_odds;
  return o;
}

TEST(HandIdentity, NewHandsAreEstablishedAfterAFewFrames) {
  HandIdentityTracker t;
  for (int i = 0; i < 3; ++i) {
    t.Update({At(0, 0, 0.5)});
    ASSERT_EQ(t.hands().size(), 1u);
    EXPECT_EQ(t.hands()[0].id, 0);
    EXPECT_EQ(t.hands()[0].established, i >= 2) << i;
  }
}

TEST(HandIdentity, CrossingHandsKeepTheirIds) {
  // Two hands moving towards each other in x at different depths, crossing at frame 50.
  HandIdentityTracker t;
  int a_id = -1, b_id = -1;
  for (int i = 0; i <= 100; ++i) {
    const double x = -0.25 + 0.005 * i;
    t.Update({At(x, 0.0, 0.45), At(-x, 0.01, 0.55)});
    const HandTrack* a = t.TrackOf(0);
    const HandTrack* b = t.TrackOf(1);
    ASSERT_NE(a, nullptr);
    ASSERT_NE(b, nullptr);
    if (i == 0) a_id = a->id, b_id = b->id;
    EXPECT_EQ(a->id, a_id) << "frame " << i;
    EXPECT_EQ(b->id, b_id) << "frame " << i;
  }
  EXPECT_EQ(t.hands().size(), 2u);
  // Labels are decided while the hands are on their sides and kept when they cross: the
  // first hand started on the image's left (the user's right, camera facing the user).
  EXPECT_EQ(t.TrackOf(0)->handedness, Handedness::kRight);
  EXPECT_EQ(t.TrackOf(1)->handedness, Handedness::kLeft);
}

TEST(HandIdentity, ModelEvidenceAddedAfterTheUpdate) {
  HandIdentityTracker t;
  for (int i = 0; i < 5; ++i) {
    std::vector<HandObservation> obs = {At(0.0, 0, 0.5)};
    t.Update(obs);
    obs[0].right_log_odds = -1.0;  // the left model fitted better
    t.AddModelEvidence(obs);
  }
  EXPECT_EQ(t.TrackOf(0)->handedness, Handedness::kLeft);
  // Decided: later evidence no longer changes it.
  for (int i = 0; i < 10; ++i) {
    std::vector<HandObservation> obs = {At(0.0, 0, 0.5, 2.0)};
    t.Update(obs);
    t.AddModelEvidence(obs);
  }
  EXPECT_EQ(t.TrackOf(0)->handedness, Handedness::kLeft);
}

TEST(HandIdentity, UnseenHandKeepsItsIdForTwentyFrames) {
  HandIdentityTracker t;
  for (int i = 0; i < 5; ++i) t.Update({At(0.1, 0, 0.5), At(-0.1, 0, 0.5)});
  const int right_one = t.TrackOf(0)->id;
  for (int i = 0; i < 20; ++i) t.Update({At(-0.1, 0, 0.5)});  // the first hand leaves
  EXPECT_EQ(t.hands().size(), 2u);
  t.Update({At(-0.1, 0, 0.5), At(0.11, 0, 0.5)});  // and comes back
  EXPECT_EQ(t.TrackOf(1)->id, right_one);
  for (int i = 0; i < 21; ++i) t.Update({At(-0.1, 0, 0.5)});  // gone for longer: dropped
  EXPECT_EQ(t.hands().size(), 1u);
  t.Update({At(-0.1, 0, 0.5), At(0.1, 0, 0.5)});
  EXPECT_NE(t.TrackOf(1)->id, right_one);
  EXPECT_FALSE(t.TrackOf(1)->established);
}

TEST(HandIdentity, HandednessFromTheModelAndNeverTwoAlike) {
  HandIdentityTracker t;
  for (int i = 0; i < 10; ++i) t.Update({At(0.1, 0, 0.5, -1.0), At(-0.1, 0, 0.5, 1.0)});
  EXPECT_EQ(t.TrackOf(0)->handedness, Handedness::kLeft);
  EXPECT_EQ(t.TrackOf(1)->handedness, Handedness::kRight);
  // Both now say "right" weakly: the one with the weaker evidence gives way.
  t.Update({At(0.1, 0, 0.5, 0.5), At(-0.1, 0, 0.5, 0.5)});
  EXPECT_NE(t.TrackOf(0)->handedness, t.TrackOf(1)->handedness);
  EXPECT_EQ(t.TrackOf(1)->handedness, Handedness::kRight);
}

TEST(HandIdentity, PlaceRuleWithoutAModel) {
  // Camera facing the user: the user's right hand is on the image's left (negative x).
  HandIdentityTracker facing;
  for (int i = 0; i < 5; ++i) facing.Update({At(0.1, 0, 0.5), At(-0.1, 0, 0.5)});
  EXPECT_EQ(facing.TrackOf(0)->handedness, Handedness::kLeft);
  EXPECT_EQ(facing.TrackOf(1)->handedness, Handedness::kRight);
  HandIdentityOptions o;
  o.camera_faces_user = false;
  HandIdentityTracker behind(o);
  for (int i = 0; i < 5; ++i) behind.Update({At(0.1, 0, 0.5), At(-0.1, 0, 0.5)});
  EXPECT_EQ(behind.TrackOf(0)->handedness, Handedness::kRight);
  // One hand alone, its forearm leaving towards the image's left: a right hand.
  HandIdentityTracker one;
  HandObservation o1 = At(0, 0, 0.5);
  o1.forearm_direction = Eigen::Vector3d(-0.7, 0.7, 0.1).normalized();
  for (int i = 0; i < 3; ++i) one.Update({o1});
  EXPECT_EQ(one.TrackOf(0)->handedness, Handedness::kRight);
}

// Two hands, labelled by model evidence; the right one (id 0) is at x = -0.1.
HandIdentityTracker TwoDecidedHands() {
  HandIdentityTracker t;
  for (int i = 0; i < 8; ++i) t.Update({At(-0.1, 0, 0.5, 1.0), At(0.1, 0, 0.5, -1.0)});
  return t;
}

TEST(HandIdentity, AHandFoundAgainElsewhereTakesItsIdBackByItsLabel) {
  HandIdentityTracker t = TwoDecidedHands();
  ASSERT_EQ(t.TrackOf(0)->id, 0);
  ASSERT_EQ(t.TrackOf(0)->handedness, Handedness::kRight);
  // The right hand is lost for 3 frames and found again 25 cm away (beyond the gate).
  for (int i = 0; i < 3; ++i) t.Update({At(0.1, 0, 0.5)});
  std::vector<int> reported;
  for (int i = 0; i < 8; ++i) {
    t.Update({At(0.1, 0, 0.5), At(-0.1, 0.25, 0.5, 1.0)});
    const HandTrack* found = t.TrackOf(1);
    ASSERT_NE(found, nullptr);
    if (found->established) reported.push_back(found->id);
    if (i == 5) {  // its label decided with this frame: it takes id 0 back
      ASSERT_EQ(t.renamed().size(), 1u);
      EXPECT_EQ(t.renamed()[0].to, 0);
    } else {
      EXPECT_TRUE(t.renamed().empty()) << i;
    }
  }
  // Not reported under its new id first, only under its own one once decided.
  ASSERT_FALSE(reported.empty());
  for (int id : reported) EXPECT_EQ(id, 0);
  EXPECT_EQ(t.TrackOf(1)->handedness, Handedness::kRight);
  EXPECT_EQ(t.hands().size(), 2u);  // the old track of id 0 is gone
}

TEST(HandIdentity, ARememberedIdComesBackAfterTheUncertaintyCounter) {
  HandIdentityTracker t = TwoDecidedHands();
  for (int i = 0; i < 40; ++i) t.Update({At(0.1, 0, 0.5)});  // the right hand gone 40 frames
  ASSERT_EQ(t.hands().size(), 1u);
  for (int i = 0; i < 6; ++i) t.Update({At(0.1, 0, 0.5), At(-0.05, 0.1, 0.5, 1.0)});
  EXPECT_EQ(t.TrackOf(1)->id, 0);
  EXPECT_TRUE(t.TrackOf(1)->established);
  // Forgotten after remember_frames: a new id.
  HandIdentityOptions o;
  o.remember_frames = 0;
  HandIdentityTracker forgetful(o);
  for (int i = 0; i < 8; ++i) forgetful.Update({At(-0.1, 0, 0.5, 1.0), At(0.1, 0, 0.5, -1.0)});
  for (int i = 0; i < 40; ++i) forgetful.Update({At(0.1, 0, 0.5)});
  for (int i = 0; i < 6; ++i) forgetful.Update({At(0.1, 0, 0.5), At(-0.05, 0.1, 0.5, 1.0)});
  EXPECT_EQ(forgetful.TrackOf(1)->id, 2);
}

TEST(HandIdentity, ADecidingTrackShownTheOtherLabelKeepsItsEvidence) {
  HandIdentityTracker t;
  for (int i = 0; i < 8; ++i) t.Update({At(-0.1, 0, 0.5, 1.0)});  // a right hand, decided
  // A second hand with right-hand evidence: shown "left" while deciding, its evidence kept.
  t.Update({At(-0.1, 0, 0.5), At(0.1, 0, 0.5, 2.0)});
  EXPECT_EQ(t.TrackOf(1)->handedness, Handedness::kLeft);
  EXPECT_GT(t.TrackOf(1)->right_log_odds, 1.0);
}

TEST(HandIdentity, OptionsAreChecked) {
  HandIdentityOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.gate_m = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("gate_m"), std::string::npos);
  o = HandIdentityOptions();
  o.remember_frames = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("remember_frames"), std::string::npos);
}

}  // namespace
}  // namespace gausshand
