// Detection guidance, built into the Tracker (Sridhar et al., CVPR 2015, Sec. 4-5): per
// frame, the hand-part random forest (forest/forest.h) classifies the hand region found by
// hand finding, fingertips and palm are detected from the part probabilities
// (detection/fingertips.h), and a pose is fitted to them by inverse kinematics
// (detection/pose_fit.h). The part probabilities weight the similarity by part agreement;
// the detection-fitted pose joins the late fusion as a hypothesis and, with no previous pose
// (first frame, after a loss), is what starts the tracker; disagreement between the tracked
// and the detected fingertips resets the track. TrackerOptions::guidance holds these options,
// TrackResult::guidance what the guidance did on a frame.
#pragma once

#include <string>

#include "gausshand/detection/fingertips.h"
#include "gausshand/detection/pose_fit.h"
#include "gausshand/forest/forest.h"
#include "gausshand/forest/hand_region.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct GuidanceOptions {
  // false: tracking alone (purely model-based, no forest loaded).
  bool enabled = true;
  // The part-classifier forest; empty: the shipped models/forest.bin (core/shipped_models.h).
  // Ignored when the Tracker is created with a forest.
  std::string forest_path;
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
  // Weight part agreement into the similarity's w_ij (EnergyOptions::part_label_weight is
  // then the mixing weight lambda).
  bool part_probabilities = true;
  // Offer the detection-fitted pose as a hypothesis to the late fusion.
  bool hypothesis = true;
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
  // (frames with fewer neither count nor clear the count), the tracker resets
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
  // Schedule: while the track is confident (last frame tracked with
  // confidence >= confident_confidence, no disagreement pending), the guide runs on every
  // `confident_interval`-th frame only and the frames between are tracked from the
  // temporal hypotheses alone; with no pose, after a doubtful frame and while loss is
  // suspected it runs on every frame. 1 = every frame. The default 2 (with
  // TrackerOptions::finger_reset_interval 2) was chosen on the tuning sequences of
  // docs/performance.md, where it tracked as well as 1 at a fraction of the guidance's cost.
  int confident_interval = 2;
  double confident_confidence = 0.8;
  // On guided frames of a confident track, run the forest and detection (part weights,
  // loss detection) but fit the IK hypothesis only when loss is declared.
  bool fit_only_when_doubtful = false;

  bool IsValid(std::string* error) const;
};

struct GuidanceSummary {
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
  bool ran = false;          // the guidance ran on this frame (enabled and not skipped)
  bool skipped = false;      // the schedule skipped it (confident track)
  bool reset = false;        // the track was reset by detection disagreement
  bool reset_rejected = false;  // a reset was tried and the track had the higher energy
  HandDetections detections;  // the detected fingertips and palm (when it ran)
  std::string message;       // why no hypothesis, if none
};

}  // namespace gausshand
