#include "gausshand/projection/projection.h"

#include <random>

#include <gtest/gtest.h>

#include "gausshand/core/rotation.h"

namespace gausshand {
namespace {

Camera TestCamera(bool rotated) {
  Camera c;
  if (rotated) {
    c.world_from_camera.linear() = ExpSO3(Eigen::Vector3d(0.1, -0.2, 0.05));
    c.world_from_camera.translation() = Eigen::Vector3d(0.02, -0.01, 0.03);
  }
  return c;
}

WorldGaussian TestGaussian(bool iso) {
  WorldGaussian g;
  g.mean = Eigen::Vector3d(0.05, -0.03, 0.42);
  if (iso) {
    g.sigma = 0.011;
    g.covariance = g.sigma * g.sigma * Eigen::Matrix3d::Identity();
  } else {
    const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0.4, 0.9, -0.3));
    g.covariance = R * Eigen::Vector3d(0.008, 0.012, 0.025).cwiseAbs2().asDiagonal() * R.transpose();
  }
  return g;
}

TEST(Projection, IsotropicMatchesDesignFormula) {
  const Camera c = TestCamera(false);
  const WorldGaussian g = TestGaussian(true);
  const ProjectedGaussian p = ProjectGaussian(c, g, GaussianKind::kIsotropic);
  ASSERT_TRUE(p.visible);
  EXPECT_NEAR(p.mean_px.x(), c.fx * 0.05 / 0.42 + c.cx, 1e-12);
  EXPECT_NEAR(p.mean_px.y(), c.fy * -0.03 / 0.42 + c.cy, 1e-12);
  EXPECT_NEAR(p.sigma_px, std::sqrt(c.fx * c.fy) * 0.011 / 0.42, 1e-12);
  EXPECT_NEAR(p.depth_m, 0.42 - 0.011, 1e-12);
}

TEST(Projection, BehindCameraIsInvisible) {
  WorldGaussian g = TestGaussian(true);
  g.mean.z() = 0.01;
  EXPECT_FALSE(ProjectGaussian(TestCamera(false), g, GaussianKind::kIsotropic).visible);
}

// Scalar test function of the projected outputs with fixed random weights.
double Scalar(const ProjectedGaussian& p, const ProjectionGradient& w) {
  return w.mean.dot(p.mean_px) + (w.covariance.cwiseProduct(p.covariance_px2)).sum() + w.depth * p.depth_m;
}

void CheckBackprop(bool iso) {
  const Camera c = TestCamera(false);
  const GaussianKind kind = iso ? GaussianKind::kIsotropic : GaussianKind::kAnisotropic;
  const WorldGaussian g = TestGaussian(iso);
  ProjectionGradient w;
  w.mean = Eigen::Vector2d(0.3, -0.7);
  w.covariance << 0.2, 0.05, 0.05, -0.4;  // symmetric
  w.depth = 1.7;
  Eigen::Vector3d dm;
  Eigen::Matrix3d dS;
  BackpropagateProjection(c, g, kind, w, &dm, &dS);
  const double h = 1e-7;
  for (int k = 0; k < 3; ++k) {
    WorldGaussian a = g, b = g;
    a.mean[k] += h;
    b.mean[k] -= h;
    const double fd = (Scalar(ProjectGaussian(c, a, kind), w) - Scalar(ProjectGaussian(c, b, kind), w)) / (2 * h);
    EXPECT_NEAR(dm[k], fd, 1e-5 * (1 + std::abs(fd))) << "mean " << k;
  }
  if (iso) {
    EXPECT_TRUE(dS.isZero());
    return;
  }
  // Symmetric perturbations E_kl + E_lk: d = trace(H dS) = H_kl + H_lk (k != l), H_kk (k == l).
  const double hs = 1e-9;
  for (int k = 0; k < 3; ++k) {
    for (int l = k; l < 3; ++l) {
      WorldGaussian a = g, b = g;
      a.covariance(k, l) += hs;
      b.covariance(k, l) -= hs;
      if (k != l) {
        a.covariance(l, k) += hs;
        b.covariance(l, k) -= hs;
      }
      const double fd = (Scalar(ProjectGaussian(c, a, kind), w) - Scalar(ProjectGaussian(c, b, kind), w)) / (2 * hs);
      const double an = k == l ? dS(k, k) : dS(k, l) + dS(l, k);
      EXPECT_NEAR(an, fd, 1e-4 * (1 + std::abs(fd))) << "cov " << k << l;
    }
  }
}

TEST(Projection, IsotropicBackpropMatchesFiniteDifferences) { CheckBackprop(true); }
TEST(Projection, AnisotropicBackpropMatchesFiniteDifferences) { CheckBackprop(false); }

// The Gaussian is in the camera's own frame: the camera's pose in the world does not move
// its projection (the tracker's pose is in the depth camera's frame, docs/design.md).
TEST(Projection, CameraPoseIsNotApplied) {
  for (const bool iso : {true, false}) {
    const GaussianKind kind = iso ? GaussianKind::kIsotropic : GaussianKind::kAnisotropic;
    const WorldGaussian g = TestGaussian(iso);
    const ProjectedGaussian a = ProjectGaussian(TestCamera(false), g, kind);
    const ProjectedGaussian b = ProjectGaussian(TestCamera(true), g, kind);
    EXPECT_EQ(a.mean_px, b.mean_px);
    EXPECT_EQ(a.covariance_px2, b.covariance_px2);
    EXPECT_EQ(a.depth_m, b.depth_m);
  }
}

// The first-order projection against the moments of projected samples, in a colour camera
// placed elsewhere: the depth-frame Gaussian is moved by CameraFromDepth first.
TEST(Projection, AnisotropicAgreesWithSampling) {
  const Camera depth = TestCamera(false);
  Camera c = TestCamera(true);
  c.kind = CameraKind::kColor;
  const Eigen::Isometry3d camera_from_depth = CameraFromDepth(depth, c);
  const WorldGaussian g = TestGaussian(false);
  const ProjectedGaussian p = ProjectGaussian(c, MoveGaussian(camera_from_depth, g), GaussianKind::kAnisotropic);
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  const Eigen::Matrix3d L = g.covariance.llt().matrixL();
  const int n = 200000;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  for (int s = 0; s < n; ++s) {
    const Eigen::Vector3d x = g.mean + L * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    const Eigen::Vector3d xc = c.world_from_camera.inverse() * (depth.world_from_camera * x);
    const Eigen::Vector2d u = c.Project(xc);
    mean += u;
    second += u * u.transpose();
  }
  mean /= n;
  const Eigen::Matrix2d cov = second / n - mean * mean.transpose();
  EXPECT_LT((mean - p.mean_px).norm(), 0.05 * p.sigma_px);
  EXPECT_LT((cov - p.covariance_px2).norm(), 0.06 * p.covariance_px2.norm());
}

}  // namespace
}  // namespace gausshand
