// gausshand::Tracker: real-time articulated hand tracking from single depth frames, after
// Sridhar et al., "Fast and Robust Hand Tracking Using Detection-Guided Optimization"
// (CVPR 2015). The whole method is one call per frame, `tracker->track(frame)`:
//
//   depth -> working resolution and large planes removed (image/resample.h, plane_removal.h)
//         -> hand finding: the best-scoring candidate region, not the nearest
//            (image/segmentation.h), in the search window of the track's prediction
//         -> detection guidance on that hand (tracker/guidance.h): the part forest, fingertip
//            and palm detection, a pose fitted to them by IK
//         -> quadtree of 2D depth Gaussians (image/quadtree.h) with part probabilities
//         -> hypotheses: previous pose, constant-velocity prediction, detection fits, the
//            caller's extra poses, or, with no pose yet, poses placed on the blob
//         -> late fusion: the best by starting energy are optimized (energy/energy.h,
//            optimizer/optimizer.h) with a bounded budget, the best final energy wins
//         -> refinement: the contact hypothesis and per-finger hypotheses
//         -> TrackResult: 26 DOFs, 26 OpenXR joints (rotations, radii), fingertips, a
//            calibrated confidence (tracker/confidence.h), what the guidance did, timing
//         -> state: pose history, loss handling (low confidence; detections that disagree
//            with the track reset it), the hand's size estimated online.
//
// The guidance is built in: Tracker::Create loads the shipped forest (or the one in
// TrackerOptions::guidance.forest_path); TrackerOptions::guidance.enabled = false tracks
// purely model-based. No method needs to be called in a particular order.
//
// A Tracker holds per-sequence state (last poses) and work buffers: not thread-safe, but
// separate instances share nothing mutable (a forest given to several is read only) and can
// run in separate threads. Deterministic: the same frames in the same order give the same
// results.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/energy/energy.h"
#include "gausshand/forest/forest.h"
#include "gausshand/image/color_gaussians.h"
#include "gausshand/image/image.h"
#include "gausshand/image/plane_removal.h"
#include "gausshand/image/quadtree.h"
#include "gausshand/image/resample.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/image/skin_model.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/optimizer/optimizer.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/skeleton/skeleton.h"
#include "gausshand/tracker/confidence.h"
#include "gausshand/tracker/guidance.h"

namespace gausshand {

// Online estimation of the hand's size while tracking (docs/tracking.md, "Hand size"; the
// online calibration of Tkach et al. 2017 reduced to one global scale). On every
// `interval`-th frame tracked with confidence >= `min_confidence`, the fused pose is
// refined (`refine_evaluations`, no E_smo) with the model scaled about the palm by
// (1 - step), 1 and (1 + step) of its current size. A parabola's vertex inside that
// bracket is one measurement, weighted by the parabola's curvature (an open hand says more
// about the hand's length than a fist); the estimate is the weighted mean of the
// measurements in log scale, older weights forgotten by `memory` per measurement, moving at
// most `max_rate` of the way per measurement. A vertex beyond the bracket only gives a
// direction: while fewer than `min_averaged` measurements are averaged, or after
// `seek_streak` such readings the same way in a row, the model steps that way by `step` and
// the average starts again; otherwise the reading is ignored. The estimate stays within
// [min_scale, max_scale] of the created model, which is rebuilt at the estimate whenever it
// has moved by more than `rebuild_change`. The measurement's energy weighs E_cov (model on
// data) by `coverage_weight` times E_sim (data on model): E_sim alone favours a larger
// model, E_cov a smaller one. Off (enabled = false): the created model's size is pinned,
// e.g. for a model fitted by fit-model.
struct OnlineScaleOptions {
  bool enabled = true;
  int interval = 2;
  // Once the scale's average holds `settled_after` measurements (the estimate has settled
  // and changes slowly), measure on every `settled_interval`-th confident frame instead.
  // 4 takes a third of the shape stage's time off a frame and tracked the tuning sequences
  // of docs/performance.md as well (9.09 -> 8.97 mm), but on the generalization benchmark
  // static gestures fell from 84.8 to 80.8 % (12.52 -> 12.79 mm): more than the 5 % the
  // speed work may cost, so the default keeps `interval`.
  int settled_after = 20;
  int settled_interval = 2;
  double min_confidence = 0.5;
  double step = 0.05;
  int refine_evaluations = 8;
  double memory = 0.99;
  double max_rate = 0.6;
  int min_averaged = 5;
  int seek_streak = 3;
  double min_scale = 0.7;
  double max_scale = 1.4;
  double rebuild_change = 0.005;
  double coverage_weight = 0.75;
  // Per-finger lengths: once the scale's average holds `min_averaged` measurements, every
  // other measurement is of one finger's length instead, the fingers in turn (thumb ..
  // little): the pose refined with that finger's phalanges (1 - step), 1 and (1 + step)
  // times as long (ScaleFingerModel), the parabola's vertex, clamped to the bracket, weighted
  // by its curvature (a curled or hidden finger says little about its length) into a
  // forgetting average in log scale per finger, as for the scale; each factor stays within
  // [min_finger, max_finger] of the created model's finger.
  bool finger_lengths = true;
  double min_finger = 0.8;
  double max_finger = 1.25;
  // E_cov's weight (relative to E_sim) in the finger measurement. E_cov rewards a fingertip
  // Gaussian drawn inside the silhouette, so it pulls a finger short; E_sim alone pulls it
  // long. 0.25 balances the two (unaltered fingers within about 1 % on seeds 101-104;
  // at the scale's 0.75 they came out 4-6 % short, docs/tracking.md).
  double finger_coverage_weight = 0.25;
  bool IsValid(std::string* error) const;
};

// Which cameras of a frame the tracker fits the model to (docs/multiview.md, "Tracking with
// colour views"): the depth camera alone (the default, and the only mode before colour
// views), the calibrated colour views alone (Frame::color_views; no depth is read), or both.
enum class TrackingViews { kDepth, kColor, kAll };
// "depth", "color", "all" (the words of `gausshand track --views`).
const char* TrackingViewsName(TrackingViews views);
bool ParseTrackingViews(const std::string& name, TrackingViews* views);

// Tracking with colour views (TrackerOptions::views = kColor or kAll; docs/multiview.md).
// Per view and frame: the hand's region (kAll: the depth hand region carried into the view,
// ProjectDepthRegionToView with `region_projection`, whose margin_px widens it; kColor: the
// view's skin region, FindSkinRegion), the colour quadtree over it (DecomposeColor), and
// every model Gaussian's colour in the view set to the mean colour of its leaves (kAll) or
// of the leaves the skin model calls skin (kColor: EstimateSkinColor with `min_skin`); the
// energy then has the colour term (energy/color_energy.h) with weight
// `weight` (kAll) or `color_only_weight` and no depth terms (kColor). A view whose
// decomposition has fewer than `min_view_gaussians` Gaussians is left out of the frame.
struct ColorTrackingOptions {
  // The depth region carried into the views with a margin of 4 pixels: the parts of the
  // hand the depth camera does not see lie along its outline in the other views.
  static RegionProjectionOptions DefaultRegionProjection() {
    RegionProjectionOptions o;
    o.margin_px = 4;
    return o;
  }
  // Coarser leaves than the decomposition's defaults (4 px and a colour spread of 0.12):
  // the cost of the colour term grows with the Gaussians per view, and the shading, noise and
  // texture of skin split the defaults' cells into 2 px leaves that say no more about the
  // pose.
  static ColorQuadtreeOptions DefaultQuadtree() {
    ColorQuadtreeOptions o;
    o.min_cell_px = 4;
    o.max_color_spread = 0.12;
    return o;
  }
  double weight = 1.0;             // w_color beside the depth terms (kAll)
  double color_only_weight = 1.0;  // w_color alone (kColor)
  // The skin model: empty = the generic prior (SkinModel()); else a file (SkinModel::Load,
  // read by Tracker::Create).
  std::string skin_model_path;
  SkinRegionOptions skin_region;
  RegionProjectionOptions region_projection = DefaultRegionProjection();
  ColorQuadtreeOptions quadtree = DefaultQuadtree();
  double min_skin = 0.5;
  int min_view_gaussians = 8;
  // Colour alone while tracking: the skin pixels (all components) within the predicted
  // joints' box in each view widened by this (pixels); without a trusted pose, FindSkinRegion.
  double track_window_margin_px = 20.0;
  // Colour alone, TrackResult::confidence = clamp((E_csim - low) / (high - low), 0, 1) of the
  // final pose (there is no depth for the calibrated cues of tracker/confidence.h).
  double confidence_low = 0.05;
  double confidence_high = 0.3;
  // Colour only: a hand is found when at least this many views have a region; the start
  // (no pose to continue) needs two to triangulate (docs/multiview.md, "Start and recovery").
  int min_views = 2;
  bool IsValid(std::string* error) const;
};

struct TrackerOptions {
  // The cameras used (above); kDepth changes nothing of the depth tracker.
  TrackingViews views = TrackingViews::kDepth;
  ColorTrackingOptions color;
  SegmentationOptions segmentation;
  QuadtreeOptions quadtree;
  EnergyOptions energy;
  OptimizerOptions optimizer;
  // Detection guidance (tracker/guidance.h): on by default, with the shipped forest.
  GuidanceOptions guidance;
  // Add the constant-velocity prediction (last pose + last motion) as a hypothesis, and use
  // it as E_smo's predicted pose (else the last pose).
  bool constant_velocity_hypothesis = true;
  // Cut the forearm at the predicted wrist (when a pose exists; else the blob's axis).
  bool wrist_hint_from_pose = true;
  // With a pose, segment only inside the predicted joints' image box widened by this margin
  // (pixels; 0 = the whole frame). The whole frame is searched when the window has no blob.
  double search_window_margin_px = 40.0;
  // Late fusion: all hypotheses are scored at their start; the best
  // `max_optimized_hypotheses` by starting energy are optimized (each with
  // optimizer.max_evaluations), the best final energy wins. 1 since the per-finger
  // hypotheses below (2 cost their time and were no more accurate, docs/tracking.md).
  int max_optimized_hypotheses = 1;
  // The same on frames with no pose to continue (start-up, after a loss or a reset), where
  // there are no temporal hypotheses and the starts (blob, blob axis, detections) differ
  // most: 2 fit the first real SR305 frame (docs/tracking.md) where 1 did not.
  int max_optimized_start_hypotheses = 2;
  // Open-hand blob starts: every blob start also with the fingers spread, each centred on
  // the blob by its model's centroid, and 2 more start hypotheses optimized than
  // max_optimized_start_hypotheses. Real open palms were fitted bunched without them
  // (docs/tracking.md, "Hypotheses and late fusion"). MultiHandTracker turns them off
  // (MultiHandOptions::open_hand_starts).
  bool open_hand_starts = true;
  // Per-finger hypotheses, after the fusion (docs/tracking.md): a finger caught in a wrong
  // local optimum (left extended and hidden behind or along another finger while the image
  // shows it curled, or the opposite) is not pulled out by the gradient. Each finger of the
  // fused pose is re-set, one at a time, to each of `finger_proposals` (MCP flexion, -, PIP,
  // DIP in radians; the abduction is kept; not the thumb) and, with
  // `finger_hypotheses_from_guidance`, to that finger of each guidance hypothesis (all four
  // DOFs, thumb included). With `finger_extra_candidates` one
  // finger per frame, in turn, also tries the proposals with zero abduction and its
  // neighbours' flexion. A candidate is scored by the energy with E_smo's prediction of the
  // changed finger set to the candidate's, so that the jump itself costs nothing and the
  // data decide. The best `finger_refinements` candidates (not those more than
  // `finger_max_deficit` below the fused energy) are refined with
  // `finger_reset_evaluations` evaluations; the best refined one replaces the fused pose
  // when its energy is higher by more than `finger_min_gain`.
  bool finger_resets = true;
  // The per-finger hypotheses run on every `finger_reset_interval`-th frame of a continued
  // track (1 = every frame); a frame with no pose to continue always runs them. They replace
  // the fused pose on a few percent of frames and cost about a quarter of a frame: every
  // 2nd frame (default, docs/performance.md) halves that cost and catches a stuck finger
  // one frame later.
  int finger_reset_interval = 2;
  // Threads (OpenMP) for the independent work of a frame: the online shape's three
  // candidate refinements and the per-finger hypotheses' refinements, each on an energy of
  // its own over the same frame, and with colour views the views' preparation and colour
  // term (per-view sums added in view order). Results are bit-identical for any count
  // (tested); 1 = the calling thread only, the budgeted case (docs/performance.md,
  // "Threads"; docs/multiview.md).
  int num_threads = 1;
  std::vector<std::array<double, 4>> finger_proposals = {{0.1, 0.0, 0.1, 0.05}, {1.2, 0.0, 1.4, 0.9}};
  std::vector<std::array<double, 4>> thumb_proposals = {{0.0, 0.3, 0.2, 0.2}, {0.0, 0.9, 0.2, 0.2}, {0.6, 0.3, 0.6, 0.5}, {0.6, 0.9, 0.6, 0.5}};
  bool finger_hypotheses_from_guidance = true;
  bool finger_extra_candidates = true;
  int finger_refinements = 2;
  int finger_reset_evaluations = 10;
  double finger_min_gain = 0.002;
  double finger_max_deficit = 0.03;
  // Whole-hand contact hypothesis, on every `contact_hypothesis_interval`-th frame (0 = off;
  // docs/tracking.md): a finger curled onto the thumb (ok, pinch) is a local optimum the
  // per-finger hypotheses cannot reach when the wrist and the neighbouring fingers have
  // bent to fit the wrong finger. From the fused pose, the finger whose knuckle is nearest
  // the thumb tip (within reach, tip not already there) is half curled and its tip pulled
  // onto the thumb tip by IK, the rest of the hand held; that pose is optimized with the
  // full budget, E_smo's prediction of the thumb and that finger moved with it, and
  // replaces the fused pose when its energy is higher by more than finger_min_gain.
  int contact_hypothesis_interval = 4;
  // The similarity confidence clamp((E_sim - low) / (high - low), 0, 1) of the final pose
  // (SimilarityConfidence): the gate of the online scale (OnlineScaleOptions::min_confidence).
  // It was TrackResult::confidence before the calibrated confidence.
  double confidence_low = 0.25;
  double confidence_high = 0.7;
  // TrackResult::confidence: the logistic model of tracker/confidence.h over the frame's cues.
  ConfidenceOptions confidence;
  // Below this confidence the frame is reported as not tracked and, after
  // `max_lost_frames` such frames in a row, the state is reset (the next frame starts over).
  // Chosen from the ROC of the calibration set (docs/hand_finding.md, "Confidence"): the
  // threshold that keeps 99 % of its good poses (0.2698, rounded).
  double lost_confidence = 0.27;
  int max_lost_frames = 5;
  // Working resolution: a depth frame wider than this (pixels) is first reduced by the
  // smallest integer factor that brings it within (image/resample.h), e.g. a 640x480
  // RealSense frame to 320x240, the resolution of the budgets and of the forest's
  // training. 0 = always the input resolution. Results (joints, metres) do not depend on it;
  // last_segmentation() and last_image_gaussians() are in working-resolution pixels.
  int max_working_width = 320;
  DownsampleOptions downsample;
  OnlineScaleOptions online_scale;
  // Large planes (a table the forearm rests on, a wall or a body behind the hand) removed
  // from the working frame before the hand is looked for (image/plane_removal.h); on by
  // default (max_planes = 0 turns it off). What it removed is kept in
  // Frame::removed_by_planes, so that hand finding can tell a cut along a removed plane from
  // a forearm (HandEvidenceOptions::max_plane_contact). docs/tracking.md, "Stages".
  PlaneRemovalOptions plane_removal;
  bool IsValid(std::string* error) const;
};

// The frame the tracker works on (hand finding, guidance and tracking alike): `frame` itself
// (*working untouched, *reduced = false) when it is within options.max_working_width and
// options.plane_removal is off; else a copy (*reduced = true, colour views not copied)
// whose depth is reduced to the working resolution as described there and has its large
// planes removed. A frame within max_working_width whose removed_by_planes has its depth's
// size has been through plane removal already and is returned untouched too (a working
// frame given back is not reduced twice). Errors only for invalid frames/options.
Status ReduceToWorkingResolution(const Frame& frame, const TrackerOptions& options, Frame* working,
                                 bool* reduced);

// Wall-clock milliseconds per stage of Tracker::track, in the order they run, and the
// thread's CPU time of the whole call (equal to `total` on an idle core; smaller when other
// processes share the core). The stages sum to `total` but for bookkeeping between them
// (a few microseconds). docs/performance.md has the profile they make.
struct StageTimingMs {
  double reduction = 0.0;     // validation, working resolution and large-plane removal
  double segmentation = 0.0;  // hand finding (candidate regions, scores, forearm cut)
  double guidance = 0.0;      // detection guidance: GuidanceSummary splits it (classify, detect, fit)
  double quadtree = 0.0;      // image Gaussians (and the part probabilities attached to them)
  double energy_setup = 0.0;  // the energy's frame: silhouette distance transform and pair grid
  double optimization = 0.0;  // hypotheses, their optimization and the late fusion
  double contact = 0.0;       // the whole-hand contact hypothesis (when scheduled)
  double fingers = 0.0;       // the per-finger hypotheses (TrackerOptions::finger_resets)
  double confidence = 0.0;    // the result's joints and the calibrated confidence's cues
  double shape = 0.0;         // the online hand scale and finger lengths (when scheduled)
  double color = 0.0;         // colour views: skin regions and colour quadtrees (views color, all)
  double reset = 0.0;         // the reset by detection disagreement (when it happens)
  double total = 0.0;
  double cpu_total = 0.0;
};

// The stages by name ("total", "cpu", "reduction", ..., "reset"; cpu = cpu_total), as
// poses.jsonl's "timing_ms" holds them.
std::map<std::string, double> StageTimingToMap(const StageTimingMs& timing);

struct TrackResult {
  Status status;              // error only for bad input (invalid frame)
  bool tracked = false;       // a pose was found with confidence >= lost_confidence
  bool hand_found = false;    // the segmentation found a hand blob
  std::string message;        // why not tracked, or notes (never empty when !tracked)
  // The probability (0..1) that the pose is a good fit of a hand (tracker/confidence.h),
  // from `confidence_cues`; 0 when no pose was fitted.
  double confidence = 0.0;
  ConfidenceCues confidence_cues;
  double similarity_confidence = 0.0;  // SimilarityConfidence of the final pose
  // Every pose, joint and point here is in the DEPTH CAMERA's frame (frame.depth_camera),
  // not the sequence's world frame: the tracker never applies world_from_camera. Files are
  // in the world frame; skeleton/frames.h converts (docs/design.md, "Conventions").
  Dofs dofs = Dofs::Zero();   // wrist position and rotation in the depth camera's frame
  HandJoints joints;          // 26 OpenXR joints, depth camera frame
  std::array<Eigen::Vector3d, kNumFingers> fingertips;  // thumb first, depth camera frame
  EnergyTerms energy;         // terms at the final pose
  int num_image_gaussians = 0;
  // Colour views used on this frame and their colour image Gaussians (views color, all).
  int num_color_views = 0;
  int num_color_gaussians = 0;
  int best_hypothesis = -1;
  std::string best_hypothesis_source;
  int evaluations = 0;        // energy evaluations over all hypotheses
  GuidanceSummary guidance;   // what the detection guidance did on this frame
  // The scale of the model this frame was fitted with, relative to the model the tracker
  // was created with (OnlineScaleOptions), and whether this frame measured it.
  double hand_scale = 1.0;
  bool scale_measured = false;
  StageTimingMs timing_ms;
};

// The state of the online scale estimate (OnlineScaleOptions).
struct OnlineScaleState {
  double hand_scale = 1.0;       // the estimate, relative to the created model
  int measurements = 0;          // all measurements so far
  double information = 0.0;      // weight of the current average (forgotten at `memory`)
  int averaged = 0;              // measurements in the current average (since the last step)
  int streak = 0;                // consecutive readings beyond the bracket (+: larger, -: smaller)
  int frames_since_measurement = 0;
  // Per-finger length factors (thumb first) relative to the created model's fingers (after
  // the scale), the weight of each average, the next finger to measure and whether the next
  // measurement is a finger's (OnlineScaleOptions::finger_lengths).
  std::array<double, kNumFingers> finger_lengths{1.0, 1.0, 1.0, 1.0, 1.0};
  std::array<double, kNumFingers> finger_information{};
  int next_finger = 0;
  bool finger_next = false;
};

// The pose history the next frame starts from (Tracker::history / set_history), so that a
// caller can try a reset on a frame and go back to the track it had.
struct TrackerHistory {
  bool has_pose = false;
  bool has_previous = false;  // `previous` is valid (constant-velocity prediction)
  Dofs last = Dofs::Zero();
  Dofs previous = Dofs::Zero();
  int lost_frames = 0;
  // The online scale estimate; restoring a history restores the model's size too.
  OnlineScaleState scale;
};

class Tracker {
 public:
  // Validates the model and options and, with options.guidance.enabled, loads the forest
  // (options.guidance.forest_path, or the shipped models/forest.bin); on success *tracker
  // holds a ready tracker. Errors name the file or the option.
  static Status Create(const HandModel& model, const TrackerOptions& options,
                       std::unique_ptr<Tracker>* tracker);
  // Same with a forest already loaded or trained (it may be shared by several trackers);
  // options.guidance.forest_path is not read. Error when guidance is enabled and the forest
  // is null or empty.
  static Status Create(const HandModel& model, const TrackerOptions& options,
                       std::shared_ptr<const RandomForest> forest, std::unique_ptr<Tracker>* tracker);
  ~Tracker();
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  // Tracks one frame: the whole method above. Frames should come in time order. A bad
  // frame (wrong size, NaN) is an error in the result's status and changes no state; a
  // frame without a hand is not an error (hand_found = false).
  TrackResult track(const Frame& frame) { return Track(frame); }
  TrackResult Track(const Frame& frame);
  // Same, with extra starting poses (e.g. from another detector) in the late fusion.
  TrackResult Track(const Frame& frame, const std::vector<Hypothesis>& extra_hypotheses);
  // The hand finding Track does first (image/segmentation.h, docs/hand_finding.md): the
  // best-scoring candidate region of `frame` at the working resolution, with the wrist
  // hint and search window of the current track. Changes no tracking state. Errors only
  // for bad input; "no hand" is out->found = false.
  Status FindHand(const Frame& frame, HandSegmentation* out);

  // Forgets the pose history and the guidance's loss and schedule state: the next frame
  // starts from the blob and the detections. The estimated hand size is kept (it is the
  // same hand); ResetShape() forgets it too, so Reset() + ResetShape() make the tracker
  // behave like a new one.
  void Reset();
  void ResetShape();
  // The current online scale estimate (1 = the created model's size) and per-finger length
  // factors (1 = the created model's finger at that scale).
  double hand_scale() const;
  std::array<double, kNumFingers> finger_lengths() const;
  // Sets the current pose (depth camera frame; ground truth from a file is moved there by
  // skeleton/frames.h's DofsToCamera) or a detection fit; the next frame starts from it.
  // Error when the pose is not finite.
  Status Initialize(const Dofs& dofs);
  bool has_pose() const;
  TrackerHistory history() const;
  // Error (and no change) when a pose it holds is not finite or lost_frames < 0.
  Status set_history(const TrackerHistory& history);

  // The model in use: the created model scaled by hand_scale(), its fingers by
  // finger_lengths().
  const HandModel& model() const;
  const TrackerOptions& options() const;
  // Data of the last frame, for overlays and debugging.
  const HandSegmentation& last_segmentation() const;
  // The colour views of the last frame as the energy used them (views color, all; empty
  // otherwise): camera, camera_from_depth, colour Gaussians (valid until the next Track).
  const std::vector<ColorEnergyView>& last_color_views() const;
  const ImageGaussians& last_image_gaussians() const;
  // The last frame as the tracker worked on it (reduced to the working resolution, large
  // planes removed: ReduceToWorkingResolution), or null when it worked on the input as it
  // was. Valid until the next Track or FindHand.
  const Frame* last_working_frame() const;
  // Projected model Gaussians (means, sigmas in pixels) at the last result's pose.
  void LastModelProjection(std::vector<Eigen::Vector2d>* means_px,
                           std::vector<double>* sigmas_px) const;

 private:
  Tracker();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A starting pose for a hand with no history: palm facing the camera, fingers up (image
// -y), slightly flexed, with the middle of the palm at `palm_center_m`.
Dofs CanonicalFacingPose(const Skeleton& skeleton, const Eigen::Vector3d& palm_center_m);

}  // namespace gausshand
