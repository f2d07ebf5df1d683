#include "gausshand/energy/color_energy.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "color_terms.h"
#include "gausshand/core/status.h"

namespace gausshand {

bool ColorEnergyOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { return Invalid(error, std::string("colour energy options: ") + m); };
  if (!(std::isfinite(weight) && weight >= 0)) return fail("weight must be finite and >= 0");
  if (!(color_radius > 0 && color_radius <= 2)) return fail("color_radius must be in (0, 2]");
  if (!(std::isfinite(coverage_weight) && coverage_weight >= 0))
    return fail("coverage_weight must be finite and >= 0");
  if (!(occlusion_depth_m > 0 && occlusion_depth_m < 1)) return fail("occlusion_depth_m must be in (0, 1) m");
  if (num_threads < 1 || num_threads > 64) return fail("num_threads must be in [1, 64]");
  return true;
}

bool EstimateSkinColor(const ColorImageGaussians& image, double min_skin, Eigen::Vector3d* color) {
  GH_CHECK(color != nullptr, "colour output is null");
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double count = 0.0;
  for (const ColorImageGaussian& g : image.gaussians) {
    if (!(g.skin >= min_skin) || g.pixel_count <= 0 || !g.color.allFinite()) continue;
    sum += g.pixel_count * g.color;
    count += g.pixel_count;
  }
  if (count <= 0) return false;
  *color = sum / count;
  return true;
}

namespace energy_internal {

void ColorFrame::Set(std::vector<ColorEnergyView> color_views, int num_model_gaussians) {
  views = std::move(color_views);
  grids.resize(views.size());
  packed.resize(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    const ColorEnergyView& view = views[v];
    GH_CHECK(view.image != nullptr, "colour view '" + view.camera.name + "' has no colour image Gaussians");
    GH_CHECK(view.model_colors.empty() || static_cast<int>(view.model_colors.size()) == num_model_gaussians,
             "colour view '" + view.camera.name + "': model_colors must be empty or one per model Gaussian");
    const std::vector<ColorImageGaussian>& img = view.image->gaussians;
    grids[v].Build(img);
    packed[v].resize(img.size());
    for (size_t k = 0; k < img.size(); ++k) {
      const ColorImageGaussian& q = img[grids[v].items[k]];
      packed[v][k] = {q.mean_px, q.sigma_px * q.sigma_px, q.color};
    }
  }
}

double ColorTerms::Evaluate(const ColorFrame& frame, const HandModel& model, const ColorEnergyOptions& options,
                            double prune_sigmas, bool soft_clamp, const std::vector<WorldGaussian>& world,
                            bool want_grad, double scale, std::vector<Eigen::Vector3d>* d_mean,
                            std::vector<Eigen::Matrix3d>* d_cov, ColorSums* sums) {
  *sums = ColorSums();
  const int views = static_cast<int>(frame.views.size());
  if (views == 0) return 0.0;
  Setting s{&model, &options, prune_sigmas * prune_sigmas, soft_clamp, want_grad, scale / views};
  if (static_cast<int>(work_.size()) < views) work_.resize(views);
  const int threads = std::max(1, std::min(options.num_threads, views));
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (threads > 1)
  for (int v = 0; v < views; ++v) View(frame, v, s, world, &work_[v]);
  // In view order, whatever the threads: the sums of one thread.
  double total = 0.0;
  const int n = static_cast<int>(world.size());
  for (int v = 0; v < views; ++v) {
    const ViewWork& w = work_[v];
    total += w.value;
    sums->similarity += w.sums.similarity;
    sums->coverage += w.sums.coverage;
    sums->pairs += w.sums.pairs;
    if (!want_grad) continue;
    for (int i = 0; i < n; ++i) {
      if (!w.has_grad[i]) continue;
      (*d_mean)[i] += w.d_mean[i];
      (*d_cov)[i] += w.d_cov[i];
    }
  }
  sums->similarity /= views;
  sums->coverage /= views;
  return total / views;
}

// V_i = prod over nearer model Gaussians k (other bones) of f_ik = 1 - s_ik O_ik.
void ColorTerms::Visibility(const Setting& s, ViewWork* w) {
  const HandModel& model = *s.model;
  const int n = static_cast<int>(w->projected.size());
  const double inv_ro = 1.0 / s.options->occlusion_depth_m;
  w->occluders.clear();
  w->occluder_start.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    w->occluder_start[i] = static_cast<int>(w->occluders.size());
    if (!w->usable[i]) continue;
    const ProjectedGaussian& pi = w->projected[i];
    double v = 1.0;
    for (int k = 0; k < n; ++k) {
      if (k == i || !w->usable[k] || model.gaussians[k].bone == model.gaussians[i].bone) continue;
      const ProjectedGaussian& pk = w->projected[k];
      const double x = (pi.depth_m - pk.depth_m) * inv_ro;
      if (!(x > 0)) continue;  // i is in front of k
      double dphi = 0.0;
      const double sk = 1.0 - Wendland(x, &dphi);
      if (!(sk > 0)) continue;
      const Eigen::Matrix2d A = pi.covariance_px2 + pk.covariance_px2;
      const Eigen::Matrix2d ainv = A.inverse();
      const Eigen::Vector2d d = pi.mean_px - pk.mean_px;
      const Eigen::Vector2d ad = ainv * d;
      const double q = d.dot(ad);
      if (q > s.k2) continue;
      const double o = std::sqrt(pk.covariance_px2.determinant() / A.determinant()) * std::exp(-0.5 * q);
      Occluder oc;
      oc.i = i;
      oc.k = k;
      oc.o = o;
      oc.s = sk;
      oc.ds = -dphi * inv_ro;
      oc.f = 1.0 - sk * o;
      oc.ad = ad;
      oc.ainv = ainv;
      w->occluders.push_back(oc);
      v *= oc.f;
    }
    w->visibility[i] = v;
  }
  w->occluder_start[n] = static_cast<int>(w->occluders.size());
}

// w->d_visibility (dE/dV_i) -> w->d_proj of i and of its occluders.
void ColorTerms::BackpropagateVisibility(ViewWork* w) {
  const int n = static_cast<int>(w->projected.size());
  for (int i = 0; i < n; ++i) {
    const double gv = w->d_visibility[i];
    if (gv == 0.0) continue;
    const int begin = w->occluder_start[i], end = w->occluder_start[i + 1];
    for (int e = begin; e < end; ++e) {
      const Occluder& oc = w->occluders[e];
      // dV_i / df_ik: the product of i's other factors.
      double others = 1.0;
      if (oc.f > 1e-9) {
        others = w->visibility[i] / oc.f;
      } else {
        for (int e2 = begin; e2 < end; ++e2)
          if (e2 != e) others *= w->occluders[e2].f;
      }
      const double gf = gv * others;  // dE / df_ik
      // f = 1 - s O: df / d(d_i - d_k) = -O ds, df / dO = -s.
      const double g_depth = -gf * oc.o * oc.ds;
      w->d_proj[i].depth += g_depth;
      w->d_proj[oc.k].depth -= g_depth;
      const double go = -gf * oc.s;  // dE / dO
      // O = sqrt(|S_k| / |A|) exp(-1/2 d^T A^-1 d), A = S_i + S_k, d = u_i - u_k.
      const Eigen::Vector2d dm = -go * oc.o * oc.ad;
      w->d_proj[i].mean += dm;
      w->d_proj[oc.k].mean -= dm;
      const Eigen::Matrix2d common = go * 0.5 * oc.o * (oc.ad * oc.ad.transpose() - oc.ainv);
      w->d_proj[i].covariance += common;
      w->d_proj[oc.k].covariance += common + go * 0.5 * oc.o * w->projected[oc.k].covariance_px2.inverse();
    }
  }
}

void ColorTerms::View(const ColorFrame& frame, int v, const Setting& s, const std::vector<WorldGaussian>& world,
                      ViewWork* w) {
  const ColorEnergyView& view = frame.views[v];
  const ColorImageGaussians& img = *view.image;
  const PairGrid& grid = frame.grids[v];
  const std::vector<ColorFrame::Item>& packed = frame.packed[v];
  const HandModel& model = *s.model;
  const ColorEnergyOptions& o = *s.options;
  const bool isotropic = model.kind == GaussianKind::kIsotropic;
  const int n = static_cast<int>(world.size());
  const int m = static_cast<int>(img.gaussians.size());

  w->moved.resize(n);
  w->projected.resize(n);
  w->usable.assign(n, 0);
  int visible = 0;
  for (int i = 0; i < n; ++i) {
    w->moved[i] = MoveGaussian(view.camera_from_depth, world[i]);
    w->projected[i] = ProjectGaussian(view.camera, w->moved[i], model.kind);
    if (!w->projected[i].visible) continue;
    ++visible;
    w->usable[i] = w->projected[i].covariance_px2.determinant() > 0;
  }
  w->visibility.assign(n, 1.0);
  if (o.occlusion) Visibility(s, w);

  // Pairs within the pruning radius with a colour weight above 0.
  w->image_sum.assign(m, 0.0);
  w->model_sum.assign(n, 0.0);
  w->pairs.clear();
  const double inv_rc = 1.0 / o.color_radius;
  if (m > 0) {
    for (int i = 0; i < n; ++i) {
      if (!w->usable[i]) continue;
      const ProjectedGaussian& p = w->projected[i];
      const Eigen::Matrix2d& S = p.covariance_px2;
      const double a = S(0, 0), b = S(0, 1), c = S(1, 1);
      const double lmax = 0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b);
      const ModelCovariance cov{a, b, c, a * c - b * b};
      const Eigen::Vector3d& ci = view.model_colors.empty() ? model.gaussians[i].color : view.model_colors[i];
      int cx0, cx1, cy0, cy1;
      if (!grid.Cells(p.mean_px, std::sqrt(s.k2 * (lmax + grid.max_variance)), &cx0, &cx1, &cy0, &cy1)) continue;
      for (int cy = cy0; cy <= cy1; ++cy) {
        const int row = cy * grid.w, begin = grid.start[row + cx0], end = grid.start[row + cx1 + 1];
        for (int idx = begin; idx < end; ++idx) {
          const ColorFrame::Item& q = packed[idx];
          const Eigen::Vector2d d = p.mean_px - q.mean_px;
          const double r2 = d.squaredNorm();
          if (r2 > s.k2 * (lmax + q.variance_px2)) continue;
          double dphi = 0.0;
          const double wc = Wendland((ci - q.color).norm() * inv_rc, &dphi);
          if (!(wc > 0)) continue;
          Pair pr;
          pr.i = i;
          pr.j = grid.items[idx];
          if (!PairOverlap(isotropic, cov, q.variance_px2, d, r2, s.k2, 1.0, s.want_grad, &pr.d, &pr.d_mean,
                           &pr.d_cov))
            continue;
          pr.wc = wc;
          w->image_sum[pr.j] += w->visibility[i] * wc * pr.d;
          w->model_sum[i] += wc * pr.d;
          w->pairs.push_back(pr);
        }
      }
    }
  }
  w->sums.pairs = static_cast<int>(w->pairs.size());

  // E_csim.
  double sim = 0.0;
  w->image_slope.assign(m, 0.0);
  for (int j = 0; j < m; ++j) {
    const double djj = M_PI * img.gaussians[j].sigma_px * img.gaussians[j].sigma_px;
    sim += Clamp(s.soft_clamp, w->image_sum[j], djj, &w->image_slope[j]);
  }
  const double norm = img.self_overlap > 0 ? 1.0 / img.self_overlap : 0.0;
  sim *= norm;

  // E_ccov.
  double cov = 0.0;
  w->model_slope.assign(n, 0.0);
  std::vector<double>& ratio = w->model_ratio;
  ratio.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    if (!w->usable[i]) continue;
    ratio[i] = w->model_sum[i] / (M_PI * std::sqrt(w->projected[i].covariance_px2.determinant()));
    cov += Clamp(s.soft_clamp, ratio[i], 1.0, &w->model_slope[i]);
  }
  const double inv_vis = visible > 0 ? 1.0 / visible : 0.0;
  cov *= inv_vis;
  w->sums.similarity = sim;
  w->sums.coverage = cov;
  w->value = sim + o.coverage_weight * cov;
  if (!s.want_grad) return;

  w->d_proj.assign(n, ProjectionGradient());
  w->has_grad.assign(n, 0);
  w->d_mean.resize(n);
  w->d_cov.resize(n);
  const double s_sim = s.scale * norm;
  const double s_cov = s.scale * o.coverage_weight * inv_vis;
  // Coverage through D_ii.
  for (int i = 0; i < n; ++i) {
    if (!w->usable[i] || w->model_slope[i] == 0.0 || ratio[i] <= 0.0) continue;
    w->d_proj[i].covariance -= s_cov * w->model_slope[i] * 0.5 * ratio[i] * w->projected[i].covariance_px2.inverse();
  }
  w->d_visibility.assign(n, 0.0);
  for (const Pair& pr : w->pairs) {
    ProjectionGradient& g = w->d_proj[pr.i];
    const double gs = s_sim * w->image_slope[pr.j] * pr.wc;
    if (gs != 0.0) {
      const double vi = w->visibility[pr.i];
      g.mean += gs * vi * pr.d_mean;
      AddOverlapCovariance(isotropic, gs * vi, pr.d_cov, &g.covariance);
      w->d_visibility[pr.i] += gs * pr.d;
    }
    if (w->model_slope[pr.i] != 0.0 && s_cov != 0.0) {
      const double dii = M_PI * std::sqrt(w->projected[pr.i].covariance_px2.determinant());
      const double gc = s_cov * w->model_slope[pr.i] / dii * pr.wc;
      g.mean += gc * pr.d_mean;
      AddOverlapCovariance(isotropic, gc, pr.d_cov, &g.covariance);
    }
  }
  if (o.occlusion) BackpropagateVisibility(w);

  // Back through the projection into the view and the move into its frame.
  for (int i = 0; i < n; ++i) {
    if (!w->projected[i].visible) continue;
    const ProjectionGradient& g = w->d_proj[i];
    if (g.mean.isZero(0) && g.covariance.isZero(0) && g.depth == 0) continue;
    Eigen::Vector3d dm_view, dm;
    Eigen::Matrix3d dc_view, dc;
    BackpropagateProjection(view.camera, w->moved[i], model.kind, g, &dm_view, &dc_view);
    BackpropagateMove(view.camera_from_depth, dm_view, dc_view, &dm, &dc);
    w->has_grad[i] = 1;
    w->d_mean[i] = dm;
    w->d_cov[i] = dc;
  }
}

}  // namespace energy_internal
}  // namespace gausshand
