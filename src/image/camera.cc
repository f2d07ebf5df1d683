#include "gausshand/image/camera.h"

#include <cmath>

#include "gausshand/core/status.h"

namespace gausshand {

bool Camera::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) { return Invalid(error, "camera '" + name + "': " + m); };
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    return fail("width and height must be in 1..16384");
  if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0))
    return fail("fx and fy must be finite and positive");
  if (!(std::isfinite(cx) && std::isfinite(cy))) return fail("cx and cy must be finite");
  if (kind == CameraKind::kDepth && !(std::isfinite(depth_unit_m) && depth_unit_m > 0 && depth_unit_m < 1))
    return fail("depth_unit_m must be in (0, 1)");
  const Eigen::Matrix4d m = world_from_camera.matrix();
  if (!m.allFinite()) return fail("world_from_camera is not finite");
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-5 || R.determinant() < 0)
    return fail("world_from_camera is not a rigid transform");
  return true;
}

}  // namespace gausshand
