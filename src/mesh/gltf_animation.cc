// ReadGltfHandAnimation on the tinygltf document of gltf_document.h: the joint nodes by
// name, the first animation's TRS channels sampled at their key times, and the skinned
// surface of the first node with a mesh and a skin.
#include "gausshand/mesh/gltf_animation.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <utility>

#include "mesh/gltf_document.h"

namespace gausshand {
namespace {

using mesh_internal::GltfError;
using mesh_internal::ReadGltfAccessor;

// Node of OpenXR joint j in the tree (wrist is the root of the joint tree).
constexpr std::array<int, kNumJoints> kJointParent = {
    kWrist, -1,                                                         // palm, wrist
    kWrist, kThumbMetacarpal, kThumbProximal, kThumbDistal,             // thumb
    kWrist, kIndexMetacarpal, kIndexProximal, kIndexIntermediate, kIndexDistal,
    kWrist, kMiddleMetacarpal, kMiddleProximal, kMiddleIntermediate, kMiddleDistal,
    kWrist, kRingMetacarpal, kRingProximal, kRingIntermediate, kRingDistal,
    kWrist, kLittleMetacarpal, kLittleProximal, kLittleIntermediate, kLittleDistal};

// Local TRS of a node (static part).
struct Trs {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  bool has_matrix = false;
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();

  Eigen::Matrix4d Matrix() const {
    if (has_matrix) return matrix;
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.block<3, 3>(0, 0) = r.normalized().toRotationMatrix() * s.asDiagonal();
    M.block<3, 1>(0, 3) = t;
    return M;
  }
};

struct Channel {
  int node = 0;
  std::string path;
  bool step = false;
  std::vector<double> input;
  std::vector<double> output;
  int width = 0;
};

// Value of a channel at time t (LINEAR: lerp, slerp for rotations; STEP: previous key).
Eigen::VectorXd Sample(const Channel& ch, double t) {
  const size_t n = ch.input.size();
  auto key = [&](size_t i) {
    return Eigen::Map<const Eigen::VectorXd>(ch.output.data() + i * ch.width, ch.width);
  };
  if (t <= ch.input.front()) return key(0);
  if (t >= ch.input.back()) return key(n - 1);
  const size_t hi = std::upper_bound(ch.input.begin(), ch.input.end(), t) - ch.input.begin();
  const size_t lo = hi - 1;
  if (ch.step) return key(lo);
  const double u = (t - ch.input[lo]) / (ch.input[hi] - ch.input[lo]);
  if (ch.path == "rotation") {
    const Eigen::Quaterniond a(key(lo)[3], key(lo)[0], key(lo)[1], key(lo)[2]);
    const Eigen::Quaterniond b(key(hi)[3], key(hi)[0], key(hi)[1], key(hi)[2]);
    const Eigen::Quaterniond q = a.normalized().slerp(u, b.normalized());
    Eigen::VectorXd out(4);
    out << q.x(), q.y(), q.z(), q.w();
    return out;
  }
  return (1 - u) * key(lo) + u * key(hi);
}

}  // namespace

const std::array<std::string, kNumJoints>& GltfJointNodeNames() {
  static const std::array<std::string, kNumJoints> names = [] {
    std::array<std::string, kNumJoints> n;
    for (int j = 0; j < kNumJoints; ++j) {
      std::string upper = JointNames()[j];
      for (char& c : upper) c = static_cast<char>(std::toupper(c));
      n[j] = "XR_HAND_JOINT_" + upper + "_EXT";
    }
    return n;
  }();
  return names;
}

int GltfJointParent(int joint) {
  GH_CHECK(joint >= 0 && joint < kNumJoints, "joint index out of range");
  return kJointParent[joint];
}

Eigen::Isometry3d GltfFromCamera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return T;
}

std::array<Eigen::Vector3d, kNumJoints> GltfHandAnimation::JointPositions(int key) const {
  GH_CHECK(key >= 0 && key < static_cast<int>(camera_from_joint.size()), "key out of range");
  std::array<Eigen::Vector3d, kNumJoints> out;
  for (int j = 0; j < kNumJoints; ++j) out[j] = camera_from_joint[key][j].translation();
  return out;
}

void GltfHandAnimation::SkinnedSurface(int key, std::vector<Eigen::Vector3f>* out_positions,
                                       std::vector<Eigen::Vector3f>* out_normals) const {
  GH_CHECK(key >= 0 && key < static_cast<int>(camera_from_joint.size()), "key out of range");
  std::array<Eigen::Matrix4d, kNumJoints> skin;
  for (int j = 0; j < kNumJoints; ++j) skin[j] = camera_from_joint[key][j].matrix() * inverse_bind[j];
  out_positions->resize(positions.size());
  out_normals->resize(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    for (int k = 0; k < 4; ++k)
      if (skin_weights[i][k] > 0) M += skin_weights[i][k] * skin[skin_joints[i][k]];
    const Eigen::Vector3d p = positions[i].cast<double>();
    (*out_positions)[i] = (M.block<3, 3>(0, 0) * p + M.block<3, 1>(0, 3)).cast<float>();
    const Eigen::Vector3d n = i < normals.size()
                                  ? Eigen::Vector3d(M.block<3, 3>(0, 0) * normals[i].cast<double>())
                                  : Eigen::Vector3d(Eigen::Vector3d::UnitZ());
    (*out_normals)[i] = n.normalized().cast<float>();
  }
}

namespace {

// The node hierarchy: static local transforms, parents and the 26 joint nodes.
struct NodeTree {
  std::vector<Trs> trs;
  std::vector<int> parent;
  std::array<int, kNumJoints> joint_node;
};

// Reads the nodes (transforms, parents, joint names and radii); checks that every joint
// has a node. (Types, index ranges and the hierarchy are checked by LoadGltfDocument.)
// `prefix`: of the joint node names ("" in a one-hand file, "hand<ID>_" with several hands).
Status ReadNodes(const std::string& path, const tinygltf::Model& model, const std::string& prefix,
                 NodeTree* tree, GltfHandAnimation* out) {
  const int num_nodes = static_cast<int>(model.nodes.size());
  tree->trs.assign(num_nodes, Trs());
  tree->parent.assign(num_nodes, -1);
  tree->joint_node.fill(-1);
  for (int i = 0; i < num_nodes; ++i) {
    const tinygltf::Node& n = model.nodes[i];
    Trs& trs = tree->trs[i];
    if (n.translation.size() == 3) trs.t = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
    if (n.rotation.size() == 4) trs.r = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    if (n.scale.size() == 3) trs.s = Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]);
    if (n.matrix.size() == 16) {
      trs.has_matrix = true;
      trs.matrix = Eigen::Map<const Eigen::Matrix4d>(n.matrix.data());  // column-major
    }
    for (int c : n.children) tree->parent[c] = i;
    for (int j = 0; j < kNumJoints; ++j) {
      if (n.name.size() != prefix.size() + GltfJointNodeNames()[j].size() ||
          n.name.compare(0, prefix.size(), prefix) != 0 ||
          n.name.compare(prefix.size(), std::string::npos, GltfJointNodeNames()[j]) != 0)
        continue;
      tree->joint_node[j] = i;
      if (n.extras.IsObject() && n.extras.Has("radius_m") && n.extras.Get("radius_m").IsNumber() &&
          std::isfinite(n.extras.Get("radius_m").GetNumberAsDouble()))
        out->joint_radii[j] = n.extras.Get("radius_m").GetNumberAsDouble();
    }
  }
  for (int j = 0; j < kNumJoints; ++j)
    if (tree->joint_node[j] < 0)
      return GltfError(path, "nodes", "no node named " + prefix + GltfJointNodeNames()[j]);
  return Status::Ok();
}

// One sampler of the first animation as a channel of key times and values.
Status ReadSampler(const std::string& path, const tinygltf::Model& model,
                   const tinygltf::Animation& anim, int si, Channel* channel) {
  const tinygltf::AnimationSampler& sampler = anim.samplers[si];
  const std::string sfield = "animations[0].samplers[" + std::to_string(si) + "]";
  if (sampler.interpolation == "CUBICSPLINE")
    return GltfError(path, sfield + ".interpolation", "CUBICSPLINE is not supported");
  channel->step = sampler.interpolation == "STEP";
  channel->width = channel->path == "rotation" ? 4 : 3;
  GH_RETURN_IF_ERROR(ReadGltfAccessor(path, model, sampler.input, sfield + ".input", 1, &channel->input));
  GH_RETURN_IF_ERROR(ReadGltfAccessor(path, model, sampler.output, sfield + ".output",
                                      channel->width, &channel->output));
  if (channel->input.empty() || channel->output.size() != channel->input.size() * channel->width)
    return GltfError(path, sfield, "input and output counts differ or are empty");
  for (size_t k = 1; k < channel->input.size(); ++k)
    if (!(channel->input[k] > channel->input[k - 1]))
      return GltfError(path, sfield + ".input", "times do not increase");
  return Status::Ok();
}

// The translation, rotation and scale channels of the first animation.
Status ReadChannels(const std::string& path, const tinygltf::Model& model,
                    std::vector<Channel>* channels) {
  if (model.animations.empty()) return Status::Ok();
  const tinygltf::Animation& anim = model.animations[0];
  for (size_t c = 0; c < anim.channels.size(); ++c) {
    const tinygltf::AnimationChannel& ch = anim.channels[c];
    const std::string field = "animations[0].channels[" + std::to_string(c) + "]";
    if (ch.target_node < 0 || ch.sampler < 0) return GltfError(path, field, "needs a sampler and a target node");
    Channel channel;
    channel.node = ch.target_node;
    channel.path = ch.target_path;
    if (channel.path != "translation" && channel.path != "rotation" && channel.path != "scale")
      continue;  // morph weights: irrelevant here
    GH_RETURN_IF_ERROR(ReadSampler(path, model, anim, ch.sampler, &channel));
    channels->push_back(std::move(channel));
  }
  return Status::Ok();
}

// Evaluates the channels at the key times and composes each joint's camera-frame pose.
Status EvaluateKeys(const std::string& path, const NodeTree& tree, const std::vector<Channel>& channels,
                    GltfHandAnimation* out_animation) {
  const std::vector<Trs>& trs = tree.trs;
  const std::vector<int>& parent = tree.parent;
  const std::array<int, kNumJoints>& joint_node = tree.joint_node;
  GltfHandAnimation& out = *out_animation;
  // Key times: those of the wrist translation channel, else the union of all channels.
  std::vector<double> times;
  for (const Channel& ch : channels)
    if (ch.node == joint_node[kWrist] && ch.path == "translation") times = ch.input;
  if (times.empty()) {
    for (const Channel& ch : channels) times.insert(times.end(), ch.input.begin(), ch.input.end());
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());
  }
  if (times.empty()) times.push_back(0.0);  // static file: its one pose

  const Eigen::Matrix4d camera_from_scene = GltfFromCamera().inverse().matrix();
  for (double t : times) {
    std::vector<Trs> local = trs;
    for (const Channel& ch : channels) {
      const Eigen::VectorXd v = Sample(ch, t);
      Trs& l = local[ch.node];
      if (l.has_matrix) return GltfError(path, "nodes[" + std::to_string(ch.node) + "]", "animated node has a matrix");
      if (ch.path == "translation") l.t = v.head<3>();
      else if (ch.path == "rotation") l.r = Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
      else l.s = v.head<3>();
    }
    std::array<Eigen::Isometry3d, kNumJoints> pose;
    bool visible = true;
    for (int j = 0; j < kNumJoints; ++j) {
      Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
      for (int n = joint_node[j]; n >= 0; n = parent[n]) M = local[n].Matrix() * M;
      Eigen::Matrix4d C = camera_from_scene * M;
      // A hidden hand (scale 0 on an ancestor) has a vanishing linear part.
      if (j == kWrist) visible = std::abs(C.block<3, 3>(0, 0).determinant()) > 1e-12;
      Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
      // Joint frames are rigid; strip any scale before storing as an isometry.
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(C.block<3, 3>(0, 0), Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
      if (R.determinant() < 0) {
        Eigen::Matrix3d U = svd.matrixU();
        U.col(2) *= -1;
        R = U * svd.matrixV().transpose();
      }
      iso.linear() = R;
      iso.translation() = C.block<3, 1>(0, 3);
      if (!iso.matrix().allFinite())
        return GltfError(path, "nodes[" + std::to_string(joint_node[j]) + "]",
                           "transform of joint " + GltfJointNodeNames()[j] + " is not finite");
      pose[j] = iso;
    }
    out.times_s.push_back(t);
    out.visible.push_back(visible);
    out.camera_from_joint.push_back(pose);
  }
  return Status::Ok();
}

// The skin of the surface node: skin joints as OpenXR joints, inverse bind matrices.
Status ReadSkin(const std::string& path, const tinygltf::Model& model, int skin_index,
                const NodeTree& tree, std::vector<int>* skin_to_joint, GltfHandAnimation* out) {
  const tinygltf::Skin& skin = model.skins[skin_index];
  const std::string sfield = "skins[" + std::to_string(skin_index) + "]";
  for (int node : skin.joints) {
    int joint = -1;
    for (int j = 0; j < kNumJoints; ++j)
      if (tree.joint_node[j] == node) joint = j;
    if (joint < 0) return GltfError(path, sfield + ".joints", "holds a node that is no hand joint");
    skin_to_joint->push_back(joint);
  }
  for (auto& m : out->inverse_bind) m.setIdentity();
  if (skin.inverseBindMatrices >= 0) {
    std::vector<double> ibm;
    GH_RETURN_IF_ERROR(ReadGltfAccessor(path, model, skin.inverseBindMatrices,
                                        sfield + ".inverseBindMatrices", 16, &ibm));
    if (ibm.size() != skin_to_joint->size() * 16)
      return GltfError(path, sfield + ".inverseBindMatrices", "count differs from joints");
    for (size_t k = 0; k < skin_to_joint->size(); ++k)
      out->inverse_bind[(*skin_to_joint)[k]] = Eigen::Map<const Eigen::Matrix4d>(ibm.data() + 16 * k);
  }
  return Status::Ok();
}

// Accessor `name` of a primitive, or -1.
int Attribute(const tinygltf::Primitive& prim, const char* name) {
  const auto it = prim.attributes.find(name);
  return it == prim.attributes.end() ? -1 : it->second;
}

// Per-vertex colours: COLOR_0 (3 or 4 components) times the material's base colour.
Status ReadColors(const std::string& path, const tinygltf::Model& model,
                  const tinygltf::Primitive& prim, const std::string& mfield, size_t nv,
                  GltfHandAnimation* out) {
  Eigen::Vector3f material_color(0.8f, 0.6f, 0.5f);
  if (prim.material >= 0) {
    const std::vector<double>& c = model.materials[prim.material].pbrMetallicRoughness.baseColorFactor;
    if (c.size() >= 3) material_color = Eigen::Vector3f(float(c[0]), float(c[1]), float(c[2]));
    if (!material_color.allFinite())
      return GltfError(path, "materials: pbrMetallicRoughness.baseColorFactor", "must be finite");
  }
  const int color = Attribute(prim, "COLOR_0");
  if (color < 0) {
    out->colors.assign(nv, material_color);
    return Status::Ok();
  }
  const std::string field = mfield + ".attributes.COLOR_0";
  const int w = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(model.accessors[color].type));
  std::vector<double> v;
  GH_RETURN_IF_ERROR(ReadGltfAccessor(path, model, color, field, 0, &v));
  if (v.size() != static_cast<size_t>(w) * nv || w < 3) return GltfError(path, field, "count differs from POSITION");
  for (size_t k = 0; k < nv; ++k)
    out->colors.push_back(material_color.cwiseProduct(Eigen::Vector3f(v[w * k], v[w * k + 1], v[w * k + 2])));
  return Status::Ok();
}

// Skin joints (as OpenXR joints) and weights of each vertex.
Status ReadSkinWeights(const std::string& path, const tinygltf::Model& model,
                       const tinygltf::Primitive& prim, const std::string& mfield, size_t nv,
                       const std::vector<int>& skin_to_joint, GltfHandAnimation* out) {
  std::vector<double> v, wv;
  GH_RETURN_IF_ERROR(ReadGltfAccessor(path, model, Attribute(prim, "JOINTS_0"), mfield + ".attributes.JOINTS_0", 4, &v));
  if (v.size() != 4 * nv) return GltfError(path, mfield + ".attributes.JOINTS_0", "count differs from POSITION");
  GH_RETURN_IF_ERROR(ReadGltfAccessor(path, model, Attribute(prim, "WEIGHTS_0"), mfield + ".attributes.WEIGHTS_0", 4, &wv));
  if (wv.size() != 4 * nv) return GltfError(path, mfield + ".attributes.WEIGHTS_0", "count differs from POSITION");
  for (size_t k = 0; k < nv; ++k) {
    std::array<int, 4> j{};
    std::array<float, 4> wt{};
    for (int c = 0; c < 4; ++c) {
      wt[c] = static_cast<float>(wv[4 * k + c]);
      if (!(wt[c] >= 0.0f) || !std::isfinite(wt[c]))
        return GltfError(path, mfield + ".attributes.WEIGHTS_0", "holds a negative weight");
      if (wt[c] > 0 && !(v[4 * k + c] >= 0 && v[4 * k + c] < static_cast<double>(skin_to_joint.size())))
        return GltfError(path, mfield + ".attributes.JOINTS_0", "joint index outside the skin");
      const int sj = wt[c] > 0 ? static_cast<int>(v[4 * k + c]) : 0;
      j[c] = wt[c] > 0 ? skin_to_joint[sj] : 0;
    }
    out->skin_joints.push_back(j);
    out->skin_weights.push_back(wt);
  }
  return Status::Ok();
}

// The first primitive of the surface mesh: vertices, normals, colours, skin weights and
// triangles.
Status ReadPrimitive(const std::string& path, const tinygltf::Model& model, int mesh_index,
                     const std::vector<int>& skin_to_joint, GltfHandAnimation* out) {
  const tinygltf::Mesh& mesh = model.meshes[mesh_index];
  const std::string mfield = "meshes[" + std::to_string(mesh_index) + "].primitives[0]";
  if (mesh.primitives.empty()) return GltfError(path, mfield, "missing");
  const tinygltf::Primitive& prim = mesh.primitives[0];
  if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES)
    return GltfError(path, mfield + ".mode", "only triangles are supported");
  for (const char* name : {"POSITION", "JOINTS_0", "WEIGHTS_0"})
    if (Attribute(prim, name) < 0) return GltfError(path, mfield + ".attributes." + name, "missing");
  std::vector<double> v;
  GH_RETURN_IF_ERROR(ReadGltfAccessor(path, model, Attribute(prim, "POSITION"), mfield + ".attributes.POSITION", 3, &v));
  const size_t nv = v.size() / 3;
  for (size_t k = 0; k < nv; ++k) out->positions.emplace_back(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
  if (Attribute(prim, "NORMAL") >= 0) {
    GH_RETURN_IF_ERROR(ReadGltfAccessor(path, model, Attribute(prim, "NORMAL"), mfield + ".attributes.NORMAL", 3, &v));
    if (v.size() != 3 * nv) return GltfError(path, mfield + ".attributes.NORMAL", "count differs from POSITION");
    for (size_t k = 0; k < nv; ++k) out->normals.emplace_back(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
  }
  GH_RETURN_IF_ERROR(ReadColors(path, model, prim, mfield, nv, out));
  GH_RETURN_IF_ERROR(ReadSkinWeights(path, model, prim, mfield, nv, skin_to_joint, out));
  if (prim.indices < 0) return GltfError(path, mfield + ".indices", "missing");
  GH_RETURN_IF_ERROR(ReadGltfAccessor(path, model, prim.indices, mfield + ".indices", 1, &v));
  if (v.size() % 3 != 0) return GltfError(path, mfield + ".indices", "count is not a multiple of 3");
  for (size_t k = 0; k < v.size(); k += 3) {
    for (size_t c = k; c < k + 3; ++c)
      if (!(v[c] >= 0 && v[c] < static_cast<double>(nv)))
        return GltfError(path, mfield + ".indices", "index outside the vertices");
    out->triangles.push_back({static_cast<int>(v[k]), static_cast<int>(v[k + 1]), static_cast<int>(v[k + 2])});
  }
  return Status::Ok();
}

// "handedness" of a node's or the asset's extras, empty when absent.
std::string ExtrasHandedness(const tinygltf::Value& extras) {
  if (!extras.IsObject() || !extras.Has("handedness") || !extras.Get("handedness").IsString()) return "";
  return extras.Get("handedness").Get<std::string>();
}

// The hands of a file by their wrist nodes: "" for a plain-named one-hand file, else the
// ids of the "hand<ID>_" prefixes, ascending. A file with neither gives the one-hand prefix
// (ReadNodes then names the missing joint).
std::vector<std::pair<int, std::string>> HandPrefixes(const tinygltf::Model& model) {
  const std::string& wrist = GltfJointNodeNames()[kWrist];
  std::vector<std::pair<int, std::string>> prefixes;
  for (const tinygltf::Node& n : model.nodes) {
    if (n.name == wrist) return {{-1, ""}};
    if (n.name.size() <= wrist.size() + 5 || n.name.compare(0, 4, "hand") != 0 ||
        n.name.compare(n.name.size() - wrist.size() - 1, std::string::npos, "_" + wrist) != 0)
      continue;
    const std::string digits = n.name.substr(4, n.name.size() - wrist.size() - 5);
    if (digits.empty() || digits.size() > 6 ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
      continue;
    prefixes.emplace_back(std::stoi(digits), n.name.substr(0, n.name.size() - wrist.size()));
  }
  std::sort(prefixes.begin(), prefixes.end());
  prefixes.erase(std::unique(prefixes.begin(), prefixes.end()), prefixes.end());
  if (prefixes.empty()) prefixes.emplace_back(-1, "");
  return prefixes;
}

// One hand of the document: its joint nodes, animation and surface.
Status ReadHand(const std::string& path, const tinygltf::Model& model, const std::vector<Channel>& channels,
                int hand_id, const std::string& prefix, GltfHandAnimation* hand) {
  NodeTree tree;
  GltfHandAnimation out;
  out.hand_id = hand_id;
  GH_RETURN_IF_ERROR(ReadNodes(path, model, prefix, &tree, &out));
  GH_RETURN_IF_ERROR(EvaluateKeys(path, tree, channels, &out));
  out.handedness = ExtrasHandedness(model.asset.extras);
  const int wrist_parent = tree.parent[tree.joint_node[kWrist]];
  if (wrist_parent >= 0 && !ExtrasHandedness(model.nodes[wrist_parent].extras).empty())
    out.handedness = ExtrasHandedness(model.nodes[wrist_parent].extras);
  // Surface: in a one-hand file the first node with a mesh and a skin; with several hands
  // the first whose skin's first joint is one of this hand's.
  for (const tinygltf::Node& n : model.nodes) {
    if (n.mesh < 0 || n.skin < 0) continue;
    if (!prefix.empty()) {
      const std::vector<int>& joints = model.skins[n.skin].joints;
      if (joints.empty() || std::find(tree.joint_node.begin(), tree.joint_node.end(), joints[0]) ==
                                tree.joint_node.end())
        continue;
    }
    std::vector<int> skin_to_joint;
    GH_RETURN_IF_ERROR(ReadSkin(path, model, n.skin, tree, &skin_to_joint, &out));
    GH_RETURN_IF_ERROR(ReadPrimitive(path, model, n.mesh, skin_to_joint, &out));
    break;
  }
  *hand = std::move(out);
  return Status::Ok();
}

Status ReadGltfHandAnimationsUnguarded(const std::string& path, bool first_only,
                                       std::vector<GltfHandAnimation>* hands) {
  tinygltf::Model model;
  GH_RETURN_IF_ERROR(mesh_internal::LoadGltfDocument(path, &model));
  const std::vector<std::pair<int, std::string>> prefixes = HandPrefixes(model);
  // Nodes first, as the one-hand reader always did: a file without the joints says so
  // before anything about its animation.
  {
    NodeTree tree;
    GltfHandAnimation unused;
    GH_RETURN_IF_ERROR(ReadNodes(path, model, prefixes[0].second, &tree, &unused));
  }
  std::vector<Channel> channels;
  GH_RETURN_IF_ERROR(ReadChannels(path, model, &channels));
  std::vector<GltfHandAnimation> out(first_only ? 1 : prefixes.size());
  for (size_t h = 0; h < out.size(); ++h)
    GH_RETURN_IF_ERROR(ReadHand(path, model, channels, prefixes[h].first, prefixes[h].second, &out[h]));
  *hands = std::move(out);
  return Status::Ok();
}

}  // namespace

Status ReadGltfHandAnimation(const std::string& path, GltfHandAnimation* animation) {
  GH_CHECK(animation != nullptr, "animation output is null");
  std::vector<GltfHandAnimation> hands;
  GH_RETURN_IF_ERROR(mesh_internal::ReadGltfWithoutThrowing(
      path, [&] { return ReadGltfHandAnimationsUnguarded(path, true, &hands); }));
  *animation = std::move(hands[0]);
  return Status::Ok();
}

Status ReadGltfHandAnimations(const std::string& path, std::vector<GltfHandAnimation>* hands) {
  GH_CHECK(hands != nullptr, "hands output is null");
  return mesh_internal::ReadGltfWithoutThrowing(
      path, [&] { return ReadGltfHandAnimationsUnguarded(path, false, hands); });
}

}  // namespace gausshand
