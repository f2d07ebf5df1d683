// Internal to the energy module: the colour term of energy/color_energy.h, evaluated by
// Energy (energy.cc). ColorFrame is what SetFrame builds from the colour views (shared by
// ShareFrame); ColorTerms holds one evaluation's buffers (one per Energy).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gausshand/energy/color_energy.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/projection/projection.h"
#include "overlap.h"

namespace gausshand::energy_internal {

// The colour views of a frame, each with a pair grid over its image Gaussians and those
// packed in grid order for the pair search.
struct ColorFrame {
  struct Item {
    Eigen::Vector2d mean_px;
    double variance_px2;
    Eigen::Vector3d color;
  };
  std::vector<ColorEnergyView> views;
  std::vector<PairGrid> grids;
  std::vector<std::vector<Item>> packed;
  // Keeps the views and builds their grids. Preconditions (checked): every view has an
  // image, and its model_colors is empty or has `num_model_gaussians` entries.
  void Set(std::vector<ColorEnergyView> color_views, int num_model_gaussians);
};

// Sums of one evaluation over the views.
struct ColorSums {
  double similarity = 0.0;  // mean over views of E_csim
  double coverage = 0.0;    // mean over views of E_ccov
  int pairs = 0;
};

class ColorTerms {
 public:
  // E_color = (1 / n_views) sum_v (E_csim_v + w_ccov E_ccov_v) at the posed Gaussians
  // `world` (depth camera frame). With `want_grad`, adds `scale` times its gradient with
  // respect to each world mean and covariance to (*d_mean)[i], (*d_cov)[i].
  // `prune_sigmas` and `soft_clamp` are the depth terms' (EnergyOptions). The views are
  // evaluated on options.num_threads OpenMP threads, each into buffers of its own, and
  // summed in view order: the result does not depend on the thread count.
  double Evaluate(const ColorFrame& frame, const HandModel& model, const ColorEnergyOptions& options,
                  double prune_sigmas, bool soft_clamp, const std::vector<WorldGaussian>& world, bool want_grad,
                  double scale, std::vector<Eigen::Vector3d>* d_mean, std::vector<Eigen::Matrix3d>* d_cov,
                  ColorSums* sums);

 private:
  struct Pair {
    int i, j;
    double d, wc;  // D_ij and the colour weight
    Eigen::Vector2d d_mean;
    Eigen::Matrix2d d_cov;
  };
  // Model Gaussian k in front of i: factor f = 1 - s O of V_i.
  struct Occluder {
    int i, k;
    double f, o, s, ds;  // ds = d s / d (d_i - d_k)
    Eigen::Vector2d ad;  // A^-1 d
    Eigen::Matrix2d ainv;
  };
  struct Setting {
    const HandModel* model;
    const ColorEnergyOptions* options;
    double k2;
    bool soft_clamp, want_grad;
    double scale;
  };
  // One view's buffers, its value, sums and gradient (scale included) with respect to the
  // world means and covariances.
  struct ViewWork {
    std::vector<WorldGaussian> moved;
    std::vector<ProjectedGaussian> projected;
    std::vector<char> usable;  // visible with a positive-definite 2D covariance
    std::vector<double> visibility, d_visibility;
    std::vector<Occluder> occluders;
    std::vector<int> occluder_start;  // occluders of i: occluders[occluder_start[i] .. [i + 1])
    std::vector<Pair> pairs;
    std::vector<double> image_sum, image_slope, model_sum, model_slope, model_ratio;
    std::vector<ProjectionGradient> d_proj;
    double value = 0.0;  // E_csim_v + w_ccov E_ccov_v
    ColorSums sums;      // this view's E_csim, E_ccov and pairs
    std::vector<char> has_grad;  // d_mean[i], d_cov[i] were set
    std::vector<Eigen::Vector3d> d_mean;
    std::vector<Eigen::Matrix3d> d_cov;
  };
  // One view's E_csim + w_ccov E_ccov and, with s.want_grad, s.scale times its gradient, into w.
  static void View(const ColorFrame& frame, int v, const Setting& s, const std::vector<WorldGaussian>& world,
                   ViewWork* w);
  static void Visibility(const Setting& s, ViewWork* w);
  static void BackpropagateVisibility(ViewWork* w);

  std::vector<ViewWork> work_;  // one per view
};

}  // namespace gausshand::energy_internal
