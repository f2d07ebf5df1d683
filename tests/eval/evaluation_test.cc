#include "gausshand/eval/evaluation.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gausshand/io/png.h"
#include "io/io_test_util.h"

namespace gausshand {
namespace {

std::vector<GroundTruthFrame> MakeGroundTruth(int n) {
  std::vector<GroundTruthFrame> gt(n);
  for (int i = 0; i < n; ++i) {
    gt[i].frame = i;
    GroundTruthHand hand;
    for (int k = 0; k < kNumJoints; ++k)
      hand.joints[k] = Eigen::Vector3d(0.01 * std::sin(k + i), 0.005 * k - 0.05, 0.4 + 0.001 * i);
    gt[i].hands.push_back(hand);
  }
  return gt;
}

std::vector<PoseRecord> PredictionsFrom(const std::vector<GroundTruthFrame>& gt, const Eigen::Vector3d& offset_m) {
  std::vector<PoseRecord> records;
  for (const GroundTruthFrame& f : gt) {
    PoseRecord r;
    r.frame = f.frame;
    for (const GroundTruthHand& g : f.hands) {
      TrackedHand h;
      h.handedness = g.handedness;
      for (int k = 0; k < kNumJoints; ++k) h.joints[k] = g.joints[k] + offset_m;
      r.hands.push_back(h);
    }
    records.push_back(r);
  }
  return records;
}

TEST(Evaluate, PerfectPredictionGivesZeroAndFullFractions) {
  const auto gt = MakeGroundTruth(10);
  EvalReport report;
  ASSERT_TRUE(Evaluate(gt, PredictionsFrom(gt, Eigen::Vector3d::Zero()), EvalOptions(), &report).ok());
  EXPECT_EQ(report.frames, 10);
  EXPECT_EQ(report.failed_frames, 0);
  EXPECT_EQ(report.mean_fingertip_error_mm, 0.0);
  EXPECT_EQ(report.median_fingertip_error_mm, 0.0);
  EXPECT_EQ(report.mean_joint_error_mm, 0.0);
  for (double e : report.per_finger_error_mm) EXPECT_EQ(e, 0.0);
  ASSERT_EQ(report.thresholds_mm.size(), 19u);
  EXPECT_EQ(report.thresholds_mm.front(), 10.0);
  EXPECT_EQ(report.thresholds_mm.back(), 100.0);
  for (double f : report.fraction_below) EXPECT_EQ(f, 1.0);
  EXPECT_FALSE(report.gesture_accuracy.has_value());
}

TEST(Evaluate, ConstantOffsetGivesThatOffset) {
  const auto gt = MakeGroundTruth(10);
  const Eigen::Vector3d offset = Eigen::Vector3d(2, -3, 6).normalized() * 0.007;  // 7 mm
  EvalReport report;
  ASSERT_TRUE(Evaluate(gt, PredictionsFrom(gt, offset), EvalOptions(), &report).ok());
  EXPECT_NEAR(report.mean_fingertip_error_mm, 7.0, 1e-9);
  EXPECT_NEAR(report.median_fingertip_error_mm, 7.0, 1e-9);
  EXPECT_NEAR(report.mean_joint_error_mm, 7.0, 1e-9);
  for (double e : report.per_finger_error_mm) EXPECT_NEAR(e, 7.0, 1e-9);
  for (double e : report.per_joint_error_mm) EXPECT_NEAR(e, 7.0, 1e-9);
  for (double f : report.fraction_below) EXPECT_EQ(f, 1.0);
  // A 12 mm offset is above the 10 mm threshold but within 15 mm.
  ASSERT_TRUE(Evaluate(gt, PredictionsFrom(gt, Eigen::Vector3d(0, 0, 0.012)), EvalOptions(), &report).ok());
  EXPECT_EQ(report.fraction_below[0], 0.0);
  EXPECT_EQ(report.fraction_below[1], 1.0);
}

TEST(Evaluate, MissingAndUntrackedFramesAreFailures) {
  const auto gt = MakeGroundTruth(10);
  auto pred = PredictionsFrom(gt, Eigen::Vector3d(0.005, 0, 0));
  pred.erase(pred.begin() + 7);              // frame 7 missing
  pred.erase(pred.begin() + 2);              // frame 2 missing
  pred[0].hands[0].tracked = false;          // frame 0 untracked
  pred[4].hands.clear();                     // frame 5: "hands": []
  pred[5].hands[0].handedness = "left";      // frame 6: wrong hand
  EvalReport report;
  ASSERT_TRUE(Evaluate(gt, pred, EvalOptions(), &report).ok());
  EXPECT_EQ(report.frames, 10);
  EXPECT_EQ(report.missing_frames, 2);
  EXPECT_EQ(report.untracked_frames, 3);
  EXPECT_EQ(report.failed_frames, 5);
  EXPECT_EQ(report.evaluated_frames, 5);
  EXPECT_NEAR(report.mean_fingertip_error_mm, 5.0, 1e-9);  // means over tracked frames only
  for (double f : report.fraction_below) EXPECT_DOUBLE_EQ(f, 0.5);
  EXPECT_TRUE(std::isinf(report.frame_fingertip_error_mm[2]));
  EvalOptions any_hand;
  any_hand.match_handedness = false;
  ASSERT_TRUE(Evaluate(gt, pred, any_hand, &report).ok());
  EXPECT_EQ(report.failed_frames, 4);
  // Nothing predicted at all: every frame failed, means undefined.
  ASSERT_TRUE(Evaluate(gt, {}, EvalOptions(), &report).ok());
  EXPECT_EQ(report.failed_frames, 10);
  EXPECT_TRUE(std::isnan(report.mean_fingertip_error_mm));
  for (double f : report.fraction_below) EXPECT_EQ(f, 0.0);
  const auto j = nlohmann::json::parse(EvalReportToJson(report));
  EXPECT_TRUE(j["mean_fingertip_error_mm"].is_null());
}

TEST(Evaluate, HandsReportedOnFramesWithoutAHandAreCounted) {
  auto gt = MakeGroundTruth(6);
  const auto pred_with_hands = PredictionsFrom(gt, Eigen::Vector3d::Zero());
  for (auto& f : gt) f.hands.clear();  // "hands": [] on every frame
  auto pred = pred_with_hands;
  pred[1].hands[0].tracked = false;  // reported but not tracked: not a hand
  pred[2].hands.clear();
  pred.erase(pred.begin() + 5);      // missing
  EvalReport report;
  ASSERT_TRUE(Evaluate(gt, pred, EvalOptions(), &report).ok());
  EXPECT_EQ(report.frames, 0);
  EXPECT_EQ(report.frames_without_hand, 6);
  EXPECT_EQ(report.false_hand_frames, 3);  // frames 0, 3, 4
  const auto j = nlohmann::json::parse(EvalReportToJson(report));
  EXPECT_EQ(j["false_hand_frames"], 3);
  EXPECT_NE(FormatEvalTable(report).find("a hand reported on 3"), std::string::npos);
}

TEST(Evaluate, TwoHandsAreMatchedByHandedness) {
  auto gt = MakeGroundTruth(3);
  for (auto& f : gt) {
    GroundTruthHand left = f.hands[0];
    left.handedness = "left";
    for (auto& p : left.joints) p.x() += 0.2;
    f.hands.push_back(left);
  }
  auto pred = PredictionsFrom(gt, Eigen::Vector3d(0, 0.004, 0));
  for (auto& r : pred) std::swap(r.hands[0], r.hands[1]);  // order must not matter
  EvalReport report;
  ASSERT_TRUE(Evaluate(gt, pred, EvalOptions(), &report).ok());
  EXPECT_EQ(report.failed_frames, 0);
  EXPECT_NEAR(report.mean_fingertip_error_mm, 4.0, 1e-9);
}

TEST(Evaluate, GestureAccuracyWhereLabelsExist) {
  auto gt = MakeGroundTruth(4);
  gt[0].gesture = "open";
  gt[1].gesture = "fist";
  gt[2].gesture = "";  // labelled "no gesture"
  // gt[3]: no label
  auto pred = PredictionsFrom(gt, Eigen::Vector3d::Zero());
  pred[0].hands[0].gestures = {{"fist", 0.5, true}, {"open", 0.9, true}};   // open: right
  pred[1].hands[0].gestures = {{"fist", 0.99, false}, {"open", 0.2, true}}; // open: wrong
  pred[2].hands[0].gestures = {{"open", 0.9, false}};                       // none: right
  pred[3].hands[0].gestures = {{"open", 0.9, true}};                        // not scored
  EvalReport report;
  ASSERT_TRUE(Evaluate(gt, pred, EvalOptions(), &report).ok());
  EXPECT_EQ(report.gesture_frames, 3);
  EXPECT_EQ(report.gesture_correct, 2);
  ASSERT_TRUE(report.gesture_accuracy.has_value());
  EXPECT_NEAR(*report.gesture_accuracy, 2.0 / 3.0, 1e-12);
  ASSERT_EQ(report.gesture_by_label.size(), 3u);
  EXPECT_EQ(report.gesture_by_label["open"].correct, 1);
  EXPECT_EQ(report.gesture_by_label["fist"].correct, 0);
  EXPECT_EQ(report.gesture_by_label["none"].frames, 1);
  EXPECT_EQ(report.gesture_by_label["none"].correct, 1);
  const auto j = nlohmann::json::parse(EvalReportToJson(report));
  EXPECT_NEAR(j["gesture_accuracy"].get<double>(), 2.0 / 3.0, 1e-12);
  EXPECT_EQ(j["gesture_by_label"]["open"]["frames"].get<int>(), 1);
}

TEST(Evaluate, ReportJsonHasFormatsKeysAndPlotIsWritten) {
  TempFolder tmp;
  const auto gt = MakeGroundTruth(20);
  auto pred = PredictionsFrom(gt, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < pred.size(); ++i)
    for (auto& p : pred[i].hands[0].joints) p.z() += 0.003 * i;  // 0..57 mm
  EvalReport report;
  ASSERT_TRUE(Evaluate(gt, pred, EvalOptions(), &report).ok());
  ASSERT_TRUE(WriteEvalReport(tmp / "report.json", report).ok());
  const auto j = nlohmann::json::parse(ReadText(tmp / "report.json"));
  for (const char* key : {"mean_fingertip_error_mm", "median_fingertip_error_mm", "mean_joint_error_mm",
                          "per_finger_error_mm", "fraction_below_mm", "frames", "failed_frames",
                          "gesture_accuracy"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["mean_fingertip_error_mm"].get<double>(), 28.5, 1e-9);
  EXPECT_NEAR(j["median_fingertip_error_mm"].get<double>(), 28.5, 1e-9);
  EXPECT_TRUE(j["per_finger_error_mm"].contains("thumb"));
  EXPECT_TRUE(j["per_finger_error_mm"].contains("little"));
  EXPECT_NEAR(j["fraction_below_mm"]["10"].get<double>(), 4.0 / 20, 1e-12);  // 0, 3, 6, 9 mm
  EXPECT_NEAR(j["fraction_below_mm"]["100"].get<double>(), 1.0, 1e-12);
  EXPECT_TRUE(j["gesture_accuracy"].is_null());
  ASSERT_TRUE(WriteErrorCurvePng(tmp / "curve.png", report, "test").ok());
  ColorImage plot;
  ASSERT_TRUE(ReadColorPng(tmp / "curve.png", &plot).ok());
  EXPECT_EQ(plot.width, 640);
  EXPECT_EQ(plot.height, 480);
  EXPECT_FALSE(FormatEvalTable(report).empty());
}

TEST(Evaluate, DegenerateReportsStillPlot) {
  TempFolder tmp;
  EvalReport report;
  ASSERT_TRUE(Evaluate({}, {}, EvalOptions(), &report).ok());  // no frames at all
  EXPECT_EQ(report.frames, 0);
  EXPECT_TRUE(WriteErrorCurvePng(tmp / "empty.png", report, "empty").ok());
  ASSERT_TRUE(Evaluate(MakeGroundTruth(3), {}, EvalOptions(), &report).ok());  // all failed
  EXPECT_TRUE(WriteErrorCurvePng(tmp / "failed.png", report, "failed").ok());
  EXPECT_FALSE(FormatEvalTable(report).empty());
  EXPECT_FALSE(WriteErrorCurvePng(tmp / "no_such_folder/x.png", report, "x").ok());
  EXPECT_FALSE(WriteErrorCurvePng(tmp / "tiny.png", report, "x", 10, 10).ok());
  EvalReport perfect;
  const auto gt = MakeGroundTruth(3);
  ASSERT_TRUE(Evaluate(gt, PredictionsFrom(gt, Eigen::Vector3d::Zero()), EvalOptions(), &perfect).ok());
  EXPECT_TRUE(WriteErrorCurvesPng(tmp / "two.png", {&report, &perfect}, {"failed", "perfect"}).ok());
  EXPECT_FALSE(WriteErrorCurvesPng(tmp / "bad.png", {&report, &perfect}, {"one label"}).ok());
}

TEST(Evaluate, DuplicateFramesAreAnError) {
  const auto gt = MakeGroundTruth(2);
  auto pred = PredictionsFrom(gt, Eigen::Vector3d::Zero());
  pred[1].frame = 0;
  EvalReport report;
  EXPECT_FALSE(Evaluate(gt, pred, EvalOptions(), &report).ok());
}

TEST(Evaluate, OptionsAreValidated) {
  std::string error;
  EXPECT_TRUE(EvalOptions().IsValid(&error)) << error;
  const std::vector<std::vector<double>> bad_thresholds = {
      {}, {10, 10}, {20, 10}, {-5, 10}, {0, 10}, {10, std::nan("")}};
  for (const std::vector<double>& t : bad_thresholds) {
    EvalOptions options;
    options.thresholds_mm = t;
    error.clear();
    EXPECT_FALSE(options.IsValid(&error)) << t.size();
    EXPECT_NE(error.find("thresholds_mm"), std::string::npos) << error;
    EvalReport report;
    const Status s = Evaluate({}, {}, options, &report);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("evaluation options: thresholds_mm"), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace gausshand
