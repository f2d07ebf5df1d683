#include "gausshand/energy/energy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "gausshand/core/parts.h"
#include "gausshand/core/rotation.h"
#include "gausshand/core/status.h"
#include "gausshand/projection/projection.h"
#include "color_terms.h"
#include "overlap.h"

namespace gausshand {
namespace {

using energy_internal::Clamp;
using energy_internal::ModelCovariance;
using energy_internal::PairGrid;
using energy_internal::PairOverlap;
using energy_internal::Wendland;

// Finger of a bone for collisions: -1 for the wrist and the rigid metacarpals.
int CollisionFingerOfBone(int bone) { return IsFingerMetacarpal(bone) ? -1 : FingerOfBone(bone); }

// 1D squared Euclidean distance transform (Felzenszwalb & Huttenlocher 2012) of f[0..n).
void DistanceTransform1D(const double* f, int n, double* d, int* v, double* z) {
  const double inf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -inf;
  z[1] = inf;
  for (int q = 1; q < n; ++q) {
    double s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * (q - v[k]));
    while (s <= z[k]) {
      --k;
      s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * (q - v[k]));
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

// Pair of a model Gaussian i and an image Gaussian j within the pruning radius: the 2D
// overlap D_ij with its derivatives, and the two depth weights (times the part factor).
// Filled field by field in CollectPairs (no initializers: the pair buffer is reused across
// evaluations and the fields a pair does not need are never read). The derivatives are set
// only when the gradient is wanted; for isotropic models dD/dS_i is g I and only
// d_cov(0, 0) = g is stored.
struct Pair {
  int i, j;
  double d;                 // D_ij
  Eigen::Vector2d d_mean;   // dD/d(mu_i)
  Eigen::Matrix2d d_cov;    // dD/d(S_i), symmetric gradient
  double w, dw;             // two-sided weight (E_sim) and d w / d depth_i
  double wc, dwc;           // one-sided weight (E_cov) and its derivative
};

// What SetFrame computes from a frame, once for every energy that shares it (ShareFrame):
// the camera, the image Gaussians (referenced), the silhouette's distance transform in a
// window around the hand, and a uniform grid over the image Gaussians' means.
struct EnergyFrame {
  Camera camera;  // copied: the caller's may not outlive the frame
  const ImageGaussians* image = nullptr;
  double cap_px = 0.0;  // EnergyOptions::empty_space_cap_px it was built for (the window's margin)
  // Distance transform window.
  int wx0 = 0, wy0 = 0, ww = 0, wh = 0;
  bool has_silhouette = false;
  std::vector<float> dt;
  std::vector<double> dt_f, dt_d, dt_z;  // scratch of the 1D transforms
  std::vector<int> dt_v;

  PairGrid grid;  // over the image Gaussians' means
  energy_internal::ColorFrame color;  // the colour views (empty: none)
  // The image Gaussians in grid order (grid_items), packed for the pair search: mean, variance
  // sigma^2 and depth, read one after the other.
  struct Item {
    Eigen::Vector2d mean_px;
    double variance_px2;
    double depth_m;
  };
  std::vector<Item> grid_packed;

  void BuildGrid();
  void BuildDistanceTransform(const HandSegmentation& seg);
  double Distance(double x, double y, double cap, Eigen::Vector2d* grad) const;
};

}  // namespace

bool EnergyOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { return Invalid(error, std::string("energy options: ") + m); };
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0; };
  if (!nonneg(similarity_weight) || !nonneg(coverage_weight) || !nonneg(limit_weight) || !nonneg(collision_weight) ||
      !nonneg(smoothness_weight) || !nonneg(empty_space_weight) || !nonneg(coupling_weight))
    return fail("weights must be finite and >= 0");
  if (!(depth_radius_m > 0 && depth_radius_m < 1)) return fail("depth_radius_m must be in (0, 1) m");
  if (!(prune_sigmas >= 1 && prune_sigmas <= 10)) return fail("prune_sigmas must be in [1, 10]");
  if (!(part_label_weight >= 0 && part_label_weight <= 1)) return fail("part_label_weight must be in [0, 1]");
  if (!(smoothness_translation_m > 0 && smoothness_rotation > 0 && smoothness_finger_rad > 0))
    return fail("smoothness scales must be positive");
  if (!(empty_space_cap_px > 0)) return fail("empty_space_cap_px must be positive");
  if (!(dip_pip_ratio >= 0 && dip_pip_ratio <= 2)) return fail("dip_pip_ratio must be in [0, 2]");
  if (!(collision_sigmas > 0 && collision_sigmas < 10)) return fail("collision_sigmas must be in (0, 10)");
  return color.IsValid(error);
}

struct Energy::Impl {
  HandModel model;
  Skeleton skeleton;
  EnergyOptions options;
  bool isotropic = true;
  // Rotational DOFs (>= 3) that move each bone.
  std::array<std::vector<int>, kNumBones> chain_dofs;
  std::vector<int> collision_finger;  // per model Gaussian
  std::vector<std::pair<int, int>> collision_pairs;

  // The frame (SetFrame), shared with other energies by ShareFrame; null before SetFrame.
  std::shared_ptr<EnergyFrame> frame;
  const Camera* camera = nullptr;         // &frame->camera
  const ImageGaussians* image = nullptr;  // frame->image

  // Buffers of one evaluation.
  PoseKinematics kin;
  std::vector<WorldGaussian> world;
  std::vector<ProjectedGaussian> projected;
  int visible = 0;  // visible projected Gaussians
  std::vector<Pair> pairs;  // the first num_pairs are this evaluation's
  int num_pairs = 0;
  std::vector<double> image_sum;
  std::vector<double> model_sum, model_ratio, model_self, model_slope, image_slope;
  // dE/d(projected mean, covariance, depth), then dE/d(world mean, covariance).
  std::vector<ProjectionGradient> d_proj;
  std::vector<Eigen::Vector3d> d_mean;
  std::vector<Eigen::Matrix3d> d_cov;
  energy_internal::ColorTerms color_terms;

  Impl(const HandModel& m, const EnergyOptions& o);

  double Distance(double x, double y, Eigen::Vector2d* grad) const {
    if (!frame) {  // no frame yet: no silhouette, as after a frame without a hand
      if (grad) grad->setZero();
      return options.empty_space_cap_px;
    }
    return frame->Distance(x, y, options.empty_space_cap_px, grad);
  }

  // Evaluate, in the order it runs: each term adds its gradient to d_proj (image terms),
  // d_mean / d_cov (3D terms) or the DOF gradient (pose terms).
  double Evaluate(const Dofs& dofs, const Dofs* prediction, Dofs* gradient, EnergyTerms* terms);
  void PoseAndProject(const Dofs& dofs);
  void CollectPairs(bool do_sim, bool do_cov, bool want_grad);
  // *covariance += scale * dD/dS of the pair (isotropic: only the diagonal, g I).
  void AddCovarianceGradient(double scale, const Pair& pr, Eigen::Matrix2d* covariance) const {
    energy_internal::AddOverlapCovariance(isotropic, scale, pr.d_cov, covariance);
  }
  double Similarity(bool want_grad);
  double Coverage(bool want_grad);
  double EmptySpace(bool want_grad);
  void BackpropagateProjections();
  double Collision(bool want_grad);
  void GaussianGradientsToDofs(Dofs* gradient) const;
  double Limits(const Dofs& dofs, Dofs* gradient) const;
  double Coupling(const Dofs& dofs, Dofs* gradient) const;
  double Smoothness(const Dofs& dofs, const Dofs& prediction, Dofs* gradient) const;
};

Energy::Impl::Impl(const HandModel& m, const EnergyOptions& o) : model(m), skeleton(m.skeleton), options(o) {
  isotropic = model.kind == GaussianKind::kIsotropic;
  for (int b = 0; b < kNumBones; ++b) {
    chain_dofs[b] = {3, 4, 5};
    for (int k = 6; k < kNumDofs; ++k) {
      for (int a = b; a > 0; a = BoneParent(a))
        if (BoneOfDof(k) == a) chain_dofs[b].push_back(k);
    }
  }
  const int n = static_cast<int>(model.gaussians.size());
  collision_finger.resize(n);
  for (int i = 0; i < n; ++i) collision_finger[i] = CollisionFingerOfBone(model.gaussians[i].bone);
  for (int p = 0; p < n; ++p)
    for (int q = p + 1; q < n; ++q)
      if (collision_finger[p] >= 0 && collision_finger[q] >= 0 && collision_finger[p] != collision_finger[q])
        collision_pairs.emplace_back(p, q);
  world.reserve(n);
  projected.resize(n);
  d_mean.resize(n);
  d_cov.resize(n);
  d_proj.resize(n);
  model_sum.resize(n);
  model_ratio.resize(n);
  model_self.resize(n);
  model_slope.resize(n);
}

void EnergyFrame::BuildGrid() {
  const std::vector<ImageGaussian>& img = image->gaussians;
  grid.Build(img);
  const int m = static_cast<int>(img.size());
  grid_packed.resize(m);
  for (int k = 0; k < m; ++k) {
    const ImageGaussian& q = img[grid.items[k]];
    grid_packed[k] = {q.mean_px, q.sigma_px * q.sigma_px, q.depth_m};
  }
}

void EnergyFrame::BuildDistanceTransform(const HandSegmentation& seg) {
  has_silhouette = seg.found;
  if (!seg.found) return;
  const int margin = static_cast<int>(std::ceil(cap_px)) + 2;
  wx0 = std::max(0, seg.x_begin - margin);
  wy0 = std::max(0, seg.y_begin - margin);
  const int wx1 = std::min(seg.mask.width, seg.x_end + margin);
  const int wy1 = std::min(seg.mask.height, seg.y_end + margin);
  ww = wx1 - wx0;
  wh = wy1 - wy0;
  const float inf = 1e10f;
  dt.resize(static_cast<size_t>(ww) * wh);
  for (int y = 0; y < wh; ++y)
    for (int x = 0; x < ww; ++x)
      dt[static_cast<size_t>(y) * ww + x] = seg.mask.at(wx0 + x, wy0 + y) ? 0.0f : inf;
  const int nmax = std::max(ww, wh);
  dt_f.resize(nmax);
  dt_d.resize(nmax);
  dt_z.resize(nmax + 1);
  dt_v.resize(nmax);
  double* f = dt_f.data();
  double* d = dt_d.data();
  for (int x = 0; x < ww; ++x) {
    for (int y = 0; y < wh; ++y) f[y] = dt[static_cast<size_t>(y) * ww + x];
    DistanceTransform1D(f, wh, d, dt_v.data(), dt_z.data());
    for (int y = 0; y < wh; ++y) dt[static_cast<size_t>(y) * ww + x] = d[y];
  }
  for (int y = 0; y < wh; ++y) {
    float* row = &dt[static_cast<size_t>(y) * ww];
    std::copy(row, row + ww, f);
    DistanceTransform1D(f, ww, d, dt_v.data(), dt_z.data());
    for (int x = 0; x < ww; ++x) row[x] = static_cast<float>(std::sqrt(d[x]));
  }
}

inline double EnergyFrame::Distance(double x, double y, double cap, Eigen::Vector2d* grad) const {
  if (!has_silhouette) {
    if (grad) grad->setZero();
    return cap;
  }
  double lx = x - wx0, ly = y - wy0;
  // Outside the window the distance exceeds the cap: report cap + distance to the window.
  const double cx = std::clamp(lx, 0.0, static_cast<double>(ww - 1));
  const double cy = std::clamp(ly, 0.0, static_cast<double>(wh - 1));
  if (cx != lx || cy != ly) {
    const Eigen::Vector2d off(lx - cx, ly - cy);
    const double n = off.norm();
    if (grad) *grad = off / n;
    return cap + n;
  }
  const int x0 = std::min(static_cast<int>(lx), ww - 2 < 0 ? 0 : ww - 2);
  const int y0 = std::min(static_cast<int>(ly), wh - 2 < 0 ? 0 : wh - 2);
  const int x1 = std::min(x0 + 1, ww - 1), y1 = std::min(y0 + 1, wh - 1);
  const double fx = lx - x0, fy = ly - y0;
  auto at = [&](int xx, int yy) { return static_cast<double>(dt[static_cast<size_t>(yy) * ww + xx]); };
  const double v00 = at(x0, y0), v10 = at(x1, y0), v01 = at(x0, y1), v11 = at(x1, y1);
  if (grad) {
    (*grad)(0) = (1 - fy) * (v10 - v00) + fy * (v11 - v01);
    (*grad)(1) = (1 - fx) * (v01 - v00) + fx * (v11 - v10);
  }
  return (1 - fy) * ((1 - fx) * v00 + fx * v10) + fy * ((1 - fx) * v01 + fx * v11);
}

// The pose's model Gaussians in the world and in the image; clears the gradient buffers.
void Energy::Impl::PoseAndProject(const Dofs& dofs) {
  skeleton.Compute(dofs, &kin);
  PoseGaussians(model, kin, &world);
  const int n = static_cast<int>(world.size());
  visible = 0;
  for (int i = 0; i < n; ++i) {
    projected[i] = ProjectGaussian(*camera, world[i], model.kind);
    visible += projected[i].visible;
    d_proj[i] = ProjectionGradient();
    d_mean[i].setZero();
  }
}

// The model/image pairs within the pruning radius (E_sim and E_cov share them): for each
// visible model Gaussian i, the image Gaussians of the grid cells within the radius, with
// D_ij (times the part factor), its derivatives and both depth weights; image_sum[j] =
// sum_i w_ij D_ij and model_sum[i] = sum_j w'_ij D_ij.
void Energy::Impl::CollectPairs(bool do_sim, bool do_cov, bool want_grad) {
  const EnergyOptions& o = options;
  const EnergyFrame& fr = *frame;
  const bool use_parts = !image->part_probabilities.empty() && o.part_label_weight > 0;
  const double k2 = o.prune_sigmas * o.prune_sigmas;
  const double inv_r = 1.0 / o.depth_radius_m;
  const int n = static_cast<int>(world.size());
  for (int i = 0; i < n; ++i) {
    const ProjectedGaussian& p = projected[i];
    if (!p.visible) continue;
    const Eigen::Matrix2d& S = p.covariance_px2;
    const double a = S(0, 0), b = S(0, 1), c = S(1, 1);
    const double lmax = 0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b);
    const double det_s = a * c - b * b;
    if (!(det_s > 0)) continue;
    const int part_i = model.gaussians[i].part;
    const double reach = std::sqrt(k2 * (lmax + fr.grid.max_variance));
    int cx0, cx1, cy0, cy1;
    // The cells cx0..cx1 of a grid row hold consecutive items: one run per row (none when
    // the reach misses the grid).
    if (!fr.grid.Cells(p.mean_px, reach, &cx0, &cx1, &cy0, &cy1)) continue;
    const ModelCovariance cov{a, b, c, det_s};
    for (int cy = cy0; cy <= cy1; ++cy) {
    const int row = cy * fr.grid.w, begin = fr.grid.start[row + cx0], end = fr.grid.start[row + cx1 + 1];
    for (int idx = begin; idx < end; ++idx) {
      const EnergyFrame::Item& q = fr.grid_packed[idx];
      const double vj = q.variance_px2;
      const Eigen::Vector2d d = p.mean_px - q.mean_px;
      const double r2 = d.squaredNorm();
      if (r2 > k2 * (lmax + vj)) continue;
      const int j = fr.grid.items[idx];
      // Two-sided depth weight phi(|d_i - d_j| / r); one-sided phi(max(0, d_j - d_i) / r)
      // (a model Gaussian behind the observed surface may be occluded).
      const double xd = (p.depth_m - q.depth_m) * inv_r;
      double dphi = 0, dphic = 0;
      const double w = do_sim ? Wendland(std::abs(xd), &dphi) : 0.0;
      const double wc = do_cov ? (xd >= 0 ? 1.0 : Wendland(-xd, &dphic)) : 0.0;
      if (w <= 0 && wc <= 0) continue;
      double part_factor = 1.0;
      if (use_parts)
        part_factor = (1.0 - o.part_label_weight) + o.part_label_weight * image->part_probabilities[j][part_i];
      if (num_pairs == static_cast<int>(pairs.size())) pairs.resize(2 * pairs.size() + 256);
      Pair& pr = pairs[num_pairs];
      pr.i = i;
      pr.j = j;
      if (!PairOverlap(isotropic, cov, vj, d, r2, k2, part_factor, want_grad, &pr.d, &pr.d_mean, &pr.d_cov))
        continue;
      pr.w = w;
      pr.wc = wc;
      if (want_grad) {
        pr.dw = dphi * (xd >= 0 ? 1.0 : -1.0) * inv_r;
        pr.dwc = xd >= 0 ? 0.0 : -dphic * inv_r;
      }
      image_sum[j] += pr.w * pr.d;
      model_sum[i] += pr.wc * pr.d;
      ++num_pairs;
    }
    }
  }
}

// E_sim = sum_j clamp(image_sum[j], D_jj) / self_overlap.
double Energy::Impl::Similarity(bool want_grad) {
  const EnergyOptions& o = options;
  const std::vector<ImageGaussian>& img = image->gaussians;
  const int m = static_cast<int>(img.size());
  // Clamp min(x, D_jj), or the soft clamp D_jj (1 - exp(-x / D_jj)); image_slope[j] is
  // its derivative with respect to x.
  double sim = 0.0;
  image_slope.resize(m);
  for (int j = 0; j < m; ++j) {
    const double djj = M_PI * img[j].sigma_px * img[j].sigma_px;
    sim += Clamp(o.soft_clamp, image_sum[j], djj, &image_slope[j]);
  }
  const double norm = 1.0 / image->self_overlap;
  if (want_grad) {
    const double scale = o.similarity_weight * norm;
    for (int k = 0; k < num_pairs; ++k) {
      const Pair& pr = pairs[k];
      if (pr.w <= 0 || image_slope[pr.j] == 0.0) continue;
      const double s2 = scale * image_slope[pr.j];
      ProjectionGradient& g = d_proj[pr.i];
      g.mean += s2 * pr.w * pr.d_mean;
      AddCovarianceGradient(s2 * pr.w, pr, &g.covariance);
      g.depth += s2 * pr.d * pr.dw;
    }
  }
  return sim * norm;
}

// E_cov = mean over visible model Gaussians of min(sum_j w'_ij D_ij / D_ii, 1),
// D_ii = pi sqrt(|S_i|) (self-overlap of the projected model Gaussian).
double Energy::Impl::Coverage(bool want_grad) {
  const EnergyOptions& o = options;
  const int n = static_cast<int>(world.size());
  double cov = 0.0;
  for (int i = 0; i < n; ++i) {
    model_ratio[i] = 0.0;
    model_slope[i] = 0.0;
    if (!projected[i].visible) continue;
    const double dii = M_PI * std::sqrt(projected[i].covariance_px2.determinant());
    model_self[i] = dii;
    model_ratio[i] = model_sum[i] / dii;
    cov += Clamp(o.soft_clamp, model_ratio[i], 1.0, &model_slope[i]);
  }
  const double inv_vis = visible > 0 ? 1.0 / visible : 0.0;
  if (want_grad && visible > 0) {
    const double scale = o.coverage_weight * inv_vis;
    for (int k = 0; k < num_pairs; ++k) {
      const Pair& pr = pairs[k];
      if (pr.wc <= 0 || model_slope[pr.i] == 0.0) continue;
      const double s2 = scale * model_slope[pr.i] / model_self[pr.i];
      ProjectionGradient& g = d_proj[pr.i];
      g.mean += s2 * pr.wc * pr.d_mean;
      AddCovarianceGradient(s2 * pr.wc, pr, &g.covariance);
      g.depth += s2 * pr.d * pr.dwc;
    }
    for (int i = 0; i < n; ++i) {
      if (!projected[i].visible || model_slope[i] == 0.0 || model_ratio[i] <= 0.0) continue;
      // d(A / D_ii) / dS from D_ii: -(A / D_ii^2) * 0.5 D_ii S^-1 = -(ratio / 2) S^-1.
      d_proj[i].covariance -=
          scale * model_slope[i] * 0.5 * model_ratio[i] * projected[i].covariance_px2.inverse();
    }
  }
  return cov * inv_vis;
}

// E_emp = mean over visible model Gaussians of (min(D(mu_i), cap) / sigma_i)^2.
double Energy::Impl::EmptySpace(bool want_grad) {
  const EnergyOptions& o = options;
  const int n = static_cast<int>(world.size());
  double sum = 0.0;
  const double inv_n = visible > 0 ? 1.0 / visible : 0.0;
  for (int i = 0; i < n; ++i) {
    const ProjectedGaussian& p = projected[i];
    if (!p.visible) continue;
    Eigen::Vector2d dgrad = Eigen::Vector2d::Zero();
    double dist = Distance(p.mean_px.x(), p.mean_px.y(), want_grad ? &dgrad : nullptr);
    bool capped = false;
    if (dist >= o.empty_space_cap_px) {
      dist = o.empty_space_cap_px;
      capped = true;
    }
    if (dist <= 0) continue;
    const double x = dist / p.sigma_px;
    sum += x * x;
    if (want_grad) {
      const double s = -o.empty_space_weight * inv_n;
      ProjectionGradient& g = d_proj[i];
      if (!capped) g.mean += s * (2.0 * x / p.sigma_px) * dgrad;
      // sigma = sqrt(trace(S) / 2): d sigma / dS = I / (4 sigma).
      const double d_sigma = s * (-2.0 * x * x / p.sigma_px);
      g.covariance += d_sigma / (4.0 * p.sigma_px) * Eigen::Matrix2d::Identity();
    }
  }
  return sum * inv_n;
}

// d_proj (image terms) -> d_mean, d_cov (world means and covariances).
void Energy::Impl::BackpropagateProjections() {
  const int n = static_cast<int>(world.size());
  for (int i = 0; i < n; ++i) {
    d_cov[i].setZero();
    if (!projected[i].visible) continue;
    const ProjectionGradient& g = d_proj[i];
    if (g.mean.isZero(0) && g.covariance.isZero(0) && g.depth == 0) continue;
    BackpropagateProjection(*camera, world[i], model.kind, g, &d_mean[i], &d_cov[i]);
  }
}

// E_col over the pairs of Gaussians on different fingers; the gradient goes to d_mean, d_cov.
double Energy::Impl::Collision(bool want_grad) {
  const EnergyOptions& o = options;
  double sum = 0.0;
  for (const auto& [p, q] : collision_pairs) {
    // Collision radius of each Gaussian along the line joining the two means,
    // sigma(u) = sqrt(u^T S u) (the sigma itself for isotropic ones): an elongated finger
    // Gaussian reaches far along its bone but little towards the neighbouring finger.
    const Eigen::Vector3d d = world[p].mean - world[q].mean;
    const double r2 = d.squaredNorm();
    const double r = std::sqrt(r2);
    Eigen::Vector3d u = Eigen::Vector3d::UnitX();
    if (r > 1e-12) u = d / r;
    double sp = world[p].sigma, sq = world[q].sigma;
    Eigen::Vector3d Sp_u = Eigen::Vector3d::Zero(), Sq_u = Eigen::Vector3d::Zero();
    if (!isotropic) {
      Sp_u = world[p].covariance * u;
      Sq_u = world[q].covariance * u;
      sp = std::sqrt(std::max(u.dot(Sp_u), 1e-18));
      sq = std::sqrt(std::max(u.dot(Sq_u), 1e-18));
    }
    const double reach = o.collision_sigmas * (sp + sq);
    if (r2 >= reach * reach) continue;
    const double pen = (reach - r) / reach;  // penetration as a fraction of the reach
    sum += pen * pen;
    if (want_grad && r > 1e-12) {
      // pen = 1 - r / reach: d(-w_col pen^2) = -w_col 2 pen (-dr / reach + r dreach / reach^2).
      const double c = o.collision_weight * 2.0 * pen;
      const Eigen::Vector3d g = c / reach * u;  // through r
      d_mean[p] += g;
      d_mean[q] -= g;
      if (!isotropic) {
        // Through reach = k (sigma_p(u) + sigma_q(u)): d sigma(u)/d d = (I - u u^T) S u /
        // (r sigma), d sigma / d S = u u^T / (2 sigma).
        const double b = -c * r / (reach * reach) * o.collision_sigmas;
        const Eigen::Vector3d v = Sp_u / sp + Sq_u / sq;
        const Eigen::Vector3d d_reach_d_d = (v - u * u.dot(v)) / r;
        d_mean[p] += b * d_reach_d_d;
        d_mean[q] -= b * d_reach_d_d;
        const Eigen::Matrix3d uu = u * u.transpose();
        d_cov[p] += b / (2.0 * sp) * uu;
        d_cov[q] += b / (2.0 * sq) * uu;
      }
    }
  }
  return sum;
}

// d_mean, d_cov -> *gradient (overwritten) through the skeleton's Jacobians.
void Energy::Impl::GaussianGradientsToDofs(Dofs* gradient) const {
  const int n = static_cast<int>(world.size());
  gradient->setZero();
  Eigen::Matrix<double, 3, kNumDofs> J;
  for (int i = 0; i < n; ++i) {
    const bool has_mean = !d_mean[i].isZero(0);
    const bool has_cov = !isotropic && !d_cov[i].isZero(0);
    if (!has_mean && !has_cov) continue;
    const int bone = model.gaussians[i].bone;
    if (has_mean) {
      skeleton.PointJacobian(kin, bone, world[i].mean, &J);
      *gradient += J.transpose() * d_mean[i];
    }
    if (has_cov) {
      // d Sigma / d theta_k = [w_k] Sigma - Sigma [w_k]; trace(H (.)) = w_k . vee(Sigma H - H Sigma).
      const Eigen::Matrix3d M = world[i].covariance * d_cov[i] - d_cov[i] * world[i].covariance;
      const Eigen::Vector3d v(M(1, 2) - M(2, 1), M(2, 0) - M(0, 2), M(0, 1) - M(1, 0));
      for (int k : chain_dofs[bone]) (*gradient)[k] += kin.axis_world[k].dot(v);
    }
  }
}

// E_lim; subtracts w_lim dE_lim from *gradient when non-null.
double Energy::Impl::Limits(const Dofs& dofs, Dofs* gradient) const {
  Dofs g;
  const double limits = skeleton.LimitViolation(dofs, gradient ? &g : nullptr);
  if (gradient) *gradient -= options.limit_weight * g;
  return limits;
}

// E_cpl: DIP ~ kappa PIP.
double Energy::Impl::Coupling(const Dofs& dofs, Dofs* gradient) const {
  const EnergyOptions& o = options;
  double sum = 0.0;
  for (int f = 1; f < kNumFingers; ++f) {
    const int pip = FingerDof(f, 2), dip = FingerDof(f, 3);
    const double r = dofs[dip] - o.dip_pip_ratio * dofs[pip];
    sum += r * r;
    if (gradient) {
      (*gradient)[dip] -= o.coupling_weight * 2.0 * r;
      (*gradient)[pip] += o.coupling_weight * 2.0 * r * o.dip_pip_ratio;
    }
  }
  return sum;
}

// E_smo against `prediction`.
double Energy::Impl::Smoothness(const Dofs& dofs, const Dofs& prediction, Dofs* gradient) const {
  const EnergyOptions& o = options;
  const double it2 = 1.0 / (o.smoothness_translation_m * o.smoothness_translation_m);
  const double ir2 = 1.0 / (o.smoothness_rotation * o.smoothness_rotation);
  const double if2 = 1.0 / (o.smoothness_finger_rad * o.smoothness_finger_rad);
  const Eigen::Vector3d dt3 = dofs.head<3>() - prediction.head<3>();
  const Eigen::Matrix3d R = ExpSO3(dofs.segment<3>(3));
  const Eigen::Matrix3d predicted_rotation = ExpSO3(prediction.segment<3>(3));
  const double rot = (R - predicted_rotation).squaredNorm();
  double fing = 0.0;
  for (int k = 6; k < kNumDofs; ++k) fing += (dofs[k] - prediction[k]) * (dofs[k] - prediction[k]);
  if (gradient) {
    const double w = o.smoothness_weight;
    gradient->head<3>() -= w * 2.0 * it2 * dt3;
    // d/d delta |exp(delta) R - Rp|^2 = -2 vee-part of M = R Rp^T (see docs/tracking.md).
    const Eigen::Matrix3d M = R * predicted_rotation.transpose();
    const Eigen::Vector3d v(M(1, 2) - M(2, 1), M(2, 0) - M(0, 2), M(0, 1) - M(1, 0));
    gradient->segment<3>(3) -= w * ir2 * (-2.0) * v;
    for (int k = 6; k < kNumDofs; ++k) (*gradient)[k] -= w * 2.0 * if2 * (dofs[k] - prediction[k]);
  }
  return dt3.squaredNorm() * it2 + rot * ir2 + fing * if2;
}

// The assembly: pose and project, then the terms in the order their gradients flow (image
// terms, back through the projection, 3D terms, to the DOFs, then the DOF-space terms).
double Energy::Impl::Evaluate(const Dofs& dofs, const Dofs* prediction, Dofs* gradient, EnergyTerms* terms) {
  GH_CHECK(camera != nullptr && image != nullptr, "Energy::SetFrame was not called");
  const EnergyOptions& o = options;
  const bool want_grad = gradient != nullptr;
  PoseAndProject(dofs);
  EnergyTerms t;

  const int n = static_cast<int>(world.size());
  const int m = static_cast<int>(image->gaussians.size());
  GH_CHECK(image->part_probabilities.empty() || static_cast<int>(image->part_probabilities.size()) == m,
           "part probabilities do not match the image Gaussians");
  image_sum.assign(m, 0.0);
  model_sum.assign(n, 0.0);
  num_pairs = 0;
  const bool do_sim = o.similarity_weight > 0 && m > 0 && image->self_overlap > 0;
  const bool do_cov = o.coverage_weight > 0;
  if ((do_sim || do_cov) && m > 0) {
    CollectPairs(do_sim, do_cov, want_grad);
    t.pairs = num_pairs;
  }
  if (do_sim) t.similarity = Similarity(want_grad);
  if (do_cov) t.coverage = Coverage(want_grad);
  if (o.empty_space_weight > 0) t.empty_space = EmptySpace(want_grad);
  if (want_grad) BackpropagateProjections();
  const bool do_color = o.color.weight > 0 && !frame->color.views.empty();
  if (do_color) {
    energy_internal::ColorSums sums;
    t.color = color_terms.Evaluate(frame->color, model, o.color, o.prune_sigmas, o.soft_clamp, world, want_grad,
                                   o.color.weight, &d_mean, &d_cov, &sums);
    t.color_similarity = sums.similarity;
    t.color_coverage = sums.coverage;
    t.color_views = static_cast<int>(frame->color.views.size());
    t.color_pairs = sums.pairs;
  }
  if (o.collision_weight > 0) t.collision = Collision(want_grad);
  if (want_grad) GaussianGradientsToDofs(gradient);
  if (o.limit_weight > 0) t.limits = Limits(dofs, gradient);
  if (o.coupling_weight > 0) t.coupling = Coupling(dofs, gradient);
  if (o.smoothness_weight > 0 && prediction != nullptr) t.smoothness = Smoothness(dofs, *prediction, gradient);

  t.total = o.similarity_weight * t.similarity + o.coverage_weight * t.coverage - o.limit_weight * t.limits -
            o.collision_weight * t.collision - o.smoothness_weight * t.smoothness -
            o.empty_space_weight * t.empty_space - o.coupling_weight * t.coupling;
  if (do_color) t.total += o.color.weight * t.color;
  if (terms) *terms = t;
  return t.total;
}

Energy::Energy(const HandModel& model, const EnergyOptions& options) {
  std::string error;
  GH_CHECK(model.IsValid(&error), error);
  GH_CHECK(options.IsValid(&error), error);
  impl_ = std::make_unique<Impl>(model, options);
}
Energy::~Energy() = default;

const HandModel& Energy::model() const { return impl_->model; }
const Skeleton& Energy::skeleton() const { return impl_->skeleton; }
const EnergyOptions& Energy::options() const { return impl_->options; }
void Energy::set_options(const EnergyOptions& options) {
  std::string error;
  GH_CHECK(options.IsValid(&error), error);
  impl_->options = options;
}

void Energy::SetFrame(const Camera& camera, const ImageGaussians& image, const HandSegmentation& segmentation) {
  SetFrame(camera, image, segmentation, {});
}

void Energy::SetFrame(const Camera& camera, const ImageGaussians& image, const HandSegmentation& segmentation,
                      std::vector<ColorEnergyView> color_views) {
  Impl& m = *impl_;
  // The buffers are reused unless another energy still shares them.
  if (!m.frame || m.frame.use_count() > 1) m.frame = std::make_shared<EnergyFrame>();
  EnergyFrame& f = *m.frame;
  f.camera = camera;
  f.image = &image;
  f.cap_px = m.options.empty_space_cap_px;
  f.BuildDistanceTransform(segmentation);
  f.BuildGrid();
  f.color.Set(std::move(color_views), static_cast<int>(m.model.gaussians.size()));
  m.camera = &f.camera;
  m.image = f.image;
}

void Energy::ShareFrame(const Energy& source) {
  const Impl& from = *source.impl_;
  GH_CHECK(from.frame != nullptr, "ShareFrame: the source energy has no frame");
  GH_CHECK(from.frame->cap_px == impl_->options.empty_space_cap_px,
           "ShareFrame: the energies' empty_space_cap_px differ");
  impl_->frame = from.frame;
  impl_->camera = &from.frame->camera;
  impl_->image = from.frame->image;
}

const std::vector<ColorEnergyView>& Energy::color_views() const {
  static const std::vector<ColorEnergyView> kNone;
  return impl_->frame ? impl_->frame->color.views : kNone;
}

double Energy::SilhouetteDistance(double x, double y, Eigen::Vector2d* gradient) const {
  return impl_->Distance(x, y, gradient);
}

void Energy::LastProjection(std::vector<Eigen::Vector2d>* means_px, std::vector<double>* sigmas_px,
                            std::vector<double>* depths_m) const {
  means_px->clear();
  sigmas_px->clear();
  depths_m->clear();
  for (const ProjectedGaussian& p : impl_->projected) {
    if (!p.visible) continue;
    means_px->push_back(p.mean_px);
    sigmas_px->push_back(p.sigma_px);
    depths_m->push_back(p.depth_m);
  }
}

double Energy::Evaluate(const Dofs& dofs, const Dofs* prediction, Dofs* gradient, EnergyTerms* terms) {
  return impl_->Evaluate(dofs, prediction, gradient, terms);
}

}  // namespace gausshand
