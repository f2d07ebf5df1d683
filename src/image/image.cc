#include "gausshand/image/image.h"

#include <limits>

namespace gausshand {

Status Frame::Validate() const {
  std::string error;
  if (!depth_camera.IsValid(&error)) return Status::Error("frame " + std::to_string(index) + ": " + error);
  if (depth.width != depth_camera.width || depth.height != depth_camera.height ||
      depth.data.size() != static_cast<size_t>(depth.width) * depth.height)
    return Status::Error("frame " + std::to_string(index) + ": depth image is " +
                         std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                         " but camera '" + depth_camera.name + "' is " +
                         std::to_string(depth_camera.width) + "x" + std::to_string(depth_camera.height));
  if (!removed_by_planes.empty() &&
      (removed_by_planes.width != depth.width || removed_by_planes.height != depth.height ||
       removed_by_planes.data.size() != depth.data.size()))
    return Status::Error("frame " + std::to_string(index) + ": removed_by_planes is not the depth image's size");
  // One pass without an early exit, so that it vectorizes (every frame is checked).
  int bad = 0;
  const float largest = std::numeric_limits<float>::max();
  for (float d : depth.data) bad |= static_cast<int>(!(d >= 0.0f)) | static_cast<int>(!(d <= largest));
  if (bad) return Status::Error("frame " + std::to_string(index) + ": depth has NaN, Inf or negative values");
  for (const ColorView& v : color_views) {
    if (!v.camera.IsValid(&error)) return Status::Error("frame " + std::to_string(index) + ": " + error);
    if (v.image.width != v.camera.width || v.image.height != v.camera.height ||
        v.image.data.size() != static_cast<size_t>(v.image.width) * v.image.height)
      return Status::Error("frame " + std::to_string(index) + ": colour image of camera '" +
                           v.camera.name + "' does not match its size");
  }
  return Status::Ok();
}

}  // namespace gausshand
