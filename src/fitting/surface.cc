// The skinned template surface of FitOptions::surface_mesh: built from a mesh, stretched by
// a shape, posed, and matched to the data points.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "fitting/fitting_internal.h"
#include "gausshand/mesh/rasterizer.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {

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

}  // namespace gausshand
