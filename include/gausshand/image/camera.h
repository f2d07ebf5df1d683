// Pinhole camera: intrinsics and pose. Camera frame follows OpenCV (+x right, +y down,
// +z forward into the scene). `world_from_camera` maps camera coordinates to the sequence's
// world frame (sequence.json; docs/sequences.md), in which groundtruth.jsonl and poses.jsonl
// are written. The tracker works in the depth camera's frame and never applies it: the
// conversions of poses and joints between the two frames are skeleton/frames.h's, and a
// colour camera sees depth-camera-frame points through CameraFromDepth below.
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gausshand {

enum class CameraKind { kDepth, kColor };

struct Camera {
  std::string name = "depth";
  CameraKind kind = CameraKind::kDepth;
  int width = 320;
  int height = 240;
  // Intrinsics in pixels; defaults are the Dexter 1 time-of-flight camera.
  double fx = 224.502;
  double fy = 230.494;
  double cx = 160.0;
  double cy = 120.0;
  double depth_unit_m = 0.001;  // depth cameras: metres per depth-image unit
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();

  // Pixel (u, v) of a camera-frame point (precondition: z > 0).
  Eigen::Vector2d Project(const Eigen::Vector3d& x_in_camera) const {
    return {fx * x_in_camera.x() / x_in_camera.z() + cx, fy * x_in_camera.y() / x_in_camera.z() + cy};
  }
  // Camera-frame point at pixel (u, v) and depth z (metres).
  Eigen::Vector3d Unproject(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  bool IsValid(std::string* error) const;
};

// camera_from_depth = camera.world_from_camera^-1 * depth_camera.world_from_camera: maps
// points in the depth camera's frame (the tracker's) into `camera`'s frame.
inline Eigen::Isometry3d CameraFromDepth(const Camera& depth_camera, const Camera& camera) {
  return camera.world_from_camera.inverse() * depth_camera.world_from_camera;
}

}  // namespace gausshand
