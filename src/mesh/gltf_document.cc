#include "mesh/gltf_document.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"

namespace gausshand::mesh_internal {
namespace {

using Json = nlohmann::json;

constexpr uint64_t kMaxIndex = (uint64_t{1} << 31) - 1;
// An accessor without a buffer view is all zeros; a file must not make us allocate more.
constexpr size_t kMaxZeroAccessor = size_t{1} << 24;
// glTF itself needs fewer than 20 levels; tinygltf recurses once per level.
constexpr int kMaxJsonNesting = 64;

// The members the loaders read, with their JSON types, so that a wrong type is an error
// naming the field instead of a value tinygltf quietly ignores.
enum class Kind {
  kObject,    // an object with `members`
  kObjects,   // an array of objects with `members`
  kString,
  kBool,
  kIndex,     // an integer in [0, 2^31); with `target`, an index into that array
  kIndices,   // an array of kIndex
  kIndexMap,  // an object whose values are kIndex
  kNumbers,   // an array of `size` finite numbers
};
struct Field {
  Field(const char* key_, Kind kind_, const char* target_ = nullptr, int size_ = 0,
        std::vector<Field> members_ = {})
      : key(key_), kind(kind_), target(target_), size(size_), members(std::move(members_)) {}
  const char* key;
  Kind kind;
  const char* target;          // kIndex/kIndices/kIndexMap: the array indexed
  int size;                    // kNumbers
  std::vector<Field> members;  // kObject/kObjects
};

const Field& Schema() {
  static const Field schema = {
      "", Kind::kObject, nullptr, 0,
      {{"asset", Kind::kObject, nullptr, 0, {{"version", Kind::kString}}},
       {"buffers", Kind::kObjects, nullptr, 0,
        {{"byteLength", Kind::kIndex}, {"uri", Kind::kString}}},
       {"bufferViews", Kind::kObjects, nullptr, 0,
        {{"buffer", Kind::kIndex, "buffers"},
         {"byteOffset", Kind::kIndex},
         {"byteLength", Kind::kIndex},
         {"byteStride", Kind::kIndex}}},
       {"accessors", Kind::kObjects, nullptr, 0,
        {{"bufferView", Kind::kIndex, "bufferViews"},
         {"byteOffset", Kind::kIndex},
         {"componentType", Kind::kIndex},
         {"normalized", Kind::kBool},
         {"count", Kind::kIndex},
         {"type", Kind::kString}}},
       {"nodes", Kind::kObjects, nullptr, 0,
        {{"name", Kind::kString},
         {"children", Kind::kIndices, "nodes"},
         {"mesh", Kind::kIndex, "meshes"},
         {"skin", Kind::kIndex, "skins"},
         {"translation", Kind::kNumbers, nullptr, 3},
         {"rotation", Kind::kNumbers, nullptr, 4},
         {"scale", Kind::kNumbers, nullptr, 3},
         {"matrix", Kind::kNumbers, nullptr, 16}}},
       {"skins", Kind::kObjects, nullptr, 0,
        {{"joints", Kind::kIndices, "nodes"},
         {"inverseBindMatrices", Kind::kIndex, "accessors"}}},
       {"meshes", Kind::kObjects, nullptr, 0,
        {{"primitives", Kind::kObjects, nullptr, 0,
          {{"attributes", Kind::kIndexMap, "accessors"},
           {"indices", Kind::kIndex, "accessors"},
           {"material", Kind::kIndex, "materials"},
           {"mode", Kind::kIndex}}}}},
       {"materials", Kind::kObjects, nullptr, 0,
        {{"pbrMetallicRoughness", Kind::kObject, nullptr, 0,
          {{"baseColorFactor", Kind::kNumbers, nullptr, 4}}}}},
       {"animations", Kind::kObjects, nullptr, 0,
        {{"channels", Kind::kObjects, nullptr, 0,
          {{"sampler", Kind::kIndex, "samplers"},
           {"target", Kind::kObject, nullptr, 0,
            {{"node", Kind::kIndex, "nodes"}, {"path", Kind::kString}}}}},
         {"samplers", Kind::kObjects, nullptr, 0,
          {{"input", Kind::kIndex, "accessors"},
           {"output", Kind::kIndex, "accessors"},
           {"interpolation", Kind::kString}}}}}}};
  return schema;
}

class JsonChecker {
 public:
  JsonChecker(const std::string& path, const Json& doc) : path_(path), doc_(doc) {}

  Status Check() { return CheckMembers(doc_, "", Schema().members); }

 private:
  Status Fail(const std::string& field, const std::string& what) const {
    return GltfError(path_, field, what);
  }

  // The array an index refers to: `target` in the nearest enclosing object that has it (an
  // animation's "samplers"), else the top-level array.
  size_t TargetSize(const char* target) const {
    for (auto it = scopes_.rbegin(); it != scopes_.rend(); ++it) {
      const auto m = (*it)->find(target);
      if (m != (*it)->end() && m->is_array()) return m->size();
    }
    const auto m = doc_.find(target);
    return m != doc_.end() && m->is_array() ? m->size() : 0;
  }

  Status CheckIndex(const Json& v, const std::string& field, const char* target) const {
    if (!v.is_number_unsigned() || v.get<uint64_t>() > kMaxIndex)
      return Fail(field, "must be a non-negative integer below 2^31");
    if (target != nullptr && v.get<uint64_t>() >= TargetSize(target)) {
      std::string noun = target;  // "bufferViews" -> "buffer views"
      for (size_t i = 1; i < noun.size(); ++i)
        if (std::isupper(static_cast<unsigned char>(noun[i]))) {
          noun[i] = static_cast<char>(std::tolower(static_cast<unsigned char>(noun[i])));
          noun.insert(i, " ");
        }
      return Fail("", field + " " + std::to_string(v.get<uint64_t>()) + " out of range (" +
                          std::to_string(TargetSize(target)) + " " + noun + ")");
    }
    return Status::Ok();
  }

  Status CheckMembers(const Json& obj, const std::string& where, const std::vector<Field>& fields) {
    scopes_.push_back(&obj);
    for (const Field& f : fields) {
      const auto it = obj.find(f.key);
      if (it == obj.end()) continue;
      GH_RETURN_IF_ERROR(CheckField(*it, where.empty() ? f.key : where + "." + f.key, f));
    }
    scopes_.pop_back();
    return Status::Ok();
  }

  Status CheckField(const Json& v, const std::string& field, const Field& f) {
    switch (f.kind) {
      case Kind::kObject:
        if (!v.is_object()) return Fail(field, "must be an object");
        return CheckMembers(v, field, f.members);
      case Kind::kObjects:
        if (!v.is_array()) return Fail(field, "must be an array");
        for (size_t i = 0; i < v.size(); ++i) {
          const std::string element = field + "[" + std::to_string(i) + "]";
          if (!v[i].is_object()) return Fail(element, "must be an object");
          GH_RETURN_IF_ERROR(CheckMembers(v[i], element, f.members));
        }
        return Status::Ok();
      case Kind::kString:
        return v.is_string() ? Status::Ok() : Fail(field, "must be a string");
      case Kind::kBool:
        return v.is_boolean() ? Status::Ok() : Fail(field, "must be true or false");
      case Kind::kIndex:
        return CheckIndex(v, field, f.target);
      case Kind::kIndices:
        if (!v.is_array()) return Fail(field, "must be an array of indices");
        for (size_t i = 0; i < v.size(); ++i)
          GH_RETURN_IF_ERROR(CheckIndex(v[i], field + "[" + std::to_string(i) + "]", f.target));
        return Status::Ok();
      case Kind::kIndexMap:
        if (!v.is_object()) return Fail(field, "must be an object");
        for (auto it = v.begin(); it != v.end(); ++it)
          GH_RETURN_IF_ERROR(CheckIndex(it.value(), field + "." + it.key(), f.target));
        return Status::Ok();
      case Kind::kNumbers:
        if (!v.is_array() || static_cast<int>(v.size()) != f.size)
          return Fail(field, "must have " + std::to_string(f.size) + " numbers");
        for (const Json& x : v)
          if (!x.is_number() || !std::isfinite(x.get<double>()))
            return Fail(field, "must hold finite numbers");
        return Status::Ok();
    }
    return Status::Ok();
  }

  const std::string& path_;
  const Json& doc_;
  std::vector<const Json*> scopes_;
};

// The rules tinygltf enforces with messages that name no field.
Status CheckJsonRules(const std::string& path, const Json& doc) {
  const auto asset = doc.find("asset");
  if (asset == doc.end()) return GltfError(path, "asset", "missing");
  const auto version = asset->find("version");
  if (version == asset->end() || *version != "2.0")
    return GltfError(path, "asset.version", "must be \"2.0\"");
  const auto views = doc.find("bufferViews");
  if (views != doc.end())
    for (size_t i = 0; i < views->size(); ++i) {
      const auto stride = (*views)[i].find("byteStride");
      if (stride != (*views)[i].end() &&
          (stride->get<uint64_t>() < 4 || stride->get<uint64_t>() > 252 ||
           stride->get<uint64_t>() % 4 != 0))
        return GltfError(path, "bufferViews[" + std::to_string(i) + "].byteStride",
                         "must be a multiple of 4 from 4 to 252");
    }
  return Status::Ok();
}

bool JsonNestingWithin(const char* data, size_t size, int max_depth) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < size; ++i) {
    const char c = data[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return false;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return true;
}

// The JSON text of a file: all of it, or the first chunk of a GLB container.
Status JsonText(const std::string& path, const std::string& bytes, bool binary,
                std::string* text) {
  if (!binary) {
    if (bytes.empty() || bytes.find_first_not_of(" \t\r\n") != bytes.find('{') ||
        bytes.find('{') == std::string::npos)
      return GltfError(path, "", "not a glTF file (no glb magic and not JSON)");
    *text = bytes;
    return Status::Ok();
  }
  if (bytes.size() < 20) return GltfError(path, "", "truncated glb header");
  uint32_t total = 0, json_bytes = 0, json_type = 0;
  std::memcpy(&total, bytes.data() + 8, 4);
  std::memcpy(&json_bytes, bytes.data() + 12, 4);
  std::memcpy(&json_type, bytes.data() + 16, 4);
  if (total > bytes.size())
    return GltfError(path, "", "truncated glb (header says " + std::to_string(total) +
                                   " bytes, file has " + std::to_string(bytes.size()) + ")");
  if (json_type != 0x4E4F534A) return GltfError(path, "", "glb: the first chunk is not JSON");
  if (json_bytes > bytes.size() - 20)
    return GltfError(path, "", "truncated glb (JSON chunk runs past the end of the file)");
  *text = bytes.substr(20, json_bytes);
  return Status::Ok();
}

bool ImageLoaderStub(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                     const unsigned char*, int, void*) {
  return true;  // textures are not needed
}

// Byte ranges against the decoded buffers (known only after tinygltf), accessor types.
Status CheckByteRanges(const std::string& path, const tinygltf::Model& model) {
  for (size_t i = 0; i < model.bufferViews.size(); ++i) {
    const tinygltf::BufferView& v = model.bufferViews[i];
    const size_t size = model.buffers[v.buffer].data.size();
    // Offsets and lengths are below 2^31 (checked on the JSON): no sum wraps.
    if (v.byteOffset + v.byteLength > size)
      return GltfError(path, "bufferViews[" + std::to_string(i) + "]",
                       "bytes " + std::to_string(v.byteOffset) + ".." +
                           std::to_string(v.byteOffset + v.byteLength) + " run past the end of buffers[" +
                           std::to_string(v.buffer) + "] (" + std::to_string(size) + " bytes)");
  }
  for (size_t i = 0; i < model.accessors.size(); ++i) {
    const tinygltf::Accessor& a = model.accessors[i];
    const std::string field = "accessors[" + std::to_string(i) + "]";
    const int width = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
    if (width <= 0) return GltfError(path, field + ".type", "missing or unknown");
    const int csize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
    if (csize <= 0 || a.componentType == TINYGLTF_COMPONENT_TYPE_INT ||
        a.componentType == TINYGLTF_COMPONENT_TYPE_DOUBLE)
      return GltfError(path, field + ".componentType",
                       std::to_string(a.componentType) + " unsupported");
    if (a.bufferView < 0) {
      if (a.count > kMaxZeroAccessor)
        return GltfError(path, field + ".count", "too large for an accessor without data");
      continue;
    }
    const tinygltf::BufferView& v = model.bufferViews[a.bufferView];
    const size_t element = static_cast<size_t>(csize) * width;
    const size_t stride = v.byteStride == 0 ? element : v.byteStride;
    if (stride < element)
      return GltfError(path, "bufferViews[" + std::to_string(a.bufferView) + "].byteStride",
                       std::to_string(stride) + " smaller than one element of " + field);
    if (a.count > 0 && a.byteOffset + (a.count - 1) * stride + element > v.byteLength)
      return GltfError(path, field + ".count",
                       std::to_string(a.count) + " exceeds its buffer view (bufferViews[" +
                           std::to_string(a.bufferView) + "], " + std::to_string(v.byteLength) +
                           " bytes)");
  }
  return Status::Ok();
}

// Every node has at most one parent, and no chain of parents returns to its start.
Status CheckHierarchy(const std::string& path, const tinygltf::Model& model) {
  const int n = static_cast<int>(model.nodes.size());
  std::vector<int> parent(n, -1);
  for (int i = 0; i < n; ++i)
    for (int c : model.nodes[i].children) {
      if (parent[c] >= 0)
        return GltfError(path, "nodes[" + std::to_string(i) + "].children",
                         "node " + std::to_string(c) + " has two parents");
      parent[c] = i;
    }
  for (int i = 0; i < n; ++i) {
    int steps = 0;
    for (int p = parent[i]; p >= 0 && steps <= n; p = parent[p]) ++steps;
    if (steps > n) return GltfError(path, "nodes", "the node hierarchy has a cycle");
  }
  return Status::Ok();
}

}  // namespace

Status LoadGltfDocument(const std::string& path, tinygltf::Model* model) {
  std::string bytes;
  GH_RETURN_IF_ERROR(ReadFile(path, &bytes));
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  std::string text;
  GH_RETURN_IF_ERROR(JsonText(path, bytes, binary, &text));
  if (!JsonNestingWithin(text.data(), text.size(), kMaxJsonNesting))
    return GltfError(path, "", "JSON nested deeper than " + std::to_string(kMaxJsonNesting) + " levels");
  const Json doc = Json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return GltfError(path, "(top level)", "not valid glTF JSON");
  GH_RETURN_IF_ERROR(JsonChecker(path, doc).Check());
  GH_RETURN_IF_ERROR(CheckJsonRules(path, doc));

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&ImageLoaderStub, nullptr);
  std::string err, warn;
  bool ok = false;
  if (binary) {
    ok = loader.LoadBinaryFromMemory(model, &err, &warn,
                                     reinterpret_cast<const unsigned char*>(bytes.data()),
                                     static_cast<unsigned int>(bytes.size()), "");
  } else {
    const size_t slash = path.find_last_of('/');
    const std::string base = slash == std::string::npos ? "." : path.substr(0, slash);
    ok = loader.LoadASCIIFromString(model, &err, &warn, bytes.data(),
                                    static_cast<unsigned int>(bytes.size()), base);
  }
  if (!ok) {
    std::string e = err.empty() ? "glTF parse error" : err;
    while (!e.empty() && e.back() == '\n') e.pop_back();
    std::replace(e.begin(), e.end(), '\n', ' ');
    return GltfError(path, "", "cannot read glTF: " + e);
  }
  GH_RETURN_IF_ERROR(CheckByteRanges(path, *model));
  return CheckHierarchy(path, *model);
}

namespace {

template <typename T>
T Component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t t;
      std::memcpy(&t, p, 1);
      return normalized ? std::max(T(t) / T(127), T(-1)) : T(t);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? T(*p) / T(255) : T(*p);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t t;
      std::memcpy(&t, p, 2);
      return normalized ? std::max(T(t) / T(32767), T(-1)) : T(t);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t t;
      std::memcpy(&t, p, 2);
      return normalized ? T(t) / T(65535) : T(t);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t t;
      std::memcpy(&t, p, 4);
      return T(t);
    }
    default: {  // FLOAT (others are rejected by CheckByteRanges)
      float t;
      std::memcpy(&t, p, 4);
      return T(t);
    }
  }
}

}  // namespace

Status GltfError(const std::string& path, const std::string& field, const std::string& what) {
  return Status::Error(path + ": " + (field.empty() ? "" : field + ": ") + what);
}

template <typename T>
Status ReadGltfAccessor(const std::string& path, const tinygltf::Model& model, int index,
                        const std::string& field, int components, std::vector<T>* out) {
  // LoadGltfDocument checked every index the file gives; -1 is an optional member absent.
  if (index < 0 || index >= static_cast<int>(model.accessors.size()))
    return GltfError(path, field, "missing");
  const tinygltf::Accessor& a = model.accessors[index];
  const std::string name = "accessors[" + std::to_string(index) + "]";
  const int width = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  if (a.sparse.isSparse) return GltfError(path, name, "sparse accessors are not supported (" + field + ")");
  if (components > 0 && width != components)
    return GltfError(path, name + ".type", "has " + std::to_string(width) + " components, " + field +
                                               " needs " + std::to_string(components));
  out->assign(a.count * width, T(0));
  if (a.bufferView < 0) return Status::Ok();
  const tinygltf::BufferView& view = model.bufferViews[a.bufferView];
  const int csize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  const size_t stride = view.byteStride == 0 ? static_cast<size_t>(csize) * width : view.byteStride;
  const unsigned char* base = model.buffers[view.buffer].data.data() + view.byteOffset + a.byteOffset;
  for (size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < width; ++c) {
      const T x = Component<T>(base + i * stride + c * csize, a.componentType, a.normalized);
      if (!std::isfinite(x)) return GltfError(path, name, "holds NaN or infinity (" + field + ")");
      (*out)[i * width + c] = x;
    }
  return Status::Ok();
}

template Status ReadGltfAccessor<float>(const std::string&, const tinygltf::Model&, int,
                                        const std::string&, int, std::vector<float>*);
template Status ReadGltfAccessor<double>(const std::string&, const tinygltf::Model&, int,
                                         const std::string&, int, std::vector<double>*);

}  // namespace gausshand::mesh_internal
