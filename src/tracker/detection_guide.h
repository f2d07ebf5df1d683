// Internal to the tracker module: the detection guidance of one Tracker
// (tracker/guidance.h): the forest, fingertip and palm detection and the IK fit on the hand
// that hand finding chose, with its per-track state (the loss count and the schedule).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/detection/fingertips.h"
#include "gausshand/forest/forest.h"
#include "gausshand/forest/hand_region.h"
#include "gausshand/image/image.h"
#include "gausshand/image/quadtree.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/optimizer/optimizer.h"
#include "gausshand/skeleton/skeleton.h"
#include "gausshand/tracker/guidance.h"

namespace gausshand {

// What one frame's tracking step gets besides the frame: the hand found in it, the part
// probabilities of the guidance (or null) and the starting poses it offers (detection fits
// and the caller's extra hypotheses).
struct TrackingGuidance {
  const HandSegmentation* segmentation = nullptr;            // working-resolution pixels
  const PartProbabilityImage* part_probabilities = nullptr;  // full image, or null
  std::vector<Hypothesis> hypotheses;
};

class DetectionGuide {
 public:
  // `skeleton` must be the tracked model's (handedness and proportions).
  static Status Create(std::shared_ptr<const RandomForest> forest, const Skeleton& skeleton,
                       const GuidanceOptions& options, std::unique_ptr<DetectionGuide>* guide);

  // Classifies `hand` (found in `frame` by hand finding; its region_mask bounds the
  // classifier's region, so a nearer object is not classified instead) and detects its
  // fingertips and palm; with `fit_hypothesis` also fits the detection hypotheses. Adds the
  // part probabilities (pointing into this object, valid until the next call) and the
  // hypotheses to `guidance`. "No hand" is not an error.
  Status Compute(const Frame& frame, const HandSegmentation& hand, bool fit_hypothesis,
                 TrackingGuidance* guidance, GuidanceSummary* summary);
  // Fits the detection hypotheses (IK) to the last computed frame's detections and appends
  // them to `guidance`; `summary` gets the fit's figures and time added.
  void AddHypotheses(TrackingGuidance* guidance, GuidanceSummary* summary);

  // Updates the disagreement count with the tracked fingertips and palm of the last
  // computed frame; true when the track is to be reset (GuidanceOptions::loss_disagreement_m).
  bool UpdateLoss(bool fitted, const std::array<Eigen::Vector3d, kNumFingers>& fingertips,
                  const Eigen::Vector3d& palm);
  // The schedule (GuidanceOptions::confident_interval): doubtful = no pose, the last frame
  // not confidently tracked, or loss suspected; then the guide runs on every frame.
  bool Doubtful(bool has_pose) const;
  bool ShouldRun(bool has_pose) const;
  void UpdateSchedule(bool confident, bool ran);
  // Forgets the loss count and the schedule (a new track).
  void ResetState();
  // Keeps the IK skeleton the tracked model's as its size changes (online scale).
  void SetSkeleton(const Skeleton& skeleton) { skeleton_ = skeleton; }

  const GuidanceOptions& options() const { return options_; }
  const PartMap& last_part_map() const { return part_map_; }
  const HandDetections& last_detections() const { return detections_; }

 private:
  DetectionGuide(std::shared_ptr<const RandomForest> forest, const Skeleton& skeleton, const GuidanceOptions& options)
      : forest_(std::move(forest)), skeleton_(skeleton), options_(options) {}

  std::shared_ptr<const RandomForest> forest_;
  Skeleton skeleton_;
  GuidanceOptions options_;
  HandRegion region_;
  PartMap part_map_;
  HandDetections detections_;
  PartProbabilityImage probabilities_;  // full image; zero outside the last box
  int box_x0_ = 0, box_y0_ = 0, box_x1_ = 0, box_y1_ = 0;
  int disagreement_frames_ = 0;
  bool last_confident_ = false;
  int frames_since_run_ = 0;
};

}  // namespace gausshand
