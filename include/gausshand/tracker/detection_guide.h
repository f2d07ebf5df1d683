// Detection guidance for the Tracker (Sridhar et al., CVPR 2015, Sec. 4-5): per frame, the
// hand-part random forest (forest/forest.h) classifies the hand region, fingertips and
// palm are detected from the part probabilities (detection/fingertips.h), and a pose is
// fitted to them by inverse kinematics (detection/pose_fit.h). The result is a
// TrackingGuidance: the part probabilities (which weight the similarity by part
// agreement) and the detection-fitted pose as an extra hypothesis that competes with the
// temporal ones by energy (late fusion). With no previous pose (first frame, after loss)
// the detection hypothesis is what starts the tracker.
//
// GuidedTrack(tracker, guide, frame) is the whole guided step (it finds the hand once,
// Tracker::FindHand, and gives it to both); a DetectionGuide keeps its
// buffers between frames (one per Tracker; not thread-safe).
#pragma once

#include <array>
#include <memory>
#include <string>

#include "gausshand/core/status.h"
#include "gausshand/detection/fingertips.h"
#include "gausshand/detection/pose_fit.h"
#include "gausshand/forest/forest.h"
#include "gausshand/forest/hand_region.h"
#include "gausshand/image/image.h"
#include "gausshand/image/quadtree.h"
#include "gausshand/skeleton/skeleton.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand {

struct DetectionGuideOptions {
  HandRegionOptions region;
  // The forest classifies every 2nd pixel in x and y (1.8 instead of 4.8 ms CPU for the
  // hand region, docs/forest.md); all guided figures in docs/ are measured at stride 2.
  ClassifyOptions classify = [] {
    ClassifyOptions c;
    c.stride = 2;
    return c;
  }();
  FingertipDetectionOptions detection;
  DetectionFitOptions fit;
  bool part_probabilities = true;  // pass the part probabilities to the tracker
  bool hypothesis = true;          // pass the detection-fitted pose as a hypothesis
  // No hypothesis when fewer fingertips than this are detected (the palm is required).
  int min_fingertips = 2;
  // No hypothesis when the IK fit leaves an RMS point error above this (metres).
  double max_fit_rms_m = 0.03;
  // Up to this many detection hypotheses: the IK's other local minima (FitPosesToDetections)
  // whose fingertips differ from the ones already offered by more than
  // `min_hypothesis_separation_m` on average; the tracker's energy picks among them.
  int max_hypotheses = 1;
  double min_hypothesis_separation_m = 0.015;
  // Loss detection by detection agreement: when the tracked fingertips and palm are on
  // average farther than this from the confident (>= min_agreement_confidence) detected
  // ones, on `loss_frames` frames with at least `min_agreement_points` such detections
  // (frames with fewer neither count nor clear the count), GuidedTrack resets the tracker
  // and tracks the frame again from the detection hypothesis. 0 frames disables it.
  double loss_disagreement_m = 0.03;
  double min_agreement_confidence = 0.5;
  int min_agreement_points = 3;
  int loss_frames = 2;
  // The reset's result replaces the track only when its energy without E_smo (the temporal
  // term, which a reset drops) is higher than the track's: the forest's fingertips are
  // wrong often enough that a disagreement alone does not prove the track lost. Else the
  // track and its history are kept. false: the reset always wins (the earlier behaviour).
  bool reset_only_when_better = true;
  // Schedule (GuidedTrack): while the track is confident (last frame tracked with
  // confidence >= confident_confidence, no disagreement pending), the guide runs on every
  // `confident_interval`-th frame only and the frames between are tracked from the
  // temporal hypotheses alone; with no pose, after a doubtful frame and while loss is
  // suspected it runs on every frame. 1 = every frame (default: with 2, the median CPU
  // time per frame drops from 8.3 to 7.3 ms but recovery from 48 to 44 of 50 trials).
  int confident_interval = 1;
  double confident_confidence = 0.8;
  // On guided frames of a confident track, run the forest and detection (part weights,
  // loss detection) but fit the IK hypothesis only when loss is declared.
  bool fit_only_when_doubtful = false;

  bool IsValid(std::string* error) const;
};

struct DetectionGuideSummary {
  bool region_found = false;
  int num_fingertips = 0;
  bool palm_found = false;
  bool hypothesis = false;
  Dofs hypothesis_dofs = Dofs::Zero();  // the detection-fitted pose (when `hypothesis`)
  double fit_rms_m = 0.0;
  double classify_ms = 0.0;  // region + forest
  double detect_ms = 0.0;    // fingertips and palm
  double fit_ms = 0.0;       // IK
  double total_ms = 0.0;
  bool skipped = false;      // GuidedTrack: the schedule skipped the guide on this frame
  bool reset = false;        // GuidedTrack: the tracker was reset by detection disagreement
  bool reset_rejected = false;  // GuidedTrack: a reset was tried and the track had the higher energy
  std::string message;       // why no hypothesis, if none
};

class DetectionGuide {
 public:
  // `skeleton` must be the tracked model's (handedness and proportions).
  static Status Create(std::shared_ptr<const RandomForest> forest, const Skeleton& skeleton,
                       const DetectionGuideOptions& options, std::unique_ptr<DetectionGuide>* guide);

  // Computes guidance for `frame`. The returned guidance points into this object (valid
  // until the next call). "No hand" is not an error: the guidance is then empty.
  Status Compute(const Frame& frame, TrackingGuidance* guidance, DetectionGuideSummary* summary);
  // Same; with fit_hypothesis = false the IK is not run (no hypothesis) and can be added
  // later for this frame's detections with AddHypotheses.
  Status Compute(const Frame& frame, bool fit_hypothesis, TrackingGuidance* guidance,
                 DetectionGuideSummary* summary);
  // Same, on the hand `hand` found in `frame` (Tracker::FindHand): the classifier's region
  // is looked for within hand->region_mask only, so a nearer object is not classified
  // instead; no region when !hand->found. Null `hand`: the nearest surface's region.
  Status Compute(const Frame& frame, bool fit_hypothesis, const HandSegmentation* hand,
                 TrackingGuidance* guidance, DetectionGuideSummary* summary);
  // Fits the detection hypotheses (IK) to the last computed frame's detections and appends
  // them to `guidance`; `summary` gets the fit's figures and time added.
  void AddHypotheses(TrackingGuidance* guidance, DetectionGuideSummary* summary);

  const PartMap& last_part_map() const { return part_map_; }
  const HandDetections& last_detections() const { return detections_; }
  const DetectionGuideOptions& options() const { return options_; }

  // Updates the disagreement count with a tracking result of the last computed frame;
  // true when the tracker should be reset (see loss_disagreement_m).
  bool UpdateLoss(const TrackResult& result);

  // Schedule of GuidedTrack (see confident_interval): whether the next frame needs the
  // guide, and the bookkeeping after a frame (`ran`: the guide ran on it).
  bool ShouldRun(const Tracker& tracker) const;
  // No pose, the last frame not confidently tracked, or loss suspected.
  bool Doubtful(const Tracker& tracker) const;
  void UpdateSchedule(const TrackResult& result, bool ran);
  // Keeps the IK skeleton the tracker's: its size follows the tracker's online scale
  // (GuidedTrack calls it on every frame; cheap when the scale has not changed).
  void FollowTrackerScale(const Tracker& tracker);

 private:
  DetectionGuide(std::shared_ptr<const RandomForest> forest, const Skeleton& skeleton,
                 const DetectionGuideOptions& options)
      : forest_(std::move(forest)), skeleton_(skeleton), options_(options) {}

  std::shared_ptr<const RandomForest> forest_;
  Skeleton skeleton_;
  double skeleton_scale_ = 1.0;  // the tracker's hand_scale() that skeleton_ was made at
  std::array<double, kNumFingers> skeleton_fingers_{1.0, 1.0, 1.0, 1.0, 1.0};  // and finger_lengths()
  DetectionGuideOptions options_;
  HandRegion region_;
  PartMap part_map_;
  HandDetections detections_;
  PartProbabilityImage probabilities_;  // full image; zero outside the last box
  int box_x0_ = 0, box_y0_ = 0, box_x1_ = 0, box_y1_ = 0;
  int disagreement_frames_ = 0;
  bool last_confident_ = false;
  int frames_since_run_ = 0;
};

// One guided frame, at the tracker's working resolution (TrackerOptions::max_working_width:
// a wider frame is reduced once, for the guide and the tracker): guide->Compute (unless the
// schedule skips it), then tracker->Track
// with the guidance; on loss by detection disagreement the tracker is reset and the frame
// tracked again from the detection hypothesis (kept when better: reset_only_when_better). The result's timing includes the guide
// (timing_ms.guidance; total and cpu_total cover the whole step). A guidance error (bad
// input) is returned in the result's status.
TrackResult GuidedTrack(Tracker* tracker, DetectionGuide* guide, const Frame& frame,
                        DetectionGuideSummary* summary);

}  // namespace gausshand
