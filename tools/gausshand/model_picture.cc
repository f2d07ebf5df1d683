#include "model_picture.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "gausshand/core/parts.h"
#include "gausshand/mesh/rasterizer.h"
#include "gausshand/skeleton/joints.h"
#include "overlay.h"

namespace gausshand::cli {
namespace {

// BGR colours of the hand parts (0 background .. 12 little tip).
const cv::Scalar kPartColors[kNumParts] = {
    {128, 128, 128}, {120, 120, 120}, {60, 180, 255},   // background, forearm, palm (orange)
    {60, 60, 230},   {150, 150, 255},                    // thumb base/tip (red)
    {60, 200, 60},   {150, 240, 150},                    // index (green)
    {230, 120, 40},  {255, 200, 140},                    // middle (blue)
    {200, 60, 200},  {255, 160, 255},                    // ring (magenta)
    {40, 200, 220},  {150, 240, 250},                    // little (yellow)
};

// An orthographic view: camera_from_wrist rotation (OpenCV axes: x right, y down, z away).
struct View {
  Eigen::Matrix3d R;
  const char* name;
};

std::vector<View> Views(Handedness h) {
  // Wrist frame (OpenXR): +Y out of the back of the hand, fingers along -Z.
  // Front of the palm: looking along +Y, fingers up (image y = +Z).
  Eigen::Matrix3d front;
  front.row(2) = Eigen::Vector3d(0, 1, 0);
  front.row(1) = Eigen::Vector3d(0, 0, 1);
  front.row(0) = front.row(1).cross(front.row(2));
  // Thumb side: a right thumb is at -X, so look along +X (left hand: along -X).
  const double s = h == Handedness::kRight ? 1.0 : -1.0;
  Eigen::Matrix3d side;
  side.row(2) = Eigen::Vector3d(s, 0, 0);
  side.row(1) = Eigen::Vector3d(0, 0, 1);
  side.row(0) = side.row(1).cross(side.row(2));
  return {{front, "palm"}, {side, "thumb side"}};
}

template <typename ToPx>
void DrawSkeleton(const HandJoints& joints, const Eigen::Matrix3d& view_from_wrist,
                  double axis_length_m, const ToPx& to_px, cv::Mat* panel) {
  auto pt = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d px = to_px(view_from_wrist * p);
    return cv::Point(static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y())));
  };
  for (int j = 0; j < kNumJoints; ++j) {
    const int parent = DrawParent(j);
    if (parent >= 0)
      cv::line(*panel, pt(joints.positions[parent]), pt(joints.positions[j]), cv::Scalar(40, 40, 40), 2,
               cv::LINE_AA);
  }
  const cv::Scalar axis_colors[3] = {{40, 40, 220}, {40, 170, 40}, {220, 90, 30}};  // X Y Z (BGR)
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Matrix3d R = joints.orientations[j].toRotationMatrix();
    for (int a = 0; a < 3; ++a)
      cv::line(*panel, pt(joints.positions[j]), pt(joints.positions[j] + axis_length_m * R.col(a)),
               axis_colors[a], 1, cv::LINE_AA);
    cv::circle(*panel, pt(joints.positions[j]), 3, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
    cv::circle(*panel, pt(joints.positions[j]), 3, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
}

// Flat-shaded mesh in an orthographic view, z-buffered by the mesh module's rasterizer. The
// rasterizer is a pinhole: vertex (u, v, depth) in panel pixels and view depth is handed to
// it as the camera-frame point (u z, v z, z) with z = kOrthoDepthM + depth, which projects
// (fx = fy = 1, cx = cy = 0) back to (u, v); depth offsets of a hand's size against 10 m
// keep 1/z linear in depth to 1e-4. Pixel (x, y) is sampled at its centre, to_px (x + 0.5,
// y + 0.5).
template <typename ToPx>
void DrawMesh(const HandMesh& mesh, const std::vector<Eigen::Vector3f>& verts,
              const Eigen::Matrix3d& view_from_wrist, const ToPx& to_px, cv::Mat* panel) {
  constexpr double kOrthoDepthM = 10.0;
  std::vector<Eigen::Vector3d> cam(verts.size());
  std::vector<Eigen::Vector3f> in_camera(verts.size());
  for (size_t i = 0; i < verts.size(); ++i) {
    cam[i] = view_from_wrist * verts[i].cast<double>();
    const Eigen::Vector2d px = to_px(cam[i]) - Eigen::Vector2d(0.5, 0.5);
    const double z = kOrthoDepthM + cam[i].z();
    in_camera[i] = Eigen::Vector3d(px.x() * z, px.y() * z, z).cast<float>();
  }
  Camera camera;
  camera.width = panel->cols;
  camera.height = panel->rows;
  camera.fx = camera.fy = 1.0;
  camera.cx = camera.cy = 0.0;
  const Image<int32_t> ids = RasterizeTriangleIds(camera, RasterOptions(), in_camera, mesh.triangles);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const int32_t id = ids.at(x, y);
      if (id < 0) continue;
      const auto& t = mesh.triangles[id];
      const Eigen::Vector3d n = (cam[t[1]] - cam[t[0]]).cross(cam[t[2]] - cam[t[0]]).normalized();
      if (!n.allFinite()) continue;
      const double shade = 0.35 + 0.6 * std::abs(n.z());
      panel->at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(170 * shade),
                                             static_cast<uchar>(185 * shade),
                                             static_cast<uchar>(205 * shade));
    }
  }
}

}  // namespace

Dofs FistPose(const HandModel& model) {
  const DofLimits& l = model.skeleton.limits;
  Dofs d = Dofs::Zero();
  for (int f = 1; f < kNumFingers; ++f) {
    const int k = FingerDof(f);
    d[k] = 0.9 * l.upper[k];
    d[k + 2] = 0.9 * l.upper[k + 2];
    d[k + 3] = 0.75 * l.upper[k + 3];
  }
  d[6] = 0.6 * l.upper[6];  // thumb CMC flexion: across the palm
  d[7] = 0.2 * l.upper[7];
  d[8] = 0.6 * l.upper[8];
  d[9] = 0.5 * l.upper[9];
  return d;
}

Status WriteModelPicture(const std::string& path, const HandModel& model, const HandMesh* mesh,
                         const Dofs& dofs_in, const ModelPictureOptions& options) {
  Dofs dofs = dofs_in;
  dofs.head<6>().setZero();
  const Skeleton skeleton(model.skeleton);
  PoseKinematics kin;
  skeleton.Compute(dofs, &kin);
  std::vector<WorldGaussian> gaussians;
  PoseGaussians(model, kin, &gaussians);
  std::vector<Eigen::Vector3f> verts, normals;
  if (mesh) SkinMesh(*mesh, kin, &verts, &normals);

  const std::vector<View> views = Views(model.skeleton.handedness);
  const int W = options.panel_width, H = options.panel_height;
  // One scale for all panels: fit the hand (mesh and 2-sigma Gaussians) with a margin.
  double scale = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector2d> centers;
  for (const View& v : views) {
    Eigen::AlignedBox2d box;
    for (const auto& p : verts) box.extend((v.R * p.cast<double>()).head<2>());
    for (const auto& g : gaussians) {
      const Eigen::Vector2d c = (v.R * g.mean).head<2>();
      const double r = 2.0 * std::sqrt(g.covariance.eigenvalues().real().maxCoeff());
      box.extend(c - Eigen::Vector2d::Constant(r));
      box.extend(c + Eigen::Vector2d::Constant(r));
    }
    scale = std::min(scale, std::min(0.92 * W / box.sizes().x(), 0.84 * H / box.sizes().y()));
    centers.push_back(box.center());
  }

  cv::Mat canvas(H, W * static_cast<int>(views.size()), CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t vi = 0; vi < views.size(); ++vi) {
    const View& view = views[vi];
    cv::Mat panel = canvas(cv::Rect(static_cast<int>(vi) * W, 0, W, H));
    auto to_px = [&](const Eigen::Vector3d& cam) {
      return Eigen::Vector2d((cam.x() - centers[vi].x()) * scale + 0.5 * W,
                             (cam.y() - centers[vi].y()) * scale + 0.5 * H + 0.01 * H);
    };
    if (mesh) DrawMesh(*mesh, verts, view.R, to_px, &panel);
    if (options.skeleton) {
      DrawSkeleton(ComputeJoints(skeleton, kin, model.joint_radii), view.R, options.axis_length_m,
                   to_px, &panel);
    } else {
      // Gaussians, far to near, as translucent 1-sigma ellipses with an outline.
      std::vector<size_t> order(gaussians.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](size_t i, size_t j) {
        return (view.R * gaussians[i].mean).z() > (view.R * gaussians[j].mean).z();
      });
      for (size_t i : order) {
        const WorldGaussian& g = gaussians[i];
        const Eigen::Vector2d c = to_px(view.R * g.mean);
        const Eigen::Matrix2d S = (view.R * g.covariance * view.R.transpose()).topLeftCorner<2, 2>();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
        const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt() * scale;
        const Eigen::Vector2d major = es.eigenvectors().col(1);
        const double angle_deg = std::atan2(major.y(), major.x()) * 180.0 / M_PI;
        const cv::Point2f center(static_cast<float>(c.x()), static_cast<float>(c.y()));
        const cv::Size2f axes(static_cast<float>(2 * ev[1]), static_cast<float>(2 * ev[0]));
        const cv::RotatedRect box(center, axes, static_cast<float>(angle_deg));
        cv::Mat overlay = panel.clone();
        const cv::Scalar color = kPartColors[std::clamp(g.part, 0, kNumParts - 1)];
        cv::ellipse(overlay, box, color, cv::FILLED, cv::LINE_AA);
        cv::addWeighted(overlay, options.fill_alpha, panel, 1.0 - options.fill_alpha, 0.0, panel);
        cv::ellipse(panel, box, color * 0.6, 1, cv::LINE_AA);
      }
    }
    cv::putText(panel, view.name, cv::Point(8, H - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  if (!options.title.empty())
    cv::putText(canvas, options.title, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  return WritePng(path, canvas, 9);
}

}  // namespace gausshand::cli
