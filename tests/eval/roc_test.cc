// eval/roc.h: ROC curves and AUC of known scores (ties count half), the operating point's
// counts, the labelling of tracked frames, and the plot.
#include "gausshand/eval/roc.h"

#include <cmath>

#include <gtest/gtest.h>

#include "gausshand/io/png.h"
#include "gausshand/skeleton/joints.h"
#include "io/io_test_util.h"

namespace gausshand {
namespace {

TEST(Roc, KnownScoresGiveKnownCurveAndArea) {
  // Positives 0.9, 0.7; negatives 0.8, 0.6: of the 4 pairs, 3 rank right -> AUC 0.75.
  RocCurve c;
  ASSERT_TRUE(ComputeRoc({0.9, 0.8, 0.7, 0.6}, {true, false, true, false}, &c).ok());
  EXPECT_DOUBLE_EQ(c.auc, 0.75);
  EXPECT_EQ(c.positives, 2);
  EXPECT_EQ(c.negatives, 2);
  ASSERT_EQ(c.tpr.size(), 5u);
  EXPECT_EQ(c.tpr.front(), 0.0);
  EXPECT_EQ(c.fpr.front(), 0.0);
  EXPECT_EQ(c.tpr.back(), 1.0);
  EXPECT_EQ(c.fpr.back(), 1.0);
  EXPECT_EQ(c.thresholds[1], 0.9);
  EXPECT_EQ(c.tpr[1], 0.5);
  EXPECT_EQ(c.fpr[1], 0.0);
  // Perfect separation, and all scores tied (chance: a tie counts half).
  ASSERT_TRUE(ComputeRoc({0.9, 0.8, 0.2, 0.1}, {true, true, false, false}, &c).ok());
  EXPECT_DOUBLE_EQ(c.auc, 1.0);
  ASSERT_TRUE(ComputeRoc({0.5, 0.5, 0.5}, {true, false, false}, &c).ok());
  EXPECT_DOUBLE_EQ(c.auc, 0.5);
  EXPECT_EQ(c.tpr.size(), 2u);
  // Errors.
  EXPECT_FALSE(ComputeRoc({0.5, 0.4}, {true, true}, &c).ok());
  EXPECT_FALSE(ComputeRoc({0.5}, {true, false}, &c).ok());
  EXPECT_FALSE(ComputeRoc({std::nan(""), 0.4}, {true, false}, &c).ok());
}

TEST(Roc, OperatingPointCounts) {
  const RocOperatingPoint p = RocAtThreshold({0.9, 0.8, 0.7, 0.6, 0.1}, {true, false, true, false, true}, 0.7);
  EXPECT_EQ(p.true_positives, 2);   // 0.9, 0.7 (>= threshold)
  EXPECT_EQ(p.false_positives, 1);  // 0.8
  EXPECT_EQ(p.false_negatives, 1);  // 0.1
  EXPECT_EQ(p.true_negatives, 1);   // 0.6
  EXPECT_DOUBLE_EQ(p.tpr, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.fpr, 0.5);
  EXPECT_TRUE(std::isnan(RocAtThreshold({0.9}, {true}, 0.5).fpr));
}

TEST(Roc, SamplesAreLabelledByFingertipError) {
  // Frame 0: hand, pose 10 mm off (good); 1: hand, 30 mm off (bad, untracked); 2: hand,
  // nothing reported; 3: no hand, a pose reported; 4: no hand, nothing.
  std::vector<GroundTruthFrame> gt(5);
  std::vector<PoseRecord> pred(5);
  for (int i = 0; i < 5; ++i) {
    gt[i].frame = pred[i].frame = i;
    GroundTruthHand g;
    for (int k = 0; k < kNumJoints; ++k) g.joints[k] = Eigen::Vector3d(0.01 * k, 0.0, 0.4);
    if (i < 3) gt[i].hands.push_back(g);
    TrackedHand h;
    h.confidence = 0.1 * i;
    h.confidence_cues = {{"similarity", 0.5}};
    for (int k = 0; k < kNumJoints; ++k) h.joints[k] = g.joints[k] + Eigen::Vector3d(0, i == 1 ? 0.03 : 0.01, 0);
    h.tracked = i != 1;
    if (i != 2 && i != 4) pred[i].hands.push_back(h);
  }
  std::vector<ConfidenceSample> s;
  ASSERT_TRUE(LabelConfidenceSamples(gt, pred, ConfidenceSampleOptions(), &s).ok());
  ASSERT_EQ(s.size(), 5u);
  EXPECT_TRUE(s[0].hand && s[0].reported && s[0].tracked && s[0].good);
  EXPECT_NEAR(s[0].error_mm, 10.0, 1e-9);
  EXPECT_EQ(s[0].cues.at("similarity"), 0.5);
  EXPECT_TRUE(s[1].hand && s[1].reported && !s[1].tracked && !s[1].good);
  EXPECT_NEAR(s[1].error_mm, 30.0, 1e-9);
  EXPECT_TRUE(s[2].hand && !s[2].reported && !s[2].good);
  EXPECT_TRUE(std::isnan(s[2].error_mm));
  EXPECT_TRUE(!s[3].hand && s[3].reported && !s[3].good);
  EXPECT_DOUBLE_EQ(s[3].confidence, 0.3);
  EXPECT_TRUE(!s[4].hand && !s[4].reported);
  pred.push_back(pred[0]);  // frame 0 twice
  EXPECT_FALSE(LabelConfidenceSamples(gt, pred, ConfidenceSampleOptions(), &s).ok());
  ConfidenceSampleOptions bad;
  bad.good_fit_mm = 0.0;
  EXPECT_FALSE(LabelConfidenceSamples(gt, {}, bad, &s).ok());
}

TEST(Roc, PlotIsWritten) {
  TempFolder tmp;
  RocCurve a, b;
  ASSERT_TRUE(ComputeRoc({0.9, 0.8, 0.7, 0.6}, {true, false, true, false}, &a).ok());
  ASSERT_TRUE(ComputeRoc({0.9, 0.8, 0.2, 0.1}, {true, true, false, false}, &b).ok());
  const RocOperatingPoint p = RocAtThreshold({0.9, 0.8, 0.7, 0.6}, {true, false, true, false}, 0.75);
  ASSERT_TRUE(WriteRocPng(tmp / "roc.png", "test", {&a, &b}, {"a", "b"}, {p, p}).ok());
  ColorImage plot;
  ASSERT_TRUE(ReadColorPng(tmp / "roc.png", &plot).ok());
  EXPECT_EQ(plot.width, 640);
  EXPECT_EQ(plot.height, 480);
  EXPECT_TRUE(WriteRocPng(tmp / "no_points.png", "test", {&a}, {"a"}, {}).ok());
  EXPECT_FALSE(WriteRocPng(tmp / "x.png", "test", {&a}, {"a", "b"}, {}).ok());
  EXPECT_FALSE(WriteRocPng(tmp / "x.png", "test", {&a}, {"a"}, {p, p}).ok());
  EXPECT_FALSE(WriteRocPng(tmp / "tiny.png", "test", {&a}, {"a"}, {}, 10, 10).ok());
}

}  // namespace
}  // namespace gausshand
