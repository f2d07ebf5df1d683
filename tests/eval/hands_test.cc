#include "gausshand/eval/hands.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gausshand {
namespace {

std::array<Eigen::Vector3d, kNumJoints> HandAt(double x) {
  std::array<Eigen::Vector3d, kNumJoints> j;
  for (int k = 0; k < kNumJoints; ++k) j[k] = Eigen::Vector3d(x + 0.001 * k, 0.002 * k, 0.5);
  return j;
}

GroundTruthFrame TwoHands(int frame) {
  GroundTruthFrame g;
  g.frame = frame;
  GroundTruthHand r, l;
  r.handedness = "right", r.joints = HandAt(-0.1);
  l.handedness = "left", l.joints = HandAt(0.1);
  g.hands = {r, l};
  return g;
}

TrackedHand Predicted(int id, const std::string& handedness, double x) {
  TrackedHand h;
  h.id = id;
  h.handedness = handedness;
  h.joints = HandAt(x);
  return h;
}

TEST(EvaluateHands, CountsErrorsSwapsAndHandedness) {
  std::vector<GroundTruthFrame> gt;
  std::vector<PoseRecord> pred;
  for (int i = 0; i < 10; ++i) {
    gt.push_back(TwoHands(i));
    PoseRecord r;
    r.frame = i;
    // The right hand 5 mm off in x everywhere; from frame 6 the two ids are exchanged (two
    // swaps), and frames 3-4 label the left hand "right".
    const bool swapped = i >= 6;
    r.hands.push_back(Predicted(swapped ? 1 : 0, "right", -0.095));
    if (i != 8) r.hands.push_back(Predicted(swapped ? 0 : 1, i == 3 || i == 4 ? "right" : "left", 0.1));
    pred.push_back(r);
  }
  HandsEvalReport report;
  ASSERT_TRUE(EvaluateHands(gt, pred, HandsEvalOptions(), &report).ok());
  ASSERT_EQ(report.hands.size(), 2u);
  EXPECT_EQ(report.frames, 10);
  EXPECT_EQ(report.hands[0].matched_frames, 10);
  EXPECT_NEAR(report.hands[0].mean_fingertip_error_mm, 5.0, 1e-9);
  EXPECT_EQ(report.hands[1].matched_frames, 9);  // frame 8 has no left hand
  EXPECT_NEAR(report.hands[1].mean_fingertip_error_mm, 0.0, 1e-9);
  EXPECT_NEAR(report.hands[1].fraction_below_20mm, 0.9, 1e-12);
  EXPECT_EQ(report.hands[0].identity_swaps, 1);
  EXPECT_EQ(report.hands[1].identity_swaps, 1);
  EXPECT_EQ(report.identity_swaps, 2);
  EXPECT_NEAR(report.swaps_per_1000_frames, 200.0, 1e-9);
  EXPECT_EQ(report.hands[1].handedness_correct, 7);
  EXPECT_NEAR(report.handedness_accuracy, 17.0 / 19.0, 1e-12);
  // Untracked hands and hands beyond the gate are not matched.
  pred[0].hands[0].tracked = false;
  pred[1].hands[0].joints = HandAt(-0.5);
  ASSERT_TRUE(EvaluateHands(gt, pred, HandsEvalOptions(), &report).ok());
  EXPECT_EQ(report.hands[0].matched_frames, 8);
  EXPECT_NE(HandsEvalReportToJson(report).find("\"identity_swaps\""), std::string::npos);
  EXPECT_NE(FormatHandsEvalTable(report).find("swaps"), std::string::npos);
  HandsEvalOptions bad;
  bad.match_gate_m = std::nan("");
  EXPECT_FALSE(EvaluateHands(gt, pred, bad, &report).ok());
}

}  // namespace
}  // namespace gausshand
