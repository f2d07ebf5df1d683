// The confidence (tracker/confidence.h): the logistic map against a hand computation, the
// fit against a known maximum-likelihood answer, the cues' map round trip, the options'
// validation, and the tracker's confidence on frames rendered from the shipped WebXR hand
// mesh with the shipped SoG model: high for a fit started at the true pose, low for a pose
// fitted to a box.
#include "gausshand/tracker/confidence.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gausshand/tracker/tracker.h"
#include "tracker/mesh_scene.h"
#include "tracker/testing.h"

namespace gausshand {
namespace {

TEST(ConfidenceTest, LogisticMatchesHandComputation) {
  ConfidenceOptions o;
  o.bias = -2.0;
  o.weights = {4.0, 1.0, -3.0, -2.0, 0.8, -1.0, 0.5};
  ConfidenceCues c;
  c.similarity = 0.8;
  c.coverage = 0.6;
  c.far_fraction = 0.1;
  c.unsupported_fraction = 0.2;
  c.shape_score = 2.0;  // / max_shape_score 4 -> 0.5
  c.has_previous = true;
  c.motion_mm = 10.0;  // / max_motion_mm 50 -> 0.2
  // x = -2 + 4*0.8 + 1*0.6 - 3*0.1 - 2*0.2 + 0.8*0.5 - 1*0.2 + 0.5*0 = 1.3
  EXPECT_NEAR(ConfidenceFromCues(c, o), 1.0 / (1.0 + std::exp(-1.3)), 1e-12);
  c.has_previous = false;  // motion ignored, start feature 1: x = 1.3 + 0.2 + 0.5 = 2.0
  EXPECT_NEAR(ConfidenceFromCues(c, o), 1.0 / (1.0 + std::exp(-2.0)), 1e-12);
  c.shape_score = 100.0;  // clamped to max_shape_score: feature 1, x = 2.0 + 0.8 * 0.5
  EXPECT_NEAR(ConfidenceFromCues(c, o), 1.0 / (1.0 + std::exp(-2.4)), 1e-12);
  o.bias = -800.0;  // far out: no overflow, 0 < p
  EXPECT_GE(ConfidenceFromCues(c, o), 0.0);
  EXPECT_LT(ConfidenceFromCues(c, o), 1e-300);
  EXPECT_NEAR(SimilarityConfidence(0.475, 0.25, 0.7), 0.5, 1e-12);
  EXPECT_EQ(SimilarityConfidence(0.1, 0.25, 0.7), 0.0);
  EXPECT_EQ(SimilarityConfidence(0.9, 0.25, 0.7), 1.0);
}

TEST(ConfidenceTest, FitRecoversTheMaximumLikelihoodAnswer) {
  // Feature 0 is 0 or 1, the others 0: with 2 of 10 positives at 0 and 8 of 10 at 1 the
  // maximum-likelihood model has p(0) = 0.2 and p(1) = 0.8, i.e. bias = logit(0.2) and
  // weight 0 = logit(0.8) - logit(0.2).
  std::vector<std::array<double, kNumConfidenceFeatures>> features;
  std::vector<bool> labels;
  for (int i = 0; i < 20; ++i) {
    std::array<double, kNumConfidenceFeatures> f{};
    f[0] = i < 10 ? 0.0 : 1.0;
    features.push_back(f);
    labels.push_back(i < 10 ? i < 2 : i < 18);
  }
  ConfidenceFitOptions fit;
  fit.l2 = 1e-10;
  ConfidenceOptions o;
  ConfidenceFitSummary summary;
  ASSERT_TRUE(FitConfidenceModel(features, labels, fit, &o, &summary).ok());
  EXPECT_TRUE(summary.converged) << summary.message;
  const double logit02 = std::log(0.2 / 0.8);
  EXPECT_NEAR(o.bias, logit02, 1e-6);
  EXPECT_NEAR(o.weights[0], -2 * logit02, 1e-6);
  for (int k = 1; k < kNumConfidenceFeatures; ++k) EXPECT_NEAR(o.weights[k], 0.0, 1e-9);
  // log-likelihood per sample: (2 log 0.2 + 8 log 0.8) / 10 on each half.
  EXPECT_NEAR(summary.log_likelihood, 0.2 * std::log(0.2) + 0.8 * std::log(0.8), 1e-9);

  ConfidenceFitOptions bad_fit;
  bad_fit.l2 = -1.0;
  const Status invalid = FitConfidenceModel(features, labels, bad_fit, &o, &summary);
  EXPECT_FALSE(invalid.ok());
  EXPECT_NE(invalid.message().find("l2"), std::string::npos) << invalid.message();
  labels.assign(labels.size(), true);
  EXPECT_FALSE(FitConfidenceModel(features, labels, fit, &o, &summary).ok());  // one class
  labels.pop_back();
  EXPECT_FALSE(FitConfidenceModel(features, labels, fit, &o, &summary).ok());  // sizes
}

TEST(ConfidenceTest, CuesMapRoundTripAndMissingCue) {
  ConfidenceCues c;
  c.similarity = 0.61;
  c.coverage = 0.52;
  c.far_fraction = 0.03;
  c.unsupported_fraction = 0.125;
  c.shape_score = 2.25;
  c.has_previous = true;
  c.motion_mm = 4.5;
  std::map<std::string, double> map = ConfidenceCuesToMap(c);
  ConfidenceCues back;
  ASSERT_TRUE(ConfidenceCuesFromMap(map, &back).ok());
  EXPECT_EQ(back.similarity, c.similarity);
  EXPECT_EQ(back.coverage, c.coverage);
  EXPECT_EQ(back.far_fraction, c.far_fraction);
  EXPECT_EQ(back.unsupported_fraction, c.unsupported_fraction);
  EXPECT_EQ(back.shape_score, c.shape_score);
  EXPECT_EQ(back.has_previous, c.has_previous);
  EXPECT_EQ(back.motion_mm, c.motion_mm);
  map.erase("far_fraction");
  const Status s = ConfidenceCuesFromMap(map, &back);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("far_fraction"), std::string::npos) << s.message();
}

TEST(ConfidenceTest, InvalidOptionsAreRejectedWithTheField) {
  auto message = [](const TrackerOptions& o) {
    std::string error;
    EXPECT_FALSE(o.IsValid(&error));
    return error;
  };
  TrackerOptions o = testing::TrackingAlone();
  std::string error;
  ASSERT_TRUE(o.IsValid(&error)) << error;
  o.confidence.far_distance_m = 0.0;
  EXPECT_NE(message(o).find("far_distance_m"), std::string::npos);
  o = testing::TrackingAlone();
  o.confidence.weights[3] = std::nan("");
  EXPECT_NE(message(o).find("weights"), std::string::npos);
  o = testing::TrackingAlone();
  o.confidence.max_motion_mm = -1.0;
  EXPECT_NE(message(o).find("max_motion_mm"), std::string::npos);
  o = testing::TrackingAlone();
  o.lost_confidence = 1.5;
  EXPECT_NE(message(o).find("lost_confidence"), std::string::npos);
}

// Three frames of the `adbadd` motion from the shipped mesh, and the shipped SoG model.
const testing::MeshScene& GetScene() {
  static const testing::MeshScene scene = testing::MakeMeshScene("adbadd", 3, 20, 3);
  return scene;
}

TEST(ConfidenceTest, FitStartedAtTheTruthOnACleanFrameIsConfident) {
  const testing::MeshScene& s = GetScene();
  if (!s.ok) GTEST_SKIP() << "shipped models not available: " << s.error;
  std::unique_ptr<Tracker> tracker;
  ASSERT_TRUE(Tracker::Create(s.model, testing::TrackingAlone(), &tracker).ok());
  ASSERT_TRUE(tracker->Initialize(s.truth_dofs[0]).ok());
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const TrackResult r = tracker->Track(s.frames[f]);
    ASSERT_TRUE(r.status.ok()) << r.message;
    EXPECT_TRUE(r.tracked) << "frame " << f << ": " << r.message;
    EXPECT_GT(r.confidence, 0.8) << "frame " << f;
    // Measured 0.91, far 0.10-0.14 (the mesh's surface is not the model's), unsupported <= 0.03.
    EXPECT_LT(r.confidence_cues.far_fraction, 0.2) << "frame " << f;
    EXPECT_LT(r.confidence_cues.unsupported_fraction, 0.1) << "frame " << f;
    EXPECT_TRUE(r.confidence_cues.has_previous);
    EXPECT_LT(r.confidence_cues.motion_mm, 15.0) << "frame " << f;
  }
}

// A 12 x 9 x 6 cm box, its front face 45 cm from the camera, in the middle of the image.
Frame BoxFrame() {
  Frame frame;
  const Camera& c = frame.depth_camera;
  frame.depth = DepthImage(c.width, c.height, 0.0f);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const Eigen::Vector3d ray = c.Unproject(x, y, 0.45);
      if (std::abs(ray.x()) < 0.06 && std::abs(ray.y()) < 0.045) frame.depth.at(x, y) = 0.45f;
    }
  return frame;
}

TEST(ConfidenceTest, PoseFittedToABoxIsNotConfident) {
  const testing::MeshScene& s = GetScene();
  if (!s.ok) GTEST_SKIP() << "shipped models not available: " << s.error;
  // Hand finding rejects the box; the nearest blob makes the tracker fit it anyway.
  TrackerOptions options = testing::TrackingAlone();
  options.segmentation.score_candidates = false;
  std::unique_ptr<Tracker> tracker;
  ASSERT_TRUE(Tracker::Create(s.model, options, &tracker).ok());
  const Frame box = BoxFrame();
  for (int f = 0; f < 3; ++f) {
    const TrackResult r = tracker->Track(box);
    ASSERT_TRUE(r.status.ok()) << r.message;
    ASSERT_TRUE(r.hand_found);
    EXPECT_LT(r.confidence, options.lost_confidence) << "frame " << f << ": " << r.confidence;
    EXPECT_FALSE(r.tracked) << "frame " << f;
    // About 0.29 with the spread-finger starts (spread fingers cover more of the box's face),
    // above 0.3 before them.
    EXPECT_GT(r.confidence_cues.far_fraction + r.confidence_cues.unsupported_fraction, 0.25) << "frame " << f;
  }
}

}  // namespace
}  // namespace gausshand
