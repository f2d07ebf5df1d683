// The reader of exported hand animations (ReadGltfHandAnimation): GLB or JSON with embedded
// base64 buffers, every field type-checked and named in errors.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <utility>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "gausshand/io/gltf_export.h"
#include "io/base64.h"
#include "io/json_util.h"

namespace gausshand {
namespace {

using io_internal::Base64Decode;
using io_internal::Json;

constexpr int kFloat = 5126;

// Parsed document with typed accessor reads; the first error is kept with its field path.
class GltfReader {
 public:
  GltfReader(std::string path) : path_(std::move(path)) {}

  Status Load() {
    std::string content;
    GH_RETURN_IF_ERROR(ReadFile(path_, &content));
    std::string json_text;
    std::string glb_bin;
    bool have_glb_bin = false;
    if (content.size() >= 4 && content.compare(0, 4, "glTF") == 0) {
      auto u32 = [&](size_t at) {
        uint32_t v = 0;
        for (int k = 0; k < 4; ++k) v |= uint32_t(uint8_t(content[at + k])) << (8 * k);
        return v;
      };
      if (content.size() < 20) return Fail("GLB header", "file shorter than 20 bytes");
      if (u32(4) != 2) return Fail("GLB header", "version is not 2");
      if (u32(8) != content.size()) return Fail("GLB header", "length differs from the file size");
      size_t at = 12;
      while (at + 8 <= content.size()) {
        const uint32_t len = u32(at), type = u32(at + 4);
        if (at + 8 + len > content.size()) return Fail("GLB chunk", "runs past the end of the file");
        if (type == 0x4E4F534A) json_text = content.substr(at + 8, len);
        if (type == 0x004E4942 && !have_glb_bin) {
          glb_bin = content.substr(at + 8, len);
          have_glb_bin = true;
        }
        at += 8 + len;
      }
      if (json_text.empty()) return Fail("GLB", "no JSON chunk");
    } else {
      json_text = content;
    }
    doc_ = Json::parse(json_text, nullptr, false);
    if (doc_.is_discarded() || !doc_.is_object()) return Fail("(top level)", "not valid glTF JSON");
    std::string version;
    if (!doc_.contains("asset") || !doc_["asset"].is_object()) return Fail("asset", "missing or not an object");
    GH_RETURN_IF_ERROR(OptString(doc_["asset"], "version", "asset", "", &version));
    if (version != "2.0") return Fail("asset.version", "must be \"2.0\"");
    // Buffers.
    if (doc_.contains("buffers")) {
      if (!doc_["buffers"].is_array()) return Fail("buffers", "must be an array");
      for (size_t b = 0; b < doc_["buffers"].size(); ++b) {
        const auto& buf = doc_["buffers"][b];
        const std::string field = "buffers[" + std::to_string(b) + "]";
        size_t byte_length = 0;
        if (!buf.is_object() || !buf.contains("byteLength")) return Fail(field + ".byteLength", "missing");
        GH_RETURN_IF_ERROR(Index(buf["byteLength"], field + ".byteLength", &byte_length));
        std::string data;
        if (buf.contains("uri")) {
          if (!buf["uri"].is_string()) return Fail(field + ".uri", "must be a string");
          const std::string uri = buf["uri"];
          const size_t comma = uri.find(',');
          if (uri.rfind("data:", 0) != 0 || comma == std::string::npos ||
              uri.find(";base64") == std::string::npos || uri.find(";base64") > comma)
            return Fail(field + ".uri", "only embedded base64 data URIs are supported");
          if (!Base64Decode(uri, comma + 1, &data)) return Fail(field + ".uri", "invalid base64");
        } else if (b == 0 && have_glb_bin) {
          data = glb_bin;
        } else {
          return Fail(field, "has no data (no uri and no GLB BIN chunk)");
        }
        if (data.size() < byte_length)
          return Fail(field + ".byteLength", "larger than its data");
        buffers_.push_back(data);
      }
    }
    return Status::Ok();
  }

  const Json& doc() const { return doc_; }

  Status Fail(const std::string& field, const std::string& what) const {
    return io_internal::FieldError(path_, field, what);
  }

  // Optional members of a JSON object, by type: an absent member (or a parent that is no
  // object) gives the default, a member of the wrong type an error naming the field.
  Status OptString(const Json& obj, const char* key, const std::string& field,
                   const std::string& fallback, std::string* out) const {
    *out = fallback;
    const Json* v = io_internal::Find(obj, key);
    return v ? io_internal::ToString(*v, path_, io_internal::Sub(field, key), out) : Status::Ok();
  }
  Status OptBool(const Json& obj, const char* key, const std::string& field,
                 bool fallback, bool* out) const {
    *out = fallback;
    const Json* v = io_internal::Find(obj, key);
    return v ? io_internal::ToBool(*v, path_, io_internal::Sub(field, key), out) : Status::Ok();
  }
  // A non-negative integer below 2^31 (indices, counts, byte offsets and enums).
  Status OptIndex(const Json& obj, const char* key, const std::string& field,
                  size_t fallback, size_t* out) const {
    *out = fallback;
    const Json* v = io_internal::Find(obj, key);
    return v ? Index(*v, io_internal::Sub(field, key), out) : Status::Ok();
  }
  Status Index(const Json& value, const std::string& field, size_t* out) const {
    if (!value.is_number_unsigned() || value.get<uint64_t>() > kMaxIndex)
      return Fail(field, "must be a non-negative integer below 2^31");
    *out = static_cast<size_t>(value.get<uint64_t>());
    return Status::Ok();
  }
  // The element `index` of the top-level array `name` ("meshes", ...), or an error naming
  // `field` when there is no such element.
  Status Element(const char* name, const Json& index_json, const std::string& field,
                 const Json** out) const {
    size_t index = 0;
    GH_RETURN_IF_ERROR(Index(index_json, field, &index));
    if (!doc_.contains(name) || !doc_[name].is_array() || index >= doc_[name].size())
      return Fail(field, std::string(name) + "[" + std::to_string(index) + "] does not exist");
    *out = &doc_[name][index];
    return Status::Ok();
  }
  static constexpr uint64_t kMaxIndex = (uint64_t{1} << 31) - 1;
  static constexpr size_t kMaxZeroAccessor = size_t{1} << 24;

  // Reads accessor `index` as doubles (count * components), normalising integer types
  // when the accessor says so. `expect_type` ("VEC3", ...) is checked when non-empty.
  Status ReadAccessor(const Json& index_json, const std::string& where,
                      const std::string& expect_type, std::vector<double>* out, int* components) {
    const Json* accessor = nullptr;
    GH_RETURN_IF_ERROR(Element("accessors", index_json, where, &accessor));
    const auto& a = *accessor;
    const std::string field = "accessors[" + std::to_string(index_json.get<uint64_t>()) + "]";
    if (!a.is_object()) return Fail(field, "must be an object");
    static const std::map<std::string, int> kWidth = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3},
                                                      {"VEC4", 4},   {"MAT2", 4}, {"MAT3", 9},
                                                      {"MAT4", 16}};
    std::string type;
    GH_RETURN_IF_ERROR(OptString(a, "type", field, "", &type));
    if (!kWidth.count(type)) return Fail(field + ".type", "missing or unknown");
    if (!expect_type.empty() && type != expect_type)
      return Fail(field + ".type", "is " + type + ", expected " + expect_type);
    const int width = kWidth.at(type);
    size_t ctype = 0;
    GH_RETURN_IF_ERROR(OptIndex(a, "componentType", field, 0, &ctype));
    int csize;
    switch (ctype) {
      case 5120: case 5121: csize = 1; break;
      case 5122: case 5123: csize = 2; break;
      case 5125: case kFloat: csize = 4; break;
      default: return Fail(field + ".componentType", "unsupported");
    }
    if (!a.contains("count")) return Fail(field + ".count", "missing");
    size_t count = 0;
    GH_RETURN_IF_ERROR(Index(a["count"], field + ".count", &count));
    *components = width;
    if (!a.contains("bufferView")) {  // all zeros (sparse unsupported)
      if (count > kMaxZeroAccessor) return Fail(field + ".count", "too large for an accessor without data");
      out->assign(count * width, 0.0);
      return Status::Ok();
    }
    const Json* view = nullptr;
    GH_RETURN_IF_ERROR(Element("bufferViews", a["bufferView"], field + ".bufferView", &view));
    const auto& v = *view;
    const std::string vfield = "bufferViews[" + std::to_string(a["bufferView"].get<uint64_t>()) + "]";
    size_t buffer = 0, view_offset = 0, view_length = 0, offset = 0, stride = 0;
    const size_t element = static_cast<size_t>(csize) * width;
    GH_RETURN_IF_ERROR(OptIndex(v, "buffer", vfield, 0, &buffer));
    if (buffer >= buffers_.size()) return Fail(vfield + ".buffer", "does not exist");
    GH_RETURN_IF_ERROR(OptIndex(v, "byteOffset", vfield, 0, &view_offset));
    GH_RETURN_IF_ERROR(OptIndex(v, "byteLength", vfield, 0, &view_length));
    GH_RETURN_IF_ERROR(OptIndex(a, "byteOffset", field, 0, &offset));
    GH_RETURN_IF_ERROR(OptIndex(v, "byteStride", vfield, element, &stride));
    if (stride < element) return Fail(vfield + ".byteStride", "smaller than one element");
    // All operands are below 2^31, so none of these sums overflows a 64-bit size_t.
    if (count > 0 && offset + (count - 1) * stride + element > view_length)
      return Fail(field + ".count", "exceeds its buffer view");
    if (view_offset + view_length > buffers_[buffer].size())
      return Fail(vfield, "exceeds its buffer");
    bool normalized = false;
    GH_RETURN_IF_ERROR(OptBool(a, "normalized", field, false, &normalized));
    out->assign(count * width, 0.0);
    const char* base = buffers_[buffer].data() + view_offset + offset;
    for (size_t i = 0; i < count; ++i) {
      for (int c = 0; c < width; ++c) {
        const char* p = base + i * stride + c * csize;
        double x = 0;
        switch (ctype) {
          case 5120: { int8_t t; std::memcpy(&t, p, 1); x = normalized ? std::max(t / 127.0, -1.0) : t; break; }
          case 5121: { uint8_t t; std::memcpy(&t, p, 1); x = normalized ? t / 255.0 : t; break; }
          case 5122: { int16_t t; std::memcpy(&t, p, 2); x = normalized ? std::max(t / 32767.0, -1.0) : t; break; }
          case 5123: { uint16_t t; std::memcpy(&t, p, 2); x = normalized ? t / 65535.0 : t; break; }
          case 5125: { uint32_t t; std::memcpy(&t, p, 4); x = t; break; }
          case kFloat: { float t; std::memcpy(&t, p, 4); x = t; break; }
        }
        if (!std::isfinite(x)) return Fail(field, "holds NaN or infinity");
        (*out)[i * width + c] = x;
      }
    }
    return Status::Ok();
  }

 private:
  std::string path_;
  Json doc_;
  std::vector<std::string> buffers_;
};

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

// Reads the nodes (transforms, children, joint names and radii); checks that every joint
// has a node and that the hierarchy has no cycle.
Status ReadNodes(GltfReader& reader, NodeTree* tree, GltfHandAnimation* out) {
  const Json& doc = reader.doc();
  const auto& nodes = doc["nodes"];
  const int num_nodes = static_cast<int>(nodes.size());
  std::vector<Trs>& trs = tree->trs;
  std::vector<int>& parent = tree->parent;
  std::array<int, kNumJoints>& joint_node = tree->joint_node;
  trs.assign(num_nodes, Trs());
  parent.assign(num_nodes, -1);
  joint_node.fill(-1);
  for (int i = 0; i < num_nodes; ++i) {
    const auto& n = nodes[i];
    const std::string field = "nodes[" + std::to_string(i) + "]";
    if (!n.is_object()) return reader.Fail(field, "must be an object");
    auto vec = [&](const char* key, int width, std::vector<double>* v) -> Status {
      if (!n.contains(key)) return Status::Ok();
      const auto& a = n[key];
      if (!a.is_array() || static_cast<int>(a.size()) != width)
        return reader.Fail(field + "." + key, "must have " + std::to_string(width) + " numbers");
      v->clear();
      for (const auto& x : a) {
        if (!x.is_number() || !std::isfinite(x.get<double>()))
          return reader.Fail(field + "." + key, "must hold finite numbers");
        v->push_back(x.get<double>());
      }
      return Status::Ok();
    };
    std::vector<double> v;
    v.clear();
    GH_RETURN_IF_ERROR(vec("translation", 3, &v));
    if (!v.empty()) trs[i].t = Eigen::Vector3d(v[0], v[1], v[2]);
    v.clear();
    GH_RETURN_IF_ERROR(vec("rotation", 4, &v));
    if (!v.empty()) trs[i].r = Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
    v.clear();
    GH_RETURN_IF_ERROR(vec("scale", 3, &v));
    if (!v.empty()) trs[i].s = Eigen::Vector3d(v[0], v[1], v[2]);
    v.clear();
    GH_RETURN_IF_ERROR(vec("matrix", 16, &v));
    if (!v.empty()) {
      trs[i].has_matrix = true;
      trs[i].matrix = Eigen::Map<const Eigen::Matrix4d>(v.data());  // column-major
    }
    if (n.contains("children")) {
      if (!n["children"].is_array()) return reader.Fail(field + ".children", "must be an array");
      for (const auto& c : n["children"]) {
        size_t child = 0;
        GH_RETURN_IF_ERROR(reader.Index(c, field + ".children", &child));
        if (child >= static_cast<size_t>(num_nodes))
          return reader.Fail(field + ".children", "holds an invalid node index");
        if (parent[child] >= 0) return reader.Fail(field + ".children", "node has two parents");
        parent[child] = i;
      }
    }
    std::string name;
    GH_RETURN_IF_ERROR(reader.OptString(n, "name", field, "", &name));
    for (int j = 0; j < kNumJoints; ++j) {
      if (name != GltfJointNodeNames()[j]) continue;
      joint_node[j] = i;
      if (n.contains("extras") && n["extras"].is_object() && n["extras"].contains("radius_m") &&
          n["extras"]["radius_m"].is_number() && std::isfinite(n["extras"]["radius_m"].get<double>()))
        out->joint_radii[j] = n["extras"]["radius_m"].get<double>();
    }
  }
  for (int j = 0; j < kNumJoints; ++j)
    if (joint_node[j] < 0) return reader.Fail("nodes", "no node named " + GltfJointNodeNames()[j]);
  for (int i = 0; i < num_nodes; ++i) {  // cycle check
    int p = parent[i], steps = 0;
    while (p >= 0 && steps <= num_nodes) p = parent[p], ++steps;
    if (steps > num_nodes) return reader.Fail("nodes", "the node hierarchy has a cycle");
  }
  return Status::Ok();
}

// The translation, rotation and scale channels of the first animation.
Status ReadChannels(GltfReader& reader, int num_nodes, std::vector<Channel>* channels_out) {
  const Json& doc = reader.doc();
  std::vector<Channel>& channels = *channels_out;
  // Animation channels (the first animation).
  if (doc.contains("animations") && doc["animations"].is_array() && !doc["animations"].empty()) {
    const auto& anim = doc["animations"][0];
    if (!anim.is_object() || !anim.contains("channels") || !anim.contains("samplers") ||
        !anim["channels"].is_array() || !anim["samplers"].is_array())
      return reader.Fail("animations[0]", "needs arrays of channels and samplers");
    for (size_t c = 0; c < anim["channels"].size(); ++c) {
      const auto& ch = anim["channels"][c];
      const std::string field = "animations[0].channels[" + std::to_string(c) + "]";
      if (!ch.is_object() || !ch.contains("target") || !ch["target"].is_object() ||
          !ch["target"].contains("node") || !ch.contains("sampler"))
        return reader.Fail(field, "needs a sampler and a target node");
      Channel channel;
      size_t node = 0;
      GH_RETURN_IF_ERROR(reader.Index(ch["target"]["node"], field + ".target.node", &node));
      GH_RETURN_IF_ERROR(reader.OptString(ch["target"], "path", field + ".target", "", &channel.path));
      if (node >= static_cast<size_t>(num_nodes))
        return reader.Fail(field + ".target.node", "does not exist");
      channel.node = static_cast<int>(node);
      if (channel.path != "translation" && channel.path != "rotation" && channel.path != "scale")
        continue;  // morph weights: irrelevant here
      size_t si = 0;
      GH_RETURN_IF_ERROR(reader.Index(ch["sampler"], field + ".sampler", &si));
      if (si >= anim["samplers"].size()) return reader.Fail(field + ".sampler", "does not exist");
      const auto& sampler = anim["samplers"][si];
      const std::string sfield = "animations[0].samplers[" + std::to_string(si) + "]";
      if (!sampler.is_object()) return reader.Fail(sfield, "must be an object");
      std::string interpolation;
      GH_RETURN_IF_ERROR(reader.OptString(sampler, "interpolation", sfield, "LINEAR", &interpolation));
      if (interpolation == "CUBICSPLINE")
        return reader.Fail(sfield + ".interpolation", "CUBICSPLINE is not supported");
      channel.step = interpolation == "STEP";
      int w = 0;
      if (!sampler.contains("input") || !sampler.contains("output"))
        return reader.Fail(sfield, "needs input and output");
      GH_RETURN_IF_ERROR(reader.ReadAccessor(sampler["input"], sfield + ".input", "SCALAR",
                                             &channel.input, &w));
      GH_RETURN_IF_ERROR(reader.ReadAccessor(sampler["output"], sfield + ".output",
                                             channel.path == "rotation" ? "VEC4" : "VEC3",
                                             &channel.output, &channel.width));
      if (channel.input.empty() || channel.output.size() != channel.input.size() * channel.width)
        return reader.Fail(sfield, "input and output counts differ or are empty");
      for (size_t k = 1; k < channel.input.size(); ++k)
        if (!(channel.input[k] > channel.input[k - 1]))
          return reader.Fail(sfield + ".input", "times do not increase");
      channels.push_back(std::move(channel));
    }
  }
  return Status::Ok();
}

// Evaluates the channels at the key times and composes each joint's camera-frame pose.
Status EvaluateKeys(GltfReader& reader, const NodeTree& tree, const std::vector<Channel>& channels,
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
      if (l.has_matrix) return reader.Fail("nodes[" + std::to_string(ch.node) + "]", "animated node has a matrix");
      if (ch.path == "translation") l.t = v.head<3>();
      else if (ch.path == "rotation") l.r = Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
      else l.s = v.head<3>();
    }
    std::array<Eigen::Isometry3d, kNumJoints> pose;
    for (int j = 0; j < kNumJoints; ++j) {
      Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
      for (int n = joint_node[j]; n >= 0; n = parent[n]) M = local[n].Matrix() * M;
      Eigen::Matrix4d C = camera_from_scene * M;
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
        return reader.Fail("nodes[" + std::to_string(joint_node[j]) + "]",
                           "transform of joint " + GltfJointNodeNames()[j] + " is not finite");
      pose[j] = iso;
    }
    out.times_s.push_back(t);
    out.camera_from_joint.push_back(pose);
  }
  return Status::Ok();
}

// The skin of the surface node: skin joints as OpenXR joints, inverse bind matrices.
Status ReadSkin(GltfReader& reader, const Json& skin_json, const std::string& sfield,
                const NodeTree& tree, std::vector<int>* skin_to_joint_out,
                GltfHandAnimation* out_animation) {
  const std::array<int, kNumJoints>& joint_node = tree.joint_node;
  std::vector<int>& skin_to_joint = *skin_to_joint_out;
  GltfHandAnimation& out = *out_animation;
  const auto& skin = skin_json;
  if (!skin.is_object() || !skin.contains("joints") || !skin["joints"].is_array())
    return reader.Fail(sfield + ".joints", "missing or not an array");
  for (const auto& jn : skin["joints"]) {
    size_t node = 0;
    GH_RETURN_IF_ERROR(reader.Index(jn, sfield + ".joints", &node));
    int joint = -1;
    for (int j = 0; j < kNumJoints; ++j)
      if (joint_node[j] == static_cast<int>(node)) joint = j;
    if (joint < 0) return reader.Fail(sfield + ".joints", "holds a node that is no hand joint");
    skin_to_joint.push_back(joint);
  }
  for (auto& m : out.inverse_bind) m.setIdentity();
  if (skin.contains("inverseBindMatrices")) {
    std::vector<double> ibm;
    int w = 0;
    GH_RETURN_IF_ERROR(reader.ReadAccessor(skin["inverseBindMatrices"],
                                           sfield + ".inverseBindMatrices", "MAT4", &ibm, &w));
    if (ibm.size() != skin_to_joint.size() * 16)
      return reader.Fail(sfield + ".inverseBindMatrices", "count differs from joints");
    for (size_t k = 0; k < skin_to_joint.size(); ++k)
      out.inverse_bind[skin_to_joint[k]] = Eigen::Map<const Eigen::Matrix4d>(ibm.data() + 16 * k);
  }
  return Status::Ok();
}

// The first primitive of the surface mesh: vertices, normals, colours, skin weights and
// triangles.
Status ReadPrimitive(GltfReader& reader, const Json& mesh_json, const std::string& mesh_field,
                     const std::vector<int>& skin_to_joint, GltfHandAnimation* out_animation) {
  GltfHandAnimation& out = *out_animation;
  const auto& mesh = mesh_json;
  const std::string mfield = mesh_field + ".primitives[0]";
  if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array() ||
      mesh["primitives"].empty())
    return reader.Fail(mfield, "missing");
  const auto& prim = mesh["primitives"][0];
  if (!prim.is_object() || !prim.contains("attributes") || !prim["attributes"].is_object())
    return reader.Fail(mfield + ".attributes", "missing or not an object");
  const auto& attr = prim["attributes"];
  size_t mode = 4;
  GH_RETURN_IF_ERROR(reader.OptIndex(prim, "mode", mfield, 4, &mode));
  if (mode != 4) return reader.Fail(mfield + ".mode", "only triangles are supported");
  std::vector<double> v;
  int w = 0;
  auto need = [&](const char* name) -> Status {
    if (!attr.contains(name)) return reader.Fail(mfield + ".attributes." + name, "missing");
    return Status::Ok();
  };
  GH_RETURN_IF_ERROR(need("POSITION"));
  GH_RETURN_IF_ERROR(need("JOINTS_0"));
  GH_RETURN_IF_ERROR(need("WEIGHTS_0"));
  GH_RETURN_IF_ERROR(reader.ReadAccessor(attr["POSITION"], mfield + ".attributes.POSITION", "VEC3", &v, &w));
  const size_t nv = v.size() / 3;
  for (size_t k = 0; k < nv; ++k) out.positions.emplace_back(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
  if (attr.contains("NORMAL")) {
    GH_RETURN_IF_ERROR(reader.ReadAccessor(attr["NORMAL"], mfield + ".attributes.NORMAL", "VEC3", &v, &w));
    if (v.size() != 3 * nv) return reader.Fail(mfield + ".attributes.NORMAL", "count differs from POSITION");
    for (size_t k = 0; k < nv; ++k) out.normals.emplace_back(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
  }
  Eigen::Vector3f material_color(0.8f, 0.6f, 0.5f);
  if (prim.contains("material")) {
    const Json* mat = nullptr;
    GH_RETURN_IF_ERROR(reader.Element("materials", prim["material"], mfield + ".material", &mat));
    if (mat->is_object() && mat->contains("pbrMetallicRoughness") &&
        (*mat)["pbrMetallicRoughness"].is_object() &&
        (*mat)["pbrMetallicRoughness"].contains("baseColorFactor")) {
      const auto& c = (*mat)["pbrMetallicRoughness"]["baseColorFactor"];
      if (!c.is_array() || c.size() < 3 || !c[0].is_number() || !c[1].is_number() || !c[2].is_number())
        return reader.Fail("materials: pbrMetallicRoughness.baseColorFactor", "must hold 4 numbers");
      material_color = Eigen::Vector3f(c[0].get<float>(), c[1].get<float>(), c[2].get<float>());
      if (!material_color.allFinite())
        return reader.Fail("materials: pbrMetallicRoughness.baseColorFactor", "must be finite");
    }
  }
  if (attr.contains("COLOR_0")) {
    GH_RETURN_IF_ERROR(reader.ReadAccessor(attr["COLOR_0"], mfield + ".attributes.COLOR_0", "", &v, &w));
    if (v.size() != static_cast<size_t>(w) * nv || w < 3)
      return reader.Fail(mfield + ".attributes.COLOR_0", "count differs from POSITION");
    for (size_t k = 0; k < nv; ++k)
      out.colors.push_back(material_color.cwiseProduct(
          Eigen::Vector3f(v[w * k], v[w * k + 1], v[w * k + 2])));
  } else {
    out.colors.assign(nv, material_color);
  }
  GH_RETURN_IF_ERROR(reader.ReadAccessor(attr["JOINTS_0"], mfield + ".attributes.JOINTS_0", "VEC4", &v, &w));
  if (v.size() != 4 * nv) return reader.Fail(mfield + ".attributes.JOINTS_0", "count differs from POSITION");
  std::vector<double> wv;
  GH_RETURN_IF_ERROR(reader.ReadAccessor(attr["WEIGHTS_0"], mfield + ".attributes.WEIGHTS_0", "VEC4", &wv, &w));
  if (wv.size() != 4 * nv) return reader.Fail(mfield + ".attributes.WEIGHTS_0", "count differs from POSITION");
  for (size_t k = 0; k < nv; ++k) {
    std::array<int, 4> j{};
    std::array<float, 4> wt{};
    for (int c = 0; c < 4; ++c) {
      wt[c] = static_cast<float>(wv[4 * k + c]);
      if (!(wt[c] >= 0.0f) || !std::isfinite(wt[c]))
        return reader.Fail(mfield + ".attributes.WEIGHTS_0", "holds a negative weight");
      if (wt[c] > 0 && !(v[4 * k + c] >= 0 && v[4 * k + c] < static_cast<double>(skin_to_joint.size())))
        return reader.Fail(mfield + ".attributes.JOINTS_0", "joint index outside the skin");
      const int sj = wt[c] > 0 ? static_cast<int>(v[4 * k + c]) : 0;
      j[c] = wt[c] > 0 ? skin_to_joint[sj] : 0;
    }
    out.skin_joints.push_back(j);
    out.skin_weights.push_back(wt);
  }
  if (!prim.contains("indices")) return reader.Fail(mfield + ".indices", "missing");
  GH_RETURN_IF_ERROR(reader.ReadAccessor(prim["indices"], mfield + ".indices", "SCALAR", &v, &w));
  if (v.size() % 3 != 0) return reader.Fail(mfield + ".indices", "count is not a multiple of 3");
  for (size_t k = 0; k < v.size(); k += 3) {
    for (size_t c = k; c < k + 3; ++c)
      if (!(v[c] >= 0 && v[c] < static_cast<double>(nv)))
        return reader.Fail(mfield + ".indices", "index outside the vertices");
    out.triangles.push_back({static_cast<int>(v[k]), static_cast<int>(v[k + 1]), static_cast<int>(v[k + 2])});
  }
  return Status::Ok();
}

Status ReadGltfHandAnimationUnguarded(const std::string& path, GltfHandAnimation* animation) {
  GltfReader reader(path);
  GH_RETURN_IF_ERROR(reader.Load());
  const Json& doc = reader.doc();
  if (!doc.contains("nodes") || !doc["nodes"].is_array()) return reader.Fail("nodes", "missing");
  NodeTree tree;
  GltfHandAnimation out;
  GH_RETURN_IF_ERROR(ReadNodes(reader, &tree, &out));
  std::vector<Channel> channels;
  GH_RETURN_IF_ERROR(ReadChannels(reader, static_cast<int>(tree.trs.size()), &channels));
  GH_RETURN_IF_ERROR(EvaluateKeys(reader, tree, channels, &out));

  // Surface: the first node with a mesh and a skin.
  const auto& nodes = doc["nodes"];
  for (size_t i = 0; i < nodes.size(); ++i) {
    const auto& n = nodes[i];
    if (!n.contains("mesh") || !n.contains("skin")) continue;
    const std::string nfield = "nodes[" + std::to_string(i) + "]";
    const Json *mesh_json = nullptr, *skin_json = nullptr;
    GH_RETURN_IF_ERROR(reader.Element("meshes", n["mesh"], nfield + ".mesh", &mesh_json));
    GH_RETURN_IF_ERROR(reader.Element("skins", n["skin"], nfield + ".skin", &skin_json));
    std::vector<int> skin_to_joint;
    GH_RETURN_IF_ERROR(ReadSkin(reader, *skin_json,
                                "skins[" + std::to_string(n["skin"].get<uint64_t>()) + "]", tree,
                                &skin_to_joint, &out));
    GH_RETURN_IF_ERROR(ReadPrimitive(reader, *mesh_json,
                                     "meshes[" + std::to_string(n["mesh"].get<uint64_t>()) + "]",
                                     skin_to_joint, &out));
    break;
  }
  *animation = std::move(out);
  return Status::Ok();
}

}  // namespace

Status ReadGltfHandAnimation(const std::string& path, GltfHandAnimation* animation) {
  GH_CHECK(animation != nullptr, "animation output is null");
  // Every field is type-checked above; this is the last line of defence.
  return io_internal::ReadWithoutThrowing(
      path, "glTF", [&] { return ReadGltfHandAnimationUnguarded(path, animation); });
}

}  // namespace gausshand
