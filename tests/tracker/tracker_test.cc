#include "gausshand/tracker/tracker.h"

#include <cmath>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "gausshand/core/rotation.h"
#include "gausshand/detection/pose_fit.h"
#include "gausshand/skeleton/joints.h"

#include "tracker/testing.h"

namespace gausshand {
namespace {

// A short synthetic sequence: the test model rendered (with a forearm) along a smooth
// motion of the wrist, the global rotation and the finger flexions.
using Sequence = testing::RenderedSequence;

// `scale`: the rendered hand is the model scaled by it about the wrist (s.model stays the
// unscaled model; the truth poses are those of the scaled hand).
Sequence MakeSequence(bool iso, int n, double scale = 1.0,
                      const std::array<double, kNumFingers>& fingers = {1.0, 1.0, 1.0, 1.0, 1.0}) {
  Sequence s;
  s.model = iso ? testing::MakeTestSogModel() : testing::MakeTestSagModel();
  HandModel rendered = scale == 1.0 ? s.model : ScaleModel(s.model, scale);
  for (int f = 0; f < kNumFingers; ++f)
    if (fingers[f] != 1.0) rendered = ScaleFingerModel(rendered, f, fingers[f]);
  testing::RenderWavingFrames(s.model, rendered, n, &s.truth, &s.frames);
  return s;
}

// A tracker of s.model with `options`, started at the sequence's first true pose; null (with
// a test failure) when it cannot be made or started.
std::unique_ptr<Tracker> StartedTracker(const Sequence& s,
                                        const TrackerOptions& options = testing::TrackingAlone()) {
  std::unique_ptr<Tracker> tracker;
  Status st = Tracker::Create(s.model, options, &tracker);
  if (st.ok()) st = tracker->Initialize(s.truth[0]);
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) tracker.reset();
  return tracker;
}

double TipErrorMm(const TrackResult& r, const HandModel& model, const Dofs& truth) {
  return testing::FingertipErrorMm(r, model, truth);
}

void CheckTracksSequence(bool iso) {
  const Sequence s = MakeSequence(iso, 24);
  std::unique_ptr<Tracker> tracker = StartedTracker(s);
  ASSERT_NE(tracker, nullptr);
  double worst = 0, sum = 0;
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const TrackResult r = tracker->Track(s.frames[f]);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_TRUE(r.tracked) << "frame " << f << ": " << r.message;
    EXPECT_GT(r.num_image_gaussians, 50);
    const double e = TipErrorMm(r, s.model, s.truth[f]);
    worst = std::max(worst, e);
    sum += e;
    EXPECT_GT(r.timing_ms.total, 0.0);
    EXPECT_GE(r.timing_ms.total, r.timing_ms.optimization);
  }
  EXPECT_LT(sum / s.frames.size(), iso ? 6.0 : 12.0) << (iso ? "sog" : "sag");
  EXPECT_LT(worst, iso ? 15.0 : 25.0) << (iso ? "sog" : "sag");
}

TEST(Tracker, TracksSyntheticSequenceSog) { CheckTracksSequence(true); }
TEST(Tracker, TracksSyntheticSequenceSag) { CheckTracksSequence(false); }

TEST(Tracker, ResultCarriesJointsAndConfidence) {
  const Sequence s = MakeSequence(true, 1);
  std::unique_ptr<Tracker> tracker = StartedTracker(s);
  ASSERT_NE(tracker, nullptr);
  const TrackResult r = tracker->Track(s.frames[0]);
  ASSERT_TRUE(r.tracked);
  EXPECT_GT(r.confidence, 0.5);
  EXPECT_EQ(r.best_hypothesis_source, "previous");
  const HandJoints expected = ComputeJoints(Skeleton(s.model.skeleton), r.dofs);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_LT((r.joints.positions[j] - expected.positions[j]).norm(), 1e-12);
    EXPECT_NEAR(r.joints.orientations[j].norm(), 1.0, 1e-9);
    EXPECT_GT(r.joints.radii[j], 0.0);
  }
  EXPECT_LT((r.fingertips[1] - r.joints.positions[kIndexTip]).norm(), 1e-12);
}

TEST(Tracker, EmptyFrameIsNotTrackedAndBadFrameIsAnError) {
  const HandModel model = testing::MakeTestSogModel();
  std::unique_ptr<Tracker> tracker;
  ASSERT_TRUE(Tracker::Create(model, testing::TrackingAlone(), &tracker).ok());
  Frame empty;
  empty.depth = DepthImage(empty.depth_camera.width, empty.depth_camera.height, 0.0f);
  TrackResult r = tracker->Track(empty);
  EXPECT_TRUE(r.status.ok());
  EXPECT_FALSE(r.tracked);
  EXPECT_FALSE(r.message.empty());
  Frame bad = empty;
  bad.depth.data[5] = std::nanf("");
  r = tracker->Track(bad);
  EXPECT_FALSE(r.status.ok());
  EXPECT_FALSE(r.tracked);
  Frame wrong;
  wrong.depth = DepthImage(10, 10, 0.5f);
  EXPECT_FALSE(tracker->Track(wrong).status.ok());
}

TEST(Tracker, InvalidOptionsAndModelAreRejected) {
  std::unique_ptr<Tracker> tracker;
  TrackerOptions o = testing::TrackingAlone();
  o.optimizer.max_evaluations = 0;
  Status s = Tracker::Create(testing::MakeTestSogModel(), o, &tracker);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("max_evaluations"), std::string::npos);
  HandModel empty = testing::MakeTestSogModel();
  empty.gaussians.clear();
  EXPECT_FALSE(Tracker::Create(empty, testing::TrackingAlone(), &tracker).ok());
  ASSERT_TRUE(Tracker::Create(testing::MakeTestSogModel(), testing::TrackingAlone(), &tracker).ok());
  Dofs nan = Dofs::Zero();
  nan[3] = std::nan("");
  EXPECT_FALSE(tracker->Initialize(nan).ok());
}

TEST(Tracker, StartsFromTheBlobWithoutAPose) {
  const Sequence s = MakeSequence(true, 1);
  std::unique_ptr<Tracker> tracker;
  // The test model's fingers lie together and its forearm stub is short: no evidence for
  // hand finding (image/hand_evidence.h) to start on. This test is about the blob start,
  // so the nearest blob is the hand.
  TrackerOptions o = testing::TrackingAlone();
  o.segmentation.score_candidates = false;
  ASSERT_TRUE(Tracker::Create(s.model, o, &tracker).ok());
  EXPECT_FALSE(tracker->has_pose());
  const TrackResult r = tracker->Track(s.frames[0]);
  EXPECT_TRUE(r.hand_found) << r.message;
  // From the blob (a per-finger reset may refine it: "blob+finger_reset").
  EXPECT_EQ(r.best_hypothesis_source.rfind("blob", 0), 0u) << r.best_hypothesis_source;
  EXPECT_TRUE(tracker->has_pose());
  // The wrist lands near the truth's (the canonical pose matches the rendered one roughly).
  EXPECT_LT((r.dofs.head<3>() - s.truth[0].head<3>()).norm(), 0.05);
}

// Issue 20: a box nearer than the hand at the image border (the nearest blob) is not
// tracked: the hand behind it is; with the box alone there is no hand, and no pose.
// (The test model's rendered fingers lie together and its forearm starts 2 cm behind the
// wrist, so its first frame has too little evidence to start on: it starts from the truth;
// tests/image/hand_evidence_test.cc has the start on a drawn hand.)
TEST(Tracker, TracksTheHandNotTheNearerBoxAndReportsNoHandWithTheBoxAlone) {
  const Sequence s = MakeSequence(true, 2);
  std::vector<Frame> frames = s.frames;
  Frame box_only = frames[0];
  std::fill(box_only.depth.data.begin(), box_only.depth.data.end(), 0.0f);
  frames.push_back(box_only);
  for (Frame& f : frames)
    for (int y = 170; y < f.depth.height; ++y)
      for (int x = 250; x < f.depth.width; ++x) f.depth.at(x, y) = 0.3f;  // a 10 x 10 cm box face at 0.3 m
  std::unique_ptr<Tracker> tracker = StartedTracker(s);
  ASSERT_NE(tracker, nullptr);
  for (int i = 0; i < 2; ++i) {
    const TrackResult r = tracker->Track(frames[i]);
    ASSERT_TRUE(r.status.ok());
    EXPECT_TRUE(r.tracked) << r.message;
    const HandSegmentation& seg = tracker->last_segmentation();
    int on_box = 0;
    for (int y = 170; y < seg.mask.height; ++y)
      for (int x = 250; x < seg.mask.width; ++x) on_box += seg.mask.at(x, y);
    EXPECT_EQ(on_box, 0);
    EXPECT_GT(seg.near_depth_m, 0.35);
    EXPECT_LT(TipErrorMm(r, s.model, s.truth[i]), 10.0) << i;
  }
  // FindHand says what Track will look at, without tracking.
  HandSegmentation found;
  ASSERT_TRUE(tracker->FindHand(box_only, &found).ok());
  EXPECT_FALSE(found.found);
  tracker->Reset();
  const TrackResult none = tracker->Track(box_only);
  ASSERT_TRUE(none.status.ok());
  EXPECT_FALSE(none.hand_found);
  EXPECT_FALSE(none.tracked);
  EXPECT_NE(none.message.find("no hand"), std::string::npos) << none.message;
  EXPECT_FALSE(tracker->has_pose());
}

// The canonical facing pose at `palm` turned by `turn_deg` in the image plane.
Dofs TurnedUpright(const HandModel& model, const Eigen::Vector3d& palm, double turn_deg) {
  const Dofs upright = CanonicalFacingPose(Skeleton(model.skeleton), palm);
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(turn_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Dofs d = upright;
  d.segment<3>(3) = LogSO3(Rz * ExpSO3(upright.segment<3>(3)));
  d.head<3>() = palm + Rz * (upright.head<3>() - palm);
  return d;
}

// `pose` rendered without a forearm and tracked from nothing, unguided, by a new tracker.
TrackResult TrackFromNothing(const HandModel& model, const Dofs& pose) {
  Frame frame;
  frame.depth = testing::RenderModelDepth(model, pose, frame.depth_camera, 1.3, /*forearm=*/false);
  std::unique_ptr<Tracker> tracker;
  TrackerOptions o = testing::TrackingAlone();
  o.segmentation.score_candidates = false;  // no forearm, fingers together: see above
  EXPECT_TRUE(Tracker::Create(model, o, &tracker).ok());
  return tracker->Track(frame);
}

// A hand turned in the image plane (fingers pointing down-left, down-right, sideways):
// with no pose and no guidance the tracker starts along the blob's long axis.
TEST(Tracker, StartsAlongTheBlobAxisWhenTheHandIsTurned) {
  const HandModel model = testing::MakeTestSogModel();
  const Eigen::Vector3d palm(0.0, 0.0, 0.45);
  for (double turn_deg : {0.0, -120.0, 90.0, 135.0}) {
    Dofs truth = TurnedUpright(model, palm, turn_deg);
    for (int k = 1; k < kNumFingers; ++k) truth[6 + 4 * k] = 0.25;
    const TrackResult r = TrackFromNothing(model, truth);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_TRUE(r.tracked) << turn_deg << ": " << r.message;
    EXPECT_LT(TipErrorMm(r, model, truth), 12.0) << turn_deg << " deg, won by " << r.best_hypothesis_source;
  }
}

// An open hand with the fingers spread, turned in the image plane, started from nothing
// without guidance: the spread-finger blob starts, centred on the blob, fit it with each
// model finger on its own data finger (the spread starts without the centring: mean
// fingertip error 14 and 38 mm at 150 and -60 degrees).
TEST(Tracker, StartsOnASpreadOpenHand) {
  const HandModel model = testing::MakeTestSogModel();
  const Eigen::Vector3d palm(0.0, 0.0, 0.45);
  const double spread[kNumFingers] = {0.0, 0.28, 0.05, -0.23, -0.35};
  for (double turn_deg : {0.0, -60.0, 150.0}) {
    Dofs truth = TurnedUpright(model, palm, turn_deg);
    for (int f = 1; f < kNumFingers; ++f) truth[FingerDof(f, 1)] = spread[f];
    truth[FingerDof(0, 0)] = -0.17;
    truth[FingerDof(0, 1)] = 0.7;
    const TrackResult r = TrackFromNothing(model, truth);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_TRUE(r.tracked) << turn_deg << ": " << r.message;
    const HandJoints want = ComputeJoints(Skeleton(model.skeleton), truth);
    for (int f = 1; f < kNumFingers; ++f) {
      const int tip = kIndexTip + 5 * (f - 1);
      EXPECT_LT((r.joints.positions[tip] - want.positions[tip]).norm(), 0.015)
          << turn_deg << " deg, finger " << f << ", won by " << r.best_hypothesis_source;
    }
  }
}

// A 640x480 frame is tracked at the 320x240 working resolution: the same pose (metres) as
// from a 320x240 rendering of the same scene, and image data in working pixels.
TEST(Tracker, WideFramesAreReducedToTheWorkingResolution) {
  const Sequence s = MakeSequence(true, 1);
  Frame vga;
  vga.depth_camera.width = 640;
  vga.depth_camera.height = 480;
  vga.depth_camera.fx = 2 * s.frames[0].depth_camera.fx;
  vga.depth_camera.fy = 2 * s.frames[0].depth_camera.fy;
  vga.depth_camera.cx = 2 * s.frames[0].depth_camera.cx + 0.5;
  vga.depth_camera.cy = 2 * s.frames[0].depth_camera.cy + 0.5;
  vga.depth = testing::RenderModelDepth(s.model, s.truth[0], vga.depth_camera, 1.3, /*forearm=*/true);
  std::unique_ptr<Tracker> tracker = StartedTracker(s);
  ASSERT_NE(tracker, nullptr);
  const TrackResult r = tracker->Track(vga);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_TRUE(r.tracked) << r.message;
  EXPECT_LT(TipErrorMm(r, s.model, s.truth[0]), 6.0);
  EXPECT_EQ(tracker->last_segmentation().mask.width, 320);
  Frame working;
  bool reduced = false;
  ASSERT_TRUE(ReduceToWorkingResolution(vga, tracker->options(), &working, &reduced).ok());
  EXPECT_TRUE(reduced);
  EXPECT_EQ(working.depth.width, 320);
  EXPECT_NEAR(working.depth_camera.fx, s.frames[0].depth_camera.fx, 1e-12);
  EXPECT_NEAR(working.depth_camera.cx, s.frames[0].depth_camera.cx, 1e-12);
  // max_working_width = 0 keeps the input resolution.
  TrackerOptions full = testing::TrackingAlone();
  full.max_working_width = 0;
  ASSERT_TRUE(Tracker::Create(s.model, full, &tracker).ok());
  ASSERT_TRUE(tracker->Initialize(s.truth[0]).ok());
  const TrackResult full_result = tracker->Track(vga);
  EXPECT_TRUE(full_result.tracked) << full_result.message;
  EXPECT_EQ(tracker->last_segmentation().mask.width, 640);
}

// With plane removal on, a frame reduced once (a working frame given back) is not reduced
// or plane-removed again by FindHand and Track; a frame that was not is.
TEST(Tracker, PlaneRemovalRunsOncePerFrame) {
  const Sequence s = MakeSequence(true, 1);
  TrackerOptions o = testing::TrackingAlone();
  o.plane_removal.max_planes = 2;
  Frame working, again;
  bool reduced = false;
  ASSERT_TRUE(ReduceToWorkingResolution(s.frames[0], o, &working, &reduced).ok());
  EXPECT_TRUE(reduced);
  EXPECT_EQ(working.removed_by_planes.width, working.depth.width);
  ASSERT_TRUE(ReduceToWorkingResolution(working, o, &again, &reduced).ok());
  EXPECT_FALSE(reduced);
}

// v_sign-like scene: the ring and little fingers curled into the palm. The tracker starts
// with the little finger extended and adducted along the ring finger (the wrong local optimum
// seen on the `gestures` motion). The per-finger hypotheses curl it within a few frames; the
// same start without them is checked to stay wrong, so the test cannot pass by itself.
// Tracks the still `frame` six times from `start` with `options` into *last; *tagged tells
// whether any frame's winning hypothesis source contains `tag` (e.g. "+finger_reset").
void TrackStillFrame(const HandModel& model, const TrackerOptions& options, const Dofs& start,
                     Frame frame, const std::string& tag, TrackResult* last, bool* tagged) {
  std::unique_ptr<Tracker> tracker;
  ASSERT_TRUE(Tracker::Create(model, options, &tracker).ok());
  ASSERT_TRUE(tracker->Initialize(start).ok());
  *tagged = false;
  for (int k = 0; k < 6; ++k) {
    frame.index = k;
    frame.time_s = k / 30.0;
    *last = tracker->Track(frame);
    ASSERT_TRUE(last->status.ok()) << last->status.message();
    *tagged |= last->best_hypothesis_source.find(tag) != std::string::npos;
  }
}

// Renders `truth`, tracks the still frame from `wrong` (TrackStillFrame) and returns finger
// f's tip error in mm; *reset tells whether a per-finger hypothesis won on any frame. The
// size is pinned: this renderer's 1.3-sigma surface reads about 4 % larger than the model
// (EstimatesTheHandScaleWhileTracking), which is not what these tests are about.
double StillFrameTipErrorMm(const HandModel& model, TrackerOptions options, const Dofs& truth, const Dofs& wrong,
                            int f, bool* reset) {
  Frame frame;
  frame.depth = testing::RenderModelDepth(model, truth, frame.depth_camera, 1.3, /*forearm=*/true);
  const Skeleton sk(model.skeleton);
  PoseKinematics kin;
  sk.Compute(truth, &kin);
  options.online_scale.enabled = false;
  TrackResult r;
  TrackStillFrame(model, options, wrong, frame, "+finger_reset", &r, reset);
  return 1000.0 * (r.fingertips[f] - sk.Fingertip(kin, f)).norm();
}

TEST(Tracker, PerFingerHypothesesCurlAFingerLeftExtended) {
  const HandModel model = testing::MakeTestSogModel();
  Dofs truth = testing::FacingPose(model.skeleton, Eigen::Vector3d(0.0, 0.06, 0.45));
  for (int f : {3, 4}) {
    truth[6 + 4 * f] = 1.3;
    truth[8 + 4 * f] = 1.5;
    truth[9 + 4 * f] = 1.0;
  }
  Dofs wrong = truth;
  wrong[6 + 4 * 4] = 0.05;
  wrong[7 + 4 * 4] = 0.3;
  wrong[8 + 4 * 4] = 0.1;
  wrong[9 + 4 * 4] = 0.05;
  double error_mm[2] = {0, 0};
  for (bool resets : {false, true}) {
    TrackerOptions o = testing::TrackingAlone();
    o.finger_resets = resets;
    bool any_reset = false;
    error_mm[resets] = StillFrameTipErrorMm(model, o, truth, wrong, 4, &any_reset);
    EXPECT_EQ(any_reset, resets);
  }
  EXPECT_GT(error_mm[0], 30.0) << "without per-finger hypotheses the little finger should stay extended";
  EXPECT_LT(error_mm[1], 10.0) << "with them it should be curled as in the image";
}

// The thumb has its own proposals (TrackerOptions::thumb_proposals): a thumb abducted away
// from the palm in the image, left folded across the palm, is re-set without guidance.
TEST(Tracker, ThumbProposalsUnfoldAThumbLeftAcrossThePalm) {
  const HandModel model = testing::MakeTestSogModel();
  Dofs truth = testing::FacingPose(model.skeleton, Eigen::Vector3d(0.0, 0.06, 0.45));
  truth.segment<4>(6) << 0.1, 0.8, 0.3, 0.3;
  Dofs wrong = truth;
  wrong.segment<4>(6) << 1.05, -0.2, 1.2, 1.5;
  double error_mm[2] = {0, 0};
  for (bool proposals : {false, true}) {
    TrackerOptions o = testing::TrackingAlone();
    if (!proposals) o.thumb_proposals.clear();
    bool any_reset = false;
    error_mm[proposals] = StillFrameTipErrorMm(model, o, truth, wrong, 0, &any_reset);
  }
  EXPECT_GT(error_mm[0], 20.0) << "without thumb proposals the thumb should stay across the palm";
  EXPECT_LT(error_mm[1], 10.0) << "with them it should be where the image shows it";
}

TEST(Tracker, FingerResetOptionsAreValidated) {
  TrackerOptions o = testing::TrackingAlone();
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.finger_refinements = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("finger_refinements"), std::string::npos) << error;
  o = testing::TrackingAlone();
  o.finger_max_deficit = -1;
  EXPECT_FALSE(o.IsValid(&error));
  o = testing::TrackingAlone();
  o.finger_min_gain = std::nan("");
  EXPECT_FALSE(o.IsValid(&error));
  o = testing::TrackingAlone();
  o.thumb_proposals[0][2] = std::nan("");
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("thumb_proposals"), std::string::npos) << error;
  o = testing::TrackingAlone();
  o.online_scale.finger_coverage_weight = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("finger_coverage_weight"), std::string::npos) << error;
}

TEST(Tracker, ExtraHypothesisJoinsLateFusion) {
  const Sequence s = MakeSequence(true, 1);
  std::unique_ptr<Tracker> tracker;
  ASSERT_TRUE(Tracker::Create(s.model, testing::TrackingAlone(), &tracker).ok());
  Dofs wrong = s.truth[0];
  wrong[0] += 0.07;
  ASSERT_TRUE(tracker->Initialize(wrong).ok());
  const TrackResult r = tracker->Track(s.frames[0], {{s.truth[0], "detector"}});
  EXPECT_EQ(r.best_hypothesis_source, "detector");
  EXPECT_LT(TipErrorMm(r, s.model, s.truth[0]), 5.0);
  // A non-finite extra pose is skipped, not optimized.
  Dofs bad = s.truth[0];
  bad[3] = NAN;
  ASSERT_TRUE(tracker->Initialize(wrong).ok());
  const TrackResult r2 = tracker->Track(s.frames[0], {{bad, "detector"}});
  ASSERT_TRUE(r2.status.ok());
  EXPECT_NE(r2.best_hypothesis_source, "detector");
  EXPECT_TRUE(AllFinite(r2.dofs));
}

// The whole-hand contact hypothesis closes a ring (the index tip on the thumb tip, "ok")
// that the tracker left open: started with the index straight, the tracker alone (no
// per-finger hypotheses, no contact) keeps it straight; with the contact hypothesis the
// index tip ends at the thumb tip as in the image.
TEST(Tracker, ContactHypothesisClosesARing) {
  const HandModel model = testing::MakeTestSogModel();
  const Skeleton sk(model.skeleton);
  Dofs truth = testing::FacingPose(model.skeleton, Eigen::Vector3d(0.0, 0.06, 0.45));
  truth[6] = 0.5;   // thumb CMC flexion
  truth[7] = 0.4;   // thumb CMC abduction
  truth[8] = 0.3;   // thumb MCP
  truth[9] = 0.2;   // thumb IP
  truth[10] = 0.8;  // index MCP, PIP, DIP half curled
  truth[12] = 0.9;
  truth[13] = 0.5;
  {  // the index tip onto the thumb tip, everything but the index's phalanges held
    const HandJoints j = ComputeJoints(sk, truth);
    std::vector<PointTarget> targets;
    for (int k = 0; k < kNumJoints; ++k)
      if (k < kIndexIntermediate || k > kIndexTip) targets.push_back(JointTarget(sk, k, j.positions[k]));
    targets.push_back(JointTarget(sk, kIndexTip, j.positions[kThumbTip], 4.0));
    PoseFitSummary summary;
    ASSERT_TRUE(FitPoseToPoints(sk, targets, PoseFitOptions(), &truth, &summary).ok());
  }
  const HandJoints tj = ComputeJoints(sk, truth);
  ASSERT_LT((tj.positions[kIndexTip] - tj.positions[kThumbTip]).norm(), 0.012) << "the test pose should be a ring";
  Dofs wrong = truth;
  wrong[10] = 0.05;
  wrong[12] = 0.1;
  wrong[13] = 0.05;
  Frame frame;
  frame.depth = testing::RenderModelDepth(model, truth, frame.depth_camera, 1.3, /*forearm=*/true);
  double error_mm[2] = {0, 0};
  for (int contact : {0, 1}) {
    TrackerOptions o = testing::TrackingAlone();
    o.finger_resets = false;
    o.contact_hypothesis_interval = contact;
    TrackResult r;
    bool any_contact = false;
    TrackStillFrame(model, o, wrong, frame, "+contact", &r, &any_contact);
    error_mm[contact] = 1000.0 * (r.fingertips[1] - tj.positions[kIndexTip]).norm();
    EXPECT_EQ(any_contact, contact == 1);
  }
  EXPECT_GT(error_mm[0], 30.0) << "without the contact hypothesis the index should stay straight";
  EXPECT_LT(error_mm[1], 10.0) << "with it the index tip should be on the thumb tip";

  TrackerOptions bad = testing::TrackingAlone();
  bad.contact_hypothesis_interval = -1;
  std::unique_ptr<Tracker> tracker;
  EXPECT_FALSE(Tracker::Create(model, bad, &tracker).ok());
  bad = testing::TrackingAlone();
  bad.max_optimized_start_hypotheses = 0;
  EXPECT_FALSE(Tracker::Create(model, bad, &tracker).ok());
}

// history() / set_history(): restoring a saved history makes the next frames exactly those
// of a tracker that never left it; bad histories are errors and change nothing.
TEST(Tracker, HistoryRestoresTheTrack) {
  const Sequence s = MakeSequence(true, 5);
  std::unique_ptr<Tracker> a, b;
  ASSERT_TRUE(Tracker::Create(s.model, testing::TrackingAlone(), &a).ok());
  ASSERT_TRUE(Tracker::Create(s.model, testing::TrackingAlone(), &b).ok());
  ASSERT_TRUE(a->Initialize(s.truth[0]).ok());
  ASSERT_TRUE(b->Initialize(s.truth[0]).ok());
  for (int f = 0; f < 3; ++f) {
    a->Track(s.frames[f]);
    b->Track(s.frames[f]);
  }
  const TrackerHistory saved = b->history();
  EXPECT_TRUE(saved.has_pose);
  EXPECT_TRUE(saved.has_previous);
  EXPECT_EQ(saved.lost_frames, 0);
  // b wanders off (a reset and a frame from the blob), then goes back.
  b->Reset();
  EXPECT_FALSE(b->has_pose());
  b->Track(s.frames[3]);
  ASSERT_TRUE(b->set_history(saved).ok());
  const TrackerHistory back = b->history();
  EXPECT_EQ(back.last, saved.last);
  EXPECT_EQ(back.previous, saved.previous);
  for (int f = 3; f < 5; ++f) EXPECT_EQ(a->Track(s.frames[f]).dofs, b->Track(s.frames[f]).dofs) << "frame " << f;

  TrackerHistory bad = b->history();
  bad.last[4] = std::nan("");
  EXPECT_FALSE(b->set_history(bad).ok());
  bad = b->history();
  bad.lost_frames = -1;
  EXPECT_FALSE(b->set_history(bad).ok());
  EXPECT_EQ(b->history().last, a->history().last) << "a rejected history must change nothing";
}

// Online scale (OnlineScaleOptions): hands 15 % smaller and larger than the model, tracked
// from their first pose, are measured 0.85 and 1.15 times the size measured for a hand of
// the model's own size (within 3 %) after 60 frames, and are tracked more accurately than
// with the size pinned. (This renderer draws the Gaussians as 1.3-sigma ellipsoids, a
// surface that is not exactly the model's: the model's own hand measures within 6 % of 1.)
TEST(Tracker, EstimatesTheHandScaleWhileTracking) {
  const std::vector<double> scales = {1.0, 0.85, 1.15};
  std::vector<double> estimates;
  for (double scale : scales) {
    const Sequence s = MakeSequence(true, 60, scale);
    const HandModel truth_model = ScaleModel(s.model, scale);
    double error[2] = {0, 0};
    for (int pinned = 0; pinned < 2; ++pinned) {
      TrackerOptions o = testing::TrackingAlone();
      o.online_scale.enabled = pinned == 0;
      std::unique_ptr<Tracker> tracker = StartedTracker(s, o);
      ASSERT_NE(tracker, nullptr);
      int measured = 0;
      for (size_t f = 0; f < s.frames.size(); ++f) {
        const TrackResult r = tracker->Track(s.frames[f]);
        ASSERT_TRUE(r.status.ok()) << r.status.message();
        if (f == 0) {
          EXPECT_EQ(r.hand_scale, 1.0);
        }
        measured += r.scale_measured;
        if (f >= 30) error[pinned] += TipErrorMm(r, truth_model, s.truth[f]) / 30.0;
      }
      if (pinned) {
        EXPECT_EQ(measured, 0);
        EXPECT_EQ(tracker->hand_scale(), 1.0);
      } else {
        EXPECT_GT(measured, 15) << "scale " << scale;
        estimates.push_back(tracker->hand_scale());
      }
    }
    if (scale != 1.0) {
      EXPECT_LT(error[0], error[1]) << "scale " << scale << ": online " << error[0] << " mm, pinned "
                                    << error[1] << " mm";
    }
  }
  ASSERT_EQ(estimates.size(), 3u);
  EXPECT_NEAR(estimates[0], 1.0, 0.06);
  for (size_t k = 1; k < scales.size(); ++k)
    EXPECT_NEAR(estimates[k] / estimates[0] / scales[k], 1.0, 0.03)
        << "scale " << scales[k] << ": " << estimates[k] << " vs " << estimates[0] << " for 1";
}

// Per-finger lengths (OnlineScaleOptions::finger_lengths): a hand whose index finger is
// 15 % longer and whose little finger is 15 % shorter than the model's, tracked from its
// first pose, is measured so relative to its other fingers, and tracked more accurately than
// with the scale alone. (As for the scale, this renderer's 1.3-sigma surface is not the
// model's: all fingers measure a few per cent short, the unaltered ones within 10 % of 1.)
TEST(Tracker, EstimatesFingerLengthsWhileTracking) {
  const std::array<double, kNumFingers> truth_fingers = {1.0, 1.15, 1.0, 1.0, 0.85};
  const Sequence s = MakeSequence(true, 200, 1.0, truth_fingers);
  HandModel truth_model = s.model;
  for (int f = 0; f < kNumFingers; ++f) truth_model = ScaleFingerModel(truth_model, f, truth_fingers[f]);
  double error[2] = {0, 0};
  std::array<double, kNumFingers> estimate{};
  for (int with_fingers = 0; with_fingers < 2; ++with_fingers) {
    TrackerOptions o = testing::TrackingAlone();
    o.online_scale.finger_lengths = with_fingers == 1;
    std::unique_ptr<Tracker> tracker = StartedTracker(s, o);
    ASSERT_NE(tracker, nullptr);
    for (size_t f = 0; f < s.frames.size(); ++f) {
      const TrackResult r = tracker->Track(s.frames[f]);
      ASSERT_TRUE(r.status.ok()) << r.status.message();
      if (f >= 100) error[with_fingers] += TipErrorMm(r, truth_model, s.truth[f]) / 100.0;
    }
    estimate = tracker->finger_lengths();
    if (!with_fingers) {
      for (double l : estimate) EXPECT_EQ(l, 1.0);
    }
  }
  std::printf("finger lengths %.3f %.3f %.3f %.3f %.3f; tip error %.2f mm (scale only %.2f mm)\n",
              estimate[0], estimate[1], estimate[2], estimate[3], estimate[4], error[1], error[0]);
  const double others = (estimate[0] + estimate[2] + estimate[3]) / 3.0;
  for (int f : {0, 2, 3}) EXPECT_NEAR(estimate[f], 1.0, 0.1) << "finger " << f;
  EXPECT_GT(estimate[1] / others, 1.08);
  EXPECT_LT(estimate[4] / others, 0.97);
  EXPECT_LT(error[1], error[0]);
}

TEST(Tracker, ScaleIsKeptByResetAndHistoryAndForgottenByResetShape) {
  const Sequence s = MakeSequence(true, 30, 0.85);
  std::unique_ptr<Tracker> tracker = StartedTracker(s);
  ASSERT_NE(tracker, nullptr);
  for (const Frame& frame : s.frames) tracker->Track(frame);
  const double scale = tracker->hand_scale();
  ASSERT_LT(scale, 0.95);
  // The rebuilt model is projected at the last result (an overlay after a rescale).
  std::vector<Eigen::Vector2d> means;
  std::vector<double> sigmas;
  tracker->LastModelProjection(&means, &sigmas);
  EXPECT_EQ(means.size(), s.model.gaussians.size());
  EXPECT_NEAR(tracker->model().skeleton.bones[9].parent_from_bone_translation.norm(),
              scale * s.model.skeleton.bones[9].parent_from_bone_translation.norm(), 1e-12);
  const TrackerHistory saved = tracker->history();
  EXPECT_NEAR(saved.scale.hand_scale, scale, 0.006);
  tracker->Reset();
  EXPECT_EQ(tracker->hand_scale(), scale) << "a pose reset keeps the hand's size";
  tracker->ResetShape();
  EXPECT_EQ(tracker->hand_scale(), 1.0);
  EXPECT_EQ(tracker->history().scale.measurements, 0);
  ASSERT_TRUE(tracker->set_history(saved).ok());
  EXPECT_NEAR(tracker->hand_scale(), scale, 0.006);
  TrackerHistory bad = saved;
  bad.scale.hand_scale = 5.0;
  EXPECT_FALSE(tracker->set_history(bad).ok());
  bad.scale.hand_scale = std::nan("");
  EXPECT_FALSE(tracker->set_history(bad).ok());
  bad = saved;
  bad.scale.information = -1.0;
  EXPECT_FALSE(tracker->set_history(bad).ok());
  bad = saved;
  bad.scale.finger_lengths[2] = 3.0;
  EXPECT_FALSE(tracker->set_history(bad).ok());
  bad = saved;
  bad.scale.finger_information[1] = std::nan("");
  EXPECT_FALSE(tracker->set_history(bad).ok());
  bad = saved;
  bad.scale.next_finger = 5;
  EXPECT_FALSE(tracker->set_history(bad).ok());
  // Finger lengths are restored with the history and forgotten by ResetShape.
  TrackerHistory fingers = saved;
  fingers.scale.finger_lengths = {1.0, 1.1, 1.0, 1.0, 0.9};
  ASSERT_TRUE(tracker->set_history(fingers).ok());
  EXPECT_EQ(tracker->finger_lengths(), fingers.scale.finger_lengths);
  EXPECT_NEAR(tracker->model().skeleton.tip_offsets[1].norm(),
              1.1 * tracker->hand_scale() * s.model.skeleton.tip_offsets[1].norm(), 1e-9);
  tracker->ResetShape();
  EXPECT_EQ(tracker->finger_lengths(), (std::array<double, kNumFingers>{1.0, 1.0, 1.0, 1.0, 1.0}));
}

TEST(Tracker, OnlineScaleOptionsAreValidated) {
  std::unique_ptr<Tracker> tracker;
  const HandModel model = testing::MakeTestSogModel();
  auto rejected = [&](auto change) {
    TrackerOptions o = testing::TrackingAlone();
    change(&o.online_scale);
    return !Tracker::Create(model, o, &tracker).ok();
  };
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->interval = 0; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->step = 0.0; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->step = std::nan(""); }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->memory = 1.0; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->max_rate = 0.0; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->min_scale = 1.2; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->max_scale = 0.9; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->refine_evaluations = 0; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->coverage_weight = -1.0; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->seek_streak = 0; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->settled_interval = 0; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->settled_after = -1; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->min_averaged = -1; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->min_finger = 1.1; }));
  EXPECT_TRUE(rejected([](OnlineScaleOptions* o) { o->max_finger = 0.9; }));
  EXPECT_FALSE(rejected([](OnlineScaleOptions*) {}));
}

TEST(Tracker, DeterministicAndIndependentAcrossThreads) {
  const Sequence s = MakeSequence(true, 6);
  auto run = [&](std::vector<Dofs>* out) {
    std::unique_ptr<Tracker> tracker = StartedTracker(s);
    ASSERT_NE(tracker, nullptr);
    for (const Frame& f : s.frames) out->push_back(tracker->Track(f).dofs);
  };
  std::vector<Dofs> a, b, c;
  run(&a);
  std::thread t1(run, &b), t2(run, &c);
  t1.join();
  t2.join();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i], b[i]);
    EXPECT_EQ(a[i], c[i]);
  }
}

}  // namespace
}  // namespace gausshand
