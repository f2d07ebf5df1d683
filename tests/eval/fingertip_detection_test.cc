// Fingertip detection figures of `gausshand eval` (eval/evaluation.h,
// EvalReport::FingertipDetection) on known answers: hands without a skeleton (the classical
// mode) and skeleton hands scored alike, greedy pairing below the threshold, the active
// gesture per label, and the table and report.json fields.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "gausshand/eval/evaluation.h"

namespace gausshand {
namespace {

GroundTruthFrame Truth(int frame) {
  GroundTruthFrame gt;
  gt.frame = frame;
  GroundTruthHand hand;
  for (int k = 0; k < kNumJoints; ++k) hand.joints[k] = Eigen::Vector3d(0.03 * k, 0.0, 0.45);
  gt.hands.push_back(hand);
  return gt;
}

TrackedHand ContourHand(const GroundTruthFrame& gt, const std::vector<Eigen::Vector3d>& tips) {
  TrackedHand h;
  h.skeleton = false;
  h.palm = gt.hands[0].joints[kPalm] + Eigen::Vector3d(0, 0.010, 0);  // 10 mm off
  h.fingertips = tips;
  return h;
}

TEST(FingertipDetection, ContourHandsGivePrecisionRecallAndMatchedError) {
  std::vector<GroundTruthFrame> gt = {Truth(0), Truth(1), Truth(2)};
  gt[0].gesture = "count_3";
  gt[2].gesture = "fist";
  const auto& tip = FingertipJoints();
  const auto& g = gt[0].hands[0].joints;
  std::vector<PoseRecord> pred(3);
  for (int i = 0; i < 3; ++i) pred[i].frame = i;
  // Frame 0: thumb and index exact, middle 5 mm off, one false tip 50 mm from every tip.
  pred[0].hands.push_back(
      ContourHand(gt[0], {g[tip[0]], g[tip[1]], g[tip[2]] + Eigen::Vector3d(0.005, 0, 0),
                          g[tip[4]] + Eigen::Vector3d(0, 0.05, 0)}));
  pred[0].hands[0].gestures = {{"count_3", 0.4, false}, {"count_4", 0.9, true}};
  // Frame 1: no hand. Frame 2: a fist (no tips), fist active.
  pred[2].hands.push_back(ContourHand(gt[2], {}));
  pred[2].hands[0].gestures = {{"fist", 0.6, true}, {"count_0", 0.8, true}};
  EvalReport report;
  const Status s = Evaluate(gt, pred, EvalOptions(), &report);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(report.frames, 3);
  EXPECT_EQ(report.failed_frames, 1);
  EXPECT_EQ(report.frames_without_skeleton, 2);
  EXPECT_EQ(report.evaluated_frames, 0);
  EXPECT_TRUE(std::isnan(report.mean_fingertip_error_mm));
  const EvalReport::FingertipDetection& d = report.fingertip_detection;
  EXPECT_EQ(d.ground_truth_tips, 15);
  EXPECT_EQ(d.detected_tips, 4);
  EXPECT_EQ(d.matched_tips, 3);
  EXPECT_DOUBLE_EQ(d.precision, 0.75);
  EXPECT_DOUBLE_EQ(d.recall, 0.2);
  EXPECT_NEAR(d.mean_matched_error_mm, 5.0 / 3.0, 1e-9);
  EXPECT_NEAR(d.mean_palm_error_mm, 10.0, 1e-9);
  EXPECT_EQ(d.palm_hands, 2);
  // The active gesture of the label: count_3 was not active in frame 0, fist was in frame 2.
  EXPECT_EQ(report.gesture_active_by_label.at("count_3").correct, 0);
  EXPECT_EQ(report.gesture_active_by_label.at("fist").correct, 1);
  EXPECT_EQ(report.gesture_active_by_label.at("fist").frames, 1);
  const std::string table = FormatEvalTable(report);
  EXPECT_NE(table.find("n/a (no skeleton"), std::string::npos) << table;
  EXPECT_NE(table.find("precision 75.0 % (3 of 4 detected), recall 20.0 % (3 of 15)"),
            std::string::npos)
      << table;
  const nlohmann::json j = nlohmann::json::parse(EvalReportToJson(report));
  EXPECT_EQ(j["frames_without_skeleton"].get<int>(), 2);
  EXPECT_EQ(j["fingertip_detection"]["matched_tips"].get<int>(), 3);
  EXPECT_EQ(j["fingertip_detection"]["match_mm"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(j["fingertip_detection"]["precision"].get<double>(), 0.75);
  EXPECT_EQ(j["gesture_active_by_label"]["fist"]["correct"].get<int>(), 1);
}

TEST(FingertipDetection, SkeletonHandsAreScoredByTheirTipJoints) {
  std::vector<GroundTruthFrame> gt = {Truth(0), Truth(1)};
  std::vector<PoseRecord> pred(2);
  for (int i = 0; i < 2; ++i) {
    pred[i].frame = i;
    TrackedHand h;
    for (int k = 0; k < kNumJoints; ++k)
      h.joints[k] = gt[i].hands[0].joints[k] + Eigen::Vector3d(0, 0, 0.025 * i);
    pred[i].hands.push_back(h);
  }
  EvalReport report;
  ASSERT_TRUE(Evaluate(gt, pred, EvalOptions(), &report).ok());
  EXPECT_EQ(report.frames_without_skeleton, 0);
  EXPECT_EQ(report.evaluated_frames, 2);
  // Frame 1 is 25 mm off: beyond 20 mm, its tips are neither matched nor right.
  EXPECT_EQ(report.fingertip_detection.ground_truth_tips, 10);
  EXPECT_EQ(report.fingertip_detection.detected_tips, 10);
  EXPECT_EQ(report.fingertip_detection.matched_tips, 5);
  EXPECT_DOUBLE_EQ(report.fingertip_detection.recall, 0.5);
  EXPECT_EQ(report.fingertip_detection.mean_matched_error_mm, 0.0);
  EXPECT_NEAR(report.fingertip_detection.mean_palm_error_mm, 12.5, 1e-9);
  // A wider threshold matches them all.
  EvalOptions wide;
  wide.tip_match_mm = 30;
  ASSERT_TRUE(Evaluate(gt, pred, wide, &report).ok());
  EXPECT_EQ(report.fingertip_detection.matched_tips, 10);
  EXPECT_NEAR(report.fingertip_detection.mean_matched_error_mm, 12.5, 1e-9);
  // The table of skeleton hands has no detection lines (its output is as before).
  EXPECT_EQ(FormatEvalTable(report).find("fingertip detection"), std::string::npos);
}

TEST(FingertipDetection, EachTipIsMatchedOnceClosestFirstAndFalseHandsCount) {
  std::vector<GroundTruthFrame> gt = {Truth(0), GroundTruthFrame()};
  gt[1].frame = 1;  // no hand
  const auto& g = gt[0].hands[0].joints;
  const Eigen::Vector3d thumb = g[FingertipJoints()[0]];
  std::vector<PoseRecord> pred(2);
  pred[0].frame = 0;
  // Two detections by the thumb: the closer one matches, the other is a false detection.
  pred[0].hands.push_back(ContourHand(
      gt[0], {thumb + Eigen::Vector3d(0.008, 0, 0), thumb + Eigen::Vector3d(0.002, 0, 0)}));
  pred[1].frame = 1;
  pred[1].hands.push_back(ContourHand(gt[0], {thumb, thumb}));
  EvalReport report;
  ASSERT_TRUE(Evaluate(gt, pred, EvalOptions(), &report).ok());
  EXPECT_EQ(report.fingertip_detection.matched_tips, 1);
  EXPECT_EQ(report.fingertip_detection.detected_tips, 4);
  EXPECT_NEAR(report.fingertip_detection.mean_matched_error_mm, 2.0, 1e-9);
  EXPECT_EQ(report.false_hand_frames, 1);
  EvalOptions bad;
  bad.tip_match_mm = 0;
  const Status s = Evaluate(gt, pred, bad, &report);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("tip_match_mm"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace gausshand
