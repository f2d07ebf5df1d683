// Internal to the energy module: what the depth terms (energy.cc) and the colour terms
// (color_energy.cc) share: the Wendland weight, the 2D overlap D_ij of a projected model
// Gaussian with an isotropic image Gaussian and its derivatives, and the uniform grid over
// image Gaussians that finds the pairs within the pruning radius.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

namespace gausshand::energy_internal {

// Wendland phi(x) = (1 - x)^4 (4x + 1) and its derivative -20 x (1 - x)^3, for x >= 0.
inline double Wendland(double x, double* derivative) {
  if (x >= 1.0) {
    *derivative = 0.0;
    return 0.0;
  }
  const double a = 1.0 - x, a3 = a * a * a;
  *derivative = -20.0 * x * a3;
  return a3 * a * (4.0 * x + 1.0);
}

// The clamp of E_sim and E_cov at `cap`: soft, cap (1 - exp(-x / cap)), or min(x, cap); its
// derivative with respect to x in *slope.
inline double Clamp(bool soft, double x, double cap, double* slope) {
  if (soft) {
    const double e = std::exp(-x / cap);
    *slope = e;
    return cap * (1.0 - e);
  }
  *slope = x < cap ? 1.0 : 0.0;
  return std::min(x, cap);
}

// A projected model Gaussian's 2D covariance S = [a b; b c] with det_s = |S| > 0, as the
// pair search reads it.
struct ModelCovariance {
  double a, b, c, det_s;
};

// D_ij = factor 2 pi sqrt(|S_i| |S_j| / |S_i + S_j|) exp(-1/2 d^T (S_i + S_j)^-1 d) of a model
// Gaussian (S_i = `s`) and an isotropic image Gaussian (S_j = vj I) at d = mu_i - mu_j
// (r2 = |d|^2); false (pair skipped) when an anisotropic pair's Mahalanobis distance
// exceeds sqrt(k2). With `want_grad`, *d_mean = dD/d(mu_i) and *d_cov = dD/d(S_i); for
// isotropic models dD/dS_i is g I and only (*d_cov)(0, 0) = g is set.
inline bool PairOverlap(bool isotropic, const ModelCovariance& s, double vj, const Eigen::Vector2d& d, double r2,
                        double k2, double factor, bool want_grad, double* D, Eigen::Vector2d* d_mean,
                        Eigen::Matrix2d* d_cov) {
  const double a = s.a, b = s.b, c = s.c, det_s = s.det_s;
  if (isotropic) {
    // S = v_i I: D = 2 pi v_i v_j / V exp(-r2 / (2 V)), V = v_i + v_j.
    const double vi = a, V = vi + vj, iV = 1.0 / V;
    *D = factor * 2.0 * M_PI * vi * vj * iV * std::exp(-0.5 * r2 * iV);
    if (want_grad) {
      *d_mean = -*D * iV * d;
      (*d_cov)(0, 0) = *D * 0.5 * (1.0 / vi - iV + 0.5 * r2 * iV * iV);
    }
    return true;
  }
  const double A00 = a + vj, A11 = c + vj, A01 = b;
  const double inv_det = 1.0 / (A00 * A11 - A01 * A01);
  Eigen::Matrix2d Ainv;
  Ainv << A11 * inv_det, -A01 * inv_det, -A01 * inv_det, A00 * inv_det;
  const Eigen::Vector2d Ad = Ainv * d;
  const double qf = d.dot(Ad);
  if (qf > k2) return false;
  *D = factor * 2.0 * M_PI * std::sqrt(det_s * vj * vj * inv_det) * std::exp(-0.5 * qf);
  if (want_grad) {
    *d_mean = -*D * Ad;
    Eigen::Matrix2d Sinv;
    Sinv << c / det_s, -b / det_s, -b / det_s, a / det_s;
    *d_cov = *D * 0.5 * (Sinv - Ainv + Ad * Ad.transpose());
  }
  return true;
}

// *covariance += scale * dD/dS_i of a pair as PairOverlap stored it (isotropic: g of g I).
inline void AddOverlapCovariance(bool isotropic, double scale, const Eigen::Matrix2d& d_cov,
                                 Eigen::Matrix2d* covariance) {
  if (isotropic) {
    const double g = scale * d_cov(0, 0);
    (*covariance)(0, 0) += g;
    (*covariance)(1, 1) += g;
  } else {
    *covariance += scale * d_cov;
  }
}

// Uniform grid over image Gaussians' means (CSR: the items of cell c are
// items[start[c] .. start[c + 1]), in row-major cell order, so the cells cx0..cx1 of one
// row hold consecutive items).
struct PairGrid {
  static constexpr double kCellPx = 8.0;
  double x0 = 0, y0 = 0, max_variance = 0;
  int w = 0, h = 0;
  std::vector<int> start, items, cell, fill;

  // G has mean_px (Eigen::Vector2d) and sigma_px (ImageGaussian, ColorImageGaussian).
  template <class G>
  void Build(const std::vector<G>& gaussians) {
    const int m = static_cast<int>(gaussians.size());
    w = h = 0;
    start.assign(1, 0);
    items.clear();
    if (m == 0) return;
    double ax = 1e18, ay = 1e18, bx = -1e18, by = -1e18;
    max_variance = 0;
    for (const G& q : gaussians) {
      ax = std::min(ax, q.mean_px.x());
      ay = std::min(ay, q.mean_px.y());
      bx = std::max(bx, q.mean_px.x());
      by = std::max(by, q.mean_px.y());
      max_variance = std::max(max_variance, q.sigma_px * q.sigma_px);
    }
    x0 = ax;
    y0 = ay;
    w = static_cast<int>((bx - ax) / kCellPx) + 1;
    h = static_cast<int>((by - ay) / kCellPx) + 1;
    start.assign(static_cast<size_t>(w) * h + 1, 0);
    cell.resize(m);
    for (int j = 0; j < m; ++j) {
      const int cx = std::min(w - 1, static_cast<int>((gaussians[j].mean_px.x() - ax) / kCellPx));
      const int cy = std::min(h - 1, static_cast<int>((gaussians[j].mean_px.y() - ay) / kCellPx));
      cell[j] = cy * w + cx;
      ++start[cell[j] + 1];
    }
    for (size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    items.resize(m);
    fill.assign(start.begin(), start.end() - 1);
    for (int j = 0; j < m; ++j) items[fill[cell[j]]++] = j;
  }

  // The cells within `reach` pixels of `mean`: columns *cx0..*cx1, rows *cy0..*cy1; false
  // when the reach misses the grid's columns.
  bool Cells(const Eigen::Vector2d& mean, double reach, int* cx0, int* cx1, int* cy0, int* cy1) const {
    *cx0 = std::max(0, static_cast<int>(std::floor((mean.x() - reach - x0) / kCellPx)));
    *cy0 = std::max(0, static_cast<int>(std::floor((mean.y() - reach - y0) / kCellPx)));
    *cx1 = std::min(w - 1, static_cast<int>(std::floor((mean.x() + reach - x0) / kCellPx)));
    *cy1 = std::min(h - 1, static_cast<int>(std::floor((mean.y() + reach - y0) / kCellPx)));
    return *cx0 <= *cx1;
  }
};

}  // namespace gausshand::energy_internal
