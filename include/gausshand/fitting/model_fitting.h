// Offline fitting of a user-specific hand model: from a short depth sequence of one hand
// (an open hand and a few poses), jointly estimate the hand's shape - a global scale,
// per-finger and per-bone length factors and Gaussian size factors - and the per-frame
// poses, starting from a default model (models/hand_sog.json), by minimizing a robust
// two-sided 3D model-to-data cost summed over the frames (cf. the per-user calibration of
// Tkach et al. 2017, "Online Generative Model Personalization for Hand Tracking", done
// offline here; the model is Sridhar's sum of Gaussians).
//
// Shape (HandShape, 31 parameters, all multiplicative, optimized in log space):
//   scale                 all translations, tip offsets, Gaussian offsets, sizes and radii;
//   5 finger factors      the phalanx lengths of each finger (IsPhalanxBone), so that a
//                         finger's bones move together (weak prior);
//   19 length factors     one per bone with a length (thumb metacarpal/proximal/distal,
//                         then metacarpal/proximal/intermediate/distal of each finger), on
//                         top of the finger factor: the bone's length is |child translation|
//                         (distal bones: |tip offset|); the factor scales that vector and the
//                         bone's Gaussians' offsets along it (stronger prior: the bones of a
//                         finger stay in proportion unless the data say otherwise);
//   6 size factors        Gaussian standard deviations of the palm group (wrist and
//                         metacarpal bones) and of each finger's phalanges.
// Algorithm (FitHandModel): track the frames with the initial model (Tracker, the SoG
// tracking energy) for the starting poses; then minimize a robust 3D cost over shape and
// poses with three parts: data -> model, each sampled back-projected hand pixel's distance
// to the nearest 1-sigma sphere of the posed model; model -> data, samples of each model
// Gaussian's visible sphere (front point and outline) in observed free space (over
// non-hand pixels of the blob before the forearm cut: distance to the silhouette; in front
// of the observed depth: the gap); fingertips, per frame and finger, the model's surface
// tip against the end of the finger's silhouette found by marching along the projected
// distal bone (ICP-like: the data tips are re-found for the current pose at every step).
// Residuals are robust, d / sqrt(1 + (d / tau)^2); soft DOF limits; priors on the log
// factors. With FitOptions::surface_mesh (the `gausshand fit-model` default) the two 3D
// terms measure to the skinned mesh the model was built from instead of the Gaussians
// (distances to its triangles, visible vertices beyond the silhouette). The SoG tracking
// energy itself is nearly flat in hand scale (docs/model_fitting.md), so it starts the
// poses but does not drive the shape.
// Steps: a coarse search over the global scale (per candidate: re-track, refine the poses,
// a few joint steps), then joint Levenberg-Marquardt over shape and all poses (forward-
// difference Jacobian with its block structure, trust region in the log parameters).
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/image/image.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/skeleton.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand {

constexpr int kNumLengthBones = 19;
constexpr int kNumSizeGroups = 6;
constexpr int kNumShapeParameters = 1 + kNumFingers + kNumLengthBones + kNumSizeGroups;

// The bones with a length, in HandShape::length_factors order: 1, 2, 3 (thumb), then
// 4..19 (metacarpal, proximal, intermediate, distal of index, middle, ring, little).
int LengthBone(int index);
// Length of bone b in a definition (metres): |translation of its child| or, for distal
// bones, |tip offset|; 0 for the wrist.
double BoneLength(const SkeletonDefinition& skeleton, int bone);
// Size group of bone b: 0 for the wrist and the metacarpals (thumb included), 1 + f for
// the phalanges of finger f.
int SizeGroupOfBone(int bone);

// The bones whose length a finger factor scales are the phalanges, IsPhalanxBone
// (skeleton/skeleton.h): thumb proximal and distal, and proximal, intermediate, distal of
// the other fingers, not the metacarpals.

struct HandShape {
  double scale = 1.0;
  // Phalanx length factor of each finger (thumb..little): multiplies the lengths of the
  // finger's phalanges (IsPhalanxBone) on top of the per-bone length factors.
  std::array<double, kNumFingers> finger_factors;
  std::array<double, kNumLengthBones> length_factors;
  std::array<double, kNumSizeGroups> size_factors;
  HandShape() {
    finger_factors.fill(1.0);
    length_factors.fill(1.0);
    size_factors.fill(1.0);
  }
  // Total length factor of bone LengthBone(i): finger factor (phalanges) * length factor.
  double TotalLengthFactor(int i) const;
  // Log-space parameter vector (scale, fingers, lengths, sizes) and back.
  Eigen::VectorXd ToLogVector() const;
  static HandShape FromLogVector(const Eigen::VectorXd& v);
  bool IsValid(std::string* error) const;  // finite, each factor in [0.3, 3]
};

// `base` with `shape` applied (see the header comment). Handedness, limits, parts, colours
// and rotations are kept. Precondition: base.IsValid(), shape.IsValid().
HandModel ApplyHandShape(const HandModel& base, const HandShape& shape);

struct FitOptions {
  // Initial tracking (poses at the start). Its online scale is off by default: the starting
  // poses must belong to the model they start the fit from, which fits the size itself.
  TrackerOptions tracker = [] {
    TrackerOptions o;
    o.online_scale.enabled = false;
    return o;
  }();
  // The forest of those trackings' detection guidance (tracker.guidance; null: the tracker
  // alone): the forest's part labels and fingertip detections start the tracker and recover
  // it, which a fit without an initial pose needs (docs/model_fitting.md).
  std::shared_ptr<const RandomForest> forest;
  int iterations = 12;  // joint shape + pose steps
  // Global scales tried before the joint steps (best cost wins); must include 1.
  std::vector<double> scale_candidates = {0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15, 1.2, 1.25};
  int search_iterations = 3;  // joint steps per scale candidate before comparing them
  // Then, relative to the best candidate's scale, warm-started from its shape and poses
  // (empty: no fine search).
  std::vector<double> fine_scale_factors = {};
  // Below 1, the search compares candidates by the mean cost over this fraction of the
  // frames, the lowest ones, re-measured after their joint steps (1: the mean over all
  // frames as the joint steps left it).
  double search_frame_fraction = 1.0;
  // Forearm cut of the data points: the tracker's margin behind the initial model's wrist
  // plus this factor times the palm lengthening of the largest scale tried (0: the
  // tracker's cut).
  double cut_margin_factor = 0.0;
  // After the scale search, cut the forearm of the data points again at the best
  // candidate's wrists (tracker's margin), for the fine search and the joint steps.
  bool recut_after_search = false;
  // Scale search from a common pool of pose starts: every candidate starts each frame from
  // the best, on its own cost, of the initial tracking and all candidates' re-trackings
  // (wrist translations scaled about the camera centre to its scale), and the candidates
  // are compared with the fingertip term only on the fingers every candidate found
  // (false: each candidate from its own re-tracking, compared on its own fingertips).
  bool search_pooled_starts = false;
  // After the coarse search, move the scale to the vertex of the parabola through the best
  // candidate's cost and its two neighbours' (log scale, within half a grid step), poses
  // warm-started from the best candidate's.
  bool search_interpolate = false;
  // Scale search and joint steps repeated this many times; each later pass searches the
  // scale with the finger, length and size factors of the previous one (1: one pass, whose
  // candidates have the initial model's proportions).
  int search_passes = 1;
  // Palm surface for the fitting cost (empty: the initial model's own Gaussians): anisotropic
  // Gaussians on the wrist and finger-metacarpal bones of the initial model's skeleton (e.g.
  // the palm of models/hand_sag.json, PalmSurfaceFromModel) that replace the initial model's
  // Gaussians on those bones in the cost, so that points on the flat palm are measured to
  // a flat surface, not to a row of spheres 3-6 mm inside it. They take the same shape
  // (scale, metacarpal lengths, palm size factor); the fitted model keeps its own Gaussians.
  std::vector<ModelGaussian> palm_surface;
  // Skinned template surface for the fitting cost (no positions: the model's Gaussians). A
  // hand mesh whose rest joints are the initial model's (e.g. the shipped WebXR hand the
  // default models were built from), posed by linear blend skinning with the shape applied:
  // each influence's offset in its bone's rest frame is stretched along the bone by the
  // bone's length factor and across it by the bone's Gaussian size factor, all times the
  // scale (ApplyHandShape's Gaussian offsets and sizes, on the skin). Data -> model becomes
  // each point's distance to the plane of its nearest triangle around its nearest visible
  // vertex, model -> data the visible vertices beyond the silhouette (no depth-gap part: it
  // is biased on steep surfaces, docs/model_fitting.md); the correspondences and the
  // visible set are re-found with the fingertip targets (ICP-like). The mesh's opening at the wrist
  // is extruded along the forearm by `surface_forearm_m`, so that the forearm points the cut leaves
  // in the data are explained by a forearm rather than by a longer palm.
  HandMesh surface_mesh;
  double surface_forearm_m = 0.06;
  // A point's data -> model residual also counts how far it lies beyond the border of its
  // nearest triangle, less this tolerance (metres): without it, data past the end of a
  // curled finger hides in the extension of the triangle's plane (docs/model_fitting.md).
  double surface_border_tolerance_m = 0.0015;
  // The joint steps run from the search's best candidate and from the next best ones, this
  // many starts in all; the lowest final cost wins (1: the best candidate only).
  int final_starts = 3;
  int pose_steps = 3;                 // Levenberg-Marquardt steps per frame and shape step
  int points_per_frame = 300;         // back-projected hand pixels sampled per frame
  double robust_scale_m = 0.01;       // tau of the robust residual d / sqrt(1 + (d / tau)^2)
  double model_to_data_weight = 1.0;  // weight of the model -> data residuals
  int silhouette_samples = 8;         // outline samples per model Gaussian (model -> data)
  double limit_weight = 1e-3;         // per radian^2 of DOF-limit violation (soft limits)
  // Curl prior: per frame and finger (index..little), curl_prior_weight times
  // rho(PIP flexion) + rho(DIP flexion), rho(x) = x^2 / (1 + (x / curl_prior_scale_rad)^2)
  // (scale 0: x^2). Of two poses that explain the depth alike, the straighter: seen from the
  // back, a model finger longer than the data's otherwise curls its tip out of sight behind
  // its own phalanges and keeps its length (docs/model_fitting.md). Robust, so it hardly
  // pulls on a finger the data show flexed (at 80 degrees, 1/78 of the quadratic's pull).
  double curl_prior_weight = 2e-6;
  double curl_prior_scale_rad = 0.5;
  double fd_step = 1e-3;   // finite-difference step in log shape parameters
  double max_step = 0.08;  // trust region: largest change of a log parameter per step
  // Fingertip term: per frame and finger, the model's tip against the end of the finger's
  // silhouette found by marching along the projected distal bone (mean squared metres).
  double tip_weight = 1.0;
  // The model's tip in the fingertip term, per finger (thumb..little): the tip-most distal
  // Gaussian's centre plus this many of its standard deviations along the distal bone.
  // 1 is its 1-sigma sphere, which ends short of the skin (the shipped model: 4.6-6.6 mm);
  // MeasureTipSurface() gives the skin's tip from the mesh the model was built from.
  std::array<double, kNumFingers> tip_surface_sigmas = {1.0, 1.0, 1.0, 1.0, 1.0};
  // Prior: squared log finger, length and size factors times these weights (the scale is
  // free). The length factors are relative to their finger's factor, so their prior keeps a
  // finger's bones in proportion (smoothness along the finger).
  double finger_prior_weight = 2e-6;
  double length_prior_weight = 2e-5;
  double size_prior_weight = 1e-4;
  bool fit_sizes = true;  // optimize the size factors (else fixed at 1)
  bool IsValid(std::string* error) const;
};

// Where the skin's fingertip lies in `mesh` relative to `model`'s distal Gaussians, per
// finger (FitOptions::tip_surface_sigmas): at rest, (s_mesh - s_centre) / sigma, with
// s_mesh the farthest point along the distal bone (distal joint -> tip joint) of the
// vertices whose largest skin weight is that bone, and s_centre, sigma the along-bone
// position and standard deviation of the tip-most distal Gaussian. Anisotropic Gaussians
// use sqrt(trace / 3). Error when the mesh's joints are not the model's (rest joints more
// than 1 mm apart), the handedness differs, or a finger has no distal vertex or Gaussian.
Status MeasureTipSurface(const HandModel& model, const HandMesh& mesh,
                         std::array<double, kNumFingers>* tip_surface_sigmas);

// The anisotropic Gaussians of `model` on the wrist and the four finger metacarpals
// (FitOptions::palm_surface). Error when `model` is not anisotropic or has none.
Status PalmSurfaceFromModel(const HandModel& model, std::vector<ModelGaussian>* palm);

// The skin of the fitting cost (FitOptions::surface_mesh): the vertices of `mesh`, whose rest
// joints must be `initial`'s, for `initial` with `shape` in the pose `dofs` (camera frame,
// metres), in the mesh's order, then the forearm extruded from the mesh's wrist opening by
// `forearm_m`. With the unit shape and zero DOFs the mesh's vertices come back; with a
// synthesizer's proportions (HandSceneOptions hand_scale and finger_scales, size factors
// equal to the finger factors) the synthesizer's skinned hand. Errors name the problem.
Status PoseSkinSurface(const HandMesh& mesh, const HandModel& initial, const HandShape& shape,
                       const Dofs& dofs, double forearm_m, std::vector<Eigen::Vector3d>* vertices);

struct FitIteration {
  // Cost (mean squared residual + prior) at the start of the iteration, with the fingertip
  // targets found for its poses, and after its step with the same targets. Targets are
  // re-found every iteration (ICP-like), so objectives of different iterations are not
  // comparable: an iteration's own objective is never above its start_objective.
  double start_objective = 0.0;
  double objective = 0.0;
  double step = 0.0;  // largest change of a log parameter (0: no improving step)
  double scale = 1.0;
};

struct FitSummary {
  HandModel model;            // the fitted model
  HandShape shape;            // relative to the initial model
  std::vector<Dofs> poses;    // per frame, fitted
  std::vector<bool> tracked;  // per frame: the initial tracking found the hand
  // Cost after the scale search and after the joint steps, each with its own fingertip
  // targets (see FitIteration: the final one can be the higher).
  double initial_objective = 0.0;
  double final_objective = 0.0;
  std::vector<FitIteration> iterations;
  // Cost of each coarse scale candidate as the search compared them (scale_candidates order;
  // the last pass's).
  std::vector<double> search_costs;
  int energy_evaluations = 0;  // residual evaluations (one posed model on one frame)
  double seconds = 0.0;
  std::string message;  // never empty: how it ended
};

// Fits `initial` to `frames` (in time order, one hand). `initial_pose` (may be null) starts
// the tracker at frame 0 (e.g. from ground truth); else the tracker starts by itself.
// Frames where no hand is found are skipped. Error for invalid options or model, no frames,
// or fewer than two frames with a hand.
Status FitHandModel(const std::vector<Frame>& frames, const HandModel& initial,
                    const Dofs* initial_pose, const FitOptions& options, FitSummary* summary);

}  // namespace gausshand
