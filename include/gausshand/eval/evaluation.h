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

  static std::vector<double> DefaultThresholdsMm();
  bool IsValid(std::string* error) const;
};

struct EvalReport {
  int frames = 0;            // ground-truth frames with at least one hand
  int evaluated_frames = 0;  // of those, tracked (frames - failed_frames)
  int failed_frames = 0;     // missing + untracked
  int missing_frames = 0;    // no record with that frame number
  int untracked_frames = 0;  // record present, but a hand not tracked
  int frames_without_hand = 0;  // ground-truth frames with no hand (not scored for pose)
  int false_hand_frames = 0;    // of those, frames where a tracked hand was reported
  // Means over evaluated frames (NaN when there are none). A frame's fingertip error is
  // the mean distance over the five fingertips of all its ground-truth hands.
  double mean_fingertip_error_mm = 0.0;
  double median_fingertip_error_mm = 0.0;
  double mean_joint_error_mm = 0.0;              // over the 26 joints
  std::array<double, kNumFingers> per_finger_error_mm{};  // fingertip of each finger
  std::array<double, kNumJoints> per_joint_error_mm{};
  std::vector<double> thresholds_mm;
  std::vector<double> fraction_below;  // fraction of `frames` with error < threshold
  // Per ground-truth frame with hands: its frame number and fingertip error (infinity when
  // failed).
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
// gesture_by_label {label: {frames, correct}}. Undefined
// means (no evaluated frame) are null.
std::string EvalReportToJson(const EvalReport& report);
Status WriteEvalReport(const std::string& path, const EvalReport& report);
// A human-readable table of the report (several lines, ends with a newline).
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
