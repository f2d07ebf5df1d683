#include "gausshand/core/rotation.h"

#include <cmath>

namespace gausshand {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d K = Skew(w);
  double a, b;  // R = I + a K + b K^2
  if (theta2 < 1e-12) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  return Eigen::Matrix3d::Identity() + a * K + b * K * K;
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  // The quaternion route is stable over the whole range, including angles near pi.
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;  // sin(theta/2) ~ theta/2
  const double theta = 2.0 * std::atan2(s, q.w());
  return v * (theta / s);
}

Eigen::Vector3d LeftIncrement(const Eigen::Vector3d& rotation_vector,
                              const Eigen::Vector3d& delta) {
  return LogSO3(ExpSO3(delta) * ExpSO3(rotation_vector));
}

Eigen::Vector4d QuaternionToXyzw(const Eigen::Quaterniond& q) {
  return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
}

Eigen::Quaterniond QuaternionFromXyzw(const Eigen::Vector4d& xyzw) {
  return Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
}

}  // namespace gausshand
