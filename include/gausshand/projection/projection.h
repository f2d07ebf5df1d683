// Projection of a model's 3D Gaussians to 2D Gaussians with depth for a pinhole camera
// (docs/design.md "Projection"), and the back-propagation of gradients through
// it, which the energy uses to differentiate with respect to the 3D mean and covariance.
//
// Frames (docs/design.md, "Conventions"; skeleton/frames.h): the Gaussian is given in the
// frame of the camera it is projected into, and `camera.world_from_camera` is not used. The
// tracker's pose, and so its posed Gaussians, are in the depth camera's frame, so the depth
// view projects them as they are. A colour camera sees them after
// MoveGaussian(CameraFromDepth(depth_camera, colour_camera), g) (image/camera.h).
//
// With the camera-frame mean m = (X, Y, Z):
// - isotropic (SoG, S = s^2 I; Sridhar et al. ICCV 2013): 2D mean (fx X/Z + cx, fy Y/Z + cy),
//   2D sigma f s / Z with f = sqrt(fx fy), depth Z - s (the front surface);
// - anisotropic (SAG; Sridhar et al. 3DV 2014): we use the first-order (Jacobian, "EWA")
//   projection rather than the exact cone/ellipse of the thesis (Sec. 2.1.3): 2D covariance
//   J S_c J^T with J = d(u, v)/d(X, Y, Z) at the mean and S_c the camera-frame covariance;
//   depth Z - sqrt(S_c[2,2]) (front surface along the optical axis). For Gaussians small
//   against their distance (hands at 0.2-1 m) both agree to a few percent; the test
//   compares the result with the moments of projected samples.
// A Gaussian whose mean is closer than `kMinProjectionDepthM` is not visible.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gausshand/image/camera.h"
#include "gausshand/model/hand_model.h"

namespace gausshand {

constexpr double kMinProjectionDepthM = 0.05;

// A projected model Gaussian.
struct ProjectedGaussian {
  bool visible = false;                               // camera-frame Z >= kMinProjectionDepthM
  Eigen::Vector2d mean_px = Eigen::Vector2d::Zero();  // pixels
  Eigen::Matrix2d covariance_px2 = Eigen::Matrix2d::Identity();  // pixels^2 (iso: sigma^2 I)
  double sigma_px = 1.0;   // isotropic: the 2D sigma; anisotropic: sqrt(trace / 2)
  double depth_m = 0.0;    // front-surface depth, metres
};

// Gradient of a scalar with respect to a projected Gaussian's outputs: `covariance` is the
// symmetric matrix G with d(scalar) = trace(G d(covariance_px2)) + mean . d(mean_px) + depth d(depth).
struct ProjectionGradient {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  double depth = 0.0;
};

// Projects `g` (in `camera`'s frame) into `camera`. `kind` selects the formula above
// (isotropic uses g.sigma, anisotropic g.covariance).
ProjectedGaussian ProjectGaussian(const Camera& camera, const WorldGaussian& g, GaussianKind kind);

// Chain rule through ProjectGaussian: given the gradient `upstream` of a scalar with respect
// to the projected outputs, returns its gradient with respect to the mean (3) and, for
// anisotropic Gaussians, the covariance (both in `camera`'s frame) as the symmetric matrix H with
// d(scalar) = trace(H d(covariance)) (zero for isotropic, whose projection ignores it).
// Precondition: the projection was visible.
void BackpropagateProjection(const Camera& camera, const WorldGaussian& g, GaussianKind kind,
                             const ProjectionGradient& upstream, Eigen::Vector3d* d_mean,
                             Eigen::Matrix3d* d_covariance);

// `g_in_a` moved into frame b: mean b_from_a * mean, covariance R C R^T (sigma, part and
// bone unchanged), e.g. from the depth camera's frame into a colour camera's.
WorldGaussian MoveGaussian(const Eigen::Isometry3d& b_from_a, const WorldGaussian& g_in_a);

// Chain rule through MoveGaussian: the gradient of a scalar with respect to the moved
// Gaussian's mean and covariance (frame b; e.g. BackpropagateProjection's outputs in a colour
// camera) to its gradient with respect to the original's (frame a, the depth camera's):
// with R = b_from_a.linear(), *d_mean_a = R^T d_mean_b and *d_covariance_a = R^T H_b R
// (the translation does not touch the covariance). A colour view's projection is thereby
// differentiated with respect to the depth-frame Gaussians, and on through the skeleton to
// the 26 DOFs as for the depth view (energy/energy.h; docs/multiview.md, "Projection of the
// SAG model into colour views").
void BackpropagateMove(const Eigen::Isometry3d& b_from_a, const Eigen::Vector3d& d_mean_b,
                       const Eigen::Matrix3d& d_covariance_b, Eigen::Vector3d* d_mean_a,
                       Eigen::Matrix3d* d_covariance_a);

}  // namespace gausshand
