// RenderGltfHandFrame: one key of an exported hand animation drawn for pictures and checks.
// Triangles go through the mesh module's rasterizer; shading and the skeleton are drawn
// here.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "gausshand/io/gltf_export.h"
#include "gausshand/mesh/rasterizer.h"

namespace gausshand {
namespace {

// A pinhole at the camera's origin looking at the hand's centre, zoomed to frame it.
struct HandView {
  Eigen::Matrix3d view_from_camera;
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  Eigen::Vector3d forward;
  double f = 1.0;  // focal length, pixels
  double half_width = 0.0, half_height = 0.0;

  Eigen::Vector3d ToView(const Eigen::Vector3d& p) const { return view_from_camera * (p - eye); }
  // Image point of a view-frame point; pixel (x, y) covers [x, x + 1) x [y, y + 1).
  Eigen::Vector2d Project(const Eigen::Vector3d& v) const {
    return Eigen::Vector2d(f * v.x() / v.z() + half_width, f * v.y() / v.z() + half_height);
  }
};

// `joints`: the joints of every hand drawn (26 per hand).
HandView FrameHand(const std::vector<Eigen::Vector3d>& joints,
                   const std::vector<Eigen::Vector3f>& positions, int width, int height) {
  HandView view;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : joints) centre += p / static_cast<double>(joints.size());
  view.forward = centre.norm() > 1e-6 ? centre.normalized() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d& forward = view.forward;
  Eigen::Vector3d down = (Eigen::Vector3d::UnitY() - forward * forward.y()).normalized();
  if (!down.allFinite()) down = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d right = down.cross(forward);
  view.view_from_camera.row(0) = right.transpose();
  view.view_from_camera.row(1) = down.transpose();
  view.view_from_camera.row(2) = forward.transpose();
  if (centre.norm() < 0.05) view.eye = centre - 0.4 * forward;  // hand at the origin: back off
  double extent = 0;
  std::vector<Eigen::Vector3d> points(joints.begin(), joints.end());
  for (const auto& p : positions) points.push_back(p.cast<double>());
  for (const auto& p : points) {
    const Eigen::Vector3d v = view.ToView(p);
    if (v.z() > 1e-3) extent = std::max({extent, std::abs(v.x() / v.z()), std::abs(v.y() / v.z())});
  }
  view.f = 0.45 * std::min(width, height) / std::max(extent, 1e-3);
  view.half_width = 0.5 * width;
  view.half_height = 0.5 * height;
  return view;
}

// Lambert-shaded surface: coverage and depth from RasterizeMesh, then per covered pixel the
// normal and colour interpolated with the pixel centre's barycentric weights in the image.
// A surface to draw: skinned vertices of one or more hands, their triangles and colours.
struct PosedSurface {
  std::vector<Eigen::Vector3f> positions, normals, colors;
  std::vector<std::array<int, 3>> triangles;
};

void DrawSurface(const PosedSurface& surface, const HandView& view, cv::Mat* canvas) {
  const std::vector<Eigen::Vector3f>& positions = surface.positions;
  const std::vector<Eigen::Vector3f>& normals = surface.normals;
  const int width = canvas->cols, height = canvas->rows;
  // The view's image point of pixel (x, y) is its centre (x + 0.5, y + 0.5); the
  // rasterizer samples pixel (x, y) at camera image point (x, y): cx = width / 2 - 0.5.
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = view.f;
  camera.cx = view.half_width - 0.5;
  camera.cy = view.half_height - 0.5;
  std::vector<Eigen::Vector3f> in_view(positions.size());
  std::vector<Eigen::Vector2d> q(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    const Eigen::Vector3d v = view.ToView(positions[i].cast<double>());
    in_view[i] = v.cast<float>();
    q[i] = view.Project(v);
  }
  RasterOptions options;
  options.near_m = 1e-3;
  const Image<int32_t> ids = RasterizeTriangleIds(camera, options, in_view, surface.triangles);

  const Eigen::Vector3d light = -view.forward;  // head light
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int32_t id = ids.at(x, y);
      if (id < 0) continue;
      const auto& t = surface.triangles[id];
      const Eigen::Vector2d p(x + 0.5, y + 0.5);
      const Eigen::Vector2d e1 = q[t[1]] - q[t[0]], e2 = q[t[2]] - q[t[0]];
      const double area = e1.x() * e2.y() - e1.y() * e2.x();
      if (std::abs(area) < 1e-12) continue;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      Eigen::Vector3d col = Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector2d& a = q[t[(c + 1) % 3]];
        const Eigen::Vector2d& d = q[t[(c + 2) % 3]];
        const double b = ((d - a).x() * (p - a).y() - (d - a).y() * (p - a).x()) / area;
        n += b * normals[t[c]].cast<double>();
        col += b * surface.colors[t[c]].cast<double>();
      }
      const double shade = 0.25 + 0.75 * std::abs(n.normalized().dot(light));
      col = (col * shade).cwiseMin(1.0);
      canvas->at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(255 * std::pow(col.z(), 1 / 2.2)),
                                              static_cast<uchar>(255 * std::pow(col.y(), 1 / 2.2)),
                                              static_cast<uchar>(255 * std::pow(col.x(), 1 / 2.2)));
    }
  }
}

void DrawJointTree(const std::array<Eigen::Vector3d, kNumJoints>& joints, const HandView& view,
                   cv::Mat* canvas) {
  const int thick = std::max(1, std::min(canvas->cols, canvas->rows) / 160);
  auto point = [&](int j) {
    const Eigen::Vector2d a = view.Project(view.ToView(joints[j]));
    return cv::Point(cvRound(a.x()), cvRound(a.y()));
  };
  for (int j = 0; j < kNumJoints; ++j) {
    const int p = GltfJointParent(j);
    if (p >= 0) cv::line(*canvas, point(j), point(p), cv::Scalar(80, 220, 240), thick, cv::LINE_AA);
  }
  for (int j = 0; j < kNumJoints; ++j)
    cv::circle(*canvas, point(j), 2 * thick, cv::Scalar(40, 90, 250), cv::FILLED, cv::LINE_AA);
}


// Every hand of `hands` at `key` in one view, z-buffered together; with `skip_hidden`, not
// the hands hidden at that key.
void RenderHands(const std::vector<const GltfHandAnimation*>& hands, int key, bool draw_skeleton,
                 bool skip_hidden, ColorImage* image) {
  GH_CHECK(image != nullptr && !image->empty(), "image must be allocated");
  const int width = image->width, height = image->height;
  std::vector<std::array<Eigen::Vector3d, kNumJoints>> hand_joints;
  std::vector<Eigen::Vector3d> all_joints;
  PosedSurface surface;
  bool skeleton_only = true;
  for (const GltfHandAnimation* hand : hands) {
    GH_CHECK(key >= 0 && key < static_cast<int>(hand->times_s.size()), "key out of range");
    if (skip_hidden && key < static_cast<int>(hand->visible.size()) && !hand->visible[key]) continue;
    hand_joints.push_back(hand->JointPositions(key));
    all_joints.insert(all_joints.end(), hand_joints.back().begin(), hand_joints.back().end());
    if (!hand->has_surface()) continue;
    skeleton_only = false;
    std::vector<Eigen::Vector3f> positions, normals;
    hand->SkinnedSurface(key, &positions, &normals);
    const int base = static_cast<int>(surface.positions.size());
    surface.positions.insert(surface.positions.end(), positions.begin(), positions.end());
    surface.normals.insert(surface.normals.end(), normals.begin(), normals.end());
    surface.colors.insert(surface.colors.end(), hand->colors.begin(), hand->colors.end());
    for (const auto& t : hand->triangles) surface.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(48, 40, 36));  // BGR
  if (!all_joints.empty()) {
    const HandView view = FrameHand(all_joints, surface.positions, width, height);
    if (!surface.triangles.empty()) DrawSurface(surface, view, &canvas);
    if (draw_skeleton || skeleton_only)
      for (const auto& joints : hand_joints) DrawJointTree(joints, view, &canvas);
  }
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const cv::Vec3b c = canvas.at<cv::Vec3b>(y, x);
      image->at(x, y) = Rgb{c[2], c[1], c[0]};
    }
}

}  // namespace

void RenderGltfHandFrame(const GltfHandAnimation& animation, int key, bool draw_skeleton,
                         ColorImage* image) {
  RenderHands({&animation}, key, draw_skeleton, false, image);
}

void RenderGltfHandsFrame(const std::vector<GltfHandAnimation>& hands, int key, bool draw_skeleton,
                          ColorImage* image) {
  std::vector<const GltfHandAnimation*> pointers;
  for (const GltfHandAnimation& h : hands) pointers.push_back(&h);
  RenderHands(pointers, key, draw_skeleton, true, image);
}

}  // namespace gausshand
