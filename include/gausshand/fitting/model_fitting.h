// Offline fitting of a user-specific hand model: from a short depth sequence of one hand
// (an open hand and a few poses), jointly estimate the hand's shape - a global scale,
// per-bone length factors and per-finger Gaussian size factors - and the per-frame poses,
// starting from a default model (models/hand_sog.json), by maximizing the tracking energy
// of energy/energy.h summed over the frames (the model-fitting use of the SoG energy, cf.
// Sridhar's thesis, Sec. 3, and the per-user calibration of Tkach et al. 2017,
// "Online Generative Model Personalization for Hand Tracking", done offline here).
//
// Shape (HandShape, 26 parameters, all multiplicative, optimized in log space):
//   scale                 all translations, tip offsets, Gaussian offsets, sizes and radii;
//   19 length factors     one per bone with a length (thumb metacarpal/proximal/distal,
//                         then metacarpal/proximal/intermediate/distal of each finger): the
//                         bone's length is |child translation| (distal bones: |tip offset|);
//                         the factor scales that vector and the bone's Gaussians' offsets
//                         along it;
//   6 size factors        Gaussian standard deviations of the palm group (wrist and
//                         metacarpal bones) and of each finger's phalanges.
// Algorithm (FitHandModel): track the frames with the initial model (Tracker, the SoG
// tracking energy) for the starting poses; then minimize a robust 3D point-to-model cost
// over shape and poses: data -> model, each sampled back-projected hand pixel's distance to
// the nearest 1-sigma sphere of the posed model; model -> data, each model Gaussian's front
// surface in free space seen by the camera (in front of the observed depth, or over
// non-hand pixels: distance to the silhouette); residuals d / sqrt(1 + (d / tau)^2); plus a
// weak prior on log length and size factors. The SoG tracking energy itself is nearly flat
// in hand scale (docs/model_fitting.md: 1.3353 for the default vs 1.3358 for the true
// model on a 0.85-scaled hand), so it starts the poses but does not drive the shape.
// Alternation: per shape step, a Levenberg-Marquardt step in the 26 log shape parameters
// (forward-difference Jacobian, poses fixed), accepted only when the cost after re-fitting
// every pose (Levenberg-Marquardt on 26 DOFs per frame) drops.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/image/image.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/skeleton.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand {

constexpr int kNumLengthBones = 19;
constexpr int kNumSizeGroups = 6;
constexpr int kNumShapeParameters = 1 + kNumLengthBones + kNumSizeGroups;

// The bones with a length, in HandShape::length_factors order: 1, 2, 3 (thumb), then
// 4..19 (metacarpal, proximal, intermediate, distal of index, middle, ring, little).
int LengthBone(int index);
// Length of bone b in a definition (metres): |translation of its child| or, for distal
// bones, |tip offset|; 0 for the wrist.
double BoneLength(const SkeletonDefinition& skeleton, int bone);
// Size group of bone b: 0 for the wrist and the metacarpals (thumb included), 1 + f for
// the phalanges of finger f.
int SizeGroupOfBone(int bone);

struct HandShape {
  double scale = 1.0;
  std::array<double, kNumLengthBones> length_factors;
  std::array<double, kNumSizeGroups> size_factors;
  HandShape() {
    length_factors.fill(1.0);
    size_factors.fill(1.0);
  }
  // Log-space parameter vector (scale, lengths, sizes) and back.
  Eigen::VectorXd ToLogVector() const;
  static HandShape FromLogVector(const Eigen::VectorXd& v);
  bool IsValid(std::string* error) const;  // finite, each factor in [0.3, 3]
};

// `base` with `shape` applied (see the header comment). Handedness, limits, parts, colours
// and rotations are kept. Precondition: base.IsValid(), shape.IsValid().
HandModel ApplyHandShape(const HandModel& base, const HandShape& shape);

struct FitOptions {
  TrackerOptions tracker;          // initial tracking (poses at the start)
  int iterations = 12;             // joint shape + pose steps
  // Global scales tried before the joint steps (best cost wins); must include 1.
  std::vector<double> scale_candidates = {0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15, 1.2, 1.25};
  int pose_steps = 3;              // Levenberg-Marquardt steps per frame and shape step
  int points_per_frame = 300;      // back-projected hand pixels sampled per frame
  double robust_scale_m = 0.01;    // tau of the robust residual d / sqrt(1 + (d / tau)^2)
  double model_to_data_weight = 1.0;  // weight of the model -> data residuals
  double limit_weight = 1e-3;      // per radian^2 of DOF-limit violation (soft limits)
  double fd_step = 1e-3;           // finite-difference step in log shape parameters
  double max_step = 0.08;          // trust region: largest change of a log parameter per step
  // Prior: squared log length and size factors times these weights (the scale is free).
  double length_prior_weight = 2e-4;
  double size_prior_weight = 1e-3;
  bool fit_sizes = true;           // optimize the size factors (else fixed at 1)
  bool IsValid(std::string* error) const;
};

struct FitIteration {
  double objective = 0.0;  // cost (mean squared residual + prior) after the iteration
  double step = 0.0;       // largest change of a log parameter (0: no improving step)
  double scale = 1.0;
};

struct FitSummary {
  HandModel model;              // the fitted model
  HandShape shape;              // relative to the initial model
  std::vector<Dofs> poses;      // per frame, fitted
  std::vector<bool> tracked;    // per frame: the initial tracking found the hand
  double initial_objective = 0.0;
  double final_objective = 0.0;
  std::vector<FitIteration> iterations;
  int energy_evaluations = 0;   // residual evaluations (one posed model on one frame)
  double seconds = 0.0;
  std::string message;          // never empty: how it ended
};

// Fits `initial` to `frames` (in time order, one hand). `initial_pose` (may be null) starts
// the tracker at frame 0 (e.g. from ground truth); else the tracker starts by itself.
// Frames where no hand is found are skipped. Error for invalid options or model, no frames,
// or fewer than two frames with a hand.
Status FitHandModel(const std::vector<Frame>& frames, const HandModel& initial,
                    const Dofs* initial_pose, const FitOptions& options, FitSummary* summary);

}  // namespace gausshand
