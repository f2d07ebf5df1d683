// Inverse kinematics: the 26-DOF pose whose points (joints, or any point rigidly attached
// to a bone) best match 3D targets, by Levenberg-Marquardt on
//   C(theta) = sum_k w_k |x_k(theta) - t_k|^2 + w_prior sum_{i>=6} (theta_i - prior_i)^2
// with the skeleton's analytic point Jacobians (skeleton.h; the global rotation is stepped
// by a left-multiplied increment) and the finger DOFs projected into their limits after
// every step. The prior keeps the under-determined fingers (5 tips and a palm give 18
// equations for 26 unknowns) near a plausible pose.
//
// FitPoseToDetections builds the detection hypothesis of Sridhar et al. (CVPR 2015): from
// the detected palm, fingertips, finger bases and forearm (fingertips.h) it aligns a
// reference pose rigidly (weighted Kabsch), then refines all DOFs by the IK above, from
// several finger configurations, and keeps the lowest cost.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/detection/fingertips.h"
#include "gausshand/optimizer/least_squares.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

// A point rigidly attached to `bone` (coordinates in the bone's frame, metres) that should
// be at `target_m` (camera frame).
struct PointTarget {
  int bone = 0;
  Eigen::Vector3d point_in_bone = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();
  double weight = 1.0;
};

// The target that pulls OpenXR joint `joint` of `skeleton` to `target_m`.
PointTarget JointTarget(const Skeleton& skeleton, int joint, const Eigen::Vector3d& target_m,
                        double weight = 1.0);

struct PoseFitOptions {
  int max_iterations = 40;
  // Weight of the prior on finger DOFs (per radian^2, relative to per-m^2 target weights).
  double prior_weight = 1e-4;
  Dofs prior = Dofs::Zero();  // finger DOFs of the prior (entries 0-5 unused)
  bool respect_limits = true;
  double initial_lambda = 1e-3;
  // Stop when the relative cost decrease of an accepted step is below this.
  double function_tolerance = 1e-10;

  bool IsValid(std::string* error) const;
  // The schedule of the damped least-squares loop (optimizer/least_squares.h) these
  // options give: Marquardt damping lambda (A_kk + 1e-9) from initial_lambda, x4 after a
  // rejected step, /3 (at least 1e-12) after an accepted one, 10 attempts per iteration.
  LeastSquaresOptions Solver() const;
};

struct PoseFitSummary {
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  // Root mean square distance between the points and their targets (metres), unweighted.
  double rms_error_m = 0.0;
  bool converged = false;  // stopped by the tolerance or at a local minimum
  LeastSquaresTermination termination = LeastSquaresTermination::kMaxIterations;
  std::string message;     // "converged" or "iteration limit reached"
};

// Refines `pose` (in: start, out: result) so the targets' points match. Error for invalid
// options, no targets, a non-finite start or an out-of-range bone.
Status FitPoseToPoints(const Skeleton& skeleton, const std::vector<PointTarget>& targets,
                       const PoseFitOptions& options, Dofs* pose, PoseFitSummary* summary);

// The IK options FitPoseToDetections uses by default: PoseFitOptions with the prior set
// to a relaxed, half-flexed hand (MCP 0.6, PIP 0.8, DIP 0.5 rad; thumb unflexed). A finger
// whose tip is not detected is then placed curled rather than straight: an extended
// finger shows its tip to the camera, so a missing tip detection more often means a bent
// or occluded finger (on the recovery trials of docs/forest.md: 42 -> 46 of 50 recovered,
// together with FingertipDetectionOptions::min_tip_separation_m).
PoseFitOptions DetectionPoseFitDefaults();

struct DetectionFitOptions {
  PoseFitOptions fit = DetectionPoseFitDefaults();
  double palm_weight = 4.0;
  double fingertip_weight = 1.0;  // times the detection's confidence
  double base_weight = 0.5;
  double forearm_weight = 0.2;
  // The forearm centroid is taken as this far from the wrist along the forearm (metres).
  double forearm_distance_m = 0.06;
  // Fewer detected points (palm + fingertips + bases) than this: no hypothesis.
  int min_points = 3;

  bool IsValid(std::string* error) const;
};

// Fits a pose to the detections. Error (no hypothesis) when the palm is missing or fewer
// than min_points points are detected; otherwise `pose` and `summary` are filled.
Status FitPoseToDetections(const Skeleton& skeleton, const HandDetections& detections,
                           const DetectionFitOptions& options, Dofs* pose, PoseFitSummary* summary);

// The same fit, keeping the result of every start (open, half-curled and fist fingers):
// `poses` and `summaries` sorted by final cost, best first. Different starts can end in
// different local minima (a finger curled or stretched to reach the same tip), which the
// tracker's energy can tell apart where the IK cost cannot.
Status FitPosesToDetections(const Skeleton& skeleton, const HandDetections& detections,
                            const DetectionFitOptions& options, std::vector<Dofs>* poses,
                            std::vector<PoseFitSummary>* summaries);

}  // namespace gausshand
