#include "gausshand/fitting/model_fitting.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include "gausshand/energy/energy.h"
#include "gausshand/image/quadtree.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/optimizer/optimizer.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/mesh/rasterizer.h"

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
  const int f = FingerOfBone(bone);
  return f >= 0 && DistalBone(f) == bone ? f : -1;
}

// Bone direction in its own frame: unit vector towards its child (or tip); zero for the wrist.
Eigen::Vector3d BoneDirection(const SkeletonDefinition& s, int bone) {
  const int child = ChildBone(bone);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (child >= 0)
    v = s.bones[child].parent_from_bone_translation;
  else if (FingerOfDistal(bone) >= 0)
    v = s.tip_offsets[FingerOfDistal(bone)];
  return v.norm() > 1e-9 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::Zero();
}

// Index into length_factors of bone b, -1 for the wrist.
int LengthIndexOfBone(int bone) { return bone == 0 ? -1 : bone - 1; }

// The wrist and the four finger metacarpals (FitOptions::palm_surface).
bool IsPalmBone(int bone) { return bone == 0 || IsFingerMetacarpal(bone); }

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
  if (bone == 0 || bone == 1) return 0;  // wrist, thumb metacarpal
  if (bone <= 3) return 1;               // thumb phalanges
  return IsFingerMetacarpal(bone) ? 0 : 1 + FingerOfBone(bone);  // palm; finger 1..4 -> 2..5
}

double HandShape::TotalLengthFactor(int i) const {
  const int bone = LengthBone(i);
  return length_factors[i] * (IsPhalanxBone(bone) ? finger_factors[FingerOfBone(bone)] : 1.0);
}

Eigen::VectorXd HandShape::ToLogVector() const {
  Eigen::VectorXd v(kNumShapeParameters);
  v[0] = std::log(scale);
  for (int f = 0; f < kNumFingers; ++f) v[1 + f] = std::log(finger_factors[f]);
  for (int i = 0; i < kNumLengthBones; ++i) v[1 + kNumFingers + i] = std::log(length_factors[i]);
  for (int i = 0; i < kNumSizeGroups; ++i)
    v[1 + kNumFingers + kNumLengthBones + i] = std::log(size_factors[i]);
  return v;
}

HandShape HandShape::FromLogVector(const Eigen::VectorXd& v) {
  GH_CHECK(v.size() == kNumShapeParameters, "shape vector has the wrong size");
  HandShape s;
  s.scale = std::exp(v[0]);
  for (int f = 0; f < kNumFingers; ++f) s.finger_factors[f] = std::exp(v[1 + f]);
  for (int i = 0; i < kNumLengthBones; ++i) s.length_factors[i] = std::exp(v[1 + kNumFingers + i]);
  for (int i = 0; i < kNumSizeGroups; ++i)
    s.size_factors[i] = std::exp(v[1 + kNumFingers + kNumLengthBones + i]);
  return s;
}

bool HandShape::IsValid(std::string* error) const {
  auto ok = [](double x) { return std::isfinite(x) && x >= 0.3 && x <= 3.0; };
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!ok(scale)) return fail("scale must be in [0.3, 3]");
  for (int f = 0; f < kNumFingers; ++f)
    if (!ok(finger_factors[f]))
      return fail("finger factor " + std::to_string(f) + " must be in [0.3, 3]");
  for (int i = 0; i < kNumLengthBones; ++i)
    if (!ok(TotalLengthFactor(i)))
      return fail("total length factor of " + BoneNames()[LengthBone(i)] + " must be in [0.3, 3]");
  for (int i = 0; i < kNumLengthBones; ++i)
    if (!ok(length_factors[i]))
      return fail("length factor of " + BoneNames()[LengthBone(i)] + " must be in [0.3, 3]");
  for (int i = 0; i < kNumSizeGroups; ++i)
    if (!ok(size_factors[i]))
      return fail("size factor " + std::to_string(i) + " must be in [0.3, 3]");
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
    const double factor = shape.TotalLengthFactor(i);
    if (child >= 0)
      s.bones[child].parent_from_bone_translation *= factor;
    else
      s.tip_offsets[FingerOfDistal(bone)] *= factor;
  }
  for (ModelGaussian& g : out.gaussians) {
    const Eigen::Vector3d u = BoneDirection(base.skeleton, g.bone);
    const int li = LengthIndexOfBone(g.bone);
    const double along_factor = li >= 0 ? shape.TotalLengthFactor(li) : 1.0;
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
  if (search_passes < 1 || search_passes > 5) return fail("search_passes must be in 1..5");
  if (final_starts < 1 || final_starts > 20) return fail("final_starts must be in 1..20");
  if (!(search_frame_fraction > 0 && search_frame_fraction <= 1))
    return fail("search_frame_fraction must be in (0, 1]");
  for (double c : fine_scale_factors)
    if (!(c >= 0.5 && c <= 2)) return fail("fine_scale_factors must be in [0.5, 2]");
  for (double c : scale_candidates)
    if (!(c >= 0.3 && c <= 3)) return fail("scale_candidates must be in [0.3, 3]");
  if (!(robust_scale_m > 0)) return fail("robust_scale_m must be > 0");
  if (!(model_to_data_weight >= 0)) return fail("model_to_data_weight must be >= 0");
  if (!(limit_weight >= 0)) return fail("limit_weight must be >= 0");
  if (!(curl_prior_weight >= 0)) return fail("curl_prior_weight must be >= 0");
  if (!(curl_prior_scale_rad >= 0)) return fail("curl_prior_scale_rad must be >= 0");
  if (!(fd_step > 1e-6 && fd_step < 0.1)) return fail("fd_step must be in (1e-6, 0.1)");
  if (!(max_step > 0 && max_step <= 0.5)) return fail("max_step must be in (0, 0.5]");
  if (!(length_prior_weight >= 0) || !(size_prior_weight >= 0) || !(finger_prior_weight >= 0))
    return fail("prior weights must be >= 0");
  if (!(tip_weight >= 0)) return fail("tip_weight must be >= 0");
  for (double k : tip_surface_sigmas)
    if (!(k >= 0 && k <= 5)) return fail("tip_surface_sigmas must be in [0, 5]");
  if (!(surface_border_tolerance_m >= 0)) return fail("surface_border_tolerance_m must be >= 0");
  if (!(surface_forearm_m >= 0 && surface_forearm_m <= 0.3))
    return fail("surface_forearm_m must be in [0, 0.3]");
  if (!surface_mesh.positions.empty() && !palm_surface.empty())
    return fail("surface_mesh and palm_surface exclude each other");
  for (const ModelGaussian& g : palm_surface) {
    if (!IsPalmBone(g.bone))
      return fail("palm_surface: Gaussians must ride on the wrist or a finger metacarpal");
    if (!(g.axes.minCoeff() > 0) || !g.axes.allFinite())
      return fail("palm_surface: axes must be positive");
  }
  return true;
}

namespace {

// Curl prior residuals per frame: PIP and DIP of index..little.
constexpr int kNumCurlResiduals = 8;

// Robust residual: ~d for |d| << tau, saturating at tau (Cauchy-like, smooth).
inline double Robust(double d, double tau) { return d / std::sqrt(1.0 + (d / tau) * (d / tau)); }

// The skinned template surface of FitOptions::surface_mesh: per vertex its influences,
// each offset split into its components along and across the bone in the bone's rest frame
// (of the initial model's skeleton), so that a shape stretches them by the bone's factors.
struct SurfaceTemplate {
  struct Influence {
    int bone = 0;
    double weight = 0;
    Eigen::Vector3d along = Eigen::Vector3d::Zero();   // offset component along the bone
    Eigen::Vector3d across = Eigen::Vector3d::Zero();  // the rest of the offset
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // rest normal in the bone's frame
  };
  std::vector<int> begin;  // per vertex, into influences (size vertices + 1)
  std::vector<Influence> influences;
  std::vector<std::array<int, 3>> triangles;
  std::vector<uint8_t> triangle_labels;            // all 1 (the rasterizer wants labels)
  std::vector<std::vector<int>> vertex_triangles;  // triangles around each vertex
  SkeletonDefinition rest;                         // the initial model's skeleton
  std::array<double, kNumBones> rest_radius{};     // mean Gaussian radius per bone (initial)
  int num_vertices() const { return static_cast<int>(begin.size()) - 1; }
};

// Per-frame data of the 3D fitting term: sampled back-projected hand points, and the
// silhouette's distance transform for model Gaussians that land off the hand.
struct PointFrame {
  Camera camera;
  DepthImage depth;
  Image<uint8_t> mask;
  Image<float> distance_px;  // signed distance to the silhouette's edge (pixels, < 0 inside)
  std::vector<Eigen::Vector3d> points;
  // Fingertip targets (pixels): where the finger's silhouette ends along the projected
  // last phalanges of the current pose; refreshed by FindTipTargets (ICP-like).
  std::array<Eigen::Vector2d, kNumFingers> tip_target_px;
  std::array<bool, kNumFingers> tip_valid{};
  // Template surface (FitOptions::surface_mesh; null: the model's Gaussians), refreshed with
  // the fingertip targets: `posed` holds the template vertices the residuals need, the
  // `num_visible` the camera sees in the current pose first; per point, its nearest surface
  // point as a triangle (indices into `posed`, -1: none) with barycentric weights.
  const SurfaceTemplate* surface = nullptr;
  std::vector<int> posed;
  int num_visible = 0;
  std::vector<std::array<int, 3>> point_triangle;
  std::vector<Eigen::Vector3d> point_barycentric;
};

// Model tip of finger f in the pose, and the base of its last two phalanges (the PIP joint;
// the thumb's MCP joint), where the fingertip search starts.
void TipAndBase(const SkeletonDefinition& def, const PoseKinematics& kin, int f,
                Eigen::Vector3d* tip, Eigen::Vector3d* base) {
  const int distal = DistalBone(f);
  *base = kin.world_from_bone[BoneParent(distal)].translation();
  *tip = kin.world_from_bone[distal] * def.tip_offsets[f];
}

// The model's surface tip of finger f: over the Gaussians on its distal bone, the farthest
// point along base -> tip (TipAndBase) of their spheres of `sigmas` standard deviations,
// in the camera frame.
Eigen::Vector3d ModelSurfaceTip(const std::vector<WorldGaussian>& g,
                                const std::vector<double>& radius, const Eigen::Vector3d& distal,
                                const Eigen::Vector3d& tip, int f, double sigmas) {
  const Eigen::Vector3d u = (tip - distal).normalized();
  Eigen::Vector3d best = tip;
  double best_s = -1e9;
  for (size_t i = 0; i < g.size(); ++i) {
    if (g[i].bone != DistalBone(f)) continue;
    const Eigen::Vector3d q = g[i].mean + sigmas * radius[i] * u;
    const double s = u.dot(q - distal);
    if (s > best_s) best_s = s, best = q;
  }
  return best;
}

// For each finger, marches in the image from the model's PIP joint (thumb: MCP) towards the
// model's fingertip until the pixel leaves the hand silhouette or jumps in depth by more than
// `jump_m` from the depth expected along the bone: that point is the finger's data tip. A
// finger is skipped when its last phalanges are foreshortened (pointing at the camera: less
// than half their length in the image), the start is off the silhouette, the march
// leaves the image or runs more than `reach_m` beyond the model's tip (finger over the palm).
void FindSurfaceTargets(const HandModel& model, const PoseKinematics& kin, PointFrame* pf);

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

// How far a model surface point q (camera frame; `front_z` its depth) lies in observed free
// space: over a non-hand pixel, the distance to the silhouette (metres at q's depth); over
// the hand (`with_depth_gap`), the depth by which it is in front of the observed surface.
// Bilinear, so smooth in q; 0 off the image (no evidence either way: a penalty would shrink
// the hand).
double FreeSpaceDistance(const PointFrame& pf, const Eigen::Vector3d& q, double front_z,
                         bool with_depth_gap = true) {
  const Eigen::Vector2d px = pf.camera.Project(q);  // pixel centres at integer coordinates
  const int x0 = static_cast<int>(std::floor(px.x())), y0 = static_cast<int>(std::floor(px.y()));
  if (!pf.mask.Contains(x0, y0) || !pf.mask.Contains(x0 + 1, y0 + 1)) return 0.0;
  const double fx = px.x() - x0, fy = px.y() - y0;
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
  double e = std::max(0.0, dist) * q.z() / pf.camera.fx;
  if (wsum > 0 && with_depth_gap) e += wsum * std::max(0.0, depth / wsum - front_z);
  return e;
}

// Signed distance (metres) of x from the 1-sigma surface of g, measured along the ray from
// its centre: |q| - sigma for a sphere; |q| (1 - 1 / m), m = sqrt(q^T S^-1 q) (the Mahalanobis
// norm, `information` = S^-1) for an ellipsoid. Negative inside.
double SurfaceDistance(const WorldGaussian& g, double radius, const Eigen::Matrix3d& information,
                       const Eigen::Vector3d& x) {
  const Eigen::Vector3d q = x - g.mean;
  if (g.sigma > 0) return q.norm() - radius;
  const double m = std::sqrt(q.dot(information * q));
  if (m < 1e-9) return -radius;
  return q.norm() * (1.0 - 1.0 / m);
}

// OK when `mesh` is the one `model` was built from: same handedness, and its 26 rest joints
// within 1 mm of the model's.
Status CheckMeshIsModels(const HandMesh& mesh, const HandModel& model) {
  if (mesh.handedness != model.skeleton.handedness)
    return Status::Error("mesh and model have different handedness");
  const HandJoints joints = ComputeJoints(Skeleton(model.skeleton), Dofs::Zero());
  const std::array<Eigen::Vector3d, kNumJoints> mesh_joints = MeshRestJoints(mesh);
  for (int j = 0; j < kNumJoints; ++j)
    if ((joints.positions[j] - mesh_joints[j]).norm() > 1e-3)
      return Status::Error("the mesh's rest joints are not the model's (joint " +
                           std::to_string(j) + " more than 1 mm away)");
  return Status::Ok();
}

// Mean radius of the Gaussians on each bone (0 for a bone without one).
std::array<double, kNumBones> MeanRadiusPerBone(const HandModel& model) {
  std::array<double, kNumBones> sum{}, count{};
  for (const ModelGaussian& g : model.gaussians) {
    sum[g.bone] += g.sigma > 0 ? g.sigma : std::sqrt(g.axes.squaredNorm() / 3.0);
    count[g.bone] += 1;
  }
  for (int b = 0; b < kNumBones; ++b) sum[b] = count[b] > 0 ? sum[b] / count[b] : 0.0;
  return sum;
}

// Builds the template from a mesh whose rest joints are `model`'s; the mesh's boundary loop
// farthest towards the elbow (+z of the wrist frame) is extruded by `forearm_m` in rings of
// 5 mm, rigid to the wrist bone.
Status BuildSurfaceTemplate(const HandMesh& mesh, const HandModel& model, double forearm_m,
                            SurfaceTemplate* out) {
  GH_RETURN_IF_ERROR(CheckMeshIsModels(mesh, model));
  if (mesh.bones.size() != mesh.positions.size() || mesh.weights.size() != mesh.positions.size() ||
      mesh.normals.size() != mesh.positions.size() || mesh.triangles.empty())
    return Status::Error("surface mesh: positions, normals, skin and triangles do not match");
  const Skeleton skeleton(model.skeleton);
  PoseKinematics rest;
  skeleton.Compute(Dofs::Zero(), &rest);
  SurfaceTemplate t;
  t.rest = model.skeleton;
  t.rest_radius = MeanRadiusPerBone(model);
  auto add_influence = [&](int bone, double w, const Eigen::Vector3d& x, const Eigen::Vector3d& n) {
    SurfaceTemplate::Influence in;
    in.bone = bone;
    in.weight = w;
    const Eigen::Vector3d o = rest.world_from_bone[bone].inverse() * x;
    const Eigen::Vector3d u = BoneDirection(model.skeleton, bone);
    in.along = u.dot(o) * u;
    in.across = o - in.along;
    in.normal = rest.world_from_bone[bone].linear().transpose() * n;
    t.influences.push_back(in);
  };
  const int nv = static_cast<int>(mesh.positions.size());
  for (int v = 0; v < nv; ++v) {
    t.begin.push_back(static_cast<int>(t.influences.size()));
    for (int k = 0; k < 4; ++k)
      if (mesh.weights[v][k] > 0 && mesh.bones[v][k] >= 0 && mesh.bones[v][k] < kNumBones)
        add_influence(mesh.bones[v][k], mesh.weights[v][k], mesh.positions[v].cast<double>(),
                      mesh.normals[v].cast<double>().normalized());
  }
  t.triangles = mesh.triangles;
  // Boundary edges (used by one triangle), chained into loops.
  std::map<std::pair<int, int>, int> edge_count;
  for (const auto& tri : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      const int a = tri[e], b = tri[(e + 1) % 3];
      ++edge_count[{std::min(a, b), std::max(a, b)}];
    }
  std::map<int, std::vector<int>> next;
  for (const auto& tri : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      const int a = tri[e], b = tri[(e + 1) % 3];
      if (edge_count[{std::min(a, b), std::max(a, b)}] == 1) next[a].push_back(b);
    }
  std::vector<int> best_loop;
  double best_z = -1e9;
  std::set<int> seen;
  for (const auto& [start, unused] : next) {
    if (seen.count(start)) continue;
    std::vector<int> loop;
    int v = start;
    while (!seen.count(v) && next.count(v)) {
      seen.insert(v);
      loop.push_back(v);
      v = next[v].front();
    }
    if (v != start || loop.size() < 6) continue;
    double z = 0;
    for (int i : loop) z += mesh.positions[i].z();
    z /= loop.size();
    if (z > best_z) best_z = z, best_loop = loop;
  }
  if (forearm_m > 0 && !best_loop.empty()) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int i : best_loop) centre += mesh.positions[i].cast<double>();
    centre /= best_loop.size();
    const int rings = std::max(1, static_cast<int>(std::round(forearm_m / 0.005)));
    const int m = static_cast<int>(best_loop.size());
    std::vector<int> previous = best_loop;
    for (int r = 1; r <= rings; ++r) {
      std::vector<int> ring(m);
      for (int i = 0; i < m; ++i) {
        Eigen::Vector3d x = mesh.positions[best_loop[i]].cast<double>();
        x.z() = std::max(x.z(), centre.z()) + forearm_m * r / rings;
        Eigen::Vector3d n = x - centre;
        n.z() = 0;
        ring[i] = t.num_vertices() + 1;
        t.begin.push_back(static_cast<int>(t.influences.size()));
        add_influence(0, 1.0, x, n.normalized());
      }
      for (int i = 0; i < m; ++i) {
        const int j = (i + 1) % m;
        t.triangles.push_back({previous[i], previous[j], ring[i]});
        t.triangles.push_back({previous[j], ring[j], ring[i]});
      }
      previous = ring;
    }
  }
  t.begin.push_back(static_cast<int>(t.influences.size()));
  t.triangle_labels.assign(t.triangles.size(), 1);
  t.vertex_triangles.assign(t.num_vertices(), {});
  for (size_t i = 0; i < t.triangles.size(); ++i)
    for (int v : t.triangles[i]) t.vertex_triangles[v].push_back(static_cast<int>(i));
  *out = std::move(t);
  return Status::Ok();
}

// Per-bone stretch of the template for `model` (the initial model with a shape): along each
// bone, its length over the rest length; across it, its Gaussians' mean radius over the
// rest radius (the scale times the size factor); the wrist bone and bones without a length
// or Gaussians take the across factor of their nearest ancestor that has one.
void SurfaceFactors(const SurfaceTemplate& t, const HandModel& model,
                    std::array<double, kNumBones>* along, std::array<double, kNumBones>* across) {
  const std::array<double, kNumBones> radius = MeanRadiusPerBone(model);
  for (int b = 0; b < kNumBones; ++b) {
    int a = b;
    while (a > 0 && !(t.rest_radius[a] > 0)) a = BoneParent(a);
    (*across)[b] = t.rest_radius[a] > 0 ? radius[a] / t.rest_radius[a] : 1.0;
    const double l0 = BoneLength(t.rest, b);
    (*along)[b] = (b > 0 && l0 > 0) ? BoneLength(model.skeleton, b) / l0 : (*across)[b];
  }
}

// 0, 1, ..., n - 1 for the template's n vertices.
std::vector<int> AllVertices(const SurfaceTemplate& t) {
  std::vector<int> all(t.num_vertices());
  for (int i = 0; i < t.num_vertices(); ++i) all[i] = i;
  return all;
}

// Posed positions (and unit normals, when `normals` is not null) of the template vertices
// `which` for `model` in pose `kin` (camera frame).
void PoseSurfaceVertices(const SurfaceTemplate& t, const HandModel& model,
                         const PoseKinematics& kin, const std::vector<int>& which,
                         std::vector<Eigen::Vector3d>* positions,
                         std::vector<Eigen::Vector3d>* normals) {
  std::array<double, kNumBones> along, across;
  SurfaceFactors(t, model, &along, &across);
  positions->resize(which.size());
  if (normals) normals->resize(which.size());
  for (size_t i = 0; i < which.size(); ++i) {
    Eigen::Vector3d x = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
    for (int k = t.begin[which[i]]; k < t.begin[which[i] + 1]; ++k) {
      const SurfaceTemplate::Influence& in = t.influences[k];
      const Eigen::Isometry3d& T = kin.world_from_bone[in.bone];
      x += in.weight * (T * (along[in.bone] * in.along + across[in.bone] * in.across));
      if (normals) n += in.weight * (T.linear() * in.normal);
    }
    (*positions)[i] = x;
    if (normals) (*normals)[i] = n.normalized();
  }
}

// Re-finds the template vertices the camera sees in the pose (front-facing and not behind
// the rendered template surface by more than 3 mm) and each point's nearest triangle.
void FindSurfaceTargets(const HandModel& model, const PoseKinematics& kin, PointFrame* pf) {
  const SurfaceTemplate& t = *pf->surface;
  std::vector<Eigen::Vector3d> x, n;
  PoseSurfaceVertices(t, model, kin, AllVertices(t), &x, &n);
  std::vector<Eigen::Vector3f> xf(x.size());
  for (size_t i = 0; i < x.size(); ++i) xf[i] = x[i].cast<float>();
  RasterTarget raster;
  raster.Reset(pf->camera.width, pf->camera.height, false, false);
  RasterMesh mesh;
  mesh.vertices_in_camera = &xf;
  mesh.triangles = &t.triangles;
  mesh.triangle_labels = &t.triangle_labels;
  RasterizeMesh(pf->camera, RasterOptions(), mesh, &raster);
  pf->posed.clear();
  for (int i = 0; i < t.num_vertices(); ++i) {
    if (x[i].z() < 0.05 || n[i].dot(x[i]) >= 0) continue;
    const Eigen::Vector2d p = pf->camera.Project(x[i]);
    const int px = static_cast<int>(std::floor(p.x() + 0.5)),
              py = static_cast<int>(std::floor(p.y() + 0.5));
    if (!raster.depth.Contains(px, py)) continue;
    const float z = raster.depth.at(px, py);
    if (z > 0 && x[i].z() > z + 0.003) continue;
    pf->posed.push_back(i);
  }
  pf->num_visible = static_cast<int>(pf->posed.size());
  // Each point's nearest visible vertex, then the nearest point on the triangles around it
  // (the plane's foot, barycentric weights clamped to the triangle).
  std::vector<int> slot(t.num_vertices(), -1);
  for (int j = 0; j < pf->num_visible; ++j) slot[pf->posed[j]] = j;
  pf->point_triangle.assign(pf->points.size(), {-1, -1, -1});
  pf->point_barycentric.assign(pf->points.size(), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < pf->points.size(); ++k) {
    const Eigen::Vector3d& q = pf->points[k];
    double best = std::numeric_limits<double>::infinity();
    int nearest = -1;
    for (int j = 0; j < pf->num_visible; ++j) {
      const double d = (x[pf->posed[j]] - q).squaredNorm();
      if (d < best) best = d, nearest = pf->posed[j];
    }
    if (nearest < 0) continue;
    best = std::numeric_limits<double>::infinity();
    for (int tri : t.vertex_triangles[nearest]) {
      const auto& v = t.triangles[tri];
      const Eigen::Vector3d a = x[v[0]], e1 = x[v[1]] - a, e2 = x[v[2]] - a;
      const Eigen::Matrix2d g{{e1.dot(e1), e1.dot(e2)}, {e1.dot(e2), e2.dot(e2)}};
      if (std::abs(g.determinant()) < 1e-18) continue;
      const Eigen::Vector2d uv = g.inverse() * Eigen::Vector2d(e1.dot(q - a), e2.dot(q - a));
      Eigen::Vector3d b(1.0 - uv.x() - uv.y(), uv.x(), uv.y());
      b = b.cwiseMax(0.0);
      b /= b.sum();
      const double d = (b[0] * x[v[0]] + b[1] * x[v[1]] + b[2] * x[v[2]] - q).squaredNorm();
      if (d < best) {
        best = d;
        pf->point_barycentric[k] = b;
        for (int c = 0; c < 3; ++c) {
          if (slot[v[c]] < 0) {
            slot[v[c]] = static_cast<int>(pf->posed.size());
            pf->posed.push_back(v[c]);
          }
          pf->point_triangle[k][c] = slot[v[c]];
        }
      }
    }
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
  std::vector<double> radius(ng);
  for (size_t i = 0; i < ng; ++i)
    radius[i] = g[i].sigma > 0 ? g[i].sigma : std::sqrt(g[i].covariance.trace() / 3.0);
  size_t tip0 = 0;
  if (pf.surface != nullptr) {
    // Template surface: each point's distance to its triangle (plane, plus the offset beyond
    // its border), and the visible vertices beyond the silhouette (the correspondences of the
    // last refresh).
    const size_t nv = pf.num_visible;
    r->resize(np + nv + kNumFingers + kNumCurlResiduals + kNumDofs);
    std::vector<Eigen::Vector3d> x;
    PoseSurfaceVertices(*pf.surface, model, kin, pf.posed, &x, nullptr);
    const double wp = 1.0 / std::sqrt(double(std::max<size_t>(np, 1)));
    for (size_t k = 0; k < np; ++k) {
      double d = 0;
      if (k < pf.point_triangle.size() && pf.point_triangle[k][0] >= 0) {
        const auto& v = pf.point_triangle[k];
        const Eigen::Vector3d& b = pf.point_barycentric[k];
        const Eigen::Vector3d foot = b[0] * x[v[0]] + b[1] * x[v[1]] + b[2] * x[v[2]];
        const Eigen::Vector3d normal = (x[v[1]] - x[v[0]]).cross(x[v[2]] - x[v[0]]).normalized();
        // The distance to the triangle's plane (the skin may slide under the point), plus
        // how far the point lies beyond the triangle's border, less a tolerance: data past
        // the end of a too short or curled finger must not hide in the plane's extension.
        if (normal.allFinite()) {
          d = normal.dot(pf.points[k] - foot);
          const double beyond = (pf.points[k] - foot - d * normal).norm();
          const double excess = std::max(0.0, beyond - o.surface_border_tolerance_m);
          d = std::copysign(std::sqrt(d * d + excess * excess), d);
        }
      }
      (*r)[k] = wp * Robust(d, o.robust_scale_m);
    }
    // Silhouette only: the depth gap of a vertex near a finger's rim, where the depth rises
    // steeply towards the edge, is overestimated by the bilinear depth (a convex function
    // interpolated linearly), so every rim vertex paid for lying on the skin and the fit
    // shrank the hand (control: scale 0.980 with the gap, 0.991 without, started at 1); the
    // data term already holds the skin to the observed depth.
    const double wm = std::sqrt(o.model_to_data_weight / double(std::max<size_t>(nv, 1)));
    for (size_t j = 0; j < nv; ++j)
      (*r)[np + j] = wm * Robust(FreeSpaceDistance(pf, x[j], x[j].z(), false), o.robust_scale_m);
    tip0 = np + nv;
  } else {
    r->resize(np + ng * (1 + std::max(0, o.silhouette_samples)) + kNumFingers + kNumCurlResiduals +
              kNumDofs);
    std::vector<Eigen::Matrix3d> information(ng);
    for (size_t i = 0; i < ng; ++i)
      if (!(g[i].sigma > 0)) information[i] = g[i].covariance.inverse();
    const double wp = 1.0 / std::sqrt(double(std::max<size_t>(np, 1)));
    for (size_t k = 0; k < np; ++k) {
      double best = 1e9;
      for (size_t i = 0; i < ng; ++i)
        best = std::min(best, SurfaceDistance(g[i], radius[i], information[i], pf.points[k]));
      (*r)[k] = wp * Robust(best, o.robust_scale_m);
    }
    // Model -> data: samples of each Gaussian's visible 1-sigma sphere (its front point and
    // `silhouette_samples` points on its outline as seen from the camera) that land where the
    // camera sees free space: over non-hand pixels (distance to the silhouette) or in front of
    // the observed surface (depth gap). Outline samples make a too long or too thick model
    // cost as much as a too short one (whose data points are left unexplained).
    const int ns = 1 + std::max(0, o.silhouette_samples);
    const double wm = std::sqrt(o.model_to_data_weight / double(std::max<size_t>(ng * ns, 1)));
    for (size_t i = 0; i < ng; ++i) {
      const Eigen::Vector3d& m = g[i].mean;
      // Anisotropic: the outline of the ellipsoid seen along the optical axis (the 2x2 x-y
      // block's ellipse, at the conditional depth) and its front-most point; for a sphere
      // both reduce to the isotropic samples.
      Eigen::Matrix2d outline = radius[i] * Eigen::Matrix2d::Identity();
      Eigen::Vector2d depth_slope = Eigen::Vector2d::Zero();
      double half_depth = radius[i];
      if (!(g[i].sigma > 0)) {
        const Eigen::Matrix3d& c = g[i].covariance;
        const Eigen::Matrix2d cxy = c.topLeftCorner<2, 2>();
        outline = cxy.llt().matrixL();
        depth_slope = cxy.inverse() * c.block<2, 1>(0, 2);
        half_depth = std::sqrt(c(2, 2));
      }
      for (int k = 0; k < ns; ++k) {
        double e = 0;
        if (m.z() > 0.05) {
          Eigen::Vector3d q = m;
          double front = m.z() - half_depth;
          if (k > 0) {
            const double t = 2.0 * M_PI * (k - 1) / (ns - 1);
            const Eigen::Vector2d dxy = outline * Eigen::Vector2d(std::cos(t), std::sin(t));
            q += Eigen::Vector3d(dxy.x(), dxy.y(), depth_slope.dot(dxy));
            front = q.z();
          }
          e = FreeSpaceDistance(pf, q, front);
        }
        (*r)[np + i * ns + k] = wm * Robust(e, o.robust_scale_m);
      }
    }
    tip0 = np + ng * ns;
  }
  // Fingertips: the model tip's offset from the data tip along the projected base -> tip
  // (metres at the tip's depth); positive when the model's finger is too long.
  const double wt = std::sqrt(o.tip_weight / kNumFingers);
  for (int f = 0; f < kNumFingers; ++f) {
    double e = 0;
    if (pf.tip_valid[f]) {
      Eigen::Vector3d tip, distal;
      TipAndBase(skeleton.definition(), kin, f, &tip, &distal);
      const Eigen::Vector3d surface_tip =
          ModelSurfaceTip(g, radius, distal, tip, f, o.tip_surface_sigmas[f]);
      const Eigen::Vector2d pd = pf.camera.Project(distal), pt = pf.camera.Project(surface_tip);
      const Eigen::Vector2d dir = (pt - pd).normalized();
      if (surface_tip.z() > 0.05 && dir.allFinite())
        e = (pt - pf.tip_target_px[f]).dot(dir) * surface_tip.z() / pf.camera.fx;
    }
    (*r)[tip0 + f] = wt * Robust(e, o.robust_scale_m);
  }
  // Joint limits as soft residuals (clamping would break the Gauss-Newton model).
  const DofLimits& lim = skeleton.definition().limits;
  const double wl = std::sqrt(o.limit_weight);
  for (int k = 0; k < kNumDofs; ++k) {
    double v = 0;
    if (k >= 6) v = std::max(0.0, lim.lower[k] - dofs[k]) + std::max(0.0, dofs[k] - lim.upper[k]);
    (*r)[r->size() - kNumDofs + k] = wl * v;
  }
  // Curl prior on the PIP and DIP flexion of the four fingers (DOFs from 10: mcp flexion,
  // abduction, pip, dip), robust: it straightens a finger that is nearly straight and hardly
  // pulls on one the data show flexed.
  const double wu = std::sqrt(o.curl_prior_weight), tau = o.curl_prior_scale_rad;
  const size_t c0 = r->size() - kNumDofs - kNumCurlResiduals;
  for (int f = 0; f < 4; ++f) {
    const int pip = FingerDof(f + 1, 2), dip = FingerDof(f + 1, 3);
    (*r)[c0 + 2 * f] = wu * (tau > 0 ? Robust(dofs[pip], tau) : dofs[pip]);
    (*r)[c0 + 2 * f + 1] = wu * (tau > 0 ? Robust(dofs[dip], tau) : dofs[dip]);
  }
}

// Levenberg-Marquardt on one frame's pose (26 DOFs, forward-difference Jacobian, rotation
// DOFs stepped as left increments, finger DOFs clamped into the limits), the fingertip
// targets re-found before every step. Returns the number of residual evaluations.
int RefineFramePose(const HandModel& model, const Skeleton& sk, const FitOptions& options,
                    int steps, PointFrame* frame, Dofs* pose, std::vector<WorldGaussian>* work) {
  Dofs& d = *pose;
  Eigen::VectorXd r0, r1;
  double lambda = 1e-3;
  int evaluations = 0;
  for (int it = 0; it < steps; ++it) {
    FindTipTargets(model, sk, d, frame);
    FrameResiduals(model, sk, d, *frame, options, work, &r0);
    Eigen::MatrixXd J(r0.size(), kNumDofs);
    for (int k = 0; k < kNumDofs; ++k) {
      Dofs step = Dofs::Zero();
      step[k] = k < 3 ? 1e-4 : 1e-3;
      FrameResiduals(model, sk, ApplyStep(d, step), *frame, options, work, &r1);
      J.col(k) = (r1 - r0) / step[k];
    }
    evaluations += kNumDofs + 1;
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd b = -J.transpose() * r0;
    bool improved = false;
    for (int tries = 0; tries < 6 && !improved; ++tries) {
      Eigen::MatrixXd Ad = A;
      for (int k = 0; k < kNumDofs; ++k) Ad(k, k) += lambda * (A(k, k) + 1e-6);
      const Dofs candidate = ApplyStep(d, Dofs(Ad.ldlt().solve(b)));
      FrameResiduals(model, sk, candidate, *frame, options, work, &r1);
      ++evaluations;
      if (r1.squaredNorm() < r0.squaredNorm()) {
        d = candidate;
        lambda = std::max(1e-6, lambda * 0.3);
        improved = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return evaluations;
}

// `model` as an anisotropic model (spheres as ellipsoids with three equal axes) whose
// Gaussians on the palm bones are replaced by `palm`.
HandModel WithPalmSurface(const HandModel& model, const std::vector<ModelGaussian>& palm) {
  HandModel out = model;
  out.kind = GaussianKind::kAnisotropic;
  out.gaussians.clear();
  for (ModelGaussian g : model.gaussians) {
    if (IsPalmBone(g.bone)) continue;
    if (model.kind == GaussianKind::kIsotropic) {
      g.axes = Eigen::Vector3d::Constant(g.sigma);
      g.rotation = Eigen::Quaterniond::Identity();
    }
    out.gaussians.push_back(g);
  }
  out.gaussians.insert(out.gaussians.end(), palm.begin(), palm.end());
  return out;
}

}  // namespace

Status PalmSurfaceFromModel(const HandModel& model, std::vector<ModelGaussian>* palm) {
  GH_CHECK(palm != nullptr, "output is null");
  if (model.kind != GaussianKind::kAnisotropic)
    return Status::Error("the palm surface model must be anisotropic (SAG)");
  palm->clear();
  for (const ModelGaussian& g : model.gaussians)
    if (IsPalmBone(g.bone)) palm->push_back(g);
  if (palm->empty()) return Status::Error("the palm surface model has no palm Gaussians");
  return Status::Ok();
}

Status MeasureTipSurface(const HandModel& model, const HandMesh& mesh,
                         std::array<double, kNumFingers>* tip_surface_sigmas) {
  GH_CHECK(tip_surface_sigmas != nullptr, "output is null");
  std::string error;
  if (!model.IsValid(&error)) return Status::Error("model: " + error);
  GH_RETURN_IF_ERROR(CheckMeshIsModels(mesh, model));
  const Skeleton skeleton(model.skeleton);
  PoseKinematics kin;
  skeleton.Compute(Dofs::Zero(), &kin);
  std::vector<WorldGaussian> g;
  PoseGaussians(model, kin, &g);
  for (int f = 0; f < kNumFingers; ++f) {
    Eigen::Vector3d tip, distal;
    TipAndBase(model.skeleton, kin, f, &tip, &distal);
    const Eigen::Vector3d u = (tip - distal).normalized();
    double mesh_s = -std::numeric_limits<double>::infinity();
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      int bone = -1;
      float weight = 0;
      for (int k = 0; k < 4; ++k)
        if (mesh.weights[v][k] > weight) weight = mesh.weights[v][k], bone = mesh.bones[v][k];
      if (bone == DistalBone(f))
        mesh_s = std::max(mesh_s, u.dot(mesh.positions[v].cast<double>() - distal));
    }
    double best = -std::numeric_limits<double>::infinity(), centre_s = 0, sigma = 0;
    for (const WorldGaussian& wg : g) {
      if (wg.bone != DistalBone(f)) continue;
      const double r = wg.sigma > 0 ? wg.sigma : std::sqrt(wg.covariance.trace() / 3.0);
      const double s = u.dot(wg.mean - distal);
      if (s + r > best) best = s + r, centre_s = s, sigma = r;
    }
    if (!std::isfinite(mesh_s) || !(sigma > 0))
      return Status::Error("finger " + std::to_string(f) + ": no distal vertex or Gaussian");
    (*tip_surface_sigmas)[f] = (mesh_s - centre_s) / sigma;
  }
  return Status::Ok();
}

namespace {

// The tracker that gives a fit its starting poses, guided by FitOptions::forest when set.
struct FitTracker {
  std::unique_ptr<Tracker> tracker;
  TrackResult Track(const Frame& frame) { return tracker->Track(frame); }
};

Status MakeFitTracker(const HandModel& model, const FitOptions& options, const Dofs* initial_pose,
                      FitTracker* out) {
  TrackerOptions o = options.tracker;
  o.guidance.enabled = options.forest != nullptr;
  GH_RETURN_IF_ERROR(Tracker::Create(model, o, options.forest, &out->tracker));
  if (initial_pose != nullptr) GH_RETURN_IF_ERROR(out->tracker->Initialize(*initial_pose));
  return Status::Ok();
}

}  // namespace

Status PoseSkinSurface(const HandMesh& mesh, const HandModel& initial, const HandShape& shape,
                       const Dofs& dofs, double forearm_m, std::vector<Eigen::Vector3d>* vertices) {
  GH_CHECK(vertices != nullptr, "output is null");
  std::string error;
  if (!initial.IsValid(&error)) return Status::Error("model: " + error);
  if (!shape.IsValid(&error)) return Status::Error("shape: " + error);
  if (!(forearm_m >= 0 && forearm_m <= 0.3)) return Status::Error("forearm_m must be in [0, 0.3]");
  SurfaceTemplate t;
  GH_RETURN_IF_ERROR(BuildSurfaceTemplate(mesh, initial, forearm_m, &t));
  const HandModel model = ApplyHandShape(initial, shape);
  PoseKinematics kin;
  Skeleton(model.skeleton).Compute(dofs, &kin);
  PoseSurfaceVertices(t, model, kin, AllVertices(t), vertices, nullptr);
  return Status::Ok();
}

Status FitHandModel(const std::vector<Frame>& frames, const HandModel& initial,
                    const Dofs* initial_pose, const FitOptions& options, FitSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("fit options: " + error);
  if (!initial.IsValid(&error)) return Status::Error("initial model: " + error);
  if (frames.empty()) return Status::Error("no frames to fit");
  FitSummary out;
  // The model the fitting cost sees (the fitted model is always `initial` with the shape).
  const HandModel fit_base =
      options.palm_surface.empty() ? initial : WithPalmSurface(initial, options.palm_surface);
  if (!fit_base.IsValid(&error)) return Status::Error("palm_surface: " + error);
  std::unique_ptr<SurfaceTemplate> surface;
  if (!options.surface_mesh.positions.empty()) {
    surface = std::make_unique<SurfaceTemplate>();
    GH_RETURN_IF_ERROR(BuildSurfaceTemplate(options.surface_mesh, fit_base,
                                            options.surface_forearm_m, surface.get()));
  }

  // 1. Initial poses: track the frames with the initial model (the tracking energy).
  FitTracker tracker;
  GH_RETURN_IF_ERROR(MakeFitTracker(initial, options, initial_pose, &tracker));
  const Skeleton initial_skeleton(initial.skeleton);
  std::vector<PointFrame> data;
  data.reserve(frames.size());
  std::vector<int> frame_of_data;
  std::vector<Dofs> poses;
  out.poses.assign(frames.size(), Dofs::Zero());
  out.tracked.assign(frames.size(), false);
  HandSegmenter segmenter;
  // The forearm cut of the data sits at the initial model's wrist; for a hand larger than
  // the model that plane lies inside the palm and removes the palm heel, which pulls the fit
  // to a shorter palm. Keep points behind it as far as the largest scale tried lengthens
  // the palm (wrist to middle knuckle); the model's forearm stub explains the extra
  // forearm points of smaller hands.
  SegmentationOptions point_options = options.tracker.segmentation;
  {
    double largest =
        *std::max_element(options.scale_candidates.begin(), options.scale_candidates.end());
    if (!options.fine_scale_factors.empty())
      largest *=
          *std::max_element(options.fine_scale_factors.begin(), options.fine_scale_factors.end());
    PoseKinematics rest;
    initial_skeleton.Compute(Dofs::Zero(), &rest);
    const double palm_m =
        (rest.world_from_bone[9].translation() - rest.world_from_bone[0].translation()).norm();
    point_options.wrist_margin_m +=
        std::max(0.0, largest - 1.0) * palm_m * options.cut_margin_factor;
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    const TrackResult r = tracker.Track(frames[i]);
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
    GH_RETURN_IF_ERROR(segmenter.Segment(frames[i].depth, frames[i].depth_camera, point_options,
                                         options.tracker.wrist_hint_from_pose ? &hint : nullptr,
                                         &seg));
    if (!seg.found) continue;
    PointFrame pf;
    BuildPointFrame(frames[i], seg, options.points_per_frame, &pf);
    {
      // The free-space term sees the blob before the forearm cut: the cut sits at the wrist
      // of the initial model's pose, and for a hand larger than the model it removes part of
      // the palm, which must not count as free space (that pulled a 1.15 hand to 1.056).
      SegmentationOptions uncut_options = options.tracker.segmentation;
      uncut_options.cut_forearm = false;
      uncut_options.score_candidates = false;  // the whole blob, forearm and all: not hand-shaped
      HandSegmentation uncut;
      GH_RETURN_IF_ERROR(segmenter.Segment(frames[i].depth, frames[i].depth_camera, uncut_options,
                                           nullptr, &uncut));
      if (uncut.found) {
        PointFrame whole;
        BuildPointFrame(frames[i], uncut, 20, &whole);
        pf.mask = std::move(whole.mask);
        pf.distance_px = std::move(whole.distance_px);
      }
    }
    if (pf.points.size() < 20) continue;
    pf.surface = surface.get();
    FindTipTargets(fit_base, initial_skeleton, r.dofs, &pf);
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
  // Prior residuals sqrt(w_k) x_k on the log parameters k >= 1 (the scale is free).
  auto prior_weight = [&](int k) {
    if (k < 1) return 0.0;
    if (k < 1 + kNumFingers) return options.finger_prior_weight;
    if (k < 1 + kNumFingers + kNumLengthBones) return options.length_prior_weight;
    return options.size_prior_weight;
  };
  auto prior_residuals = [&](const HandShape& shape) {
    const Eigen::VectorXd x = shape.ToLogVector();
    Eigen::VectorXd p(kNumShapeParameters);
    for (int k = 0; k < kNumShapeParameters; ++k) p[k] = std::sqrt(prior_weight(k)) * x[k];
    return p;
  };
  auto total_cost = [&](const HandShape& shape, const std::vector<Dofs>& p) {
    const HandModel model = ApplyHandShape(fit_base, shape);
    const Skeleton sk(model.skeleton);
    double c = 0;
    for (int f = 0; f < n; ++f) c += frame_cost(model, sk, f, p[f]);
    return c / n + prior_residuals(shape).squaredNorm();
  };

  // Cost by which the scale search compares candidates: the mean over the lowest
  // `search_frame_fraction` of the frames' costs (tip targets of the current poses), plus
  // the prior. A candidate's poses come from tracking with its scale and a few steps, and
  // a frame or two often stay in a pose's local minimum; the full mean then ranks the
  // candidates by that luck more than by their scale (docs/model_fitting.md).
  auto search_cost = [&](const HandShape& shape, const std::vector<Dofs>& p) {
    const HandModel model = ApplyHandShape(fit_base, shape);
    const Skeleton sk(model.skeleton);
    std::vector<double> c(n);
    for (int f = 0; f < n; ++f) {
      FindTipTargets(model, sk, p[f], &data[f]);
      c[f] = frame_cost(model, sk, f, p[f]);
    }
    std::sort(c.begin(), c.end());
    const int keep = std::max(1, static_cast<int>(std::ceil(options.search_frame_fraction * n)));
    double sum = 0;
    for (int f = 0; f < keep; ++f) sum += c[f];
    return sum / keep + prior_residuals(shape).squaredNorm();
  };

  auto refine_pose = [&](const HandModel& model, const Skeleton& sk, int f, int steps) {
    evaluations += RefineFramePose(model, sk, options, steps, &data[f], &poses[f], &work);
  };
  // `poses` = `from` with the wrist translations scaled by `factor` about the camera centre
  // (so the projection is kept), each refined on `model`.
  auto rescale_and_refine = [&](const HandModel& model, const Skeleton& sk,
                                const std::vector<Dofs>& from, double factor) {
    for (int f = 0; f < n; ++f) {
      poses[f] = from[f];
      poses[f].head<3>() *= factor;
      refine_pose(model, sk, f, options.pose_steps);
    }
  };

  const int active = options.fit_sizes ? kNumShapeParameters : 1 + kNumFingers + kNumLengthBones;
  // Joint Levenberg-Marquardt over the shape (26 log parameters) and all poses (26 DOFs
  // per frame): forward-difference Jacobian, block structure (a frame's residuals depend on
  // the shape and on its own pose only), dense normal equations (26 (n + 1) unknowns).
  const int m = kNumShapeParameters + kNumDofs * n;
  const double wf = 1.0 / std::sqrt(double(n));
  // Runs `iterations` joint steps from (shape, poses); returns how it ended.
  auto joint_steps = [&](int iterations, HandShape& shape, std::vector<Dofs>& poses,
                         double& current, std::vector<FitIteration>* records) {
    std::string message = "finished " + std::to_string(iterations) + " iterations";
    double lambda = 1e-3;
    for (int it = 0; it < iterations; ++it) {
      const Eigen::VectorXd x = shape.ToLogVector();
      const HandModel model = ApplyHandShape(fit_base, shape);
      const Skeleton sk(model.skeleton);
      // Fingertip targets of the current poses (ICP-like); the cost is re-measured with them.
      for (int f = 0; f < n; ++f) FindTipTargets(model, sk, poses[f], &data[f]);
      current = total_cost(shape, poses);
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
        const HandModel mk = ApplyHandShape(fit_base, HandShape::FromLogVector(xp));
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
      // Prior: d/dx_k of sqrt(w_k) x_k is sqrt(w_k).
      for (int k = 0; k < kNumShapeParameters; ++k) {
        A(k, k) += prior_weight(k);
        b[k] -= std::sqrt(prior_weight(k)) * pr[k];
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
      record.start_objective = current;
      // Each step starts from a small damping: the correspondences and tip targets were just
      // re-found, so a step that failed on the last ones says little about this one.
      lambda = std::min(lambda, 1e-2);
      for (int tries = 0; tries < 10; ++tries) {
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
        // Pose steps are clamped per DOF as well (1 cm, 0.1 rad global, 0.2 rad per finger
        // DOF): a finger DOF the data hardly constrains (a hidden phalanx) otherwise takes a
        // Gauss-Newton step of radians at small damping, and the step fails.
        for (int f = 0; f < n; ++f)
          for (int k = 0; k < kNumDofs; ++k) {
            const double limit = k < 3 ? 0.01 : (k < 6 ? 0.1 : 0.2);
            double& v = delta[kNumShapeParameters + kNumDofs * f + k];
            v = std::clamp(v, -limit, limit);
          }
        const HandShape candidate = HandShape::FromLogVector(x + ds);
        if (!candidate.IsValid(nullptr)) {
          lambda *= 10;
          continue;
        }
        const HandModel cm = ApplyHandShape(fit_base, candidate);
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
      if (records != nullptr) records->push_back(record);
      if (record.step == 0) {
        message = "converged after " + std::to_string(it + 1) + " iterations (no improving step)";
        break;
      }
    }
    return message;
  };

  // Coarse search over the global scale first (the cost is not convex in it: a smaller
  // hand must also move towards the camera): for each candidate, wrist translations are
  // scaled about the camera centre (same projection) and the poses re-fitted.
  HandShape shape;
  double current = std::numeric_limits<double>::infinity();
  // The candidates of the last search as compared: cost, shape and poses after their steps.
  struct Searched {
    double cost;
    HandShape shape;
    std::vector<Dofs> poses;
  };
  std::vector<Searched> searched;
  for (int pass = 0; pass < options.search_passes; ++pass) {
    searched.clear();
    // Later passes search the scale with the previous pass's finger, length and size factors.
    const HandShape search_base = shape;
    const double tracked_scale = shape.scale;
    current = std::numeric_limits<double>::infinity();
    {
      const std::vector<Dofs> tracked_poses = poses;
      std::vector<Dofs> best_poses = poses;
      // A few joint steps, so that finger factors and sizes adapt to a candidate's scale before
      // the candidates are compared (else long fingers pull the global scale up); keeps the
      // best candidate and its poses.
      auto keep_if_better = [&](HandShape& candidate) {
        double c = total_cost(candidate, poses);
        joint_steps(options.search_iterations, candidate, poses, c, nullptr);
        if (options.search_frame_fraction < 1) c = search_cost(candidate, poses);
        searched.push_back({c, candidate, poses});
        if (c < current) {
          current = c;
          shape = candidate;
          best_poses = poses;
        }
        return c;
      };
      std::vector<double> search_costs;
      // Poses of each candidate re-tracked with its scale (pooled_starts: all of them kept).
      std::vector<std::vector<Dofs>> retracked;
      for (double scale : options.scale_candidates) {
        HandShape candidate = search_base;
        candidate.scale = scale;
        // Re-track the frames with this scale (the tracker's poses are much better starting
        // points than rescaled ones), then refine the poses on the fitting cost.
        FitTracker t;
        GH_RETURN_IF_ERROR(
            MakeFitTracker(ApplyHandShape(initial, candidate), options, initial_pose, &t));
        int next = 0;
        for (size_t i = 0; i < frames.size() && next < n; ++i) {
          const TrackResult r = t.Track(frames[i]);
          if (static_cast<int>(i) != frame_of_data[next]) continue;
          poses[next] = r.hand_found ? r.dofs : tracked_poses[next];
          ++next;
        }
        if (options.search_pooled_starts) {
          retracked.push_back(poses);
          continue;
        }
        const HandModel model = ApplyHandShape(fit_base, candidate);
        const Skeleton sk(model.skeleton);
        for (int f = 0; f < n; ++f) refine_pose(model, sk, f, options.pose_steps);
        search_costs.push_back(keep_if_better(candidate));
      }
      if (options.search_pooled_starts) {
        // Every candidate starts each frame from the best (on its own cost) of the same pool:
        // the initial tracking and every candidate's re-tracking, wrist translations scaled
        // about the camera centre to its scale. Candidates then differ by their scale, not by
        // which of them the tracker happened to put in a better basin on a frame.
        const int nc = static_cast<int>(options.scale_candidates.size());
        std::vector<HandShape> cand_shape(nc);
        std::vector<std::vector<Dofs>> cand_poses(nc);
        std::vector<std::array<bool, kNumFingers>> common(n);
        for (auto& c : common) c.fill(true);
        for (int c = 0; c < nc; ++c) {
          HandShape candidate = search_base;
          candidate.scale = options.scale_candidates[c];
          const HandModel model = ApplyHandShape(fit_base, candidate);
          const Skeleton sk(model.skeleton);
          for (int f = 0; f < n; ++f) {
            double best = std::numeric_limits<double>::infinity();
            for (int q = -1; q < nc; ++q) {
              Dofs start = q < 0 ? tracked_poses[f] : retracked[q][f];
              start.head<3>() *=
                  candidate.scale / (q < 0 ? tracked_scale : options.scale_candidates[q]);
              FindTipTargets(model, sk, start, &data[f]);
              const double cost = frame_cost(model, sk, f, start);
              if (cost < best) best = cost, poses[f] = start;
            }
            refine_pose(model, sk, f, options.pose_steps);
          }
          double cost = total_cost(candidate, poses);
          joint_steps(options.search_iterations, candidate, poses, cost, nullptr);
          const HandModel fitted = ApplyHandShape(fit_base, candidate);
          const Skeleton fitted_sk(fitted.skeleton);
          for (int f = 0; f < n; ++f) {
            FindTipTargets(fitted, fitted_sk, poses[f], &data[f]);
            for (int k = 0; k < kNumFingers; ++k)
              common[f][k] = common[f][k] && data[f].tip_valid[k];
          }
          cand_shape[c] = candidate;
          cand_poses[c] = poses;
        }
        // Compared with the fingertip term on the fingers found by every candidate (a tip found
        // or lost changes a frame's cost by more than neighbouring scales differ).
        std::vector<double> cand_cost(nc);
        for (int c = 0; c < nc; ++c) {
          const HandModel model = ApplyHandShape(fit_base, cand_shape[c]);
          const Skeleton sk(model.skeleton);
          for (int f = 0; f < n; ++f) {
            FindTipTargets(model, sk, cand_poses[c][f], &data[f]);
            for (int k = 0; k < kNumFingers; ++k)
              data[f].tip_valid[k] = data[f].tip_valid[k] && common[f][k];
          }
          cand_cost[c] = total_cost(cand_shape[c], cand_poses[c]);
          if (cand_cost[c] < current) {
            current = cand_cost[c];
            shape = cand_shape[c];
            best_poses = cand_poses[c];
          }
        }
        search_costs = cand_cost;
      }
      out.search_costs = search_costs;
      // Between grid points: the vertex of the parabola through the best candidate's cost and
      // its neighbours' (in log scale), warm-started from the best candidate's shape and poses.
      if (options.search_interpolate) {
        const int nc = static_cast<int>(search_costs.size());
        const int k = static_cast<int>(std::min_element(search_costs.begin(), search_costs.end()) -
                                       search_costs.begin());
        if (k > 0 && k + 1 < nc) {
          const double x0 = std::log(options.scale_candidates[k - 1]);
          const double x1 = std::log(options.scale_candidates[k]);
          const double x2 = std::log(options.scale_candidates[k + 1]);
          const double c0 = search_costs[k - 1], c1 = search_costs[k], c2 = search_costs[k + 1];
          const double num = (x1 - x0) * (x1 - x0) * (c1 - c2) - (x1 - x2) * (x1 - x2) * (c1 - c0);
          const double den = (x1 - x0) * (c1 - c2) - (x1 - x2) * (c1 - c0);
          if (std::abs(den) > 0) {
            double x = x1 - 0.5 * num / den;
            x = std::clamp(x, 0.5 * (x0 + x1), 0.5 * (x1 + x2));
            const double factor = std::exp(x) / shape.scale;
            shape.scale = std::exp(x);
            const HandModel model = ApplyHandShape(fit_base, shape);
            const Skeleton sk(model.skeleton);
            rescale_and_refine(model, sk, best_poses, factor);
            best_poses = poses;
            for (int f = 0; f < n; ++f) FindTipTargets(model, sk, poses[f], &data[f]);
            current = total_cost(shape, poses);
          }
        }
      }
      poses = best_poses;
      // Re-cut the forearm at the best candidate's wrists: the first cut sat at the initial
      // model's, inside the palm of a larger hand and behind the palm heel of a smaller one.
      if (options.recut_after_search) {
        const HandModel model = ApplyHandShape(fit_base, shape);
        const Skeleton sk(model.skeleton);
        for (int f = 0; f < n; ++f) {
          PoseKinematics kin;
          sk.Compute(poses[f], &kin);
          WristHint hint;
          hint.wrist_m = kin.world_from_bone[0].translation();
          hint.direction = (kin.world_from_bone[9].translation() - hint.wrist_m).normalized();
          HandSegmentation seg;
          const Frame& frame = frames[frame_of_data[f]];
          GH_RETURN_IF_ERROR(
              segmenter.Segment(frame.depth, frame.depth_camera, point_options, &hint, &seg));
          if (!seg.found) continue;
          PointFrame cut;
          BuildPointFrame(frame, seg, options.points_per_frame, &cut);
          if (cut.points.size() >= 20) data[f].points = std::move(cut.points);
        }
        current = options.search_frame_fraction < 1 ? search_cost(shape, poses)
                                                    : total_cost(shape, poses);
      }
      // Fine search around the best candidate, warm-started from its shape and poses (wrist
      // translations scaled about the camera centre, so the projection is kept): the
      // candidates of the coarse search start from different pose basins, whose costs differ
      // by more than neighbouring scales do; these share one.
      const HandShape coarse = shape;
      const std::vector<Dofs> coarse_poses = best_poses;
      for (double factor : options.fine_scale_factors) {
        HandShape candidate = coarse;
        candidate.scale = coarse.scale * factor;
        if (!candidate.IsValid(nullptr)) continue;
        const HandModel model = ApplyHandShape(fit_base, candidate);
        const Skeleton sk(model.skeleton);
        rescale_and_refine(model, sk, coarse_poses, factor);
        keep_if_better(candidate);
      }
      poses = best_poses;
    }
    {
      const HandModel model = ApplyHandShape(fit_base, shape);
      const Skeleton sk(model.skeleton);
      for (int f = 0; f < n; ++f) FindTipTargets(model, sk, poses[f], &data[f]);
    }
    // The joint steps from the chosen candidate and from the next best ones of the search
    // (final_starts in all); the lowest final cost wins. A candidate's cost after a few steps
    // ranks the pose basins its re-tracking found as much as its scale, and a close second
    // often converges lower.
    std::sort(searched.begin(), searched.end(),
              [](const Searched& a, const Searched& b) { return a.cost < b.cost; });
    std::vector<Searched> starts = {{0.0, shape, poses}};
    for (const Searched& c : searched)
      if (static_cast<int>(starts.size()) < options.final_starts &&
          std::abs(c.shape.scale - shape.scale) > 1e-9)
        starts.push_back(c);
    double best_final = std::numeric_limits<double>::infinity();
    HandShape best_shape = shape;
    std::vector<Dofs> best_final_poses = poses;
    for (Searched& start : starts) {
      const HandModel model = ApplyHandShape(fit_base, start.shape);
      const Skeleton sk(model.skeleton);
      for (int f = 0; f < n; ++f) FindTipTargets(model, sk, start.poses[f], &data[f]);
      double c = total_cost(start.shape, start.poses);
      std::vector<FitIteration> records;
      const std::string message =
          joint_steps(options.iterations, start.shape, start.poses, c, &records);
      if (c < best_final) {
        best_final = c;
        best_shape = start.shape;
        best_final_poses = start.poses;
        out.initial_objective = records.empty() ? c : records.front().start_objective;
        out.iterations = records;
        out.message = message;
      }
    }
    shape = best_shape;
    poses = best_final_poses;
    current = best_final;
    out.final_objective = current;
  }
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
