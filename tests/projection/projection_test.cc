#include "gausshand/projection/projection.h"

#include <cstdio>
#include <random>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include "gausshand/core/rotation.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/skeleton.h"
#include "gausshand/synth/synthesizer.h"
#include "support/facing_rotation.h"
#include "support/test_paths.h"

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

// dS (symmetric gradient) against central differences of f in symmetric perturbations
// E_kl + E_lk of g's covariance: d = trace(H dS) = H_kl + H_lk (k != l), H_kk (k == l).
template <class F>
void CheckCovarianceGradient(const WorldGaussian& g, const Eigen::Matrix3d& dS, const F& f) {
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
      const double fd = (f(a) - f(b)) / (2 * hs);
      const double an = k == l ? dS(k, k) : dS(k, l) + dS(l, k);
      EXPECT_NEAR(an, fd, 1e-4 * (1 + std::abs(fd))) << "cov " << k << l;
    }
  }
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
  CheckCovarianceGradient(g, dS, [&](const WorldGaussian& x) { return Scalar(ProjectGaussian(c, x, kind), w); });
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

// The chain into a colour view: ProjectGaussian(colour, MoveGaussian(T, g)) differentiated
// with respect to the depth-frame mean and covariance by BackpropagateProjection and then
// BackpropagateMove, in a camera rotated and translated with respect to the depth camera.
TEST(Projection, MoveBackpropMatchesFiniteDifferences) {
  const Camera depth = TestCamera(false);
  Camera colour = TestCamera(true);
  colour.kind = CameraKind::kColor;
  const Eigen::Isometry3d T = CameraFromDepth(depth, colour);
  ASSERT_GT((T.linear() - Eigen::Matrix3d::Identity()).norm(), 0.1);
  ASSERT_GT(T.translation().norm(), 0.01);
  for (const bool iso : {true, false}) {
    const GaussianKind kind = iso ? GaussianKind::kIsotropic : GaussianKind::kAnisotropic;
    const WorldGaussian g = TestGaussian(iso);
    ProjectionGradient w;
    w.mean = Eigen::Vector2d(-0.4, 0.9);
    w.covariance << 0.3, -0.1, -0.1, 0.25;
    w.depth = -2.1;
    Eigen::Vector3d dm_view, dm;
    Eigen::Matrix3d dS_view, dS;
    BackpropagateProjection(colour, MoveGaussian(T, g), kind, w, &dm_view, &dS_view);
    BackpropagateMove(T, dm_view, dS_view, &dm, &dS);
    auto f = [&](const WorldGaussian& x) { return Scalar(ProjectGaussian(colour, MoveGaussian(T, x), kind), w); };
    const double h = 1e-7;
    for (int k = 0; k < 3; ++k) {
      WorldGaussian a = g, b = g;
      a.mean[k] += h;
      b.mean[k] -= h;
      const double fd = (f(a) - f(b)) / (2 * h);
      EXPECT_NEAR(dm[k], fd, 1e-5 * (1 + std::abs(fd))) << (iso ? "iso" : "aniso") << " mean " << k;
    }
    if (!iso) CheckCovarianceGradient(g, dS, f);
  }
}

// Gauss-Hermite nodes and weights for the standard normal (Golub-Welsch: the eigenvalues of
// the Jacobi matrix of the probabilists' Hermite polynomials, weights from the first
// components of the eigenvectors).
void GaussHermite(int n, std::vector<double>* nodes, std::vector<double>* weights) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) J(k, k - 1) = J(k - 1, k) = std::sqrt(static_cast<double>(k));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
  nodes->resize(n);
  weights->resize(n);
  for (int k = 0; k < n; ++k) {
    (*nodes)[k] = es.eigenvalues()[k];
    (*weights)[k] = es.eigenvectors()(0, k) * es.eigenvectors()(0, k);
  }
}

// The first-order (EWA) projection of the shipped SAG model's Gaussians against the exact
// moments of the projected Gaussian (mean and covariance of the pinhole image of the 3D
// normal, by a 16^3-node Gauss-Hermite rule: a deterministic sampled projection), in the five
// colour cameras of `synth --cameras 5` (ColorCameraRing, the ring's radius set to each
// distance 0.3 .. 0.8 m around the hand), hand facing the depth camera, fingers slightly
// flexed. Errors relative to the exact 2D size: |du| / sigma and |dC|_F / |C|_F. The figures
// are printed (docs/multiview.md, "Projection of the SAG model into colour views").
TEST(Projection, FirstOrderErrorOverTheSagModel) {
  HandModel model;
  ASSERT_TRUE(LoadHandModel(testing_support::ModelsDir() + "/hand_sag.json", &model).ok());
  ASSERT_EQ(model.kind, GaussianKind::kAnisotropic);
  const Skeleton skeleton(model.skeleton);
  const Camera depth;
  std::vector<double> nodes, weights;
  GaussHermite(16, &nodes, &weights);
  std::printf("distance_m  mean_err_max  mean_err_mean  cov_err_max  cov_err_mean  (relative, %d Gaussians x 5 views)\n",
              static_cast<int>(model.gaussians.size()));
  double all_mean_max = 0, all_cov_max = 0;
  for (const double distance : {0.3, 0.4, 0.5, 0.6, 0.7, 0.8}) {
    const Eigen::Vector3d centre(0.0, 0.0, 0.45);
    Dofs d = Dofs::Zero();
    d.segment<3>(3) = LogSO3(FacingRotation(model.skeleton));
    for (int f = 1; f < kNumFingers; ++f) {
      d[FingerDof(f, 0)] = 0.3;
      d[FingerDof(f, 2)] = 0.4;
    }
    PoseKinematics kin;
    skeleton.Compute(d, &kin);
    d.head<3>() = centre - 0.5 * (kin.world_from_bone[8].translation() + kin.world_from_bone[9].translation());
    skeleton.Compute(d, &kin);
    std::vector<WorldGaussian> world;
    PoseGaussians(model, kin, &world);
    double mean_max = 0, mean_sum = 0, cov_max = 0, cov_sum = 0;
    int count = 0;
    for (const Camera& colour : ColorCameraRing(depth, 5, centre, distance)) {
      const Eigen::Isometry3d T = CameraFromDepth(depth, colour);
      for (const WorldGaussian& g : world) {
        const WorldGaussian gc = MoveGaussian(T, g);
        const ProjectedGaussian p = ProjectGaussian(colour, gc, GaussianKind::kAnisotropic);
        ASSERT_TRUE(p.visible);
        const Eigen::Matrix3d L = gc.covariance.llt().matrixL();
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
        const int n = static_cast<int>(nodes.size());
        for (int a = 0; a < n; ++a)
          for (int b = 0; b < n; ++b)
            for (int c = 0; c < n; ++c) {
              const double wt = weights[a] * weights[b] * weights[c];
              const Eigen::Vector2d u = colour.Project(gc.mean + L * Eigen::Vector3d(nodes[a], nodes[b], nodes[c]));
              mean += wt * u;
              second += wt * u * u.transpose();
            }
        const Eigen::Matrix2d cov = second - mean * mean.transpose();
        const double sigma = std::sqrt(0.5 * cov.trace());
        const double em = (p.mean_px - mean).norm() / sigma;
        const double ec = (p.covariance_px2 - cov).norm() / cov.norm();
        mean_max = std::max(mean_max, em);
        cov_max = std::max(cov_max, ec);
        mean_sum += em;
        cov_sum += ec;
        ++count;
      }
    }
    std::printf("%10.1f  %12.4f  %13.4f  %11.4f  %12.4f\n", distance, mean_max, mean_sum / count, cov_max,
                cov_sum / count);
    all_mean_max = std::max(all_mean_max, mean_max);
    all_cov_max = std::max(all_cov_max, cov_max);
  }
  ::testing::Test::RecordProperty("mean_error_max", std::to_string(all_mean_max));
  ::testing::Test::RecordProperty("covariance_error_max", std::to_string(all_cov_max));
  // Measured: at most 0.056 (mean) and 0.028 (covariance), at 0.3 m.
  EXPECT_LT(all_mean_max, 0.08);
  EXPECT_LT(all_cov_max, 0.05);
}

}  // namespace
}  // namespace gausshand
