#include "gausshand/io/gltf_export.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "io/json_util.h"

namespace gausshand {
namespace {

using io_internal::Json;

constexpr int kFloat = 5126;
constexpr int kUnsignedByte = 5121;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
// Base64 (RFC 4648) for the data URI of a .gltf buffer.
constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string Base64Encode(const std::string& in) {
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(kBase64[(v >> (6 * k)) & 63]);
  }
  if (i < in.size()) {
    uint32_t v = uint8_t(in[i]) << 16;
    if (i + 1 < in.size()) v |= uint8_t(in[i + 1]) << 8;
    out.push_back(kBase64[(v >> 18) & 63]);
    out.push_back(kBase64[(v >> 12) & 63]);
    out.push_back(i + 1 < in.size() ? kBase64[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

constexpr char kCameraNodeName[] = "gausshand_camera";
constexpr char kMeshNodeName[] = "gausshand_hand_surface";

Eigen::Isometry3d MakeIsometry(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}


// --- writer -------------------------------------------------------------------------------

// Accumulates the binary buffer, buffer views and accessors of one glTF document.
class GltfWriter {
 public:
  explicit GltfWriter(Json* doc) : doc_(doc) {
    (*doc_)["bufferViews"] = Json::array();
    (*doc_)["accessors"] = Json::array();
  }
  const std::string& bin() const { return bin_; }

  // Appends raw bytes as a buffer view (4-byte aligned); target 0 = none. Returns its index.
  int AddView(const void* data, size_t bytes, int target) {
    while (bin_.size() % 4 != 0) bin_.push_back('\0');
    Json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
    if (target != 0) view["target"] = target;
    bin_.append(static_cast<const char*>(data), bytes);
    (*doc_)["bufferViews"].push_back(view);
    return static_cast<int>((*doc_)["bufferViews"].size()) - 1;
  }

  // Float accessor over `values` (count * width floats); min/max when `bounds`.
  int AddFloats(const std::vector<float>& values, int width, int target, bool bounds) {
    static const char* kTypes[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4", "", "", "", "", "", "",
                                   "", "", "", "", "", "MAT4"};
    const size_t count = values.size() / width;
    const int view = AddView(values.data(), values.size() * sizeof(float), target);
    Json accessor = {{"bufferView", view}, {"componentType", kFloat}, {"count", count},
                     {"type", kTypes[width]}};
    if (bounds) {
      std::vector<float> lo(width, std::numeric_limits<float>::infinity());
      std::vector<float> hi(width, -std::numeric_limits<float>::infinity());
      for (size_t i = 0; i < count; ++i) {
        for (int c = 0; c < width; ++c) {
          lo[c] = std::min(lo[c], values[i * width + c]);
          hi[c] = std::max(hi[c], values[i * width + c]);
        }
      }
      Json jlo = Json::array(), jhi = Json::array();
      for (int c = 0; c < width; ++c) {
        jlo.push_back(static_cast<double>(lo[c]));
        jhi.push_back(static_cast<double>(hi[c]));
      }
      accessor["min"] = jlo;
      accessor["max"] = jhi;
    }
    return Push(accessor);
  }

  // Unsigned integer accessor (component type chosen by the caller).
  template <typename T>
  int AddUnsigned(const std::vector<T>& values, int component_type, const char* type,
                  size_t count, int target) {
    const int view = AddView(values.data(), values.size() * sizeof(T), target);
    return Push({{"bufferView", view}, {"componentType", component_type}, {"count", count},
                 {"type", type}});
  }

 private:
  int Push(const Json& accessor) {
    (*doc_)["accessors"].push_back(accessor);
    return static_cast<int>((*doc_)["accessors"].size()) - 1;
  }

  Json* doc_;
  std::string bin_;
};

// Surface in bind space (the model's rest wrist frame), skinned to OpenXR joints.
struct Surface {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector3f> colors;  // empty: material colour only
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::array<int, 4>> joints;
  std::vector<std::array<float, 4>> weights;
};

// Rest pose of the model: wrist_from_bone for every bone (dofs = 0 puts the wrist frame at
// the origin).
std::array<Eigen::Isometry3d, kNumBones> RestBones(const Skeleton& skeleton) {
  PoseKinematics kin;
  skeleton.Compute(Dofs::Zero(), &kin);
  return kin.world_from_bone;
}

// Normalised skin weights in float: four slots, duplicates merged, unused slots (0, 0),
// the largest weight absorbing the float rounding so the sum is 1 to float precision.
void NormalizeSkin(std::array<int, 4>* joints, std::array<float, 4>* weights) {
  std::array<int, 4> j = *joints;
  std::array<double, 4> w{};
  for (int k = 0; k < 4; ++k) w[k] = std::max(0.0f, (*weights)[k]);
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
      if (w[a] > 0 && w[b] > 0 && j[a] == j[b]) {
        w[a] += w[b];
        w[b] = 0;
      }
  double sum = 0;
  for (double x : w) sum += x;
  int largest = 0;
  for (int k = 1; k < 4; ++k)
    if (w[k] > w[largest]) largest = k;
  std::array<float, 4> out{};
  float rest = 1.0f;
  for (int k = 0; k < 4; ++k) {
    if (k == largest || w[k] <= 0) continue;
    out[k] = static_cast<float>(w[k] / sum);
    rest -= out[k];
  }
  out[largest] = rest;
  for (int k = 0; k < 4; ++k) {
    if (out[k] <= 0) {
      out[k] = 0;
      j[k] = 0;
    }
  }
  *joints = j;
  *weights = out;
}

Status MeshSurface(const HandMesh& mesh, const std::array<Eigen::Isometry3d, kNumBones>& rest,
                   Surface* out) {
  const size_t n = mesh.positions.size();
  if (n == 0 || mesh.triangles.empty()) return Status::Error("hand mesh has no triangles");
  if (mesh.bones.size() != n || mesh.weights.size() != n ||
      (!mesh.normals.empty() && mesh.normals.size() != n))
    return Status::Error("hand mesh: per-vertex arrays differ in size");
  // Vertex v' = sum_b w_b (model_rest_b * mesh_rest_b^-1) v: the mesh posed into the model's
  // rest skeleton (identity for the mesh's own skeleton).
  std::array<Eigen::Isometry3d, kNumBones> rebind;
  for (int b = 0; b < kNumBones; ++b) rebind[b] = rest[b] * mesh.rest_world_from_bone[b].inverse();
  out->positions.resize(n);
  out->normals.resize(n);
  out->joints.resize(n);
  out->weights.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Vector3d nrm = Eigen::Vector3d::Zero();
    const Eigen::Vector3d v = mesh.positions[i].cast<double>();
    const Eigen::Vector3d vn = mesh.normals.empty() ? Eigen::Vector3d(Eigen::Vector3d::UnitZ())
                                                    : Eigen::Vector3d(mesh.normals[i].cast<double>());
    double wsum = 0;
    for (int k = 0; k < 4; ++k) {
      const int b = mesh.bones[i][k];
      const double w = mesh.weights[i][k];
      if (w <= 0) continue;
      if (b < 0 || b >= kNumBones)
        return Status::Error("hand mesh: vertex " + std::to_string(i) + " has bone " +
                             std::to_string(b) + " outside 0..19");
      p += w * (rebind[b] * v);
      nrm += w * (rebind[b].linear() * vn);
      wsum += w;
      out->joints[i][k] = JointOfBone(b);
    }
    if (!(wsum > 0)) return Status::Error("hand mesh: vertex " + std::to_string(i) + " has no skin weight");
    out->positions[i] = (p / wsum).cast<float>();
    if (nrm.norm() < 1e-12) nrm = Eigen::Vector3d::UnitZ();
    out->normals[i] = nrm.normalized().cast<float>();
    for (int k = 0; k < 4; ++k) {
      out->weights[i][k] = mesh.weights[i][k] > 0 ? mesh.weights[i][k] : 0.0f;
      if (!(mesh.weights[i][k] > 0)) out->joints[i][k] = 0;
    }
    NormalizeSkin(&out->joints[i], &out->weights[i]);
  }
  for (const auto& t : mesh.triangles) {
    for (int c : t)
      if (c < 0 || static_cast<size_t>(c) >= n)
        return Status::Error("hand mesh: triangle index " + std::to_string(c) + " out of range");
    // Drop degenerate triangles (the validator reports them).
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    const Eigen::Vector3f e1 = out->positions[t[1]] - out->positions[t[0]];
    const Eigen::Vector3f e2 = out->positions[t[2]] - out->positions[t[0]];
    if (e1.cross(e2).norm() <= 0.0f) continue;
    out->triangles.push_back(t);
  }
  return Status::Ok();
}

void GaussianSurface(const HandModel& model, const std::array<Eigen::Isometry3d, kNumBones>& rest,
                     const GltfExportOptions& options, Surface* out) {
  const int nlon = options.ellipsoid_segments;
  const int nlat = std::max(3, nlon / 2);
  for (const ModelGaussian& g : model.gaussians) {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d axes = Eigen::Vector3d::Constant(g.sigma);
    if (model.kind == GaussianKind::kAnisotropic) {
      R = g.rotation.normalized().toRotationMatrix();
      axes = g.axes;
    }
    axes *= options.gaussian_radius_sigmas;
    const Eigen::Isometry3d& wrist_from_bone = rest[g.bone];
    const Eigen::Matrix3d A = wrist_from_bone.linear() * R * axes.asDiagonal();
    const Eigen::Matrix3d A_normal = wrist_from_bone.linear() * R * axes.cwiseInverse().asDiagonal();
    const Eigen::Vector3d center = wrist_from_bone * g.offset;
    const int base = static_cast<int>(out->positions.size());
    auto add = [&](const Eigen::Vector3d& u) {
      out->positions.push_back((center + A * u).cast<float>());
      out->normals.push_back((A_normal * u).normalized().cast<float>());
      out->colors.push_back(g.color.cast<float>());
      out->joints.push_back({JointOfBone(g.bone), 0, 0, 0});
      out->weights.push_back({1.0f, 0.0f, 0.0f, 0.0f});
    };
    add(Eigen::Vector3d::UnitZ());  // north pole
    for (int i = 1; i < nlat; ++i) {
      const double theta = M_PI * i / nlat;
      for (int k = 0; k < nlon; ++k) {
        const double phi = 2 * M_PI * k / nlon;
        add({std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)});
      }
    }
    add(-Eigen::Vector3d::UnitZ());  // south pole
    const int south = static_cast<int>(out->positions.size()) - 1;
    auto ring = [&](int i, int k) { return base + 1 + (i - 1) * nlon + (k % nlon); };
    // Counter-clockwise seen from outside (normals point outwards).
    for (int k = 0; k < nlon; ++k) out->triangles.push_back({base, ring(1, k), ring(1, k + 1)});
    for (int i = 1; i + 1 < nlat; ++i) {
      for (int k = 0; k < nlon; ++k) {
        out->triangles.push_back({ring(i, k), ring(i + 1, k), ring(i + 1, k + 1)});
        out->triangles.push_back({ring(i, k), ring(i + 1, k + 1), ring(i, k + 1)});
      }
    }
    for (int k = 0; k < nlon; ++k)
      out->triangles.push_back({south, ring(nlat - 1, k + 1), ring(nlat - 1, k)});
  }
}

Json Vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json Quat(const Eigen::Quaterniond& q) { return Json::array({q.x(), q.y(), q.z(), q.w()}); }

// Local transforms (parent_from_joint) of all joints from camera-frame joint poses.
std::array<Eigen::Isometry3d, kNumJoints> LocalTransforms(const HandJoints& joints) {
  std::array<Eigen::Isometry3d, kNumJoints> global, local;
  for (int j = 0; j < kNumJoints; ++j)
    global[j] = MakeIsometry(joints.positions[j], joints.orientations[j]);
  for (int j = 0; j < kNumJoints; ++j) {
    const int p = GltfJointParent(j);
    local[j] = p < 0 ? global[j] : global[p].inverse() * global[j];
  }
  return local;
}

std::string ContainerGlb(const Json& doc, const std::string& bin) {
  std::string json = doc.dump();
  while (json.size() % 4 != 0) json.push_back(' ');
  std::string padded_bin = bin;
  while (padded_bin.size() % 4 != 0) padded_bin.push_back('\0');
  const uint32_t total = 12 + 8 + static_cast<uint32_t>(json.size()) +
                         (padded_bin.empty() ? 0 : 8 + static_cast<uint32_t>(padded_bin.size()));
  std::string out;
  auto u32 = [&](uint32_t v) {
    for (int k = 0; k < 4; ++k) out.push_back(char((v >> (8 * k)) & 0xFF));
  };
  u32(0x46546C67);  // "glTF"
  u32(2);
  u32(total);
  u32(static_cast<uint32_t>(json.size()));
  u32(0x4E4F534A);  // "JSON"
  out += json;
  if (!padded_bin.empty()) {
    u32(static_cast<uint32_t>(padded_bin.size()));
    u32(0x004E4942);  // "BIN\0"
    out += padded_bin;
  }
  return out;
}

}  // namespace

bool GltfExportOptions::IsValid(std::string* error) const {
  if (!(gaussian_radius_sigmas > 0 && gaussian_radius_sigmas <= 5))
    return Invalid(error, "gaussian_radius_sigmas must be in (0, 5]");
  if (ellipsoid_segments < 6 || ellipsoid_segments > 64)
    return Invalid(error, "ellipsoid_segments must be in 6..64");
  if (animation_name.empty()) return Invalid(error, "animation_name must not be empty");
  if (!mesh_color.allFinite() || mesh_color.minCoeff() < 0 || mesh_color.maxCoeff() > 1)
    return Invalid(error, "mesh_color must be in [0, 1]");
  return true;
}

Status GltfFramesFromPoses(const std::vector<PoseRecord>& records, int hand_id,
                           const HandModel* model, std::vector<GltfPoseFrame>* frames) {
  std::unique_ptr<Skeleton> skeleton;
  if (model != nullptr) {
    std::string error;
    if (!model->skeleton.IsValid(&error)) return Status::Error("hand model: " + error);
    skeleton = std::make_unique<Skeleton>(model->skeleton);
  }
  frames->clear();
  frames->reserve(records.size());
  int tracked = 0;
  for (const PoseRecord& r : records) {
    GltfPoseFrame f;
    f.time_s = r.time_s;
    for (const TrackedHand& h : r.hands) {
      if (h.id != hand_id || !h.tracked) continue;
      f.tracked = true;
      bool has_rotations = false;
      for (int j = 0; j < kNumJoints; ++j) {
        f.joints.positions[j] = h.joints[j];
        f.joints.orientations[j] = h.joint_rotations[j];
        f.joints.radii[j] = h.joint_radii[j];
        if (h.joint_rotations[j].coeffs() != Eigen::Vector4d(0, 0, 0, 1))
          has_rotations = true;
      }
      if (!has_rotations && skeleton && !h.dofs.isZero(0.0)) {
        if (!AllFinite(h.dofs))
          return Status::Error("frame " + std::to_string(r.frame) + ": dofs are not finite");
        const std::array<double, kNumJoints> radii = f.joints.radii;
        f.joints = ComputeJoints(*skeleton, h.dofs);
        f.joints.radii = radii;
      }
      break;
    }
    tracked += f.tracked ? 1 : 0;
    frames->push_back(f);
  }
  if (records.empty()) return Status::Error("no frames");
  if (tracked == 0)
    return Status::Error("no frame has hand " + std::to_string(hand_id) + " tracked");
  return Status::Ok();
}

namespace {

// Checks the frames' times and tracked joints, counts them into `s` and finds the first
// tracked frame.
Status CheckFrames(const std::vector<GltfPoseFrame>& frames, GltfExportSummary* summary,
                   int* first_tracked_out) {
  GltfExportSummary& s = *summary;
  int first_tracked = -1;
  for (size_t i = 0; i < frames.size(); ++i) {
    const GltfPoseFrame& f = frames[i];
    if (!std::isfinite(f.time_s) || f.time_s < 0)
      return Status::Error("frame " + std::to_string(i) + ": time_s must be finite and >= 0");
    if (i > 0 && !(f.time_s > frames[i - 1].time_s))
      return Status::Error("frame " + std::to_string(i) + ": time_s " + std::to_string(f.time_s) +
                           " does not increase");
    if (!f.tracked) continue;
    for (int j = 0; j < kNumJoints; ++j) {
      if (!f.joints.positions[j].allFinite() || !f.joints.orientations[j].coeffs().allFinite() ||
          std::abs(f.joints.orientations[j].norm() - 1.0) > 1e-3)
        return Status::Error("frame " + std::to_string(i) + ": joint " + JointNames()[j] +
                             " is not finite or its rotation is not a unit quaternion");
    }
    if (first_tracked < 0) first_tracked = static_cast<int>(i);
    ++s.tracked_frames;
  }
  if (first_tracked < 0) return Status::Error("no tracked hand in any of the frames");
  s.frames = static_cast<int>(frames.size());
  s.held_frames = s.frames - s.tracked_frames;
  s.duration_s = frames.back().time_s - frames.front().time_s;
  *first_tracked_out = first_tracked;
  return Status::Ok();
}

// One hand to write: its inputs and where it goes in the document.
struct HandPart {
  int id = 0;
  const HandModel* model = nullptr;
  const HandMesh* mesh = nullptr;
  const std::vector<GltfPoseFrame>* frames = nullptr;
  int first_tracked = -1;
  // Layout. A one-hand file (multi false) has no hand node, joint nodes 1..26 with plain
  // names; with several hands each hand has a node, then its 26 joint nodes.
  bool multi = false;
  int index = 0;             // its mesh, material and skin
  int hand_node = -1;        // multi: node "gausshand_hand<ID>"
  int first_joint_node = 1;  // joint j is node first_joint_node + j
  std::string prefix;        // of its joint node names and mesh names ("" for one hand)
};

constexpr char kUntrackedHeld[] = "hold the last tracked pose";
constexpr char kUntrackedHidden[] =
    "hold the hand's last tracked pose and hide it: its node gausshand_hand<ID> has a STEP "
    "scale channel, 0 on keys where the hand is not tracked";
constexpr char kAxes[] =
    "node gausshand_camera rotates the depth camera's OpenCV frame (x right, y down, z forward) "
    "by 180 degrees about x into glTF (y up, z towards the viewer); joint transforms under it "
    "are in camera coordinates, metres";

// The document's asset record and the camera root node (node 0).
void AddAssetAndCamera(const std::vector<HandPart>& parts, Json* doc_out, Json* nodes_out) {
  Json& doc = *doc_out;
  Json extras;
  if (parts.size() == 1) {
    extras = {{"handedness", HandednessName(parts[0].model->skeleton.handedness)},
              {"model", parts[0].model->name},
              {"axes", kAxes},
              {"untracked_frames", kUntrackedHeld}};
  } else {
    Json hands = Json::array();
    for (const HandPart& p : parts)
      hands.push_back({{"id", p.id},
                       {"handedness", HandednessName(p.model->skeleton.handedness)},
                       {"model", p.model->name}});
    extras = {{"hands", hands}, {"axes", kAxes}, {"untracked_frames", kUntrackedHidden}};
  }
  doc["asset"] = {{"version", "2.0"}, {"generator", "gausshand export-gltf"}, {"extras", extras}};
  doc["scene"] = 0;
  Json children = Json::array();
  for (const HandPart& p : parts) children.push_back(p.multi ? p.hand_node : p.first_joint_node + kWrist);
  Json& nodes = *nodes_out;
  nodes = Json::array();
  nodes.push_back({{"name", kCameraNodeName},
                   {"rotation", Json::array({1.0, 0.0, 0.0, 0.0})},
                   {"children", children}});
}

// A hand's node (several hands) and its joint nodes, in its first tracked pose.
void AddJointNodes(const HandPart& part, Json* nodes_out) {
  Json& nodes = *nodes_out;
  if (part.multi) {
    nodes.push_back({{"name", "gausshand_hand" + std::to_string(part.id)},
                     {"children", Json::array({part.first_joint_node + kWrist})},
                     {"extras",
                      {{"hand_id", part.id},
                       {"handedness", HandednessName(part.model->skeleton.handedness)}}}});
  }
  const std::array<Eigen::Isometry3d, kNumJoints> first_local =
      LocalTransforms((*part.frames)[part.first_tracked].joints);
  for (int j = 0; j < kNumJoints; ++j) {
    Json node = {{"name", part.prefix + GltfJointNodeNames()[j]}};
    Json children = Json::array();
    for (int c = 0; c < kNumJoints; ++c)
      if (GltfJointParent(c) == j) children.push_back(part.first_joint_node + c);
    if (!children.empty()) node["children"] = children;
    node["translation"] = Vec(first_local[j].translation());
    node["rotation"] = Quat(Eigen::Quaterniond(first_local[j].linear()).normalized());
    node["extras"] = {{"openxr_joint", JointNames()[j]}, {"radius_m", part.model->joint_radii[j]}};
    nodes.push_back(node);
  }
}

// A hand's skinned surface: accessors, material, mesh and skin, and its node.
Status AddSurface(const HandPart& part, const GltfExportOptions& options, GltfWriter* writer_out,
                  Json* doc_out, Json* nodes, Json* scene_nodes, GltfExportSummary* s) {
  const HandModel& model = *part.model;
  const Skeleton skeleton(model.skeleton);
  GltfWriter& writer = *writer_out;
  Json& doc = *doc_out;
  const std::array<Eigen::Isometry3d, kNumBones> rest = RestBones(skeleton);
  const HandJoints rest_joints = [&] {
    PoseKinematics kin;
    skeleton.Compute(Dofs::Zero(), &kin);
    return ComputeJoints(skeleton, kin, model.joint_radii);
  }();
  Surface surface;
  if (options.surface == GltfSurface::kMesh) {
    GH_RETURN_IF_ERROR(MeshSurface(*part.mesh, rest, &surface));
  } else {
    GaussianSurface(model, rest, options, &surface);
  }
  const size_t n = surface.positions.size();
  s->vertices += static_cast<int>(n);
  s->triangles += static_cast<int>(surface.triangles.size());
  std::vector<float> pos, nrm, col;
  std::vector<uint8_t> jnt;
  std::vector<float> wgt;
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      pos.push_back(surface.positions[i][c]);
      nrm.push_back(surface.normals[i][c]);
      if (!surface.colors.empty()) col.push_back(surface.colors[i][c]);
    }
    for (int k = 0; k < 4; ++k) {
      jnt.push_back(static_cast<uint8_t>(surface.joints[i][k]));
      wgt.push_back(surface.weights[i][k]);
    }
  }
  Json attributes;
  attributes["POSITION"] = writer.AddFloats(pos, 3, kArrayBuffer, true);
  attributes["NORMAL"] = writer.AddFloats(nrm, 3, kArrayBuffer, false);
  if (!col.empty()) attributes["COLOR_0"] = writer.AddFloats(col, 3, kArrayBuffer, false);
  attributes["JOINTS_0"] = writer.AddUnsigned(jnt, kUnsignedByte, "VEC4", n, kArrayBuffer);
  attributes["WEIGHTS_0"] = writer.AddFloats(wgt, 4, kArrayBuffer, false);
  int indices;
  if (n <= 65535) {
    std::vector<uint16_t> idx;
    for (const auto& t : surface.triangles)
      for (int c : t) idx.push_back(static_cast<uint16_t>(c));
    indices = writer.AddUnsigned(idx, kUnsignedShort, "SCALAR", idx.size(), kElementArrayBuffer);
  } else {
    std::vector<uint32_t> idx;
    for (const auto& t : surface.triangles)
      for (int c : t) idx.push_back(static_cast<uint32_t>(c));
    indices = writer.AddUnsigned(idx, kUnsignedInt, "SCALAR", idx.size(), kElementArrayBuffer);
  }
  const Eigen::Vector3d base_color =
      options.surface == GltfSurface::kMesh ? options.mesh_color : Eigen::Vector3d::Ones();
  const bool is_mesh = options.surface == GltfSurface::kMesh;
  for (const char* list : {"materials", "meshes", "skins"})
    if (!doc.contains(list)) doc[list] = Json::array();
  doc["materials"].push_back(
      {{"name", part.prefix + (is_mesh ? "skin" : "gaussians")},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", Json::array({base_color.x(), base_color.y(), base_color.z(), 1.0})},
         {"metallicFactor", 0.0},
         {"roughnessFactor", 0.7}}}});
  doc["meshes"].push_back(
      {{"name", part.prefix + (is_mesh ? "hand" : "hand_gaussians")},
       {"primitives",
        Json::array({{{"attributes", attributes}, {"indices", indices}, {"material", part.index}}})}});

  // Inverse bind matrices: inverse of each joint's rest pose in bind space (column-major).
  std::vector<float> ibm;
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Matrix4d M =
        MakeIsometry(rest_joints.positions[j], rest_joints.orientations[j]).inverse().matrix();
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        ibm.push_back(r == 3 ? (c == 3 ? 1.0f : 0.0f) : static_cast<float>(M(r, c)));
  }
  Json skin_joints = Json::array();
  for (int j = 0; j < kNumJoints; ++j) skin_joints.push_back(part.first_joint_node + j);
  doc["skins"].push_back({{"name", part.prefix + "hand_skin"},
                          {"inverseBindMatrices", writer.AddFloats(ibm, 16, 0, false)},
                          {"skeleton", part.multi ? part.hand_node : 0},
                          {"joints", skin_joints}});
  const std::string node_name =
      part.multi ? "gausshand_hand" + std::to_string(part.id) + "_surface" : kMeshNodeName;
  nodes->push_back({{"name", node_name}, {"mesh", part.index}, {"skin", part.index}});
  scene_nodes->push_back(static_cast<int>(nodes->size()) - 1);
  return Status::Ok();
}

// A hand's joint channels: one key per frame (untracked frames hold the last tracked pose);
// with several hands also its hand node's STEP scale, 0 where it is not tracked.
void AddHandChannels(const HandPart& part, int input, GltfWriter* writer, Json* samplers,
                     Json* channels) {
  const std::vector<GltfPoseFrame>& frames = *part.frames;
  std::vector<std::vector<float>> translations(kNumJoints), rotations(kNumJoints);
  std::vector<float> scales;
  std::array<Eigen::Quaterniond, kNumJoints> previous;
  int held = part.first_tracked;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].tracked) held = static_cast<int>(i);
    const float scale = frames[i].tracked ? 1.0f : 0.0f;
    for (int c = 0; c < 3; ++c) scales.push_back(scale);
    const std::array<Eigen::Isometry3d, kNumJoints> local = LocalTransforms(frames[held].joints);
    for (int j = 0; j < kNumJoints; ++j) {
      Eigen::Quaterniond q(local[j].linear());
      q.normalize();
      if (i > 0 && q.dot(previous[j]) < 0) q.coeffs() = -q.coeffs();  // shortest slerp path
      previous[j] = q;
      for (int c = 0; c < 3; ++c) translations[j].push_back(static_cast<float>(local[j].translation()[c]));
      Eigen::Vector4f qf(static_cast<float>(q.x()), static_cast<float>(q.y()),
                         static_cast<float>(q.z()), static_cast<float>(q.w()));
      qf.normalize();
      for (int c = 0; c < 4; ++c) rotations[j].push_back(qf[c]);
    }
  }
  auto add = [&](int output, const char* interpolation, int node, const char* path) {
    samplers->push_back({{"input", input}, {"output", output}, {"interpolation", interpolation}});
    channels->push_back({{"sampler", samplers->size() - 1}, {"target", {{"node", node}, {"path", path}}}});
  };
  for (int j = 0; j < kNumJoints; ++j) {
    const int t_out = writer->AddFloats(translations[j], 3, 0, false);
    const int r_out = writer->AddFloats(rotations[j], 4, 0, false);
    add(t_out, "LINEAR", part.first_joint_node + j, "translation");
    add(r_out, "LINEAR", part.first_joint_node + j, "rotation");
  }
  if (part.multi) add(writer->AddFloats(scales, 3, 0, false), "STEP", part.hand_node, "scale");
}

// The animation: one key per frame, every hand's channels on the same key times.
Status AddAnimation(const std::vector<HandPart>& parts, const GltfExportOptions& options,
                    GltfWriter* writer, Json* doc) {
  std::vector<float> times;
  for (const GltfPoseFrame& f : *parts[0].frames) times.push_back(static_cast<float>(f.time_s));
  for (size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] > times[i - 1]))
      return Status::Error("frame " + std::to_string(i) +
                           ": time_s too close to the previous frame for float precision");
  }
  const int input = writer->AddFloats(times, 1, 0, true);
  Json samplers = Json::array(), channels = Json::array();
  for (const HandPart& part : parts) AddHandChannels(part, input, writer, &samplers, &channels);
  (*doc)["animations"] = Json::array(
      {{{"name", options.animation_name}, {"channels", channels}, {"samplers", samplers}}});
  return Status::Ok();
}

// Checks one hand's inputs; fills its first tracked frame and adds its counts to `s`.
Status CheckHand(const GltfExportOptions& options, HandPart* part, GltfExportSummary* s) {
  std::string error;
  const HandModel& model = *part->model;
  if (!model.IsValid(&error)) return Status::Error("hand model: " + error);
  if (part->frames->empty()) return Status::Error("no frames to export");
  if (options.surface == GltfSurface::kMesh) {
    if (part->mesh == nullptr) return Status::Error("mesh surface requested but no hand mesh given");
    if (part->mesh->handedness != model.skeleton.handedness)
      return Status::Error(std::string("hand mesh is ") + HandednessName(part->mesh->handedness) +
                           " but the model is " + HandednessName(model.skeleton.handedness));
  }
  if (options.surface == GltfSurface::kGaussians && model.gaussians.empty())
    return Status::Error("Gaussian surface requested but the model has no Gaussians");
  GltfExportSummary hand;
  GH_RETURN_IF_ERROR(CheckFrames(*part->frames, &hand, &part->first_tracked));
  s->frames = hand.frames;
  s->duration_s = hand.duration_s;
  s->tracked_frames += hand.tracked_frames;
  s->held_frames += hand.held_frames;
  return Status::Ok();
}

Status BuildParts(std::vector<HandPart> parts, const GltfExportOptions& options, bool binary,
                  std::string* bytes, GltfExportSummary* summary) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("export options: " + error);
  GltfExportSummary s;
  s.hands = static_cast<int>(parts.size());
  const bool multi = parts.size() > 1;
  int next_node = 1;
  for (size_t h = 0; h < parts.size(); ++h) {
    HandPart& p = parts[h];
    for (size_t o = 0; o < h; ++o)
      if (parts[o].id == p.id) return Status::Error("hand " + std::to_string(p.id) + " is given twice");
    const Status st = CheckHand(options, &p, &s);
    if (!st.ok()) return multi ? st.WithContext("hand " + std::to_string(p.id)) : st;
    if (multi && (p.frames->size() != parts[0].frames->size() ||
                  !std::equal(p.frames->begin(), p.frames->end(), parts[0].frames->begin(),
                              [](const GltfPoseFrame& a, const GltfPoseFrame& b) { return a.time_s == b.time_s; })))
      return Status::Error("hand " + std::to_string(p.id) + ": its frame times differ from hand " +
                           std::to_string(parts[0].id) + "'s");
    p.multi = multi;
    p.index = static_cast<int>(h);
    if (multi) {
      p.hand_node = next_node++;
      p.prefix = "hand" + std::to_string(p.id) + "_";
    }
    p.first_joint_node = next_node;
    next_node += kNumJoints;
  }

  Json doc, nodes;
  AddAssetAndCamera(parts, &doc, &nodes);
  for (const HandPart& p : parts) AddJointNodes(p, &nodes);
  GltfWriter writer(&doc);
  Json scene_nodes = Json::array({0});
  if (options.surface != GltfSurface::kSkeletonOnly)
    for (const HandPart& p : parts)
      GH_RETURN_IF_ERROR(AddSurface(p, options, &writer, &doc, &nodes, &scene_nodes, &s));
  doc["nodes"] = nodes;
  doc["scenes"] = Json::array({{{"name", "gausshand"}, {"nodes", scene_nodes}}});
  GH_RETURN_IF_ERROR(AddAnimation(parts, options, &writer, &doc));

  std::string bin = writer.bin();
  while (bin.size() % 4 != 0) bin.push_back('\0');
  if (binary) {
    doc["buffers"] = Json::array({{{"byteLength", bin.size()}}});
    *bytes = ContainerGlb(doc, bin);
  } else {
    doc["buffers"] = Json::array(
        {{{"byteLength", bin.size()},
          {"uri", "data:application/octet-stream;base64," + Base64Encode(bin)}}});
    *bytes = doc.dump(1) + "\n";
  }
  s.bytes = bytes->size();
  if (summary) *summary = s;
  return Status::Ok();
}

Status OutputIsBinary(const std::string& path, bool* binary) {
  if (EndsWith(path, ".glb")) *binary = true;
  else if (EndsWith(path, ".gltf")) *binary = false;
  else return Status::Error(path + ": output must end in .glb or .gltf");
  return Status::Ok();
}

}  // namespace

void TrackedHandIds(const std::vector<PoseRecord>& records, std::vector<int>* ids,
                    std::vector<Handedness>* handedness) {
  // Per id: tracked frames labelled right and left, and the first label.
  std::map<int, std::array<int, 3>> votes;
  for (const PoseRecord& r : records)
    for (const TrackedHand& h : r.hands) {
      if (!h.tracked) continue;
      const bool left = h.handedness == "left";
      auto it = votes.find(h.id);
      if (it == votes.end()) it = votes.emplace(h.id, std::array<int, 3>{0, 0, left ? 1 : 0}).first;
      ++it->second[left ? 1 : 0];
    }
  ids->clear();
  handedness->clear();
  for (const auto& [id, v] : votes) {
    ids->push_back(id);
    const bool left = v[1] > v[0] || (v[1] == v[0] && v[2] == 1);
    handedness->push_back(left ? Handedness::kLeft : Handedness::kRight);
  }
}

Status BuildGltf(const HandModel& model, const HandMesh* mesh,
                 const std::vector<GltfPoseFrame>& frames, const GltfExportOptions& options,
                 bool binary, std::string* bytes, GltfExportSummary* summary) {
  HandPart part;
  part.model = &model;
  part.mesh = mesh;
  part.frames = &frames;
  return BuildParts({part}, options, binary, bytes, summary);
}

Status BuildGltfHands(const std::vector<GltfHandTrack>& hands, const GltfExportOptions& options,
                      bool binary, std::string* bytes, GltfExportSummary* summary) {
  if (hands.empty()) return Status::Error("no hand to export");
  std::vector<HandPart> parts;
  for (const GltfHandTrack& h : hands) {
    if (h.model == nullptr) return Status::Error("hand " + std::to_string(h.id) + ": no hand model given");
    HandPart part;
    part.id = h.id;
    part.model = h.model;
    part.mesh = h.mesh;
    part.frames = &h.frames;
    parts.push_back(part);
  }
  return BuildParts(parts, options, binary, bytes, summary);
}

Status ExportGltfHands(const std::string& path, const std::vector<GltfHandTrack>& hands,
                       const GltfExportOptions& options, GltfExportSummary* summary) {
  bool binary = false;
  GH_RETURN_IF_ERROR(OutputIsBinary(path, &binary));
  std::string bytes;
  GH_RETURN_IF_ERROR(BuildGltfHands(hands, options, binary, &bytes, summary).WithContext(path));
  return WriteFileAtomically(path, bytes);
}

Status ExportGltf(const std::string& path, const HandModel& model, const HandMesh* mesh,
                  const std::vector<GltfPoseFrame>& frames, const GltfExportOptions& options,
                  GltfExportSummary* summary) {
  bool binary = false;
  GH_RETURN_IF_ERROR(OutputIsBinary(path, &binary));
  std::string bytes;
  GH_RETURN_IF_ERROR(BuildGltf(model, mesh, frames, options, binary, &bytes, summary)
                         .WithContext(path));
  return WriteFileAtomically(path, bytes);
}

}  // namespace gausshand
