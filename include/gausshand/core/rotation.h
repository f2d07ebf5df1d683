// Rotation helpers on SO(3): the exponential and logarithm maps between rotation vectors
// (axis * angle, radians) and rotation matrices, the skew-symmetric matrix, and the
// left-multiplied increment used for global rotation DOFs (R <- exp(delta) R).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gausshand {

// [v]_x such that Skew(v) * w == v.cross(w).
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);

// exp: rotation vector (radians) -> rotation matrix (Rodrigues); exact near zero.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& rotation_vector);

// log: rotation matrix -> rotation vector with angle in [0, pi]; stable near 0 and pi.
// Precondition: R is orthonormal with det +1 (within ~1e-9).
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

// Returns the rotation vector of exp(delta) * exp(rotation_vector).
Eigen::Vector3d LeftIncrement(const Eigen::Vector3d& rotation_vector, const Eigen::Vector3d& delta);

// Quaternion [x, y, z, w] helpers for file formats.
Eigen::Vector4d QuaternionToXyzw(const Eigen::Quaterniond& q);
Eigen::Quaterniond QuaternionFromXyzw(const Eigen::Vector4d& xyzw);

}  // namespace gausshand
