#include "gausshand/core/rotation.h"

#include <random>

#include <gtest/gtest.h>

namespace gausshand {
namespace {

TEST(RotationTest, ExpLogRoundTripOverWholeRange) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> angle(0.0, M_PI - 1e-6);
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    axis.normalize();
    const double a = i < 20 ? 1e-9 * i : angle(rng);
    const Eigen::Vector3d w = axis * a;
    const Eigen::Matrix3d R = ExpSO3(w);
    EXPECT_NEAR((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_LT((LogSO3(R) - w).norm(), 1e-9) << "angle " << a;
    EXPECT_LT((R - Eigen::Matrix3d(Eigen::AngleAxisd(a, axis))).norm(), 1e-12);
  }
}

TEST(RotationTest, LeftIncrementComposes) {
  const Eigen::Vector3d r(0.3, -0.2, 1.1), d(0.01, 0.02, -0.03);
  const Eigen::Matrix3d expected = ExpSO3(d) * ExpSO3(r);
  EXPECT_LT((ExpSO3(LeftIncrement(r, d)) - expected).norm(), 1e-12);
}

TEST(RotationTest, SkewIsCrossProduct) {
  const Eigen::Vector3d a(1, 2, 3), b(-4, 0.5, 2);
  EXPECT_LT((Skew(a) * b - a.cross(b)).norm(), 1e-15);
}

TEST(RotationTest, QuaternionXyzwRoundTrip) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.1, 0.2, -0.3, 0.9).normalized();
  const Eigen::Vector4d v = QuaternionToXyzw(q);
  EXPECT_DOUBLE_EQ(v[3], q.w());
  EXPECT_TRUE(QuaternionFromXyzw(v).coeffs().isApprox(q.coeffs()));
}

}  // namespace
}  // namespace gausshand
