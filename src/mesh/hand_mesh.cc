#include "gausshand/mesh/hand_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "gausshand/core/file_util.h"
#include "gausshand/skeleton/joints.h"
#include "mesh/gltf_document.h"

namespace gausshand {
namespace {

// WebXR's 25 joints are OpenXR's 26 without the palm: WebXR joint i is OpenXR joint i + 1.
// gausshand bone of WebXR joint i (tips fold into their distal bones).
int BoneOfWebXrJoint(int i) { return BoneOfJoint(i + 1); }

// WebXR joint whose node gives bone b's frame.
int WebXrJointOfBone(int b) { return JointOfBone(b) - 1; }

// A node's local transform (TRS or matrix) as an affine matrix, scale included.
Eigen::Matrix4d NodeLocal(const tinygltf::Node& n) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) M(r, c) = n.matrix[4 * c + r];  // column-major
    return M;
  }
  if (n.rotation.size() == 4)
    M.topLeftCorner<3, 3>() =
        Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2])
            .normalized()
            .toRotationMatrix();
  if (n.scale.size() == 3)
    M.topLeftCorner<3, 3>() *= Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]).asDiagonal();
  if (n.translation.size() == 3)
    M.topRightCorner<3, 1>() = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
  return M;
}

// The rigid frame of a joint node whose global transform is s * R | t with one uniform
// scale s (e.g. an armature scaled from centimetres to metres): R and t. Returns s, or a
// negative number when the linear part is not a uniformly scaled rotation.
double RigidFrame(const Eigen::Matrix4d& global, Eigen::Isometry3d* frame) {
  const Eigen::Matrix3d A = global.topLeftCorner<3, 3>();
  const double det = A.determinant();
  if (!(det > 0.0)) return -1.0;
  const double s = std::cbrt(det);
  const Eigen::Matrix3d R = A / s;
  if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-3)) return -1.0;
  frame->setIdentity();
  frame->linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  frame->translation() = global.topRightCorner<3, 1>();
  return s;
}

}  // namespace

std::string DefaultHandMeshPath(const std::string& models_dir, Handedness handedness) {
  return models_dir + "/webxr-generic-hand/" + HandednessName(handedness) + ".glb";
}

namespace {

// How a file's skin joints map onto the gausshand skeleton. Two rigs are understood:
// - WebXR: the 25 joints "wrist", "thumb-metacarpal", ..., "pinky-finger-tip", whose
//   frames already follow OpenXR's axes;
// - Leap Motion: "Wrist" and "Finger_<f><k>" (f 0 thumb .. 4 little; for the thumb k 0..2
//   are the CMC, MCP and IP joints, for the fingers the MCP, PIP and DIP joints; k = 3 is
//   the end of the distal bone). It has no finger metacarpal joints, its "Wrist" sits in
//   the palm and its joint frames are its own; BuildRestFrames rebuilds OpenXR frames.
enum class RigKind { kWebXr, kLeap };
struct MeshRig {
  RigKind kind = RigKind::kWebXr;
  std::vector<int> skin_joint;          // skin joint of each rig joint, in the rig's order
  std::vector<int> bone_of_skin_joint;  // gausshand bone each skin joint drives (-1: none)
};

std::vector<std::string> LeapJointNames() {
  std::vector<std::string> names = {"Wrist"};
  for (int f = 0; f < kNumFingers; ++f)
    for (int k = 0; k < 4; ++k) names.push_back("Finger_" + std::to_string(f) + std::to_string(k));
  return names;
}

// gausshand bone of Leap rig joint i (0 Wrist, 1 + 4 f + k): the joint at a bone's start
// drives the bone, and the end joint (k = 3) folds into the distal bone.
int BoneOfLeapJoint(int i) {
  if (i == 0) return 0;
  const int f = (i - 1) / 4, k = std::min((i - 1) % 4, 2);
  return f == 0 ? 1 + k : 4 * f + 1 + k;
}

Status MatchRig(const std::vector<std::string>& joint_names, MeshRig* rig) {
  const std::vector<std::string> leap = LeapJointNames();
  const bool is_leap = std::find(joint_names.begin(), joint_names.end(), "Finger_10") != joint_names.end();
  const std::vector<std::string>& names = is_leap ? leap : WebXrJointNames();
  rig->kind = is_leap ? RigKind::kLeap : RigKind::kWebXr;
  rig->skin_joint.assign(names.size(), -1);
  rig->bone_of_skin_joint.assign(joint_names.size(), -1);
  for (size_t s = 0; s < joint_names.size(); ++s)
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == joint_names[s]) {
        rig->skin_joint[i] = static_cast<int>(s);
        rig->bone_of_skin_joint[s] =
            is_leap ? BoneOfLeapJoint(static_cast<int>(i)) : BoneOfWebXrJoint(static_cast<int>(i));
      }
  for (size_t i = 0; i < names.size(); ++i)
    if (rig->skin_joint[i] < 0)
      return Status::Error("skin has no joint named \"" + names[i] + "\" (" +
                           (is_leap ? "a Leap Motion rig needs Wrist and Finger_00..Finger_43"
                                    : "a WebXR rig needs its 25 joints") + ")");
  return Status::Ok();
}

// Bone frames (file frame) of a Leap rig: the default skeleton's OpenXR frames carried onto
// the rig's joints. A similarity (Umeyama) maps the default hand's thumb CMC/MCP/IP and
// finger MCP/PIP/DIP joints onto the rig's; it places the wrist and the four finger
// metacarpal joints, which the rig lacks, and its rotation is the wrist frame. Each bone's
// frame is then the default's, turned by the smallest rotation that lays the default bone
// along the rig's bone, so flexion stays about the bone's X axis. The right hand and its
// mirror image are both tried; the better fit is the handedness.
Status BuildLeapFrames(const MeshRig& rig, const std::vector<Eigen::Isometry3d>& joint_frame,
                       HandMesh* out) {
  auto P = [&](int f, int k) -> Eigen::Vector3d {
    return joint_frame[rig.skin_joint[1 + 4 * f + k]].translation();
  };
  // Rig point of each template correspondence: bone b's origin for the bones the rig has.
  std::vector<int> bones;
  std::vector<Eigen::Vector3d> rig_points;
  for (int k = 0; k < 3; ++k) {
    bones.push_back(1 + k);
    rig_points.push_back(P(0, k));
  }
  for (int f = 1; f < kNumFingers; ++f)
    for (int k = 0; k < 3; ++k) {
      bones.push_back(4 * f + 1 + k);
      rig_points.push_back(P(f, k));
    }
  const int n = static_cast<int>(bones.size());
  Eigen::Matrix3Xd dst(3, n);
  for (int i = 0; i < n; ++i) dst.col(i) = rig_points[i];

  struct Fit {
    SkeletonDefinition definition;
    PoseKinematics kinematics;
    Eigen::Matrix4d similarity;
    double residual = 0.0;  // RMS in the template's units (metres of the default hand)
  };
  std::array<Fit, 2> fits;
  for (int h = 0; h < 2; ++h) {
    Fit& fit = fits[h];
    fit.definition = h == 0 ? DefaultRightHandDefinition() : MirrorDefinition(DefaultRightHandDefinition());
    Skeleton(fit.definition).Compute(Dofs::Zero(), &fit.kinematics);
    Eigen::Matrix3Xd src(3, n);
    for (int i = 0; i < n; ++i) src.col(i) = fit.kinematics.world_from_bone[bones[i]].translation();
    fit.similarity = Eigen::umeyama(src, dst, true);
    const double scale = fit.similarity.topLeftCorner<3, 3>().determinant() > 0
                             ? std::cbrt(fit.similarity.topLeftCorner<3, 3>().determinant())
                             : 0.0;
    if (!(scale > 0.0) || !fit.similarity.allFinite())
      return Status::Error("the hand joints are degenerate (all in one point or on one line)");
    const Eigen::Matrix3Xd mapped =
        (fit.similarity.topLeftCorner<3, 3>() * src).colwise() + fit.similarity.topRightCorner<3, 1>();
    fit.residual = std::sqrt((mapped - dst).squaredNorm() / n) / scale;
  }
  const int h = fits[0].residual <= fits[1].residual ? 0 : 1;
  const double other = fits[1 - h].residual;
  if (!(other >= 1.1 * fits[h].residual))
    return Status::Error("cannot tell a right from a left hand by its joints (fit to a right hand " +
                         std::to_string(fits[0].residual * 1e3) + " mm, to a left " +
                         std::to_string(fits[1].residual * 1e3) + " mm)");
  const Fit& fit = fits[h];
  out->handedness = h == 0 ? Handedness::kRight : Handedness::kLeft;
  const double scale = std::cbrt(fit.similarity.topLeftCorner<3, 3>().determinant());
  const Eigen::Matrix3d R = fit.similarity.topLeftCorner<3, 3>() / scale;
  const Eigen::Vector3d t = fit.similarity.topRightCorner<3, 1>();
  auto map = [&](const Eigen::Vector3d& q) -> Eigen::Vector3d { return scale * (R * q) + t; };
  const Skeleton skeleton(fit.definition);

  // Origin and end point of each bone, on the rig and on the template.
  std::array<Eigen::Vector3d, kNumBones> origin, end, template_origin, template_end;
  for (int b = 0; b < kNumBones; ++b) template_origin[b] = fit.kinematics.world_from_bone[b].translation();
  origin[0] = t;
  for (int k = 0; k < 3; ++k) {
    origin[1 + k] = P(0, k);
    end[1 + k] = P(0, k + 1);
  }
  for (int f = 1; f < kNumFingers; ++f) {
    const int b0 = FirstBoneOfFinger(f);
    origin[b0] = map(template_origin[b0]);
    end[b0] = P(f, 0);
    for (int k = 0; k < 3; ++k) {
      origin[b0 + 1 + k] = P(f, k);
      end[b0 + 1 + k] = P(f, k + 1);
    }
  }
  for (int b = 1; b < kNumBones; ++b) {
    const int f = FingerOfBone(b);
    template_end[b] = b == DistalBone(f) ? skeleton.Fingertip(fit.kinematics, f)
                                         : template_origin[b + 1];
  }
  out->rest_world_from_bone[0].setIdentity();
  out->rest_world_from_bone[0].linear() = R;
  out->rest_world_from_bone[0].translation() = t;
  for (int b = 1; b < kNumBones; ++b) {
    const Eigen::Vector3d along = end[b] - origin[b];
    const Eigen::Vector3d template_along = R * (template_end[b] - template_origin[b]);
    if (!(along.norm() > 1e-9 * scale))
      return Status::Error(std::string("bone \"") + BoneNames()[b] + "\" has zero length");
    const Eigen::Matrix3d turn =
        Eigen::Quaterniond::FromTwoVectors(template_along, along).toRotationMatrix();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = turn * R * fit.kinematics.world_from_bone[b].linear();
    T.translation() = origin[b];
    out->rest_world_from_bone[b] = T;
  }
  for (int f = 0; f < kNumFingers; ++f) out->rest_fingertips[f] = P(f, 3);
  return Status::Ok();
}

// Rest frames of the 20 bones and the five (provisional) fingertips in the file's frame,
// and the handedness. WebXR frames are taken as they are; in their wrist frame a right
// thumb lies at -X of the little finger.
Status BuildRestFrames(const MeshRig& rig, const std::vector<Eigen::Isometry3d>& joint_frame,
                       HandMesh* out) {
  if (rig.kind == RigKind::kLeap) return BuildLeapFrames(rig, joint_frame, out);
  for (int b = 0; b < kNumBones; ++b) out->rest_world_from_bone[b] = joint_frame[rig.skin_joint[WebXrJointOfBone(b)]];
  for (int f = 0; f < kNumFingers; ++f)
    out->rest_fingertips[f] = joint_frame[rig.skin_joint[f == 0 ? 4 : 4 + 5 * f]].translation();
  const Eigen::Isometry3d wrist_from_world = out->rest_world_from_bone[0].inverse();
  const double thumb_x = (wrist_from_world * out->rest_world_from_bone[2].translation()).x();
  const double little_x = (wrist_from_world * out->rest_world_from_bone[17].translation()).x();
  out->handedness = thumb_x < little_x ? Handedness::kRight : Handedness::kLeft;
  return Status::Ok();
}

// Global transforms of all nodes through the hierarchy (affine: an armature may be
// scaled). Resolved without recursion so that a deep hierarchy cannot overflow the stack;
// LoadGltfDocument has checked that it has no cycle.
Status GlobalTransforms(const std::string& path, const tinygltf::Model& model,
                        std::vector<Eigen::Matrix4d>* global) {
  const int num_nodes = static_cast<int>(model.nodes.size());
  std::vector<int> parent(num_nodes, -1);
  for (int n = 0; n < num_nodes; ++n)
    for (int c : model.nodes[n].children) parent[c] = n;
  global->assign(num_nodes, Eigen::Matrix4d::Identity());
  std::vector<char> done(num_nodes, 0);
  std::vector<int> chain;  // a node and its unresolved ancestors, the node first
  for (int n = 0; n < num_nodes; ++n) {
    chain.clear();
    for (int a = n; a >= 0 && !done[a]; a = parent[a]) chain.push_back(a);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int a = *it;
      const Eigen::Matrix4d local = NodeLocal(model.nodes[a]);
      (*global)[a] = parent[a] >= 0 ? Eigen::Matrix4d((*global)[parent[a]] * local) : local;
      if (!(*global)[a].allFinite())
        return Status::Error(path + ": node " + std::to_string(a) + " has a non-finite transform");
      done[a] = 1;
    }
  }
  return Status::Ok();
}

// The rig of skin 0 (which skin joint drives which gausshand bone) and the rest frames of
// `out` in the wrist frame, from the joints' global transforms; `wrist_from_file` takes
// the file's frame to the wrist frame.
Status BuildRig(const std::string& path, const tinygltf::Model& model,
                const std::vector<Eigen::Matrix4d>& global, MeshRig* rig,
                std::vector<std::string>* joint_names, Eigen::Isometry3d* wrist_from_file,
                HandMesh* out) {
  const tinygltf::Skin& skin = model.skins[0];
  std::vector<Eigen::Isometry3d> joint_frame(skin.joints.size());
  double joint_scale = -1.0;
  for (size_t s = 0; s < skin.joints.size(); ++s) {
    const double sc = RigidFrame(global[skin.joints[s]], &joint_frame[s]);
    if (!(sc > 0.0) || (joint_scale > 0.0 && std::abs(sc / joint_scale - 1.0) > 1e-3))
      return Status::Error(path + ": joint \"" + model.nodes[skin.joints[s]].name +
                           "\" is sheared or scaled differently from the other joints (hand mesh "
                           "joints must be rigid; one uniform armature scale is allowed)");
    joint_scale = sc;
  }
  joint_names->resize(skin.joints.size());
  for (size_t s = 0; s < skin.joints.size(); ++s) (*joint_names)[s] = model.nodes[skin.joints[s]].name;
  GH_RETURN_IF_ERROR(MatchRig(*joint_names, rig).WithContext(path));
  GH_RETURN_IF_ERROR(BuildRestFrames(*rig, joint_frame, out).WithContext(path));
  *wrist_from_file = out->rest_world_from_bone[0].inverse();
  for (int b = 0; b < kNumBones; ++b) out->rest_world_from_bone[b] = *wrist_from_file * out->rest_world_from_bone[b];
  for (auto& t : out->rest_fingertips) t = *wrist_from_file * t;
  return Status::Ok();
}

// Skinning matrix of each joint of skin 0 at the file's pose: global(joint) * inverse bind
// (identity when the skin has none, as the spec says).
Status SkinningMatrices(const std::string& path, const tinygltf::Model& model,
                        const std::vector<Eigen::Matrix4d>& global,
                        std::vector<Eigen::Matrix4d>* skinning) {
  const tinygltf::Skin& skin = model.skins[0];
  std::vector<Eigen::Matrix4d> inverse_bind(skin.joints.size(), Eigen::Matrix4d::Identity());
  if (skin.inverseBindMatrices >= 0) {
    std::vector<float> ibm;
    GH_RETURN_IF_ERROR(mesh_internal::ReadGltfAccessor(path, model, skin.inverseBindMatrices,
                                                       "skins[0].inverseBindMatrices", 16, &ibm));
    if (ibm.size() != 16 * skin.joints.size())
      return Status::Error(path + ": skins[0].inverseBindMatrices: count differs from joints");
    for (size_t s = 0; s < skin.joints.size(); ++s)
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) inverse_bind[s](r, c) = ibm[16 * s + 4 * c + r];
  }
  skinning->resize(skin.joints.size());
  for (size_t s = 0; s < skin.joints.size(); ++s) (*skinning)[s] = global[skin.joints[s]] * inverse_bind[s];
  return Status::Ok();
}

// The vertex attributes of one primitive (NORMAL and TEXCOORD_0 empty when absent).
struct PrimitiveData {
  size_t count = 0;
  std::vector<float> positions, normals, uvs, joints, weights;
};

Status ReadPrimitiveData(const std::string& path, const tinygltf::Model& model,
                         const tinygltf::Primitive& prim, const std::string& pname,
                         PrimitiveData* data) {
  if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES)
    return Status::Error(path + ": " + pname + ": only triangle lists are supported");
  auto attr = [&](const char* key) {
    auto it = prim.attributes.find(key);
    return it == prim.attributes.end() ? -1 : it->second;
  };
  if (attr("POSITION") < 0) return Status::Error(path + ": " + pname + ": no POSITION");
  if (attr("JOINTS_0") < 0 || attr("WEIGHTS_0") < 0)
    return Status::Error(path + ": " + pname + ": no JOINTS_0/WEIGHTS_0 (mesh is not skinned)");
  auto read = [&](const char* key, int components, std::vector<float>* out) -> Status {
    const std::string field = pname + ".attributes." + key;
    GH_RETURN_IF_ERROR(mesh_internal::ReadGltfAccessor(path, model, attr(key), field, components, out));
    if (out->size() != data->count * components)
      return Status::Error(path + ": " + field + ": count differs from POSITION");
    return Status::Ok();
  };
  GH_RETURN_IF_ERROR(mesh_internal::ReadGltfAccessor(path, model, attr("POSITION"),
                                                     pname + ".attributes.POSITION", 3, &data->positions));
  data->count = data->positions.size() / 3;
  GH_RETURN_IF_ERROR(read("JOINTS_0", 4, &data->joints));
  GH_RETURN_IF_ERROR(read("WEIGHTS_0", 4, &data->weights));
  if (attr("NORMAL") >= 0) GH_RETURN_IF_ERROR(read("NORMAL", 3, &data->normals));
  if (attr("TEXCOORD_0") >= 0) GH_RETURN_IF_ERROR(read("TEXCOORD_0", 2, &data->uvs));
  return Status::Ok();
}

// What the vertices of a primitive are skinned with.
struct SkinContext {
  const std::vector<Eigen::Matrix4d>& skinning;
  const MeshRig& rig;
  const std::vector<std::string>& joint_names;
  Eigen::Isometry3d wrist_from_file;
};

// Adds vertex v of a primitive to `out`: skinned to the file's pose, in the wrist frame,
// with up to four gausshand bones, heaviest first, renormalised.
Status AddVertex(const std::string& where, const PrimitiveData& data, size_t v,
                 const SkinContext& skin, HandMesh* out) {
  const Eigen::Vector4d p(data.positions[3 * v], data.positions[3 * v + 1], data.positions[3 * v + 2], 1.0);
  if (!p.allFinite()) return Status::Error(where + ": POSITION " + std::to_string(v) + " is not finite");
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  std::map<int, double> per_bone;
  double wsum = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double w = data.weights[4 * v + k];
    if (!std::isfinite(w) || w < 0.0)
      return Status::Error(where + ": WEIGHTS_0 " + std::to_string(v) + " is negative or not finite");
    if (w == 0.0) continue;
    const double sj = data.joints[4 * v + k];
    if (!(sj >= 0.0 && sj < static_cast<double>(skin.skinning.size())))
      return Status::Error(where + ": JOINTS_0 " + std::to_string(v) + " names a missing joint");
    const int s = static_cast<int>(sj);
    M += w * skin.skinning[s];
    wsum += w;
    if (skin.rig.bone_of_skin_joint[s] < 0)
      return Status::Error(where + ": vertex " + std::to_string(v) + " is weighted to joint \"" +
                           skin.joint_names[s] + "\", which is not a hand joint");
    per_bone[skin.rig.bone_of_skin_joint[s]] += w;
  }
  if (wsum <= 1e-6) return Status::Error(where + ": vertex " + std::to_string(v) + " has no skin weight");
  M /= wsum;
  const Eigen::Vector3d x = skin.wrist_from_file * (M * p).head<3>();
  if (!x.cast<float>().allFinite())
    return Status::Error(where + ": vertex " + std::to_string(v) + " is not finite after skinning");
  out->positions.push_back(x.cast<float>());
  if (!data.normals.empty()) {
    Eigen::Vector3d nv = skin.wrist_from_file.linear() * M.topLeftCorner<3, 3>() *
                         Eigen::Vector3d(data.normals[3 * v], data.normals[3 * v + 1], data.normals[3 * v + 2]);
    if (nv.norm() > 1e-12) nv.normalize();
    out->normals.push_back(nv.cast<float>());
  } else {
    out->normals.push_back(Eigen::Vector3f::Zero());
  }
  out->uvs.push_back(!data.uvs.empty() ? Eigen::Vector2f(data.uvs[2 * v], data.uvs[2 * v + 1])
                                       : Eigen::Vector2f::Zero());
  std::vector<std::pair<double, int>> bw;
  for (const auto& [bone, w] : per_bone) bw.push_back({w, bone});
  std::sort(bw.begin(), bw.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  std::array<int, 4> bones{0, 0, 0, 0};
  std::array<float, 4> ws{0, 0, 0, 0};
  double total = 0.0;
  for (size_t k = 0; k < bw.size() && k < 4; ++k) total += bw[k].first;
  for (size_t k = 0; k < bw.size() && k < 4; ++k) {
    bones[k] = bw[k].second;
    ws[k] = static_cast<float>(bw[k].first / total);
  }
  out->bones.push_back(bones);
  out->weights.push_back(ws);
  return Status::Ok();
}

// The triangles of a primitive whose vertices start at `base` in `out`.
Status AddTriangles(const std::string& path, const tinygltf::Model& model,
                    const tinygltf::Primitive& prim, const std::string& pname, size_t count,
                    int base, HandMesh* out) {
  std::vector<float> idx;
  if (prim.indices >= 0) {
    GH_RETURN_IF_ERROR(mesh_internal::ReadGltfAccessor(path, model, prim.indices, pname + ".indices", 1, &idx));
  } else {
    idx.resize(count);
    for (size_t v = 0; v < count; ++v) idx[v] = static_cast<float>(v);
  }
  if (idx.size() % 3 != 0) return Status::Error(path + ": " + pname + ": index count is not a multiple of 3");
  for (size_t t = 0; t < idx.size(); t += 3) {
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      const double i = idx[t + k];
      if (i < 0 || i >= static_cast<double>(count)) return Status::Error(path + ": " + pname + ": index out of range");
      tri[k] = base + static_cast<int>(i);
    }
    out->triangles.push_back(tri);
  }
  return Status::Ok();
}

Status LoadHandMeshUnguarded(const std::string& path, HandMesh* mesh) {
  tinygltf::Model model;
  GH_RETURN_IF_ERROR(mesh_internal::LoadGltfDocument(path, &model));
  if (model.skins.empty()) return Status::Error(path + ": no skin (a rigged hand mesh is needed)");
  std::vector<Eigen::Matrix4d> global;
  GH_RETURN_IF_ERROR(GlobalTransforms(path, model, &global));
  MeshRig rig;
  std::vector<std::string> joint_names;
  Eigen::Isometry3d wrist_from_file;
  HandMesh out;
  GH_RETURN_IF_ERROR(BuildRig(path, model, global, &rig, &joint_names, &wrist_from_file, &out));

  int mesh_node = -1;  // the (last) node that uses the skin with a mesh
  for (int n = 0; n < static_cast<int>(model.nodes.size()); ++n)
    if (model.nodes[n].skin == 0 && model.nodes[n].mesh >= 0) mesh_node = n;
  if (mesh_node < 0) return Status::Error(path + ": no node uses the skin with a mesh");
  const int mesh_index = model.nodes[mesh_node].mesh;
  std::vector<Eigen::Matrix4d> skinning;
  GH_RETURN_IF_ERROR(SkinningMatrices(path, model, global, &skinning));
  const SkinContext skin{skinning, rig, joint_names, wrist_from_file};
  const std::vector<tinygltf::Primitive>& primitives = model.meshes[mesh_index].primitives;
  for (size_t pi = 0; pi < primitives.size(); ++pi) {
    const std::string pname = "meshes[" + std::to_string(mesh_index) + "].primitives[" + std::to_string(pi) + "]";
    PrimitiveData data;
    GH_RETURN_IF_ERROR(ReadPrimitiveData(path, model, primitives[pi], pname, &data));
    const int base = static_cast<int>(out.positions.size());
    for (size_t v = 0; v < data.count; ++v)
      GH_RETURN_IF_ERROR(AddVertex(path + ": " + pname, data, v, skin, &out));
    GH_RETURN_IF_ERROR(AddTriangles(path, model, primitives[pi], pname, data.count, base, &out));
  }
  if (out.positions.empty() || out.triangles.empty()) return Status::Error(path + ": mesh has no triangles");
  // The skin's tip joints sit inside the finger (about 12 mm short of its end in the WebXR
  // hand); gausshand's fingertips are the ends of the fingers (docs/skeleton.md).
  out.rest_fingertips = SkinFingerEnds(out);
  *mesh = std::move(out);
  return Status::Ok();
}

}  // namespace

Status LoadHandMesh(const std::string& path, HandMesh* mesh) {
  GH_CHECK(mesh != nullptr, "mesh output is null");
  return mesh_internal::ReadGltfWithoutThrowing(path, [&] { return LoadHandMeshUnguarded(path, mesh); });
}

void SkinMesh(const HandMesh& mesh, const PoseKinematics& kinematics,
              std::vector<Eigen::Vector3f>* positions, std::vector<Eigen::Vector3f>* normals) {
  GH_CHECK(positions != nullptr, "positions output is null");
  std::array<Eigen::Matrix<float, 3, 4>, kNumBones> skin;
  for (int b = 0; b < kNumBones; ++b)
    skin[b] = (kinematics.world_from_bone[b] * mesh.rest_world_from_bone[b].inverse())
                  .matrix()
                  .topRows<3>()
                  .cast<float>();
  const size_t n = mesh.positions.size();
  positions->resize(n);
  if (normals) normals->resize(n);
  for (size_t v = 0; v < n; ++v) {
    Eigen::Matrix<float, 3, 4> M = Eigen::Matrix<float, 3, 4>::Zero();
    for (int k = 0; k < 4; ++k)
      if (mesh.weights[v][k] > 0.0f) M += mesh.weights[v][k] * skin[mesh.bones[v][k]];
    (*positions)[v] = M.leftCols<3>() * mesh.positions[v] + M.col(3);
    if (normals && v < mesh.normals.size()) {
      Eigen::Vector3f nv = M.leftCols<3>() * mesh.normals[v];
      if (nv.norm() > 1e-12f) nv.normalize();
      (*normals)[v] = nv;
    }
  }
}

std::array<Eigen::Vector3d, kNumFingers> SkinFingerEnds(const HandMesh& mesh) {
  std::array<Eigen::Vector3d, kNumFingers> ends = mesh.rest_fingertips;
  for (int f = 0; f < kNumFingers; ++f) {
    const int distal = DistalBone(f);
    const Eigen::Vector3d origin = mesh.rest_world_from_bone[distal].translation();
    const Eigen::Vector3d along = mesh.rest_fingertips[f] - origin;
    if (!(along.norm() > 1e-6)) continue;
    const Eigen::Vector3d axis = along.normalized();
    double farthest = -std::numeric_limits<double>::infinity();
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      if (mesh.bones[v][0] != distal) continue;
      const Eigen::Vector3d x = mesh.positions[v].cast<double>();
      const double s = (x - origin).dot(axis);
      if (s > farthest) {
        farthest = s;
        ends[f] = x;
      }
    }
  }
  return ends;
}

std::array<Eigen::Vector3d, kNumJoints> MeshRestJoints(const HandMesh& mesh) {
  std::array<Eigen::Vector3d, kNumJoints> j;
  j[kWrist] = mesh.rest_world_from_bone[0].translation();
  for (int i = 0; i < 3; ++i) j[kThumbMetacarpal + i] = mesh.rest_world_from_bone[1 + i].translation();
  j[kThumbTip] = mesh.rest_fingertips[0];
  for (int f = 1; f < kNumFingers; ++f) {
    const int j0 = kIndexMetacarpal + 5 * (f - 1);
    for (int i = 0; i < 4; ++i) j[j0 + i] = mesh.rest_world_from_bone[FirstBoneOfFinger(f) + i].translation();
    j[j0 + 4] = mesh.rest_fingertips[f];
  }
  j[kPalm] = 0.5 * (j[kMiddleMetacarpal] + j[kMiddleProximal]);
  return j;
}

ModelMeshFit CompareModelToMesh(const HandModel& model, const HandMesh& mesh, const Dofs& dofs) {
  ModelMeshFit fit;
  const Skeleton skeleton(model.skeleton);
  const HandJoints rest = ComputeJoints(skeleton, Dofs::Zero());
  const std::array<Eigen::Vector3d, kNumJoints> mesh_joints = MeshRestJoints(mesh);
  for (int j = 0; j < kNumJoints; ++j) {
    const double d = (rest.positions[j] - mesh_joints[j]).norm();
    fit.mean_joint_distance_m += d / kNumJoints;
    fit.max_joint_distance_m = std::max(fit.max_joint_distance_m, d);
  }

  PoseKinematics kin;
  skeleton.Compute(dofs, &kin);
  std::vector<Eigen::Vector3f> verts;
  SkinMesh(mesh, kin, &verts, nullptr);
  std::vector<WorldGaussian> gaussians;
  PoseGaussians(model, kin, &gaussians);
  std::vector<Eigen::Matrix3d> inv(gaussians.size());
  for (size_t i = 0; i < gaussians.size(); ++i) inv[i] = gaussians[i].covariance.inverse();
  size_t within = 0;
  double outside_sum = 0.0, surface_sum = 0.0;
  for (const Eigen::Vector3f& vf : verts) {
    const Eigen::Vector3d x = vf.cast<double>();
    double best_m = std::numeric_limits<double>::infinity();
    double best_outside = std::numeric_limits<double>::infinity();
    double best_surface = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < gaussians.size(); ++i) {
      const Eigen::Vector3d d = x - gaussians[i].mean;
      const double m = std::sqrt(std::max(0.0, d.dot(inv[i] * d)));
      best_m = std::min(best_m, m);
      const double r = d.norm();
      const double surface = m > 1e-12 ? r * std::abs(1.0 - 1.0 / m) : 0.0;
      best_surface = std::min(best_surface, surface);
      best_outside = std::min(best_outside, m <= 1.0 ? 0.0 : surface);
    }
    if (best_m <= 1.5) ++within;
    outside_sum += best_outside;
    surface_sum += best_surface;
  }
  const double n = std::max<size_t>(1, verts.size());
  fit.fraction_within_1_5_sigma = within / n;
  fit.mean_distance_outside_m = outside_sum / n;
  fit.mean_surface_distance_m = surface_sum / n;
  return fit;
}

SkeletonDefinition MeshSkeletonDefinition(const HandMesh& mesh) {
  SkeletonDefinition d;
  d.handedness = mesh.handedness;
  for (int b = 0; b < kNumBones; ++b) {
    const Eigen::Isometry3d parent_from_bone =
        b == 0 ? Eigen::Isometry3d::Identity()
               : Eigen::Isometry3d(mesh.rest_world_from_bone[BoneParent(b)].inverse() *
                                   mesh.rest_world_from_bone[b]);
    d.bones[b].parent_from_bone_translation = parent_from_bone.translation();
    d.bones[b].parent_from_bone_rotation = Eigen::Quaterniond(parent_from_bone.linear()).normalized();
  }
  for (int f = 0; f < kNumFingers; ++f)
    d.tip_offsets[f] = mesh.rest_world_from_bone[DistalBone(f)].inverse() * mesh.rest_fingertips[f];
  return d;
}

HandMesh ScaleHandMesh(const HandMesh& mesh, double factor) {
  GH_CHECK(factor > 0.0 && std::isfinite(factor), "scale factor must be positive");
  HandMesh out = mesh;
  const float ff = static_cast<float>(factor);
  for (auto& p : out.positions) p *= ff;
  for (auto& T : out.rest_world_from_bone) T.translation() *= factor;
  for (auto& t : out.rest_fingertips) t *= factor;
  return out;
}

HandMesh MirrorHandMesh(const HandMesh& mesh) {
  HandMesh out = mesh;
  out.handedness = mesh.handedness == Handedness::kRight ? Handedness::kLeft : Handedness::kRight;
  const Eigen::Vector3f Sf(-1.0f, 1.0f, 1.0f);
  for (auto& p : out.positions) p = Sf.cwiseProduct(p);
  for (auto& n : out.normals) n = Sf.cwiseProduct(n);
  for (auto& t : out.triangles) std::swap(t[1], t[2]);
  const Eigen::Matrix3d S = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  for (auto& T : out.rest_world_from_bone) {
    T.linear() = S * T.linear() * S;
    T.translation() = S * T.translation();
  }
  for (auto& t : out.rest_fingertips) t = S * t;
  return out;
}

}  // namespace gausshand
