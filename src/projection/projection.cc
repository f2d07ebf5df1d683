#include "gausshand/projection/projection.h"

#include <cmath>

#include "gausshand/core/status.h"

namespace gausshand {
namespace {

bool IsIdentity(const Eigen::Isometry3d& T) { return T.matrix().isIdentity(0.0); }

// Camera-frame mean (and rotation camera_from_world when not the identity).
Eigen::Vector3d ToCamera(const Camera& camera, const Eigen::Vector3d& x, bool* identity,
                         Eigen::Matrix3d* camera_from_world_rotation) {
  *identity = IsIdentity(camera.world_from_camera);
  if (*identity) return x;
  *camera_from_world_rotation = camera.world_from_camera.linear().transpose();
  return *camera_from_world_rotation * (x - camera.world_from_camera.translation());
}

Eigen::Matrix<double, 2, 3> ProjectionJacobian(const Camera& camera, const Eigen::Vector3d& m) {
  const double iz = 1.0 / m.z();
  Eigen::Matrix<double, 2, 3> J;
  J << camera.fx * iz, 0, -camera.fx * m.x() * iz * iz, 0, camera.fy * iz, -camera.fy * m.y() * iz * iz;
  return J;
}

}  // namespace

ProjectedGaussian ProjectGaussian(const Camera& camera, const WorldGaussian& g, GaussianKind kind) {
  ProjectedGaussian p;
  bool identity;
  Eigen::Matrix3d Rcw;
  const Eigen::Vector3d m = ToCamera(camera, g.mean, &identity, &Rcw);
  if (!(m.z() >= kMinProjectionDepthM)) return p;
  p.visible = true;
  const double iz = 1.0 / m.z();
  p.mean_px = Eigen::Vector2d(camera.fx * m.x() * iz + camera.cx, camera.fy * m.y() * iz + camera.cy);
  if (kind == GaussianKind::kIsotropic) {
    const double f = std::sqrt(camera.fx * camera.fy);
    p.sigma_px = f * g.sigma * iz;
    p.covariance_px2 = p.sigma_px * p.sigma_px * Eigen::Matrix2d::Identity();
    p.depth_m = m.z() - g.sigma;
  } else {
    const Eigen::Matrix3d Sc = identity ? g.covariance : Eigen::Matrix3d(Rcw * g.covariance * Rcw.transpose());
    const Eigen::Matrix<double, 2, 3> J = ProjectionJacobian(camera, m);
    p.covariance_px2 = J * Sc * J.transpose();
    p.sigma_px = std::sqrt(0.5 * p.covariance_px2.trace());
    p.depth_m = m.z() - std::sqrt(std::max(Sc(2, 2), 0.0));
  }
  return p;
}

void BackpropagateProjection(const Camera& camera, const WorldGaussian& g, GaussianKind kind,
                             const ProjectionGradient& up, Eigen::Vector3d* d_mean,
                             Eigen::Matrix3d* d_covariance) {
  GH_CHECK(d_mean != nullptr && d_covariance != nullptr, "outputs are null");
  bool identity;
  Eigen::Matrix3d Rcw;
  const Eigen::Vector3d m = ToCamera(camera, g.mean, &identity, &Rcw);
  GH_CHECK(m.z() >= kMinProjectionDepthM, "backpropagation through an invisible Gaussian");
  const double iz = 1.0 / m.z(), iz2 = iz * iz;
  const Eigen::Matrix<double, 2, 3> J = ProjectionJacobian(camera, m);
  Eigen::Vector3d dm = J.transpose() * up.mean;
  dm.z() += up.depth;
  Eigen::Matrix3d dS = Eigen::Matrix3d::Zero();
  if (kind == GaussianKind::kIsotropic) {
    const double f = std::sqrt(camera.fx * camera.fy);
    const double sigma2d = f * g.sigma * iz;
    const double d_sigma2d = 2.0 * sigma2d * up.covariance.trace();
    dm.z() += d_sigma2d * (-f * g.sigma * iz2);
  } else {
    const Eigen::Matrix3d Sc = identity ? g.covariance : Eigen::Matrix3d(Rcw * g.covariance * Rcw.transpose());
    const Eigen::Matrix2d& G = up.covariance;
    dS = J.transpose() * G * J;
    const double szz = std::sqrt(std::max(Sc(2, 2), 1e-18));
    dS(2, 2) += -up.depth / (2.0 * szz);
    // Through J's dependence on the mean: d/dm_k = 2 tr(G dJ_k Sc J^T).
    const Eigen::Matrix<double, 3, 2> B = Sc * J.transpose() * G;  // so tr(G dJ Sc J^T) = tr(dJ B)
    Eigen::Matrix<double, 2, 3> dJ;
    dJ << 0, 0, -camera.fx * iz2, 0, 0, 0;
    dm.x() += 2.0 * (dJ * B).trace();
    dJ << 0, 0, 0, 0, 0, -camera.fy * iz2;
    dm.y() += 2.0 * (dJ * B).trace();
    dJ << -camera.fx * iz2, 0, 2 * camera.fx * m.x() * iz2 * iz, 0, -camera.fy * iz2,
        2 * camera.fy * m.y() * iz2 * iz;
    dm.z() += 2.0 * (dJ * B).trace();
  }
  if (identity) {
    *d_mean = dm;
    *d_covariance = dS;
  } else {
    *d_mean = Rcw.transpose() * dm;
    *d_covariance = Rcw.transpose() * dS * Rcw;
  }
}

}  // namespace gausshand
