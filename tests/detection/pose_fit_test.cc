#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "gausshand/core/rotation.h"
#include "gausshand/detection/pose_fit.h"
#include "support/options_test_util.h"

namespace gausshand {
namespace {

Dofs RandomPose(std::mt19937_64* rng, const Skeleton& skeleton) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Dofs d = Dofs::Zero();
  d.segment<3>(0) = Eigen::Vector3d(0.05 * (U(*rng) - 0.5), 0.05 * (U(*rng) - 0.5), 0.4 + 0.1 * U(*rng));
  const Eigen::Vector3d axis = Eigen::Vector3d(U(*rng) - 0.5, U(*rng) - 0.5, U(*rng) - 0.5).normalized();
  d.segment<3>(3) = axis * (0.2 + 2.5 * U(*rng));
  const DofLimits& lim = skeleton.definition().limits;
  for (int i = 6; i < kNumDofs; ++i) d[i] = lim.lower[i] + (lim.upper[i] - lim.lower[i]) * (0.1 + 0.6 * U(*rng));
  return d;
}

TEST(PoseFitTest, RecoversKnownPoseFromAllJoints) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Dofs truth = RandomPose(&rng, skeleton);
    const HandJoints joints = ComputeJoints(skeleton, truth);
    std::vector<PointTarget> targets;
    for (int j = 0; j < kNumJoints; ++j) targets.push_back(JointTarget(skeleton, j, joints.positions[j]));
    // Start: translation and rotation perturbed, fingers at rest.
    Dofs pose = Dofs::Zero();
    pose.segment<3>(0) = truth.segment<3>(0) + Eigen::Vector3d(0.02, -0.01, 0.03);
    pose.segment<3>(3) = LeftIncrement(truth.segment<3>(3), Eigen::Vector3d(0.2, -0.15, 0.1));
    PoseFitOptions o;
    o.prior_weight = 1e-7;
    PoseFitSummary s;
    ASSERT_TRUE(FitPoseToPoints(skeleton, targets, o, &pose, &s).ok());
    const HandJoints fitted = ComputeJoints(skeleton, pose);
    double worst = 0;
    for (int j = 0; j < kNumJoints; ++j) worst = std::max(worst, (fitted.positions[j] - joints.positions[j]).norm());
    EXPECT_LT(worst, 0.003) << "trial " << trial << ": " << s.message << " rms " << s.rms_error_m;
    EXPECT_LT(s.final_cost, s.initial_cost);
  }
}

TEST(PoseFitTest, JointTargetPointsMatchJointsAtAnyPose) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  std::mt19937_64 rng(3);
  const Dofs pose = RandomPose(&rng, skeleton);
  PoseKinematics kin;
  skeleton.Compute(pose, &kin);
  const HandJoints joints = ComputeJoints(skeleton, kin, DefaultJointRadii());
  for (int j = 0; j < kNumJoints; ++j) {
    const PointTarget t = JointTarget(skeleton, j, Eigen::Vector3d::Zero());
    EXPECT_LT((kin.world_from_bone[t.bone] * t.point_in_bone - joints.positions[j]).norm(), 1e-9) << j;
  }
}

HandDetections PerfectDetections(const Skeleton& skeleton, const Dofs& pose) {
  const HandJoints j = ComputeJoints(skeleton, pose);
  HandDetections d;
  d.palm.found = true;
  d.palm.confidence = 1;
  d.palm.position_m = j.positions[kPalm];
  for (int f = 0; f < kNumFingers; ++f) {
    d.fingertips[f].found = true;
    d.fingertips[f].confidence = 1;
    d.fingertips[f].position_m = j.positions[FingertipJoints()[f]];
  }
  return d;
}

TEST(PoseFitTest, DetectionHypothesisFromPalmAndTips) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  std::mt19937_64 rng(5);
  int good = 0;
  const int trials = 10;
  for (int trial = 0; trial < trials; ++trial) {
    const Dofs truth = RandomPose(&rng, skeleton);
    const HandDetections d = PerfectDetections(skeleton, truth);
    Dofs pose;
    PoseFitSummary s;
    ASSERT_TRUE(FitPoseToDetections(skeleton, d, DetectionFitOptions(), &pose, &s).ok());
    const HandJoints a = ComputeJoints(skeleton, pose), b = ComputeJoints(skeleton, truth);
    double tip_error = 0;
    for (int f = 0; f < kNumFingers; ++f)
      tip_error += (a.positions[FingertipJoints()[f]] - b.positions[FingertipJoints()[f]]).norm() / kNumFingers;
    good += tip_error < 0.005 ? 1 : 0;
    EXPECT_LT((a.positions[kWrist] - b.positions[kWrist]).norm(), 0.04) << trial;
  }
  EXPECT_GE(good, trials - 1);
}

TEST(PoseFitTest, AllStartsSortedByCostBestFirst) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  std::mt19937_64 rng(9);
  for (int trial = 0; trial < 4; ++trial) {
    const HandDetections d = PerfectDetections(skeleton, RandomPose(&rng, skeleton));
    std::vector<Dofs> poses;
    std::vector<PoseFitSummary> fits;
    ASSERT_TRUE(FitPosesToDetections(skeleton, d, DetectionFitOptions(), &poses, &fits).ok());
    ASSERT_EQ(poses.size(), 3u);  // open, half-curled and fist starts
    ASSERT_EQ(fits.size(), 3u);
    for (size_t k = 1; k < fits.size(); ++k) EXPECT_LE(fits[k - 1].final_cost, fits[k].final_cost);
    Dofs best;
    PoseFitSummary s;
    ASSERT_TRUE(FitPoseToDetections(skeleton, d, DetectionFitOptions(), &best, &s).ok());
    EXPECT_EQ(best, poses.front());
    EXPECT_EQ(s.final_cost, fits.front().final_cost);
  }
}

TEST(PoseFitTest, RejectsTooFewDetectionsAndBadInput) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  HandDetections d;
  Dofs pose;
  EXPECT_FALSE(FitPoseToDetections(skeleton, d, DetectionFitOptions(), &pose, nullptr).ok());
  d.palm.found = true;
  d.palm.position_m = Eigen::Vector3d(0, 0, 0.4);
  EXPECT_FALSE(FitPoseToDetections(skeleton, d, DetectionFitOptions(), &pose, nullptr).ok());
  pose = Dofs::Zero();
  EXPECT_FALSE(FitPoseToPoints(skeleton, {}, PoseFitOptions(), &pose, nullptr).ok());
  pose[0] = std::nan("");
  EXPECT_FALSE(FitPoseToPoints(skeleton, {JointTarget(skeleton, 0, Eigen::Vector3d::Zero())}, PoseFitOptions(), &pose, nullptr).ok());
}

TEST(PoseFitTest, OptionsValidity) {
  std::string error;
  EXPECT_TRUE(PoseFitOptions().IsValid(&error)) << error;
  EXPECT_TRUE(DetectionFitOptions().IsValid(&error)) << error;
  EXPECT_TRUE(PoseFitOptions().Solver().IsValid(&error)) << error;
  const PoseFitOptions fit;
  ExpectInvalidField(fit, [](PoseFitOptions& o) { o.max_iterations = 0; }, "max_iterations");
  ExpectInvalidField(fit, [](PoseFitOptions& o) { o.initial_lambda = 0; }, "initial_lambda");
  ExpectInvalidField(fit, [](PoseFitOptions& o) { o.prior[7] = std::nan(""); }, "prior");
  const DetectionFitOptions detection;
  ExpectInvalidField(detection, [](DetectionFitOptions& o) { o.palm_weight = -1; }, "weights");
  ExpectInvalidField(detection, [](DetectionFitOptions& o) { o.min_points = 0; }, "min_points");
  ExpectInvalidField(detection, [](DetectionFitOptions& o) { o.fit.function_tolerance = -1; },
                     "function_tolerance");
}

TEST(PoseFitTest, SummaryNamesTheTermination) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  Dofs truth = Dofs::Zero();
  truth.segment<3>(0) = Eigen::Vector3d(0.01, 0.02, 0.4);
  PoseKinematics kin;
  skeleton.Compute(truth, &kin);
  const HandJoints joints = ComputeJoints(skeleton, kin, DefaultJointRadii());
  std::vector<PointTarget> targets;
  for (int j : {0, 1, 5, 10, 15, 20, 25}) targets.push_back(JointTarget(skeleton, j, joints.positions[j]));
  Dofs pose = Dofs::Zero();
  pose.segment<3>(0) = Eigen::Vector3d(0, 0, 0.38);
  PoseFitSummary s;
  ASSERT_TRUE(FitPoseToPoints(skeleton, targets, PoseFitOptions(), &pose, &s).ok());
  EXPECT_TRUE(s.converged);
  EXPECT_NE(s.termination, LeastSquaresTermination::kMaxIterations);
  EXPECT_EQ(s.message, "converged");
  EXPECT_LT(s.rms_error_m, 1e-3);
  PoseFitOptions one;
  one.max_iterations = 1;
  pose = Dofs::Zero();
  pose.segment<3>(0) = Eigen::Vector3d(0, 0, 0.38);
  ASSERT_TRUE(FitPoseToPoints(skeleton, targets, one, &pose, &s).ok());
  EXPECT_EQ(s.termination, LeastSquaresTermination::kMaxIterations);
  EXPECT_EQ(s.message, "iteration limit reached");
}

}  // namespace
}  // namespace gausshand
