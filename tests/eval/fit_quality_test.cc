// Fit quality without ground truth (eval/fit_quality.h): known answers on a depth frame
// ray-cast from the sphere mesh itself, a shifted and a missing hand, bad input, and the
// report's JSON.
#include "gausshand/eval/fit_quality.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "gausshand/skeleton/joints.h"
#include "gausshand/skeleton/skeleton.h"
#include "support/facing_rotation.h"

namespace gausshand {
namespace {

// An open right hand facing the camera, wrist at (0, 0.06, 0.45) m, fingers up.
TrackedHand OpenHand(const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
  const Skeleton skeleton(DefaultRightHandDefinition());
  Dofs d = Dofs::Zero();
  // The rest pose turned so that the middle finger points to image -y and the back of the
  // hand away from the camera.
  const Eigen::AngleAxisd R(FacingRotation(skeleton.definition()));
  d.segment<3>(3) = R.angle() * R.axis();
  d.head<3>() = Eigen::Vector3d(0.0, 0.06, 0.45) + shift;
  PoseKinematics kin;
  skeleton.Compute(d, &kin);
  const HandJoints joints = ComputeJoints(skeleton, kin, DefaultJointRadii());
  TrackedHand h;
  h.joints = joints.positions;
  h.joint_radii = joints.radii;
  return h;
}

// Depth of the sphere mesh of `hand`, ray-cast (0 = background).
Frame RenderSpheres(const TrackedHand& hand) {
  Frame frame;
  const Camera& c = frame.depth_camera;
  frame.depth = DepthImage(c.width, c.height, 0.0f);
  const std::vector<SurfaceSphere> spheres = SampleHandSurface(hand.joints, hand.joint_radii, 0.002);
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      const Eigen::Vector3d ray = c.Unproject(x, y, 1.0);
      double best = std::numeric_limits<double>::infinity();
      for (const SurfaceSphere& s : spheres) {
        // |t ray - c|^2 = r^2
        const double a = ray.squaredNorm(), b = -2 * ray.dot(s.center),
                     q = s.center.squaredNorm() - s.radius * s.radius;
        const double disc = b * b - 4 * a * q;
        if (disc < 0) continue;
        best = std::min(best, (-b - std::sqrt(disc)) / (2 * a));
      }
      if (std::isfinite(best)) frame.depth.at(x, y) = static_cast<float>(best);
    }
  }
  return frame;
}

PoseRecord Record(const TrackedHand& hand) {
  PoseRecord r;
  r.frame = 3;
  r.hands.push_back(hand);
  return r;
}

TEST(FitQuality, SurfaceSpheresFollowTheBonesAndTheirRadii) {
  const TrackedHand h = OpenHand();
  const std::vector<SurfaceSphere> spheres = SampleHandSurface(h.joints, h.joint_radii, 0.002);
  ASSERT_GT(spheres.size(), 200u);
  // Every joint but the tips is the centre of a sphere of its own radius (bone ends are
  // sampled). A tip lies on the skin at the end of the finger: its sphere is centred one
  // tip radius short of it along the distal bone, so the surface ends at the tip.
  const auto& tips = FingertipJoints();
  for (int j = kWrist; j < kNumJoints; ++j) {
    const bool tip = std::find(tips.begin(), tips.end(), j) != tips.end();
    const Eigen::Vector3d along = (h.joints[j] - h.joints[j - 1]).normalized();
    const Eigen::Vector3d centre = tip ? Eigen::Vector3d(h.joints[j] - h.joint_radii[j] * along) : h.joints[j];
    double nearest = 1e9, radius = 0;
    for (const SurfaceSphere& s : spheres) {
      const double d = (s.center - centre).norm();
      if (d < nearest) {
        nearest = d;
        radius = s.radius;
      }
    }
    EXPECT_LT(nearest, 1e-12) << JointNames()[j];
    EXPECT_NEAR(radius, h.joint_radii[j], 1e-12) << JointNames()[j];
  }
  // Consecutive spheres along a bone are at most the spacing apart.
  const Eigen::Vector3d mid = 0.5 * (h.joints[kIndexProximal] + h.joints[kIndexIntermediate]);
  double nearest = 1e9;
  for (const SurfaceSphere& s : spheres) nearest = std::min(nearest, (s.center - mid).norm());
  EXPECT_LE(nearest, 0.001 + 1e-9);
}

TEST(FitQuality, ThePosedHandExplainsItsOwnRenderingAndAShiftedOneDoesNot) {
  const TrackedHand hand = OpenHand();
  const Frame frame = RenderSpheres(hand);
  FitQualityFrame good, shifted;
  ASSERT_TRUE(EvaluateFitQuality(frame, Record(hand), FitQualityOptions(), &good).ok());
  ASSERT_TRUE(good.scored) << good.note;
  EXPECT_EQ(good.frame, 3);
  EXPECT_GT(good.data_pixels, 1000);
  EXPECT_LT(good.e3d_mm, 0.2);
  EXPECT_LT(good.e2d_disagreement, 0.03);
  EXPECT_LT(good.e2d_model_to_data_px, 0.05);
  EXPECT_LT(good.e2d_data_to_model_px, 0.05);
  ASSERT_TRUE(EvaluateFitQuality(frame, Record(OpenHand(Eigen::Vector3d(0.02, 0, 0))), FitQualityOptions(),
                                 &shifted)
                  .ok());
  ASSERT_TRUE(shifted.scored) << shifted.note;
  EXPECT_GT(shifted.e3d_mm, 5.0);
  EXPECT_GT(shifted.e2d_disagreement, 0.3);
  EXPECT_GT(shifted.e2d_model_to_data_px, 1.0);
  EXPECT_GT(shifted.e2d_data_to_model_px, 1.0);
}

TEST(FitQuality, FramesWithoutAHandAreNotScoredAndBadInputIsAnError) {
  const TrackedHand hand = OpenHand();
  const Frame frame = RenderSpheres(hand);
  FitQualityFrame f;
  PoseRecord none;
  none.frame = 1;
  ASSERT_TRUE(EvaluateFitQuality(frame, none, FitQualityOptions(), &f).ok());
  EXPECT_FALSE(f.scored);
  EXPECT_NE(f.note.find("no tracked hand"), std::string::npos);
  PoseRecord lost = Record(hand);
  lost.hands[0].tracked = false;
  ASSERT_TRUE(EvaluateFitQuality(frame, lost, FitQualityOptions(), &f).ok());
  EXPECT_FALSE(f.scored);
  Frame empty;
  empty.depth = DepthImage(empty.depth_camera.width, empty.depth_camera.height, 0.0f);
  ASSERT_TRUE(EvaluateFitQuality(empty, Record(hand), FitQualityOptions(), &f).ok());
  EXPECT_FALSE(f.scored);
  EXPECT_NE(f.note.find("no hand"), std::string::npos) << f.note;
  Frame wrong = frame;
  wrong.depth = DepthImage(10, 10, 0.5f);
  EXPECT_FALSE(EvaluateFitQuality(wrong, Record(hand), FitQualityOptions(), &f).ok());
  Frame nan = frame;
  nan.depth.at(5, 5) = std::nanf("");
  EXPECT_FALSE(EvaluateFitQuality(nan, Record(hand), FitQualityOptions(), &f).ok());
  FitQualityOptions bad;
  bad.sample_spacing_m = 0.0;
  EXPECT_FALSE(EvaluateFitQuality(frame, Record(hand), bad, &f).ok());
}

TEST(FitQuality, ReportJsonCarriesMeansAndFrames) {
  FitQualityReport report;
  FitQualityFrame a, b, c;
  a.frame = 0;
  a.scored = true;
  a.e3d_mm = 2.0;
  a.e2d_disagreement = 0.1;
  a.e2d_model_to_data_px = 1.0;
  a.e2d_data_to_model_px = 3.0;
  b = a;
  b.frame = 1;
  b.e3d_mm = 4.0;
  c.frame = 2;
  c.note = "no tracked hand";
  report.frames = {a, b, c};
  SummarizeFitQuality(&report);
  EXPECT_EQ(report.scored_frames, 2);
  EXPECT_DOUBLE_EQ(report.mean_e3d_mm, 3.0);
  const nlohmann::json j = nlohmann::json::parse(FitQualityReportJson(report));
  EXPECT_DOUBLE_EQ(j["e3d_mm"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(j["e2d"]["disagreement"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j["e2d"]["data_to_model_px"].get<double>(), 3.0);
  EXPECT_EQ(j["frames"].get<int>(), 3);
  EXPECT_EQ(j["scored_frames"].get<int>(), 2);
  ASSERT_EQ(j["per_frame"].size(), 3u);
  EXPECT_FALSE(j["per_frame"][2]["scored"].get<bool>());
  EXPECT_EQ(j["per_frame"][2]["note"].get<std::string>(), "no tracked hand");
  FitQualityReport empty;
  SummarizeFitQuality(&empty);
  EXPECT_TRUE(std::isnan(empty.mean_e3d_mm));
  EXPECT_TRUE(nlohmann::json::parse(FitQualityReportJson(empty))["e3d_mm"].is_null());
}

}  // namespace
}  // namespace gausshand
