// The Tracker's built-in detection guidance (tracker/guidance.h; the internal
// DetectionGuide) on frames rendered from the shipped WebXR hand mesh (synth, noise-free,
// with a forearm) with the shipped forest and SoG model: the tracker started from a wrong
// pose recovers, loss detection fires when (and only when) the tracked fingertips disagree
// with the detections, a frame with no hand gives tracked = false without NaN, the schedule
// skips the guidance (or its IK) only on a confident track, and bad options and input are
// errors.
#include "gausshand/tracker/guidance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "gausshand/core/rotation.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/motion.h"
#include "gausshand/tracker/tracker.h"
#include "support/test_paths.h"
#include "tracker/detection_guide.h"
#include "tracker/mesh_scene.h"

namespace gausshand {
namespace {

struct Scene : testing::MeshScene {
  std::shared_ptr<RandomForest> forest;
};

// 12 frames of the `adbadd` motion (fingers spread and closed, the palm to the camera).
const Scene& GetScene() {
  static const Scene scene = [] {
    Scene s;
    static_cast<testing::MeshScene&>(s) = testing::MakeMeshScene("adbadd", 3, 20, 12);
    if (!s.ok) return s;
    s.forest = std::make_shared<RandomForest>();
    const Status st = RandomForest::Load(testing_support::ModelsDir() + "/forest.bin", s.forest.get());
    if (!st.ok()) {
      s.ok = false;
      s.error = st.message();
    }
    return s;
  }();
  return scene;
}

#define REQUIRE_SCENE(s)                                                       \
  const Scene& s = GetScene();                                                 \
  if (!s.ok) GTEST_SKIP() << "shipped models not available: " << s.error

double TipErrorMm(const TrackResult& r, const HandJoints& truth) {
  double e = 0;
  for (int f = 0; f < kNumFingers; ++f) e += (r.fingertips[f] - truth.positions[FingertipJoints()[f]]).norm();
  return 1e3 * e / kNumFingers;
}

std::unique_ptr<DetectionGuide> MakeGuide(const Scene& s, const GuidanceOptions& o = GuidanceOptions()) {
  std::unique_ptr<DetectionGuide> guide;
  EXPECT_TRUE(DetectionGuide::Create(s.forest, Skeleton(s.model.skeleton), o, &guide).ok());
  return guide;
}

// A tracker with the guidance (options `o`) and the scene's forest; guided = false: tracking
// alone.
std::unique_ptr<Tracker> MakeTracker(const Scene& s, const GuidanceOptions& o = GuidanceOptions(), bool guided = true) {
  TrackerOptions options;
  options.guidance = o;
  options.guidance.enabled = guided;
  std::unique_ptr<Tracker> tracker;
  EXPECT_TRUE(Tracker::Create(s.model, options, s.forest, &tracker).ok());
  return tracker;
}

// The guidance of frame `f` computed on the hand the tracker finds in it.
Status ComputeGuidance(const Scene& s, const Frame& frame, DetectionGuide* guide, TrackingGuidance* guidance,
                       GuidanceSummary* summary) {
  auto finder = MakeTracker(s, GuidanceOptions(), false);
  HandSegmentation hand;
  GH_RETURN_IF_ERROR(finder->FindHand(frame, &hand));
  *guidance = TrackingGuidance();
  GuidanceSummary unused;
  return guide->Compute(frame, hand, true, guidance, summary ? summary : &unused);
}

// The true pose turned by 150 degrees about an axis in the image plane, fingers curled.
Dofs WrongPose(const Dofs& truth) {
  Dofs wrong = truth;
  wrong.segment<3>(3) = LeftIncrement(truth.segment<3>(3), Eigen::Vector3d(1, 1, 0).normalized() * 2.6);
  wrong[0] += 0.02;
  for (int f = 1; f < kNumFingers; ++f) {
    wrong[10 + 4 * (f - 1)] = 1.2;
    wrong[12 + 4 * (f - 1)] = 1.4;
    wrong[13 + 4 * (f - 1)] = 0.8;
  }
  return wrong;
}

TEST(DetectionGuide, ComputesDetectionsAndAHypothesis) {
  REQUIRE_SCENE(s);
  auto guide = MakeGuide(s);
  TrackingGuidance guidance;
  GuidanceSummary summary;
  ASSERT_TRUE(ComputeGuidance(s, s.frames[0], guide.get(), &guidance, &summary).ok());
  EXPECT_TRUE(summary.region_found);
  EXPECT_TRUE(summary.palm_found);
  EXPECT_GE(summary.num_fingertips, 3);
  ASSERT_TRUE(summary.hypothesis) << summary.message;
  ASSERT_EQ(guidance.hypotheses.size(), 1u);
  EXPECT_EQ(guidance.hypotheses[0].source, "detection");
  ASSERT_NE(guidance.part_probabilities, nullptr);
  EXPECT_EQ(guidance.part_probabilities->width, s.frames[0].depth.width);
  // The detection-fitted pose is near the truth (palm within 3 cm).
  const HandJoints fitted = ComputeJoints(Skeleton(s.model.skeleton), guidance.hypotheses[0].dofs);
  EXPECT_LT((fitted.positions[kPalm] - s.truth[0].positions[kPalm]).norm(), 0.03);

  // More hypotheses: the IK's other local minima, each distinct from the ones before.
  GuidanceOptions o;
  o.max_hypotheses = 3;
  auto multi = MakeGuide(s, o);
  ASSERT_TRUE(ComputeGuidance(s, s.frames[0], multi.get(), &guidance, &summary).ok());
  ASSERT_GE(guidance.hypotheses.size(), 1u);
  ASSERT_LE(guidance.hypotheses.size(), 3u);
  EXPECT_EQ(guidance.hypotheses[0].source, "detection");
  EXPECT_EQ(guidance.hypotheses[0].dofs, summary.hypothesis_dofs);
  const Skeleton skeleton(s.model.skeleton);
  for (size_t a = 0; a < guidance.hypotheses.size(); ++a)
    for (size_t b = a + 1; b < guidance.hypotheses.size(); ++b) {
      const HandJoints ja = ComputeJoints(skeleton, guidance.hypotheses[a].dofs);
      const HandJoints jb = ComputeJoints(skeleton, guidance.hypotheses[b].dofs);
      double d = 0;
      for (int f = 0; f < kNumFingers; ++f)
        d += (ja.positions[FingertipJoints()[f]] - jb.positions[FingertipJoints()[f]]).norm();
      EXPECT_GE(d / kNumFingers, o.min_hypothesis_separation_m);
    }
}

TEST(Guidance, StartsWithoutAPose) {
  REQUIRE_SCENE(s);
  auto tracker = MakeTracker(s);
  TrackResult r;
  for (int f = 0; f < 4; ++f) {
    r = tracker->track(s.frames[f]);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
  }
  EXPECT_TRUE(r.tracked);
  EXPECT_LT(TipErrorMm(r, s.truth[3]), 15.0);
}

TEST(Guidance, RecoversFromAWrongPose) {
  REQUIRE_SCENE(s);
  double guided_mm = 0, unguided_mm = 0;
  GuidanceOptions every_frame;
  every_frame.confident_interval = 1;  // guided: the guide runs on every frame
  for (bool guided : {true, false}) {
    auto tracker = MakeTracker(s, every_frame, guided);
    ASSERT_TRUE(tracker->Initialize(WrongPose(s.truth_dofs[0])).ok());
    TrackResult r;
    bool reset = false;
    for (int f = 0; f < 6; ++f) {
      r = tracker->track(s.frames[f]);
      ASSERT_TRUE(r.status.ok());
      EXPECT_EQ(r.guidance.ran, guided);
      reset = reset || r.guidance.reset;
    }
    (guided ? guided_mm : unguided_mm) = TipErrorMm(r, s.truth[5]);
    if (guided) {
      EXPECT_TRUE(reset) << "the wrong pose should have been caught by detection disagreement";
    }
  }
  EXPECT_LT(guided_mm, 15.0);
  EXPECT_GT(unguided_mm, 40.0) << "the scene should be one the temporal hypotheses alone do not recover";
}

// A reset by detection disagreement replaces the track only when it raises the energy
// without E_smo: with loss declared on every frame, a good track (started from the truth)
// keeps its pose on frames where the detection restart ends lower, and stays accurate; with
// reset_only_when_better off every declared loss resets the tracker.
TEST(Guidance, ResetReplacesTheTrackOnlyWhenBetter) {
  REQUIRE_SCENE(s);
  GuidanceOptions o;
  o.loss_disagreement_m = 1e-6;  // any disagreement counts
  o.loss_frames = 1;
  o.min_agreement_points = 1;
  o.confident_interval = 1;  // the same frames are checked in both runs
  int resets = 0, rejected = 0, declared = 0;
  double worst_mm = 0;
  for (bool only_when_better : {true, false}) {
    o.reset_only_when_better = only_when_better;
    auto tracker = MakeTracker(s, o);
    ASSERT_TRUE(tracker->Initialize(s.truth_dofs[0]).ok());
    for (size_t f = 0; f < s.frames.size(); ++f) {
      const TrackResult r = tracker->track(s.frames[f]);
      const GuidanceSummary& summary = r.guidance;
      ASSERT_TRUE(r.status.ok()) << r.status.message();
      EXPECT_FALSE(summary.reset && summary.reset_rejected);
      if (only_when_better) {
        resets += summary.reset;
        rejected += summary.reset_rejected;
        worst_mm = std::max(worst_mm, TipErrorMm(r, s.truth[f]));
        if (summary.reset_rejected) {
          EXPECT_TRUE(tracker->has_pose());
        }
      } else {
        EXPECT_FALSE(summary.reset_rejected);
        declared += summary.reset;
      }
    }
  }
  EXPECT_GT(rejected, 0) << "a track started from the truth should beat some detection restarts";
  EXPECT_EQ(resets + rejected, declared) << "the same losses are declared either way";
  EXPECT_LT(worst_mm, 15.0);
}

// With the IK only on doubtful frames: a confident track gets no hypothesis, a wrong pose
// still gets one (it is doubtful) and recovers.
TEST(Guidance, FitOnlyWhenDoubtful) {
  REQUIRE_SCENE(s);
  GuidanceOptions o;
  o.fit_only_when_doubtful = true;
  auto tracker = MakeTracker(s, o);
  int with_hypothesis = 0;
  TrackResult r;
  for (int f = 0; f < 6; ++f) {
    r = tracker->track(s.frames[f]);
    const GuidanceSummary& summary = r.guidance;
    ASSERT_TRUE(r.status.ok());
    if (f == 0) {
      EXPECT_TRUE(summary.hypothesis) << "no pose yet: the IK must run";
    }
    with_hypothesis += summary.hypothesis ? 1 : 0;
  }
  EXPECT_LT(with_hypothesis, 6);
  EXPECT_LT(TipErrorMm(r, s.truth[5]), 15.0);

  tracker->Reset();
  ASSERT_TRUE(tracker->Initialize(WrongPose(s.truth_dofs[6])).ok());
  for (int f = 6; f < 12; ++f) r = tracker->track(s.frames[f]);
  EXPECT_LT(TipErrorMm(r, s.truth[11]), 15.0);
}

TEST(DetectionGuide, LossFiresOnDisagreementOnly) {
  REQUIRE_SCENE(s);
  GuidanceOptions o;
  o.loss_frames = 2;
  auto guide = MakeGuide(s, o);
  TrackingGuidance guidance;
  ASSERT_TRUE(ComputeGuidance(s, s.frames[0], guide.get(), &guidance, nullptr).ok());
  const HandDetections& det = guide->last_detections();
  ASSERT_TRUE(det.palm.found);
  // A pose that agrees with the detections: its fingertips and palm at the detected ones.
  std::array<Eigen::Vector3d, kNumFingers> agree, disagree;
  for (int f = 0; f < kNumFingers; ++f) {
    agree[f] = det.fingertips[f].position_m;
    disagree[f] = agree[f] + Eigen::Vector3d(0.05, 0, 0);
  }
  const Eigen::Vector3d palm = det.palm.position_m, far_palm = palm + Eigen::Vector3d(0.05, 0, 0);

  EXPECT_FALSE(guide->UpdateLoss(true, agree, palm));
  EXPECT_FALSE(guide->UpdateLoss(true, agree, palm));
  EXPECT_FALSE(guide->UpdateLoss(true, disagree, far_palm));  // one frame is not enough
  EXPECT_FALSE(guide->UpdateLoss(true, agree, palm));         // agreement clears the count
  EXPECT_FALSE(guide->UpdateLoss(true, disagree, far_palm));
  EXPECT_TRUE(guide->UpdateLoss(true, disagree, far_palm));   // two in a row
  EXPECT_FALSE(guide->UpdateLoss(true, disagree, far_palm));  // the count restarts after a reset

  // No pose at all is no evidence of loss.
  EXPECT_FALSE(guide->UpdateLoss(false, disagree, far_palm));
  EXPECT_FALSE(guide->UpdateLoss(false, disagree, far_palm));

  // Disabled.
  GuidanceOptions off;
  off.loss_frames = 0;
  auto quiet = MakeGuide(s, off);
  ASSERT_TRUE(ComputeGuidance(s, s.frames[0], quiet.get(), &guidance, nullptr).ok());
  for (int k = 0; k < 4; ++k) EXPECT_FALSE(quiet->UpdateLoss(true, disagree, far_palm));
}

TEST(Guidance, NoHandFrameIsNotTrackedAndHasNoNaN) {
  REQUIRE_SCENE(s);
  auto tracker = MakeTracker(s);
  Frame empty = s.frames[0];
  empty.depth.data.assign(empty.depth.data.size(), 0.0f);
  for (int k = 0; k < 3; ++k) {
    const TrackResult r = tracker->track(empty);
    const GuidanceSummary& summary = r.guidance;
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_FALSE(r.tracked);
    EXPECT_FALSE(r.hand_found);
    EXPECT_FALSE(r.message.empty());
    EXPECT_FALSE(summary.region_found);
    EXPECT_FALSE(summary.hypothesis);
    EXPECT_TRUE(AllFinite(r.dofs));
    for (const Eigen::Vector3d& p : r.fingertips) EXPECT_TRUE(p.allFinite());
    for (const Eigen::Vector3d& p : r.joints.positions) EXPECT_TRUE(p.allFinite());
    EXPECT_TRUE(std::isfinite(r.confidence));
    EXPECT_TRUE(std::isfinite(r.timing_ms.total) && std::isfinite(r.timing_ms.cpu_total));
  }
  // The hand appearing afterwards is picked up.
  TrackResult r;
  for (int f = 0; f < 3; ++f) r = tracker->track(s.frames[f]);
  EXPECT_TRUE(r.tracked);
  EXPECT_LT(TipErrorMm(r, s.truth[2]), 20.0);
}

TEST(Guidance, ScheduleSkipsOnlyOnAConfidentTrack) {
  REQUIRE_SCENE(s);
  GuidanceOptions o;
  o.confident_interval = 3;
  auto tracker = MakeTracker(s, o);
  std::vector<bool> skipped;
  for (int f = 0; f < 9; ++f) {
    const TrackResult r = tracker->track(s.frames[f]);
    const GuidanceSummary& summary = r.guidance;
    EXPECT_NE(summary.ran, summary.skipped);
    ASSERT_TRUE(r.status.ok());
    skipped.push_back(summary.skipped);
    if (!summary.skipped) {
      EXPECT_GT(r.timing_ms.guidance, 0.0);
    } else {
      EXPECT_EQ(r.timing_ms.guidance, 0.0);
    }
  }
  EXPECT_FALSE(skipped[0]) << "no pose yet: the guide must run";
  int runs = 0;
  for (bool k : skipped) runs += k ? 0 : 1;
  EXPECT_GE(runs, 3);  // at least every third frame
  EXPECT_LE(runs, 6);  // and skipped on a confident track
  // After a reset the guide runs again at once.
  tracker->Reset();
  EXPECT_FALSE(tracker->track(s.frames[9]).guidance.skipped);

  // Interval 1: every frame.
  GuidanceOptions every;
  every.confident_interval = 1;
  auto tracker1 = MakeTracker(s, every);
  for (int f = 0; f < 4; ++f) EXPECT_FALSE(tracker1->track(s.frames[f]).guidance.skipped);
}

TEST(Guidance, BadOptionsAndInputAreErrors) {
  REQUIRE_SCENE(s);
  std::unique_ptr<Tracker> tracker;
  TrackerOptions guided;
  EXPECT_FALSE(Tracker::Create(s.model, guided, nullptr, &tracker).ok());
  EXPECT_FALSE(Tracker::Create(s.model, guided, std::make_shared<RandomForest>(), &tracker).ok());
  // A missing forest file is named.
  guided.guidance.forest_path = "/nonexistent/forest.bin";
  const Status missing = Tracker::Create(s.model, guided, &tracker);
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("/nonexistent/forest.bin"), std::string::npos) << missing.message();
  // Tracking alone needs no forest.
  guided.guidance.enabled = false;
  EXPECT_TRUE(Tracker::Create(s.model, guided, &tracker).ok());
  auto bad = [&](auto change) {
    TrackerOptions o;
    change(&o.guidance);
    std::string error;
    EXPECT_FALSE(o.IsValid(&error));
    EXPECT_FALSE(error.empty());
    EXPECT_FALSE(Tracker::Create(s.model, o, s.forest, &tracker).ok());
  };
  bad([](GuidanceOptions* o) { o->loss_disagreement_m = 0; });
  bad([](GuidanceOptions* o) { o->min_agreement_points = 0; });
  bad([](GuidanceOptions* o) { o->min_agreement_confidence = 1.5; });
  bad([](GuidanceOptions* o) { o->confident_interval = 0; });
  bad([](GuidanceOptions* o) { o->min_fingertips = 6; });
  bad([](GuidanceOptions* o) { o->max_fit_rms_m = -1; });
  bad([](GuidanceOptions* o) { o->classify.stride = 0; });
  bad([](GuidanceOptions* o) { o->max_hypotheses = 0; });

  // A depth image that does not match its camera is an error, in the guide and the tracker.
  auto g = MakeGuide(s);
  tracker = MakeTracker(s);
  Frame wrong = s.frames[0];
  wrong.depth_camera.width = 160;
  TrackingGuidance guidance;
  GuidanceSummary summary;
  HandSegmentation hand;
  EXPECT_FALSE(g->Compute(wrong, hand, true, &guidance, &summary).ok());
  EXPECT_FALSE(tracker->track(wrong).status.ok());
  // NaN depth is an error too (Frame::Validate), not a crash.
  Frame nan = s.frames[0];
  nan.depth.data[nan.depth.data.size() / 2] = NAN;
  EXPECT_FALSE(tracker->track(nan).status.ok());
}

}  // namespace
}  // namespace gausshand
