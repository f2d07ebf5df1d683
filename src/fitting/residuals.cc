// One frame's residuals for a posed model (FrameResiduals).
#include <algorithm>
#include <cmath>

#include "fitting/fitting_internal.h"

namespace gausshand {
namespace {

// The model's surface tip of finger f: over the Gaussians on its distal bone, the farthest
// point along base -> tip (TipAndBase) of their spheres of `sigmas` standard deviations,
// in the camera frame.
Eigen::Vector3d ModelSurfaceTip(const std::vector<WorldGaussian>& g,
                                const std::vector<double>& radius, const Eigen::Vector3d& distal,
                                const Eigen::Vector3d& tip, int f, double sigmas) {
  const Eigen::Vector3d u = (tip - distal).normalized();
  Eigen::Vector3d best = tip;
  double best_s = -1e9;
  for (size_t i = 0; i < g.size(); ++i) {
    if (g[i].bone != DistalBone(f)) continue;
    const Eigen::Vector3d q = g[i].mean + sigmas * radius[i] * u;
    const double s = u.dot(q - distal);
    if (s > best_s) best_s = s, best = q;
  }
  return best;
}

// How far a model surface point q (camera frame; `front_z` its depth) lies in observed free
// space: over a non-hand pixel, the distance to the silhouette (metres at q's depth); over
// the hand (`with_depth_gap`), the depth by which it is in front of the observed surface.
// Bilinear, so smooth in q; 0 off the image (no evidence either way: a penalty would shrink
// the hand).
double FreeSpaceDistance(const PointFrame& pf, const Eigen::Vector3d& q, double front_z,
                         bool with_depth_gap = true) {
  const Eigen::Vector2d px = pf.camera.Project(q);  // pixel centres at integer coordinates
  const int x0 = static_cast<int>(std::floor(px.x())), y0 = static_cast<int>(std::floor(px.y()));
  if (!pf.mask.Contains(x0, y0) || !pf.mask.Contains(x0 + 1, y0 + 1)) return 0.0;
  const double fx = px.x() - x0, fy = px.y() - y0;
  double dist = 0, depth = 0, wsum = 0;
  for (int k = 0; k < 4; ++k) {
    const int x = x0 + (k & 1), y = y0 + (k >> 1);
    const double w = ((k & 1) ? fx : 1 - fx) * ((k >> 1) ? fy : 1 - fy);
    dist += w * pf.distance_px.at(x, y);
    if (pf.mask.at(x, y) && pf.depth.at(x, y) > 0) {
      depth += w * pf.depth.at(x, y);
      wsum += w;
    }
  }
  double e = std::max(0.0, dist) * q.z() / pf.camera.fx;
  if (wsum > 0 && with_depth_gap) e += wsum * std::max(0.0, depth / wsum - front_z);
  return e;
}


// Template surface (FitOptions::surface_mesh): each point's distance to its triangle (plane,
// plus the offset beyond its border), and the visible vertices beyond the silhouette (the
// correspondences of the last refresh). Sizes *r for the frame; returns where the
// fingertip residuals start.
size_t SurfaceResiduals(const HandModel& model, const PoseKinematics& kin, const PointFrame& pf,
                        const FitOptions& o, Eigen::VectorXd* r) {
  const size_t np = pf.points.size();
  const size_t nv = pf.num_visible;
  r->resize(np + nv + kNumFingers + kNumCurlResiduals + kNumDofs);
  std::vector<Eigen::Vector3d> x;
  PoseSurfaceVertices(*pf.surface, model, kin, pf.posed, &x, nullptr);
  const double wp = 1.0 / std::sqrt(double(std::max<size_t>(np, 1)));
  for (size_t k = 0; k < np; ++k) {
    double d = 0;
    if (k < pf.point_triangle.size() && pf.point_triangle[k][0] >= 0) {
      const auto& v = pf.point_triangle[k];
      const Eigen::Vector3d& b = pf.point_barycentric[k];
      const Eigen::Vector3d foot = b[0] * x[v[0]] + b[1] * x[v[1]] + b[2] * x[v[2]];
      const Eigen::Vector3d normal = (x[v[1]] - x[v[0]]).cross(x[v[2]] - x[v[0]]).normalized();
      // The distance to the triangle's plane (the skin may slide under the point), plus
      // how far the point lies beyond the triangle's border, less a tolerance: data past
      // the end of a too short or curled finger must not hide in the plane's extension.
      if (normal.allFinite()) {
        d = normal.dot(pf.points[k] - foot);
        const double beyond = (pf.points[k] - foot - d * normal).norm();
        const double excess = std::max(0.0, beyond - o.surface_border_tolerance_m);
        d = std::copysign(std::sqrt(d * d + excess * excess), d);
      }
    }
    (*r)[k] = wp * Robust(d, o.robust_scale_m);
  }
  // Silhouette only: the depth gap of a vertex near a finger's rim, where the depth rises
  // steeply towards the edge, is overestimated by the bilinear depth (a convex function
  // interpolated linearly), so every rim vertex paid for lying on the skin and the fit
  // shrank the hand (control: scale 0.980 with the gap, 0.991 without, started at 1); the
  // data term already holds the skin to the observed depth.
  const double wm = std::sqrt(o.model_to_data_weight / double(std::max<size_t>(nv, 1)));
  for (size_t j = 0; j < nv; ++j)
    (*r)[np + j] = wm * Robust(FreeSpaceDistance(pf, x[j], x[j].z(), false), o.robust_scale_m);
  return np + nv;
}

// The model's Gaussians: each point's distance to the nearest 1-sigma surface, and samples
// of the Gaussians' surfaces in observed free space. Sizes *r for the frame; returns where
// the fingertip residuals start.
size_t GaussianResiduals(const std::vector<WorldGaussian>& g, const std::vector<double>& radius,
                         const PointFrame& pf, const FitOptions& o, Eigen::VectorXd* r) {
  const size_t np = pf.points.size(), ng = g.size();
  r->resize(np + ng * (1 + std::max(0, o.silhouette_samples)) + kNumFingers + kNumCurlResiduals +
            kNumDofs);
  std::vector<Eigen::Matrix3d> information(ng);
  for (size_t i = 0; i < ng; ++i)
    if (!(g[i].sigma > 0)) information[i] = g[i].covariance.inverse();
  const double wp = 1.0 / std::sqrt(double(std::max<size_t>(np, 1)));
  for (size_t k = 0; k < np; ++k) {
    double best = 1e9;
    for (size_t i = 0; i < ng; ++i)
      best = std::min(best, SurfaceDistance(g[i], radius[i], information[i], pf.points[k]));
    (*r)[k] = wp * Robust(best, o.robust_scale_m);
  }
  // Model -> data: samples of each Gaussian's visible 1-sigma sphere (its front point and
  // `silhouette_samples` points on its outline as seen from the camera) that land where the
  // camera sees free space: over non-hand pixels (distance to the silhouette) or in front of
  // the observed surface (depth gap). Outline samples make a too long or too thick model
  // cost as much as a too short one (whose data points are left unexplained).
  const int ns = 1 + std::max(0, o.silhouette_samples);
  const double wm = std::sqrt(o.model_to_data_weight / double(std::max<size_t>(ng * ns, 1)));
  for (size_t i = 0; i < ng; ++i) {
    const Eigen::Vector3d& m = g[i].mean;
    // Anisotropic: the outline of the ellipsoid seen along the optical axis (the 2x2 x-y
    // block's ellipse, at the conditional depth) and its front-most point; for a sphere
    // both reduce to the isotropic samples.
    Eigen::Matrix2d outline = radius[i] * Eigen::Matrix2d::Identity();
    Eigen::Vector2d depth_slope = Eigen::Vector2d::Zero();
    double half_depth = radius[i];
    if (!(g[i].sigma > 0)) {
      const Eigen::Matrix3d& c = g[i].covariance;
      const Eigen::Matrix2d cxy = c.topLeftCorner<2, 2>();
      outline = cxy.llt().matrixL();
      depth_slope = cxy.inverse() * c.block<2, 1>(0, 2);
      half_depth = std::sqrt(c(2, 2));
    }
    for (int k = 0; k < ns; ++k) {
      double e = 0;
      if (m.z() > 0.05) {
        Eigen::Vector3d q = m;
        double front = m.z() - half_depth;
        if (k > 0) {
          const double t = 2.0 * M_PI * (k - 1) / (ns - 1);
          const Eigen::Vector2d dxy = outline * Eigen::Vector2d(std::cos(t), std::sin(t));
          q += Eigen::Vector3d(dxy.x(), dxy.y(), depth_slope.dot(dxy));
          front = q.z();
        }
        e = FreeSpaceDistance(pf, q, front);
      }
      (*r)[np + i * ns + k] = wm * Robust(e, o.robust_scale_m);
    }
  }
  return np + ng * ns;
}

// Fingertips: the model tip's offset from the data tip along the projected base -> tip
// (metres at the tip's depth); positive when the model's finger is too long.
void TipResiduals(const Skeleton& skeleton, const PoseKinematics& kin,
                  const std::vector<WorldGaussian>& g, const std::vector<double>& radius,
                  const PointFrame& pf, const FitOptions& o, size_t tip0, Eigen::VectorXd* r) {
  const double wt = std::sqrt(o.tip_weight / kNumFingers);
  for (int f = 0; f < kNumFingers; ++f) {
    double e = 0;
    if (pf.tip_valid[f]) {
      Eigen::Vector3d tip, distal;
      TipAndBase(skeleton.definition(), kin, f, &tip, &distal);
      const Eigen::Vector3d surface_tip =
          ModelSurfaceTip(g, radius, distal, tip, f, o.tip_surface_sigmas[f]);
      const Eigen::Vector2d pd = pf.camera.Project(distal), pt = pf.camera.Project(surface_tip);
      const Eigen::Vector2d dir = (pt - pd).normalized();
      if (surface_tip.z() > 0.05 && dir.allFinite())
        e = (pt - pf.tip_target_px[f]).dot(dir) * surface_tip.z() / pf.camera.fx;
    }
    (*r)[tip0 + f] = wt * Robust(e, o.robust_scale_m);
  }
}

// The pose's own residuals, at the end of *r: joint limits and the curl prior.
void PoseResiduals(const Skeleton& skeleton, const Dofs& dofs, const FitOptions& o,
                   Eigen::VectorXd* r) {
  // Joint limits as soft residuals (clamping would break the Gauss-Newton model).
  const DofLimits& lim = skeleton.definition().limits;
  const double wl = std::sqrt(o.limit_weight);
  for (int k = 0; k < kNumDofs; ++k) {
    double v = 0;
    if (k >= 6) v = std::max(0.0, lim.lower[k] - dofs[k]) + std::max(0.0, dofs[k] - lim.upper[k]);
    (*r)[r->size() - kNumDofs + k] = wl * v;
  }
  // Curl prior on the PIP and DIP flexion of the four fingers (DOFs from 10: mcp flexion,
  // abduction, pip, dip), robust: it straightens a finger that is nearly straight and hardly
  // pulls on one the data show flexed.
  const double wu = std::sqrt(o.curl_prior_weight), tau = o.curl_prior_scale_rad;
  const size_t c0 = r->size() - kNumDofs - kNumCurlResiduals;
  for (int f = 0; f < 4; ++f) {
    const int pip = FingerDof(f + 1, 2), dip = FingerDof(f + 1, 3);
    (*r)[c0 + 2 * f] = wu * (tau > 0 ? Robust(dofs[pip], tau) : dofs[pip]);
    (*r)[c0 + 2 * f + 1] = wu * (tau > 0 ? Robust(dofs[dip], tau) : dofs[dip]);
  }
}

}  // namespace

double SurfaceDistance(const WorldGaussian& g, double radius, const Eigen::Matrix3d& information,
                       const Eigen::Vector3d& x) {
  const Eigen::Vector3d q = x - g.mean;
  if (g.sigma > 0) return q.norm() - radius;
  const double m = std::sqrt(q.dot(information * q));
  if (m < 1e-9) return -radius;
  return q.norm() * (1.0 - 1.0 / m);
}

// Residuals of one frame for a posed model (fitting_internal.h): data -> model,
// model -> data, fingertips, then the pose's limits and curl prior.
void FrameResiduals(const HandModel& model, const Skeleton& skeleton, const Dofs& dofs,
                    const PointFrame& pf, const FitOptions& o, std::vector<WorldGaussian>* work,
                    Eigen::VectorXd* r) {
  PoseKinematics kin;
  skeleton.Compute(dofs, &kin);
  PoseGaussians(model, kin, work);
  const std::vector<WorldGaussian>& g = *work;
  std::vector<double> radius(g.size());
  for (size_t i = 0; i < g.size(); ++i)
    radius[i] = g[i].sigma > 0 ? g[i].sigma : std::sqrt(g[i].covariance.trace() / 3.0);
  const size_t tip0 = pf.surface != nullptr ? SurfaceResiduals(model, kin, pf, o, r)
                                            : GaussianResiduals(g, radius, pf, o, r);
  TipResiduals(skeleton, kin, g, radius, pf, o, tip0, r);
  PoseResiduals(skeleton, dofs, o, r);
}

}  // namespace gausshand
