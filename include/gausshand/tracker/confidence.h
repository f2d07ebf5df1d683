// The confidence of a tracked pose: the probability that the reported pose is a good fit of
// a hand (docs/hand_finding.md, "Confidence"). The tracker measures a few cheap cues of the
// final pose on every frame it fits (ConfidenceCues: how much of the hand's data the pose
// explains, how much of the posed model has no data behind it, how hand-like the tracked
// region is and how far the hand moved since the last frame) and maps them to a
// probability with a logistic model,
//
//   confidence = 1 / (1 + exp(-(b + sum_k w_k f_k))),   f = ConfidenceFeatures(cues),
//
// whose coefficients (ConfidenceOptions) were fitted offline (FitConfidenceModel, by
// `gausshand eval --roc --fit-confidence`) on a labelled synthetic set: frames with a hand
// whose mean fingertip error is under 20 mm are the positives, frames with a worse pose or
// with a pose fitted to an object where there is no hand the negatives
// (tools/confidence_benchmark.sh). TrackerOptions::lost_confidence, the threshold of
// `tracked`, was chosen from that set's ROC.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/image/quadtree.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

// The cues of one fitted frame.
struct ConfidenceCues {
  double similarity = 0.0;  // E_sim at the final pose (energy/energy.h), 0..1
  double coverage = 0.0;    // E_cov at the final pose, 0..1
  // Fraction of the hand's depth data (image Gaussians weighted by their pixels) farther
  // than ConfidenceOptions::far_distance_m from the posed model's surface (a Gaussian's
  // centre less its sigma), in 3D.
  double far_fraction = 0.0;
  // Fraction of the visible model Gaussians with no data behind them: the pixel at the
  // projected centre is neither a hand pixel within unsupported_depth_m of the Gaussian's
  // front depth nor any valid depth in front of it (an occluder).
  double unsupported_fraction = 0.0;
  // What the tracked region looks like: its hand-evidence score (HandSegmentation::
  // hand_score, image/hand_evidence.h) without the continuity term, which depends on the
  // track (a lost track has none) and would keep a lost track lost.
  double shape_score = 0.0;
  // Agreement with the previous frame: the mean distance (mm) of the 26 joints from those
  // of the last pose, when the last frame was tracked (has_previous); a frame after a lost
  // one or without a pose counts as a start.
  bool has_previous = false;
  double motion_mm = 0.0;
};

constexpr int kNumConfidenceFeatures = 7;

// The logistic model's coefficients (one per feature of ConfidenceFeatures, same order)
// and the cues' parameters. Defaults: fitted by `tools/confidence_benchmark.sh --fit` on
// its calibration seeds 101-110 (4844 poses; docs/hand_finding.md, "Confidence"): the
// data far from the model and the model with no data behind it lower the confidence most,
// a hand-like region raises it, a large jump from the last pose lowers it.
struct ConfidenceOptions {
  double bias = 0.4575;
  // similarity, coverage, far_fraction, unsupported_fraction, shape_score, motion, start
  std::array<double, kNumConfidenceFeatures> weights = {0.5670, 0.9218, -4.3843, -8.0793, 2.8347, -2.9416, -1.5365};
  double far_distance_m = 0.01;
  double unsupported_depth_m = 0.025;
  double max_shape_score = 4.0;  // feature clamp
  double max_motion_mm = 50.0;  // feature clamp
  bool IsValid(std::string* error) const;
};

// The features the logistic model weighs, in order: similarity, coverage, far_fraction,
// unsupported_fraction, clamp(shape_score, 0, max_shape_score) / max_shape_score, min(motion_mm,
// max_motion_mm) / max_motion_mm (0 without a previous pose), and 1 on a frame without a
// previous pose (a start), else 0.
std::array<double, kNumConfidenceFeatures> ConfidenceFeatures(const ConfidenceCues& cues,
                                                              const ConfidenceOptions& options);
// The names of the features (for reports), in the same order.
const std::array<const char*, kNumConfidenceFeatures>& ConfidenceFeatureNames();

// The logistic model: 1 / (1 + exp(-(bias + weights . features))), in (0, 1).
double ConfidenceFromCues(const ConfidenceCues& cues, const ConfidenceOptions& options);

// The confidence before calibration, clamp((similarity - low) / (high - low), 0, 1): the
// gate of the online scale (TrackerOptions::confidence_low, confidence_high).
double SimilarityConfidence(double similarity, double low, double high);

// Measures far_fraction and unsupported_fraction of `cues` for the model `model` posed by
// `kinematics` (Skeleton::Compute with the model's skeleton) on the frame's depth
// (metres, 0 = none) seen by `camera`, its image Gaussians and its segmentation (the same
// frame and working resolution). O(image Gaussians x model Gaussians); `work` keeps its
// capacity across calls. Leaves the other fields of `cues` as they are.
void MeasureFitCues(const HandModel& model, const PoseKinematics& kinematics, const Camera& camera,
                    const DepthImage& depth, const ImageGaussians& image, const HandSegmentation& segmentation,
                    const ConfidenceOptions& options, std::vector<WorldGaussian>* work, ConfidenceCues* cues);

// The cues as named numbers (poses.jsonl's "confidence_cues"; has_previous as 0/1) and
// back. FromMap: error naming the missing or non-finite cue.
std::map<std::string, double> ConfidenceCuesToMap(const ConfidenceCues& cues);
Status ConfidenceCuesFromMap(const std::map<std::string, double>& map, ConfidenceCues* cues);

struct ConfidenceFitOptions {
  double l2 = 1e-3;        // ridge on the weights (not the bias), per sample
  int max_iterations = 50;
  bool IsValid(std::string* error) const;
};
struct ConfidenceFitSummary {
  int iterations = 0;
  bool converged = false;
  double log_likelihood = 0.0;  // mean per sample at the solution
  std::string message;
};
// Logistic regression by Newton's method (iteratively reweighted least squares) of
// labels (true = positive) on features: fills options->bias and options->weights, leaves
// its other fields. Error when the sizes differ, a feature is not finite or one class is
// empty.
Status FitConfidenceModel(const std::vector<std::array<double, kNumConfidenceFeatures>>& features,
                          const std::vector<bool>& labels, const ConfidenceFitOptions& fit,
                          ConfidenceOptions* options, ConfidenceFitSummary* summary);

}  // namespace gausshand
