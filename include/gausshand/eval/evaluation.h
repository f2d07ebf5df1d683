// Evaluation of tracked poses against ground truth (`gausshand eval`), with the measures
// of the hand-tracking literature: mean/median fingertip error in mm (Sridhar et al., CVPR
// 2015, report 19.6 mm mean fingertip error on Dexter 1), mean error over the 26 joints,
// per-finger errors, and the fraction of frames whose mean fingertip error is below a
// threshold (the "percentage of frames within distance" curve of Taylor et al. 2012 /
// Sharp et al. 2015), plus the share of frames whose gesture label is predicted right.
//
// A frame is matched by its "frame" number. A ground-truth frame with hands is FAILED when
// its record is missing, or any of its ground-truth hands has no tracked predicted hand of
// the same handedness (tracked=false and "hands": [] both count). Failed frames count as
// infinite error in the fractions and are excluded from the means and the median; both
// counts are reported. Ground-truth frames without hands are not scored for pose.
//
// Hands without a skeleton (the classical contour mode, "skeleton": false in poses.jsonl)
// are matched by their palm (to the ground-truth palm joint) and scored for fingertip
// detection only (EvalReport::FingertipDetection); the frames they are matched in are
// counted in frames_without_skeleton and left out of the joint and fingertip-joint errors.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct EvalOptions {
  // Thresholds of the fraction-below curve, millimetres (default 10, 15, ..., 100).
  std::vector<double> thresholds_mm = DefaultThresholdsMm();
  // Match predicted to ground-truth hands only when their handedness agrees.
  bool match_handedness = true;
  // Fingertip detection: a detected tip matches a ground-truth tip closer than this (mm).
  double tip_match_mm = 20.0;

  static std::vector<double> DefaultThresholdsMm();
  bool IsValid(std::string* error) const;
};

struct EvalReport {
  int frames = 0;            // ground-truth frames with at least one hand
  int evaluated_frames = 0;  // of those, tracked with a skeleton (frames - failed_frames -
                             // frames_without_skeleton)
  int failed_frames = 0;     // missing + untracked
  int missing_frames = 0;    // no record with that frame number
  int untracked_frames = 0;  // record present, but a hand not tracked
  int frames_without_hand = 0;  // ground-truth frames with no hand (not scored for pose)
  int false_hand_frames = 0;    // of those, frames where a tracked hand was reported
  // Ground-truth frames with hands whose matched hands carry no skeleton (not failed; not
  // scored for joints, in the means, the median or the fractions).
  int frames_without_skeleton = 0;
  // Means over evaluated frames (NaN when there are none). A frame's fingertip error is
  // the mean distance over the five fingertips of all its ground-truth hands.
  double mean_fingertip_error_mm = 0.0;
  double median_fingertip_error_mm = 0.0;
  double mean_joint_error_mm = 0.0;              // over the 26 joints
  std::array<double, kNumFingers> per_finger_error_mm{};  // fingertip of each finger
  std::array<double, kNumJoints> per_joint_error_mm{};
  std::vector<double> thresholds_mm;
  // Fraction of the frames with a skeleton or failed (frames - frames_without_skeleton) with
  // error <= threshold.
  std::vector<double> fraction_below;
  // Per ground-truth frame with hands: its frame number and fingertip error (infinity when
  // failed, NaN without a skeleton).
  std::vector<int> frame_numbers;
  std::vector<double> frame_fingertip_error_mm;
  // Gesture labels: frames whose ground truth carries a gesture label (incl. "none").
  int gesture_frames = 0;
  int gesture_correct = 0;
  std::optional<double> gesture_accuracy;  // nullopt when no frame carries a label
  // Per ground-truth label ("none" for a frame labelled "no gesture"): labelled frames and
  // how many of them were predicted right.
  struct LabelCount {
    int frames = 0;
    int correct = 0;
  };
  std::map<std::string, LabelCount> gesture_by_label;
  // Per ground-truth label: labelled frames and how many of them had the gesture of that
  // name active (spotted) on the hand matched to the first ground-truth hand, whatever
  // else was active (gesture-eval's "positive detections", from the recorded gestures).
  std::map<std::string, LabelCount> gesture_active_by_label;

  // Fingertip detection at EvalOptions::tip_match_mm, for hands with and without a
  // skeleton alike. Each frame with ground-truth hands: the fingertips of the hand matched
  // to each ground-truth hand (HandFingertips: `fingertips`, else the five *_tip joints) are
  // paired with its five ground-truth tips greedily, the closest pair first, pairs closer
  // than the threshold only, each tip at most once. A failed frame's tips are all missed;
  // a tracked hand in a frame without ground-truth hands contributes its tips as detected.
  struct FingertipDetection {
    double match_mm = 20.0;  // EvalOptions::tip_match_mm
    int ground_truth_tips = 0;
    int detected_tips = 0;
    int matched_tips = 0;
    // matched / detected and matched / ground truth; NaN with nothing to divide by.
    double precision = 0.0;
    double recall = 0.0;
    double mean_matched_error_mm = 0.0;  // mean distance of the matched pairs (NaN: none)
    double mean_palm_error_mm = 0.0;     // matched hands' palm (HandPalm) to joint 0 (NaN: none)
    int palm_hands = 0;                  // hands in mean_palm_error_mm
  };
  FingertipDetection fingertip_detection;
};

// Scores `predictions` against `ground_truth`. The predicted gesture of a hand is its
// active gesture with the highest score, or none; of a frame, that of the hand matched to
// the first ground-truth hand (none when the frame failed).
Status Evaluate(const std::vector<GroundTruthFrame>& ground_truth,
                const std::vector<PoseRecord>& predictions, const EvalOptions& options,
                EvalReport* report);

// report.json text: mean_fingertip_error_mm, median_fingertip_error_mm,
// mean_joint_error_mm, per_finger_error_mm {thumb, index, middle, ring, little},
// per_joint_error_mm {palm, ...}, fraction_below_mm {"10": f, "15": f, ...}, frames,
// evaluated_frames, failed_frames, missing_frames, untracked_frames,
// frames_without_hand, false_hand_frames, gesture_frames, gesture_accuracy (null when no labels),
// gesture_by_label {label: {frames, correct}}, gesture_active_by_label {label: {frames,
// correct}}, frames_without_skeleton, fingertip_detection {match_mm, ground_truth_tips,
// detected_tips, matched_tips, precision, recall, mean_matched_error_mm,
// mean_palm_error_mm, palm_hands}. Undefined means (no evaluated frame) are null.
std::string EvalReportToJson(const EvalReport& report);
Status WriteEvalReport(const std::string& path, const EvalReport& report);
// A human-readable table of the report (several lines, ends with a newline); with frames
// without a skeleton, also the fingertip detection and the active-gesture counts.
std::string FormatEvalTable(const EvalReport& report);

// Draws the fraction-below curve (y: fraction of frames 0..1, x: threshold in mm) with
// axes, ticks, labels and a legend into a width x height PNG, written atomically.
// `label` names the curve in the legend.
Status WriteErrorCurvePng(const std::string& path, const EvalReport& report,
                          const std::string& label, int width = 640, int height = 480);
// Several curves in one plot (e.g. two tracker configurations on the same sequence), one
// label per report, in a fixed colour cycle.
Status WriteErrorCurvesPng(const std::string& path, const std::vector<const EvalReport*>& reports,
                           const std::vector<std::string>& labels, int width = 640,
                           int height = 480);

}  // namespace gausshand
