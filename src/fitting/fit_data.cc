// The data of a fit per frame: back-projected points, the silhouette's signed distance, and
// the fingertip targets of a pose (ICP-like correspondences).
#include <algorithm>
#include <cmath>

#include "fitting/fitting_internal.h"

namespace gausshand {

// Model tip of finger f in the pose, and the base of its last two phalanges (the PIP joint;
// the thumb's MCP joint), where the fingertip search starts.
void TipAndBase(const SkeletonDefinition& def, const PoseKinematics& kin, int f,
                Eigen::Vector3d* tip, Eigen::Vector3d* base) {
  const int distal = DistalBone(f);
  *base = kin.world_from_bone[BoneParent(distal)].translation();
  *tip = kin.world_from_bone[distal] * def.tip_offsets[f];
}

void FindTipTargets(const HandModel& model, const Skeleton& skeleton, const Dofs& dofs,
                    PointFrame* pf) {
  constexpr double kJumpM = 0.015, kReachM = 0.04, kStepPx = 0.5;
  PoseKinematics kin;
  skeleton.Compute(dofs, &kin);
  if (pf->surface != nullptr) FindSurfaceTargets(model, kin, pf);
  std::vector<WorldGaussian> g;
  PoseGaussians(model, kin, &g);
  std::vector<double> radius(g.size());
  for (size_t i = 0; i < g.size(); ++i)
    radius[i] = g[i].sigma > 0 ? g[i].sigma : std::sqrt(g[i].covariance.trace() / 3.0);
  // Finger whose phalanx Gaussian is nearest to a 3D point (-1: palm or wrist).
  auto nearest_finger = [&](const Eigen::Vector3d& x) {
    double best = 1e9;
    int finger = -1;
    for (size_t i = 0; i < g.size(); ++i) {
      const double d = (x - g[i].mean).norm() - radius[i];
      if (d < best)
        best = d, finger = IsPhalanxBone(g[i].bone) ? FingerOfBone(g[i].bone) : -1;
    }
    return finger;
  };
  const Camera& cam = pf->camera;
  for (int f = 0; f < kNumFingers; ++f) {
    pf->tip_valid[f] = false;
    Eigen::Vector3d tip, distal;
    TipAndBase(skeleton.definition(), kin, f, &tip, &distal);
    if (tip.z() < 0.05 || distal.z() < 0.05) continue;
    const Eigen::Vector2d pd = cam.Project(distal), pt = cam.Project(tip);
    const double length_px = (pt - pd).norm();
    if (length_px < 0.5 * (tip - distal).norm() * cam.fx / tip.z() || length_px < 4.0) continue;
    const Eigen::Vector2d dir = (pt - pd) / length_px;
    const double max_s = length_px + kReachM * cam.fx / tip.z();
    bool found = false, inside_start = false;
    double s_end = 0, last_depth = 0;
    for (double s = 0; s <= max_s; s += kStepPx) {
      const Eigen::Vector2d p = pd + s * dir;
      const int x = static_cast<int>(std::floor(p.x())), y = static_cast<int>(std::floor(p.y()));
      if (!pf->mask.Contains(x, y)) break;  // off the image: unknown
      const float d = pf->depth.at(x, y);
      const bool hand = pf->mask.at(x, y) && d > 0;
      if (s == 0) {
        const double expected = distal.z();
        inside_start = hand && std::abs(d - expected) < kJumpM;
        if (!inside_start) break;
        last_depth = d;
        continue;
      }
      // The tip is where the silhouette ends or the depth jumps back (an occluding edge);
      // a finger lying on the palm has neither and is skipped (the march runs out).
      // ... or where the pixel belongs to another part of the posed model (a thumb lying
      // along the index finger, a fingertip touching the palm).
      if (!hand || d - last_depth > kJumpM || nearest_finger(cam.Unproject(p.x(), p.y(), d)) != f) {
        s_end = s - 0.5 * kStepPx;
        found = true;
        break;
      }
      last_depth = d;
    }
    // A data tip short of a third of the model's is an edge next to the joint, not a tip.
    if (!found || !inside_start || s_end < 0.33 * length_px) continue;
    pf->tip_target_px[f] = pd + s_end * dir;
    pf->tip_valid[f] = true;
  }
}

void BuildPointFrame(const Frame& frame, const HandSegmentation& seg, int max_points,
                     PointFrame* out) {
  out->camera = frame.depth_camera;
  out->depth = frame.depth;
  out->mask = seg.mask;
  const int w = seg.mask.width, h = seg.mask.height;
  int count = 0;
  for (uint8_t m : seg.mask.data) count += m ? 1 : 0;
  const int stride =
      std::max(1, static_cast<int>(std::ceil(std::sqrt(double(count) / max_points))));
  out->points.clear();
  for (int y = 0; y < h; y += stride)
    for (int x = 0; x < w; x += stride)
      if (seg.mask.at(x, y) && frame.depth.at(x, y) > 0)
        out->points.push_back(out->camera.Unproject(x, y, frame.depth.at(x, y)));
  // Signed distance to the silhouette's edge (pixels): a two-pass chamfer transform from
  // the hand to each non-hand pixel and one from the background to each hand pixel, minus
  // half a pixel (the edge lies between pixel centres). Interpolated bilinearly it is 0 on
  // the edge, so a model exactly on the silhouette costs nothing.
  auto chamfer = [&](bool from_hand) {
    Image<float> d(w, h, 1e9f);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if ((seg.mask.at(x, y) != 0) == from_hand) d.at(x, y) = 0;
    auto relax = [&](int x, int y, int dx, int dy, float c) {
      const int nx = x + dx, ny = y + dy;
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) return;
      d.at(x, y) = std::min(d.at(x, y), d.at(nx, ny) + c);
    };
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        relax(x, y, -1, 0, 1.0f), relax(x, y, 0, -1, 1.0f), relax(x, y, -1, -1, 1.4142f),
            relax(x, y, 1, -1, 1.4142f);
      }
    for (int y = h - 1; y >= 0; --y)
      for (int x = w - 1; x >= 0; --x) {
        relax(x, y, 1, 0, 1.0f), relax(x, y, 0, 1, 1.0f), relax(x, y, 1, 1, 1.4142f),
            relax(x, y, -1, 1, 1.4142f);
      }
    return d;
  };
  const Image<float> outside = chamfer(true), inside = chamfer(false);
  out->distance_px = Image<float>(w, h, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      out->distance_px.at(x, y) = seg.mask.at(x, y) ? -(std::min(inside.at(x, y), 1e6f) - 0.5f)
                                                    : std::min(outside.at(x, y), 1e6f) - 0.5f;
}

}  // namespace gausshand
