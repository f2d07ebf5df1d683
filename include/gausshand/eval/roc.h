// How well a confidence separates what it should (`gausshand eval --roc`,
// docs/hand_finding.md "Confidence"): every frame of a tracked sequence with ground truth
// becomes a labelled sample (is there a hand, was a pose reported, how far its fingertips
// are from the truth), and a score (the confidence) is judged by its receiver operating
// characteristic (ROC; Fawcett, "An introduction to ROC analysis", Pattern Recognition
// Letters 2006): the true-positive rate against the false-positive rate over all
// thresholds, its area (AUC: the probability that a random positive scores above a random
// negative, ties counting half) and the rates at a chosen threshold.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"

namespace gausshand {

struct ConfidenceSampleOptions {
  double good_fit_mm = 20.0;  // a pose is a good fit when its mean fingertip error is below
  bool match_handedness = true;
  bool IsValid(std::string* error) const;
};

// One ground-truth frame. The reported hand is the frame's first predicted hand (of the
// ground-truth hand's handedness when there is one), tracked or not.
struct ConfidenceSample {
  int frame = 0;
  bool hand = false;      // the ground truth has a hand
  bool reported = false;  // a predicted hand (a fitted pose) is in the record
  bool tracked = false;   // ... and it is marked tracked
  double confidence = 0.0;
  // Mean fingertip distance (mm) of the reported hand to the first ground-truth hand; NaN
  // without both.
  double error_mm = 0.0;
  std::map<std::string, double> cues;  // the reported hand's confidence_cues
  // A good fit of a hand: hand, reported and error_mm < good_fit_mm.
  bool good = false;
};

// Error when a frame appears twice among the predictions or the options are invalid.
// Predicted frames without ground truth are ignored; a ground-truth frame without a
// record has reported = false.
Status LabelConfidenceSamples(const std::vector<GroundTruthFrame>& ground_truth,
                              const std::vector<PoseRecord>& predictions, const ConfidenceSampleOptions& options,
                              std::vector<ConfidenceSample>* samples);

struct RocCurve {
  // From the highest threshold down: point k classifies score >= thresholds[k] positive.
  // Starts at (0, 0) (threshold +infinity) and ends at (1, 1).
  std::vector<double> thresholds;
  std::vector<double> tpr;
  std::vector<double> fpr;
  double auc = 0.0;
  int positives = 0;
  int negatives = 0;
};
// Error when the sizes differ, a score is NaN, or a class is empty.
Status ComputeRoc(const std::vector<double>& scores, const std::vector<bool>& labels, RocCurve* curve);

struct RocOperatingPoint {
  double threshold = 0.0;
  int true_positives = 0, false_positives = 0, false_negatives = 0, true_negatives = 0;
  double tpr = 0.0;  // NaN without positives
  double fpr = 0.0;  // NaN without negatives
};
// The rates when score >= threshold is classified positive.
RocOperatingPoint RocAtThreshold(const std::vector<double>& scores, const std::vector<bool>& labels,
                                 double threshold);

// The ROC curves in one plot (x: false-positive rate, y: true-positive rate, the chance
// diagonal in grey), one legend per curve with its AUC, and a marker per curve at its
// operating point (`points`, one per curve; empty: none). Written atomically.
Status WriteRocPng(const std::string& path, const std::string& title, const std::vector<const RocCurve*>& curves,
                   const std::vector<std::string>& labels, const std::vector<RocOperatingPoint>& points,
                   int width = 640, int height = 480);

}  // namespace gausshand
