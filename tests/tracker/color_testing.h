// Test helpers for the colour term and colour tracking: a model's own Gaussians ray-cast
// (tracker/testing.h's RenderModelDepth) into calibrated colour cameras placed around the
// depth camera, and turned into colour image Gaussians of a known skin colour, so tests have
// a known answer without the colour decomposition of the image module.
#pragma once

#include <vector>

#include "gausshand/energy/color_energy.h"
#include "gausshand/image/color_gaussians.h"
#include "gausshand/skeleton/frames.h"
#include "tracker/testing.h"

namespace gausshand::testing {

// A colour camera looking at `target_m` (depth camera frame) from `position_m`, image "down"
// near the depth camera's +y, with the default intrinsics; world = depth camera frame.
inline Camera LookAtCamera(const Eigen::Vector3d& position_m, const Eigen::Vector3d& target_m,
                           const std::string& name) {
  Camera c;
  c.name = name;
  c.kind = CameraKind::kColor;
  const Eigen::Vector3d z = (target_m - position_m).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  c.world_from_camera.linear() << x, z.cross(x), z;
  c.world_from_camera.translation() = position_m;
  return c;
}

// `count` (1..5) colour cameras 0.4 m from `target_m`, turned by -60 .. 60 degrees about the
// vertical and tilted, so each is rotated and translated with respect to the depth camera.
inline std::vector<Camera> TestColorCameras(int count, const Eigen::Vector3d& target_m) {
  const double azimuths[] = {0.5, -0.9, 1.05, -0.3, 0.15};
  const double elevations[] = {0.2, -0.15, 0.1, 0.3, -0.25};
  std::vector<Camera> cameras;
  for (int i = 0; i < count; ++i) {
    const double a = azimuths[i], e = elevations[i];
    const Eigen::Vector3d position =
        target_m + 0.4 * Eigen::Vector3d(std::sin(a) * std::cos(e), -std::sin(e), -std::cos(a) * std::cos(e));
    cameras.push_back(LookAtCamera(position, target_m, "cam" + std::to_string(i + 1)));
  }
  return cameras;
}

// The model at `dofs` (depth camera frame) seen by `color_camera`: every ray-cast pixel of
// it is hand, the quadtree of the depth module makes the cells, each becomes a colour
// Gaussian of colour `skin` shaded by its depth (nearer is brighter, within 10 %) and skin
// probability 1.
inline ColorImageGaussians RenderColorGaussians(const HandModel& model, const Dofs& dofs, const Camera& depth_camera,
                                                const Camera& color_camera, const Eigen::Vector3d& skin) {
  const Eigen::Isometry3d depth_from_color = CameraFromDepth(depth_camera, color_camera).inverse();
  const Dofs in_color = DofsToCamera(depth_from_color, dofs);
  const DepthImage depth = RenderModelDepth(model, in_color, color_camera);
  HandSegmentation seg;
  seg.mask = Image<uint8_t>(depth.width, depth.height, 0);
  seg.x_begin = depth.width;
  seg.y_begin = depth.height;
  double near = 1e9, far = 0.0;
  for (int y = 0; y < depth.height; ++y) {
    for (int x = 0; x < depth.width; ++x) {
      const float z = depth.at(x, y);
      if (z <= 0) continue;
      seg.mask.at(x, y) = 1;
      ++seg.pixel_count;
      seg.x_begin = std::min(seg.x_begin, x);
      seg.y_begin = std::min(seg.y_begin, y);
      seg.x_end = std::max(seg.x_end, x + 1);
      seg.y_end = std::max(seg.y_end, y + 1);
      near = std::min(near, static_cast<double>(z));
      far = std::max(far, static_cast<double>(z));
    }
  }
  seg.found = seg.pixel_count > 0;
  ColorImageGaussians out;
  out.width = depth.width;
  out.height = depth.height;
  if (!seg.found) return out;
  ImageGaussians cells;
  DecomposeDepth(depth, seg, QuadtreeOptions(), &cells);
  for (const ImageGaussian& q : cells.gaussians) {
    ColorImageGaussian g;
    g.mean_px = q.mean_px;
    g.sigma_px = q.sigma_px;
    const double t = far > near ? (q.depth_m - near) / (far - near) : 0.0;
    g.color = skin * (1.05 - 0.1 * t);
    g.skin = 1.0;
    g.size_px = static_cast<int>(std::lround(2 * q.sigma_px));
    g.x = static_cast<int>(q.mean_px.x() - q.sigma_px);
    g.y = static_cast<int>(q.mean_px.y() - q.sigma_px);
    g.pixel_count = std::max(1, g.size_px * g.size_px);
    out.gaussians.push_back(g);
    out.self_overlap += M_PI * g.sigma_px * g.sigma_px;
  }
  return out;
}

// Colour views of a scene: cameras, their colour Gaussians, and the energy's views of them
// (which reference `images`: keep the struct alive and unmoved while they are used).
struct ColorViews {
  std::vector<Camera> cameras;
  std::vector<ColorImageGaussians> images;
  std::vector<ColorEnergyView> EnergyViews(const Camera& depth_camera) const {
    std::vector<ColorEnergyView> views;
    for (size_t v = 0; v < cameras.size(); ++v) {
      ColorEnergyView e;
      e.camera = cameras[v];
      e.camera_from_depth = CameraFromDepth(depth_camera, cameras[v]);
      e.image = &images[v];
      views.push_back(e);
    }
    return views;
  }
};

// A colour image of the model at `dofs` (depth camera frame) in `color_camera`: the
// ray-cast Gaussians in `skin` (nearer brighter, within 10 %), a blue-grey background.
inline ColorImage RenderColorImage(const HandModel& model, const Dofs& dofs, const Camera& depth_camera,
                                   const Camera& color_camera, const Eigen::Vector3d& skin) {
  const Dofs in_color = DofsToCamera(CameraFromDepth(depth_camera, color_camera).inverse(), dofs);
  const DepthImage depth = RenderModelDepth(model, in_color, color_camera, 1.3, /*forearm=*/true);
  ColorImage image(depth.width, depth.height);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float z = depth.at(x, y);
      Eigen::Vector3d c = Eigen::Vector3d(0.25, 0.35, 0.6) + 0.05 * std::sin(0.1 * x) * Eigen::Vector3d::Ones();
      if (z > 0) c = skin * std::clamp(1.3 - 0.6 * z, 0.8, 1.05);
      Rgb& px = image.at(x, y);
      px.r = static_cast<uint8_t>(std::lround(255 * std::clamp(c.x(), 0.0, 1.0)));
      px.g = static_cast<uint8_t>(std::lround(255 * std::clamp(c.y(), 0.0, 1.0)));
      px.b = static_cast<uint8_t>(std::lround(255 * std::clamp(c.z(), 0.0, 1.0)));
    }
  return image;
}

// Frames of tracker/testing.h's waving motion with `count` colour views (TestColorCameras
// about the first pose) rendered by RenderColorImage.
inline void AddColorViews(const HandModel& model, const std::vector<Dofs>& truth, int count,
                          std::vector<Frame>* frames) {
  const std::vector<Camera> cameras = TestColorCameras(count, truth[0].head<3>() + Eigen::Vector3d(0, -0.05, 0));
  for (size_t f = 0; f < frames->size(); ++f)
    for (const Camera& c : cameras)
      (*frames)[f].color_views.push_back(
          {c, RenderColorImage(model, truth[f], (*frames)[f].depth_camera, c, Eigen::Vector3d(0.85, 0.65, 0.55))});
}

inline ColorViews MakeColorViews(const HandModel& model, const Dofs& dofs, const Camera& depth_camera, int count,
                                 const Eigen::Vector3d& skin = Eigen::Vector3d(0.85, 0.65, 0.55)) {
  ColorViews out;
  out.cameras = TestColorCameras(count, dofs.head<3>() + Eigen::Vector3d(0, -0.05, 0));
  for (const Camera& c : out.cameras) out.images.push_back(RenderColorGaussians(model, dofs, depth_camera, c, skin));
  return out;
}

}  // namespace gausshand::testing
