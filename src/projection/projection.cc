#include "gausshand/projection/projection.h"

#include <cmath>

#include "gausshand/core/status.h"

namespace gausshand {
namespace {

Eigen::Matrix<double, 2, 3> ProjectionJacobian(const Camera& camera, const Eigen::Vector3d& m) {
  const double iz = 1.0 / m.z();
  Eigen::Matrix<double, 2, 3> J;
  J << camera.fx * iz, 0, -camera.fx * m.x() * iz * iz, 0, camera.fy * iz, -camera.fy * m.y() * iz * iz;
  return J;
}

}  // namespace

ProjectedGaussian ProjectGaussian(const Camera& camera, const WorldGaussian& g, GaussianKind kind) {
  ProjectedGaussian p;
  const Eigen::Vector3d& m = g.mean;  // in the camera's frame (no world_from_camera)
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
    const Eigen::Matrix3d& Sc = g.covariance;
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
  const Eigen::Vector3d& m = g.mean;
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
    const Eigen::Matrix3d& Sc = g.covariance;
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
  *d_mean = dm;
  *d_covariance = dS;
}

WorldGaussian MoveGaussian(const Eigen::Isometry3d& b_from_a, const WorldGaussian& g_in_a) {
  WorldGaussian g = g_in_a;
  g.mean = b_from_a * g_in_a.mean;
  g.covariance = b_from_a.linear() * g_in_a.covariance * b_from_a.linear().transpose();
  return g;
}

void BackpropagateMove(const Eigen::Isometry3d& b_from_a, const Eigen::Vector3d& d_mean_b,
                       const Eigen::Matrix3d& d_covariance_b, Eigen::Vector3d* d_mean_a,
                       Eigen::Matrix3d* d_covariance_a) {
  GH_CHECK(d_mean_a != nullptr && d_covariance_a != nullptr, "outputs are null");
  const Eigen::Matrix3d& R = b_from_a.linear();
  *d_mean_a = R.transpose() * d_mean_b;
  *d_covariance_a = R.transpose() * d_covariance_b * R;
}

}  // namespace gausshand
