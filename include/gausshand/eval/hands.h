// Evaluation of several hands per frame (docs/two_hands.md, "Measured"): for each
// ground-truth hand (in groundtruth.jsonl's order, e.g. right then left), how well it was
// tracked, whether it kept one identity, and whether its left/right label was right.
//
// Per frame, ground-truth hands are matched to the tracked predicted hands by the least
// total mean joint distance (all one-to-one assignments), regardless of handedness, over
// pairs closer than `match_gate_m`. For each ground-truth hand:
// - fingertip error: the mean over the five fingertips on the frames it was matched, and
//   the fraction of its frames (the frames it is in the ground truth) matched with error
//   below 20 mm;
// - identity swaps: the number of times the predicted id matched to it differs from the id
//   matched the last time it was matched (gaps do not count);
// - handedness: the fraction of its matched frames whose predicted handedness is its own.
#pragma once

#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"

namespace gausshand {

struct HandsEvalOptions {
  double match_gate_m = 0.1;  // mean joint distance beyond which a pair is not a match
  bool IsValid(std::string* error) const;
};

struct PerHandReport {
  std::string handedness;       // the ground truth's
  int frames = 0;               // frames with this hand in the ground truth
  int matched_frames = 0;
  double mean_fingertip_error_mm = 0.0;  // over matched frames (NaN when none)
  double fraction_below_20mm = 0.0;      // of `frames`
  int identity_swaps = 0;
  int handedness_correct = 0;   // of matched_frames
  double handedness_accuracy = 0.0;  // handedness_correct / matched_frames (NaN when none)
};

struct HandsEvalReport {
  std::vector<PerHandReport> hands;  // by ground-truth hand index
  int frames = 0;
  int identity_swaps = 0;            // summed over hands
  double swaps_per_1000_frames = 0.0;
  double handedness_accuracy = 0.0;  // over all matched hand-frames
};

// Scores `predictions` against `ground_truth` (frames matched by number; records missing
// for a frame count as no hand). Error when the options are invalid.
Status EvaluateHands(const std::vector<GroundTruthFrame>& ground_truth, const std::vector<PoseRecord>& predictions,
                     const HandsEvalOptions& options, HandsEvalReport* report);

// A table (several lines, ends with a newline) and JSON text of the report.
std::string FormatHandsEvalTable(const HandsEvalReport& report);
std::string HandsEvalReportToJson(const HandsEvalReport& report);

}  // namespace gausshand
