#include "gausshand/fitting/model_fitting.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "gausshand/energy/energy.h"
#include "gausshand/image/quadtree.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/optimizer/optimizer.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {
namespace {

// Child bone of b (-1 for the wrist, which has five, and for distal bones).
int ChildBone(int bone) {
  if (bone == 0) return -1;
  for (int c = 1; c < kNumBones; ++c)
    if (BoneParent(c) == bone) return c;
  return -1;
}

// Finger of a distal bone (-1 otherwise).
int FingerOfDistal(int bone) {
  for (int f = 0; f < kNumFingers; ++f)
    if (DistalBone(f) == bone) return f;
  return -1;
}

// Bone direction in its own frame: unit vector towards its child (or tip); zero for the wrist.
Eigen::Vector3d BoneDirection(const SkeletonDefinition& s, int bone) {
  const int child = ChildBone(bone);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (child >= 0) v = s.bones[child].parent_from_bone_translation;
  else if (FingerOfDistal(bone) >= 0) v = s.tip_offsets[FingerOfDistal(bone)];
  return v.norm() > 1e-9 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::Zero();
}

// Index into length_factors of bone b, -1 for the wrist.
int LengthIndexOfBone(int bone) { return bone == 0 ? -1 : bone - 1; }

}  // namespace

int LengthBone(int index) {
  GH_CHECK(index >= 0 && index < kNumLengthBones, "length index out of range");
  return index + 1;
}

double BoneLength(const SkeletonDefinition& skeleton, int bone) {
  GH_CHECK(bone >= 0 && bone < kNumBones, "bone out of range");
  const int child = ChildBone(bone);
  if (child >= 0) return skeleton.bones[child].parent_from_bone_translation.norm();
  const int finger = FingerOfDistal(bone);
  return finger >= 0 ? skeleton.tip_offsets[finger].norm() : 0.0;
}

int SizeGroupOfBone(int bone) {
  GH_CHECK(bone >= 0 && bone < kNumBones, "bone out of range");
  if (bone == 0 || bone == 1) return 0;       // wrist, thumb metacarpal
  if (bone <= 3) return 1;                    // thumb phalanges
  const int k = (bone - 4) % 4;
  return k == 0 ? 0 : 2 + (bone - 4) / 4;     // metacarpal: palm; else finger 1..4 -> 2..5
}

Eigen::VectorXd HandShape::ToLogVector() const {
  Eigen::VectorXd v(kNumShapeParameters);
  v[0] = std::log(scale);
  for (int i = 0; i < kNumLengthBones; ++i) v[1 + i] = std::log(length_factors[i]);
  for (int i = 0; i < kNumSizeGroups; ++i) v[1 + kNumLengthBones + i] = std::log(size_factors[i]);
  return v;
}

HandShape HandShape::FromLogVector(const Eigen::VectorXd& v) {
  GH_CHECK(v.size() == kNumShapeParameters, "shape vector has the wrong size");
  HandShape s;
  s.scale = std::exp(v[0]);
  for (int i = 0; i < kNumLengthBones; ++i) s.length_factors[i] = std::exp(v[1 + i]);
  for (int i = 0; i < kNumSizeGroups; ++i) s.size_factors[i] = std::exp(v[1 + kNumLengthBones + i]);
  return s;
}

bool HandShape::IsValid(std::string* error) const {
  auto ok = [](double x) { return std::isfinite(x) && x >= 0.3 && x <= 3.0; };
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!ok(scale)) return fail("scale must be in [0.3, 3]");
  for (int i = 0; i < kNumLengthBones; ++i)
    if (!ok(length_factors[i]))
      return fail("length factor of " + BoneNames()[LengthBone(i)] + " must be in [0.3, 3]");
  for (int i = 0; i < kNumSizeGroups; ++i)
    if (!ok(size_factors[i])) return fail("size factor " + std::to_string(i) + " must be in [0.3, 3]");
  return true;
}

HandModel ApplyHandShape(const HandModel& base, const HandShape& shape) {
  std::string error;
  GH_CHECK(shape.IsValid(&error), error);
  HandModel out = base;
  SkeletonDefinition& s = out.skeleton;
  const double k = shape.scale;
  for (int b = 0; b < kNumBones; ++b) s.bones[b].parent_from_bone_translation *= k;
  for (auto& t : s.tip_offsets) t *= k;
  for (int i = 0; i < kNumLengthBones; ++i) {
    const int bone = LengthBone(i);
    const int child = ChildBone(bone);
    if (child >= 0) s.bones[child].parent_from_bone_translation *= shape.length_factors[i];
    else s.tip_offsets[FingerOfDistal(bone)] *= shape.length_factors[i];
  }
  for (ModelGaussian& g : out.gaussians) {
    const Eigen::Vector3d u = BoneDirection(base.skeleton, g.bone);
    const int li = LengthIndexOfBone(g.bone);
    const double along_factor = li >= 0 ? shape.length_factors[li] : 1.0;
    const double along = u.dot(g.offset);
    g.offset = k * (g.offset + (along_factor - 1.0) * along * u);
    const double size = k * shape.size_factors[SizeGroupOfBone(g.bone)];
    g.sigma *= size;
    g.axes *= size;
  }
  for (int j = 0; j < kNumJoints; ++j)
    out.joint_radii[j] *= k * shape.size_factors[SizeGroupOfBone(BoneOfJoint(j))];
  return out;
}

bool FitOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!tracker.IsValid(error)) return false;
  if (iterations < 0 || iterations > 200) return fail("iterations must be in 0..200");
  if (pose_steps < 0 || pose_steps > 50) return fail("pose_steps must be in 0..50");
  if (points_per_frame < 20) return fail("points_per_frame must be >= 20");
  if (scale_candidates.empty()) return fail("scale_candidates must not be empty");
  for (double c : scale_candidates)
    if (!(c >= 0.3 && c <= 3)) return fail("scale_candidates must be in [0.3, 3]");
  if (!(robust_scale_m > 0)) return fail("robust_scale_m must be > 0");
  if (!(model_to_data_weight >= 0)) return fail("model_to_data_weight must be >= 0");
  if (!(limit_weight >= 0)) return fail("limit_weight must be >= 0");
  if (!(fd_step > 1e-6 && fd_step < 0.1)) return fail("fd_step must be in (1e-6, 0.1)");
  if (!(max_step > 0 && max_step <= 0.5)) return fail("max_step must be in (0, 0.5]");
  if (!(length_prior_weight >= 0) || !(size_prior_weight >= 0)) return fail("prior weights must be >= 0");
  return true;
}

namespace {

// Robust residual: ~d for |d| << tau, saturating at tau (Cauchy-like, smooth).
inline double Robust(double d, double tau) { return d / std::sqrt(1.0 + (d / tau) * (d / tau)); }

// Per-frame data of the 3D fitting term: sampled back-projected hand points, and the
// silhouette's distance transform for model Gaussians that land off the hand.
struct PointFrame {
  Camera camera;
  DepthImage depth;
  Image<uint8_t> mask;
  Image<float> distance_px;  // distance to the nearest hand pixel (0 on the hand)
  std::vector<Eigen::Vector3d> points;
};

void BuildPointFrame(const Frame& frame, const HandSegmentation& seg, int max_points, PointFrame* out) {
  out->camera = frame.depth_camera;
  out->depth = frame.depth;
  out->mask = seg.mask;
  const int w = seg.mask.width, h = seg.mask.height;
  int count = 0;
  for (uint8_t m : seg.mask.data) count += m ? 1 : 0;
  const int stride = std::max(1, static_cast<int>(std::ceil(std::sqrt(double(count) / max_points))));
  out->points.clear();
  for (int y = 0; y < h; y += stride)
    for (int x = 0; x < w; x += stride)
      if (seg.mask.at(x, y) && frame.depth.at(x, y) > 0)
        out->points.push_back(out->camera.Unproject(x + 0.5, y + 0.5, frame.depth.at(x, y)));
  // Two-pass chamfer distance transform (3-4 weights / 3 ~ pixels).
  out->distance_px = Image<float>(w, h, 1e9f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (seg.mask.at(x, y)) out->distance_px.at(x, y) = 0;
  auto relax = [&](int x, int y, int dx, int dy, float c) {
    const int nx = x + dx, ny = y + dy;
    if (nx < 0 || ny < 0 || nx >= w || ny >= h) return;
    out->distance_px.at(x, y) = std::min(out->distance_px.at(x, y), out->distance_px.at(nx, ny) + c);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      relax(x, y, -1, 0, 1.0f), relax(x, y, 0, -1, 1.0f), relax(x, y, -1, -1, 1.4142f), relax(x, y, 1, -1, 1.4142f);
    }
  for (int y = h - 1; y >= 0; --y)
    for (int x = w - 1; x >= 0; --x) {
      relax(x, y, 1, 0, 1.0f), relax(x, y, 0, 1, 1.0f), relax(x, y, 1, 1, 1.4142f), relax(x, y, -1, 1, 1.4142f);
    }
}

// Residuals of one frame for a posed model: points to the nearest 1-sigma sphere
// (data -> model), and model Gaussians' front surfaces in observed free space
// (model -> data), both robust, normalised so that the sum of squares is a mean.
void FrameResiduals(const HandModel& model, const Skeleton& skeleton, const Dofs& dofs,
                    const PointFrame& pf, const FitOptions& o, std::vector<WorldGaussian>* work,
                    Eigen::VectorXd* r) {
  PoseKinematics kin;
  skeleton.Compute(dofs, &kin);
  PoseGaussians(model, kin, work);
  const std::vector<WorldGaussian>& g = *work;
  const size_t np = pf.points.size(), ng = g.size();
  r->resize(np + ng + kNumDofs);
  std::vector<double> radius(ng);
  for (size_t i = 0; i < ng; ++i)
    radius[i] = g[i].sigma > 0 ? g[i].sigma : std::sqrt(g[i].covariance.trace() / 3.0);
  const double wp = 1.0 / std::sqrt(double(std::max<size_t>(np, 1)));
  for (size_t k = 0; k < np; ++k) {
    double best = 1e9;
    for (size_t i = 0; i < ng; ++i) best = std::min(best, (pf.points[k] - g[i].mean).norm() - radius[i]);
    (*r)[k] = wp * Robust(best, o.robust_scale_m);
  }
  const double wm = std::sqrt(o.model_to_data_weight / double(std::max<size_t>(ng, 1)));
  for (size_t i = 0; i < ng; ++i) {
    const Eigen::Vector3d& m = g[i].mean;
    double e = 0;
    if (m.z() > 0.05) {
      // Bilinear lookups keep the residual smooth in the pose (finite differences).
      const Eigen::Vector2d px = pf.camera.Project(m) - Eigen::Vector2d(0.5, 0.5);
      const int x0 = static_cast<int>(std::floor(px.x())), y0 = static_cast<int>(std::floor(px.y()));
      const double fx = px.x() - x0, fy = px.y() - y0;
      const double front = m.z() - radius[i];
      if (!pf.mask.Contains(x0, y0) || !pf.mask.Contains(x0 + 1, y0 + 1)) {
        e = 0;  // off the image: no evidence either way (a penalty would shrink the hand)
      } else {
        double dist = 0, depth = 0, wsum = 0;
        for (int k = 0; k < 4; ++k) {
          const int x = x0 + (k & 1), y = y0 + (k >> 1);
          const double w = ((k & 1) ? fx : 1 - fx) * ((k >> 1) ? fy : 1 - fy);
          dist += w * pf.distance_px.at(x, y);
          if (pf.mask.at(x, y) && pf.depth.at(x, y) > 0) {
            depth += w * pf.depth.at(x, y);
            wsum += w;
          }
        }
        e = dist * m.z() / pf.camera.fx;  // over empty space: distance to the silhouette
        if (wsum > 0) e += wsum * std::max(0.0, depth / wsum - front);  // in front of the surface
      }
    }
    (*r)[np + i] = wm * Robust(e, o.robust_scale_m);
  }
  // Joint limits as soft residuals (clamping would break the Gauss-Newton model).
  const DofLimits& lim = skeleton.definition().limits;
  const double wl = std::sqrt(o.limit_weight);
  for (int k = 0; k < kNumDofs; ++k) {
    double v = 0;
    if (k >= 6) v = std::max(0.0, lim.lower[k] - dofs[k]) + std::max(0.0, dofs[k] - lim.upper[k]);
    (*r)[np + ng + k] = wl * v;
  }
}

}  // namespace

Status FitHandModel(const std::vector<Frame>& frames, const HandModel& initial,
                    const Dofs* initial_pose, const FitOptions& options, FitSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("fit options: " + error);
  if (!initial.IsValid(&error)) return Status::Error("initial model: " + error);
  if (frames.empty()) return Status::Error("no frames to fit");
  FitSummary out;

  // 1. Initial poses: track the frames with the initial model (the tracking energy).
  std::unique_ptr<Tracker> tracker;
  GH_RETURN_IF_ERROR(Tracker::Create(initial, options.tracker, &tracker));
  if (initial_pose != nullptr) GH_RETURN_IF_ERROR(tracker->Initialize(*initial_pose));
  const Skeleton initial_skeleton(initial.skeleton);
  std::vector<PointFrame> data;
  data.reserve(frames.size());
  std::vector<int> frame_of_data;
  std::vector<Dofs> poses;
  out.poses.assign(frames.size(), Dofs::Zero());
  out.tracked.assign(frames.size(), false);
  HandSegmenter segmenter;
  for (size_t i = 0; i < frames.size(); ++i) {
    const TrackResult r = tracker->Track(frames[i]);
    if (!r.status.ok()) return r.status.WithContext("frame " + std::to_string(i));
    out.poses[i] = r.dofs;
    if (!r.hand_found) continue;
    out.tracked[i] = true;
    PoseKinematics kin;
    initial_skeleton.Compute(r.dofs, &kin);
    WristHint hint;
    hint.wrist_m = kin.world_from_bone[0].translation();
    hint.direction = (kin.world_from_bone[9].translation() - hint.wrist_m).normalized();
    HandSegmentation seg;
    GH_RETURN_IF_ERROR(segmenter.Segment(frames[i].depth, frames[i].depth_camera,
                                         options.tracker.segmentation,
                                         options.tracker.wrist_hint_from_pose ? &hint : nullptr, &seg));
    if (!seg.found) continue;
    PointFrame pf;
    BuildPointFrame(frames[i], seg, options.points_per_frame, &pf);
    if (pf.points.size() < 20) continue;
    data.push_back(std::move(pf));
    frame_of_data.push_back(static_cast<int>(i));
    poses.push_back(r.dofs);
  }
  if (data.size() < 2) return Status::Error("fewer than two frames with a hand to fit");
  const int n = static_cast<int>(data.size());
  int evaluations = 0;
  std::vector<WorldGaussian> work;

  // Mean over frames of the sum of squared residuals, plus the prior (minimized).
  auto frame_cost = [&](const HandModel& model, const Skeleton& sk, int f, const Dofs& d) {
    Eigen::VectorXd r;
    FrameResiduals(model, sk, d, data[f], options, &work, &r);
    ++evaluations;
    return r.squaredNorm();
  };
  auto prior_residuals = [&](const HandShape& shape) {
    Eigen::VectorXd p(kNumLengthBones + kNumSizeGroups);
    for (int i = 0; i < kNumLengthBones; ++i)
      p[i] = std::sqrt(options.length_prior_weight) * std::log(shape.length_factors[i]);
    for (int i = 0; i < kNumSizeGroups; ++i)
      p[kNumLengthBones + i] = std::sqrt(options.size_prior_weight) * std::log(shape.size_factors[i]);
    return p;
  };
  auto total_cost = [&](const HandShape& shape, const std::vector<Dofs>& p) {
    const HandModel model = ApplyHandShape(initial, shape);
    const Skeleton sk(model.skeleton);
    double c = 0;
    for (int f = 0; f < n; ++f) c += frame_cost(model, sk, f, p[f]);
    return c / n + prior_residuals(shape).squaredNorm();
  };

  // Levenberg-Marquardt on one frame's pose (26 DOFs, forward-difference Jacobian,
  // rotation DOFs stepped as left increments, finger DOFs clamped into the limits).
  auto refine_pose = [&](const HandModel& model, const Skeleton& sk, int f, int steps) {
    Dofs d = poses[f];
    Eigen::VectorXd r0, r1;
    FrameResiduals(model, sk, d, data[f], options, &work, &r0);
    double lambda = 1e-3;
    for (int it = 0; it < steps; ++it) {
      Eigen::MatrixXd J(r0.size(), kNumDofs);
      for (int k = 0; k < kNumDofs; ++k) {
        Dofs step = Dofs::Zero();
        step[k] = k < 3 ? 1e-4 : 1e-3;
        FrameResiduals(model, sk, ApplyStep(d, step), data[f], options, &work, &r1);
        J.col(k) = (r1 - r0) / step[k];
      }
      evaluations += kNumDofs + 1;
      const Eigen::MatrixXd A = J.transpose() * J;
      const Eigen::VectorXd b = -J.transpose() * r0;
      bool improved = false;
      for (int tries = 0; tries < 6 && !improved; ++tries) {
        Eigen::MatrixXd Ad = A;
        for (int k = 0; k < kNumDofs; ++k) Ad(k, k) += lambda * (A(k, k) + 1e-6);
        const Eigen::VectorXd delta = Ad.ldlt().solve(b);
        Dofs step = delta;
        const Dofs candidate = ApplyStep(d, step);
        FrameResiduals(model, sk, candidate, data[f], options, &work, &r1);
        ++evaluations;
        if (r1.squaredNorm() < r0.squaredNorm()) {
          d = candidate;
          r0 = r1;
          lambda = std::max(1e-6, lambda * 0.3);
          improved = true;
        } else {
          lambda *= 10;
        }
      }
      if (!improved) break;
    }
    poses[f] = d;
  };

  // Coarse search over the global scale first (the cost is not convex in it: a smaller
  // hand must also move towards the camera): for each candidate, wrist translations are
  // scaled about the camera centre (same projection) and the poses re-fitted.
  HandShape shape;
  double current = std::numeric_limits<double>::infinity();
  {
    const std::vector<Dofs> tracked_poses = poses;
    std::vector<Dofs> best_poses = poses;
    for (double scale : options.scale_candidates) {
      HandShape candidate;
      candidate.scale = scale;
      const HandModel model = ApplyHandShape(initial, candidate);
      const Skeleton sk(model.skeleton);
      // Re-track the frames with this scale (the tracker's poses are much better starting
      // points than rescaled ones), then refine the poses on the fitting cost.
      std::unique_ptr<Tracker> t;
      GH_RETURN_IF_ERROR(Tracker::Create(model, options.tracker, &t));
      if (initial_pose != nullptr) {
        Dofs p0 = *initial_pose;
        GH_RETURN_IF_ERROR(t->Initialize(p0));
      }
      int next = 0;
      for (size_t i = 0; i < frames.size() && next < n; ++i) {
        const TrackResult r = t->Track(frames[i]);
        if (static_cast<int>(i) != frame_of_data[next]) continue;
        poses[next] = r.hand_found ? r.dofs : tracked_poses[next];
        ++next;
      }
      for (int f = 0; f < n; ++f) refine_pose(model, sk, f, options.pose_steps);
      const double c = total_cost(candidate, poses);
      if (c < current) {
        current = c;
        shape = candidate;
        best_poses = poses;
      }
    }
    poses = best_poses;
  }
  out.initial_objective = current;
  const int active = options.fit_sizes ? kNumShapeParameters : 1 + kNumLengthBones;
  out.message = "finished " + std::to_string(options.iterations) + " iterations";
  // Joint Levenberg-Marquardt over the shape (26 log parameters) and all poses (26 DOFs
  // per frame): forward-difference Jacobian, block structure (a frame's residuals depend on
  // the shape and on its own pose only), dense normal equations (26 (n + 1) unknowns).
  const int m = kNumShapeParameters + kNumDofs * n;
  double lambda = 1e-3;
  const double wf = 1.0 / std::sqrt(double(n));
  for (int it = 0; it < options.iterations; ++it) {
    const Eigen::VectorXd x = shape.ToLogVector();
    const HandModel model = ApplyHandShape(initial, shape);
    const Skeleton sk(model.skeleton);
    std::vector<Eigen::VectorXd> r0(n), r1;
    for (int f = 0; f < n; ++f) {
      FrameResiduals(model, sk, poses[f], data[f], options, &work, &r0[f]);
      r0[f] *= wf;
    }
    // Shape columns for every frame.
    std::vector<Eigen::MatrixXd> js(n), jp(n);
    for (int f = 0; f < n; ++f) {
      js[f] = Eigen::MatrixXd::Zero(r0[f].size(), kNumShapeParameters);
      jp[f] = Eigen::MatrixXd::Zero(r0[f].size(), kNumDofs);
    }
    Eigen::VectorXd r;
    for (int k = 0; k < active; ++k) {
      Eigen::VectorXd xp = x;
      xp[k] += options.fd_step;
      const HandModel mk = ApplyHandShape(initial, HandShape::FromLogVector(xp));
      const Skeleton sk_k(mk.skeleton);
      for (int f = 0; f < n; ++f) {
        FrameResiduals(mk, sk_k, poses[f], data[f], options, &work, &r);
        js[f].col(k) = (wf * r - r0[f]) / options.fd_step;
      }
      evaluations += n;
    }
    for (int f = 0; f < n; ++f) {
      for (int k = 0; k < kNumDofs; ++k) {
        Dofs step = Dofs::Zero();
        step[k] = k < 3 ? 1e-4 : 1e-3;
        FrameResiduals(model, sk, ApplyStep(poses[f], step), data[f], options, &work, &r);
        jp[f].col(k) = (wf * r - r0[f]) / step[k];
      }
      evaluations += kNumDofs;
    }
    // Normal equations.
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, m);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
    const Eigen::VectorXd pr = prior_residuals(shape);
    // Prior: d/dx of sqrt(w) * x is sqrt(w) on the length and size parameters.
    for (int i = 0; i < kNumLengthBones + kNumSizeGroups; ++i) {
      const double w = i < kNumLengthBones ? options.length_prior_weight : options.size_prior_weight;
      A(1 + i, 1 + i) += w;
      b[1 + i] -= std::sqrt(w) * pr[i];
    }
    for (int f = 0; f < n; ++f) {
      const int o = kNumShapeParameters + kNumDofs * f;
      A.topLeftCorner(kNumShapeParameters, kNumShapeParameters) += js[f].transpose() * js[f];
      A.block(o, o, kNumDofs, kNumDofs) += jp[f].transpose() * jp[f];
      const Eigen::MatrixXd c = js[f].transpose() * jp[f];
      A.block(0, o, kNumShapeParameters, kNumDofs) += c;
      A.block(o, 0, kNumDofs, kNumShapeParameters) += c.transpose();
      b.head(kNumShapeParameters) -= js[f].transpose() * r0[f];
      b.segment(o, kNumDofs) -= jp[f].transpose() * r0[f];
    }
    FitIteration record;
    for (int tries = 0; tries < 8; ++tries) {
      Eigen::MatrixXd Ad = A;
      for (int k = 0; k < m; ++k) {
        const bool inactive = k < kNumShapeParameters && k >= active;
        Ad(k, k) += lambda * (A(k, k) + 1e-12) + (inactive ? 1.0 : 0.0);
      }
      Eigen::VectorXd delta = Ad.ldlt().solve(b);
      if (!delta.allFinite()) {
        lambda *= 10;
        continue;
      }
      Eigen::VectorXd ds = delta.head(kNumShapeParameters);
      const double biggest = ds.cwiseAbs().maxCoeff();
      if (biggest > options.max_step) delta *= options.max_step / biggest;
      ds = delta.head(kNumShapeParameters);
      const HandShape candidate = HandShape::FromLogVector(x + ds);
      if (!candidate.IsValid(nullptr)) {
        lambda *= 10;
        continue;
      }
      const HandModel cm = ApplyHandShape(initial, candidate);
      const Skeleton csk(cm.skeleton);
      std::vector<Dofs> cp(n);
      for (int f = 0; f < n; ++f) {
        const Dofs step = delta.segment(kNumShapeParameters + kNumDofs * f, kNumDofs);
        cp[f] = ApplyStep(poses[f], step);
      }
      const double c = total_cost(candidate, cp);
      if (c < current) {
        shape = candidate;
        poses = cp;
        record.step = ds.cwiseAbs().maxCoeff();
        current = c;
        lambda = std::max(1e-7, lambda * 0.3);
        break;
      }
      lambda *= 10;
    }
    record.objective = current;
    record.scale = shape.scale;
    out.iterations.push_back(record);
    if (record.step == 0) {
      out.message = "converged after " + std::to_string(it + 1) + " iterations (no improving step)";
      break;
    }
  }

  out.final_objective = current;
  out.shape = shape;
  out.model = ApplyHandShape(initial, shape);
  out.model.name = initial.name + "_fitted";
  for (int f = 0; f < n; ++f) out.poses[frame_of_data[f]] = poses[f];
  out.energy_evaluations = evaluations;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  *summary = std::move(out);
  return Status::Ok();
}

}  // namespace gausshand
