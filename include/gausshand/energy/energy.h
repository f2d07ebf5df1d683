// The tracking energy of Sridhar et al. (CVPR 2015, Sec. 5; docs/design.md "The energy"), maximized
// over the 26 DOFs:
//
//   E(theta) = w_sim E_sim + w_cov E_cov - w_lim E_lim - w_col E_col - w_smo E_smo - w_emp E_emp
//              - w_cpl E_cpl [+ w_color E_color with colour views]
//
// - E_sim = sum_j min(sum_i w_ij D_ij, D_jj) / sum_j D_jj over image Gaussians j and the
//   projected model Gaussians i (projection/projection.h), with the 2D overlap
//   D_ij = 2 pi sqrt(|S_i| |S_j| / |S_i + S_j|) exp(-1/2 d^T (S_i + S_j)^-1 d)
//   (isotropic: 2 pi s_i^2 s_j^2 / (s_i^2 + s_j^2) exp(-|d|^2 / (2 (s_i^2 + s_j^2)))) and
//   the depth weight w_ij = phi(|d_i - d_j| / r), phi(x) = (1 - x)^4 (4x + 1) for x < 1
//   (C2 Wendland), times (1 - lambda) + lambda p_j(part_i) when the image Gaussians carry
//   part probabilities (a detection/classifier cue, issue 5). In [0, 1]. Pairs further than
//   `prune_sigmas` combined standard deviations apart are skipped.
// - E_cov (model-to-image similarity; it keeps the model off empty space and off depths
//   in front of the observed surface) = mean over visible model Gaussians i of
//   min(sum_j w'_ij D_ij / D_ii, 1), D_ii = pi sqrt(|S_i|), with the one-sided depth weight
//   w'_ij = phi(max(0, d_j - d_i) / r): a model Gaussian behind the observed surface may be
//   occluded and is not penalized. Without it, E_sim saturates (its clamp) as soon as
//   every image Gaussian is covered, wherever the remaining model Gaussians are.
//   With `soft_clamp` (default) both clamps min(x, D) become D (1 - exp(-x / D)).
// - E_lim = sum of squared DOF-limit violations (radians^2; Skeleton::LimitViolation).
// - E_col = sum over pairs of Gaussians on different fingers (metacarpals and the wrist
//   excluded) of (max(0, c - |m_p - m_q|) / c)^2 with c = k (s_p + s_q) (3D spheres of k
//   sigmas that interpenetrate; an anisotropic Gaussian uses its extent towards the other,
//   s = sqrt(u^T S u) with u the unit direction between the means).
// - E_smo = |t - t_pred|^2 / s_t^2 + |R - R_pred|_F^2 / s_r^2 + sum_fingers (theta - theta_pred)^2 / s_f^2
//   against a predicted pose (off when none is given).
// - E_cpl (soft DIP-PIP coupling; Rijpkema & Girard 1991: DIP ~ 2/3 PIP) =
//   sum over the four fingers of (theta_DIP - kappa theta_PIP)^2.
// - E_emp (keeps the model off empty space) = mean over visible model Gaussians of
//   (min(D(mu_i), cap) / sigma_i)^2, D the distance in pixels from the projected mean to the
//   nearest hand pixel of the segmentation (a bilinearly interpolated distance transform).
//
// - E_color (colour views; energy/color_energy.h): w_color times the mean over the frame's
//   colour views of each view's colour similarity and coverage; off by default.
//
// All terms have analytic gradients with respect to the DOFs (rotation DOFs 3-5: the
// left-multiplied increment of ApplyStep), by the chain rule through the projection and
// Skeleton::PointJacobian; tests check each against central finite differences.
//
// Frames: the DOFs, the posed model Gaussians and the image Gaussians' 3D points are all in
// the depth camera's frame (the camera given to SetFrame); its world_from_camera is not
// applied (docs/design.md, "Conventions"; skeleton/frames.h).
//
// An Energy keeps preallocated work buffers: it is not thread-safe, use one per thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gausshand/energy/color_energy.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/quadtree.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct EnergyOptions {
  double similarity_weight = 1.0;    // w_sim
  double coverage_weight = 0.5;      // w_cov
  // Replace the hard clamps min(x, D) of E_sim and E_cov by D (1 - exp(-x / D)): smooth,
  // and still rewarding more overlap where the hard clamp is flat (sharper optimum).
  bool soft_clamp = true;
  double depth_radius_m = 0.025;     // r of the Wendland depth weight
  double prune_sigmas = 3.0;         // skip pairs further apart than this
  double part_label_weight = 0.5;    // lambda (only with part probabilities)
  double limit_weight = 1.0;         // w_lim, per radian^2
  double collision_weight = 0.05;    // w_col
  double collision_sigmas = 1.0;     // k: collision spheres of k sigmas
  double smoothness_weight = 0.002;  // w_smo
  double smoothness_translation_m = 0.01;  // s_t
  double smoothness_rotation = 0.1;        // s_r (Frobenius, ~radians)
  double smoothness_finger_rad = 0.2;      // s_f
  double coupling_weight = 0.02;     // w_cpl, per radian^2
  double dip_pip_ratio = 0.67;       // kappa
  double empty_space_weight = 0.02;  // w_emp
  double empty_space_cap_px = 40.0;  // cap of the distance in E_emp
  // The colour term (energy/color_energy.h); weight 0: off.
  ColorEnergyOptions color;
  bool IsValid(std::string* error) const;
};

// Values of the terms (unweighted) and the weighted total.
struct EnergyTerms {
  double total = 0.0;
  double similarity = 0.0;
  double coverage = 0.0;
  double limits = 0.0;
  double collision = 0.0;
  double smoothness = 0.0;
  double empty_space = 0.0;
  double coupling = 0.0;
  int pairs = 0;  // model/image pairs within the pruning radius
  // Colour views (energy/color_energy.h), means over the views: E_csim, E_ccov and
  // E_csim + w_ccov E_ccov (weighted by color.weight in `total`); 0 without colour.
  double color_similarity = 0.0;
  double color_coverage = 0.0;
  double color = 0.0;
  int color_views = 0;
  int color_pairs = 0;  // model/colour image pairs within the pruning radius, all views
};

class Energy {
 public:
  // `model` is copied. Precondition: model.IsValid().
  Energy(const HandModel& model, const EnergyOptions& options);
  ~Energy();
  Energy(const Energy&) = delete;
  Energy& operator=(const Energy&) = delete;

  const HandModel& model() const;
  const Skeleton& skeleton() const;
  const EnergyOptions& options() const;
  void set_options(const EnergyOptions& options);  // precondition: options.IsValid()

  // Sets the frame's data: the camera (copied), the image Gaussians (referenced, must outlive the
  // Evaluate calls and not change before the next SetFrame; a spatial grid over them is
  // built here) and the segmentation (its mask gives E_emp's distance transform, computed
  // here).
  void SetFrame(const Camera& camera, const ImageGaussians& image, const HandSegmentation& segmentation);
  // The same with the frame's colour views (their images referenced like `image`; a grid over
  // each is built here): E_color is evaluated when options().color.weight > 0 and
  // `color_views` is not empty. Each view's model_colors is empty or has one colour per
  // model Gaussian (checked). For colour alone, give the depth terms weight 0 and an empty
  // `image` and a segmentation with found = false.
  void SetFrame(const Camera& camera, const ImageGaussians& image, const HandSegmentation& segmentation,
                std::vector<ColorEnergyView> color_views);
  // The frame `source` was given by its last SetFrame (camera, image Gaussians, colour
  // views, distance transform and grids, shared, not computed again): for several energies on one frame, e.g.
  // models of other sizes. Holds until this energy's next SetFrame or ShareFrame; `source`
  // may change frames meanwhile. Preconditions (checked): source has a frame, and both have
  // the same EnergyOptions::empty_space_cap_px (the distance transform's window depends on it).
  void ShareFrame(const Energy& source);

  // E(dofs) with E_smo against `prediction` (null: no smoothness term); with `gradient`,
  // dE/d(dofs) (rotation: left increment). `terms` may be null. Precondition: SetFrame was
  // called. No allocation once buffers have grown.
  double Evaluate(const Dofs& dofs, const Dofs* prediction, Dofs* gradient, EnergyTerms* terms);

  // The colour views of the frame (SetFrame); empty without.
  const std::vector<ColorEnergyView>& color_views() const;

  // The posed and projected model Gaussians of the last Evaluate (for overlays).
  void LastProjection(std::vector<Eigen::Vector2d>* means_px, std::vector<double>* sigmas_px,
                      std::vector<double>* depths_m) const;

  // Distance (pixels) from (x, y) to the nearest hand pixel of the frame's segmentation,
  // bilinear; the gradient when `gradient` is non-null. Exposed for tests.
  double SilhouetteDistance(double x, double y, Eigen::Vector2d* gradient) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gausshand
