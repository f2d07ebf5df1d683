// The colour term of the tracking energy: the similarity of the projected model Gaussians
// with the colour Gaussian images of calibrated colour views (Sridhar et al., ICCV 2013,
// Sec. 4; the SAG projection of their 3DV 2014 paper), with occlusion handling and a
// model-side coverage term. Energy (energy/energy.h) evaluates it when
// EnergyOptions::color.weight > 0 and the frame has colour views (Energy::SetFrame):
//
//   E = E_depth + w_color (1 / n_views) sum_v (E_csim_v + w_ccov E_ccov_v)
//
// For view v with camera_from_depth T_v, every posed model Gaussian (depth camera frame)
// is moved into the view (MoveGaussian) and projected (ProjectGaussian, first-order for SAG):
// 2D mean u_i, covariance S_i, front depth d_i. With the view's colour image Gaussians j
// (image/color_gaussians.h: mean u_j, S_j = sigma_j^2 I, colour c_j) and D_ij the 2D
// overlap of energy.h:
//
// - Colour weight  w_ij = phi(|c_i - c_j| / r_c), phi the Wendland function of energy.h,
//   |.| the Euclidean distance of RGB in [0, 1], c_i the model Gaussian's colour in the view
//   (ColorEnergyView::model_colors, else the model's own `color`).
// - Visibility (occlusion)  V_i = prod_{k in front of i} (1 - s_ik O_ik): the fraction of
//   model Gaussian i not hidden by nearer model Gaussians along the view, with the 2D
//   covering fraction O_ik = sqrt(|S_k| / |S_i + S_k|) exp(-1/2 d^T (S_i + S_k)^-1 d),
//   d = u_i - u_k (1 when k is large and on top of i, 1/2 for two equal Gaussians on top of
//   each other, -> 0 apart), and the depth order s_ik = 1 - phi(max(0, d_i - d_k) / r_o)
//   (0 when i is in front, 1 when it is r_o or more behind k). Gaussians on the same bone do
//   not occlude each other. V_i is differentiated like every other factor (no term is held
//   fixed during an evaluation). Without occlusion handling (`occlusion` = false) V_i = 1.
// - E_csim_v = sum_j h(sum_i V_i w_ij D_ij, D_jj) / sum_j D_jj: the colour image explained
//   by the visible model, h the clamp of energy.h (soft: D (1 - exp(-x / D))), in [0, 1];
//   a hidden model Gaussian does not claim the image Gaussians of whatever hides it.
// - E_ccov_v = (1 / n_vis) sum_i h(sum_j w_ij D_ij / D_ii, 1), D_ii = pi sqrt(|S_i|): the
//   model on image Gaussians of its colour; a model Gaussian over the background or over
//   non-skin colours loses it. It takes no visibility: a hidden model Gaussian projects onto
//   the (skin-coloured) part that hides it and is covered there.
//
// Gradients go back through the projection (BackpropagateProjection), the move into the
// view (BackpropagateMove) and the skeleton as for the depth terms; tests check them per
// DOF against central differences in rotated and translated colour cameras, SAG and SoG.
// docs/multiview.md, "The colour energy".
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gausshand/image/camera.h"
#include "gausshand/image/color_gaussians.h"

namespace gausshand {

struct ColorEnergyOptions {
  // w_color. 0 (default): no colour term, the depth-only energy unchanged.
  double weight = 0.0;
  double color_radius = 0.35;     // r_c: RGB distance (in [0, 1] units) where w_ij reaches 0
  double coverage_weight = 0.5;   // w_ccov of E_ccov inside each view's term
  bool occlusion = true;          // V_i from the projected depth order (else V_i = 1)
  double occlusion_depth_m = 0.01;  // r_o of the depth order s_ik
  // OpenMP threads over the views (each view's term and gradient into buffers of its own,
  // summed in view order: the same result for any count). 1 = the calling thread.
  int num_threads = 1;
  bool IsValid(std::string* error) const;
};

// One calibrated colour view of a frame, as the energy uses it.
struct ColorEnergyView {
  Camera camera;  // intrinsics of `image`'s pixels
  // Depth camera frame (the tracker's) -> this camera's frame: CameraFromDepth(depth, camera).
  Eigen::Isometry3d camera_from_depth = Eigen::Isometry3d::Identity();
  // The view's colour Gaussians; referenced: must outlive the energy's use of the frame.
  const ColorImageGaussians* image = nullptr;
  // RGB in [0, 1] of each model Gaussian in this view (the model's order); empty: the model's
  // own ModelGaussian::color.
  std::vector<Eigen::Vector3d> model_colors;
};

// The skin colour of a view: the mean colour of its colour image Gaussians with skin
// probability >= `min_skin`, weighted by their pixel counts (RGB in [0, 1]); false when none
// qualifies. The tracker sets every model Gaussian's colour in a view to it each frame
// (docs/multiview.md, "The colour energy"), which follows lighting and white balance.
bool EstimateSkinColor(const ColorImageGaussians& image, double min_skin, Eigen::Vector3d* color);

}  // namespace gausshand
