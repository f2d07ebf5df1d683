// "GHFOREST" version 1 (little-endian; docs/forest.md):
//   char[8] magic "GHFOREST"; u32 version = 1; u32 num_parts = 13; u32 num_trees;
//   f32 background_depth_m; u32 description_bytes; description (UTF-8);
//   per tree: u32 num_nodes; u32 num_leaves;
//             num_nodes x {f32 u_x, u_y, v_x, v_y, threshold_m; i32 left; i32 leaf};
//             num_leaves x num_parts x u16 (probability * 65535, renormalized on load);
//   u64 checksum: FNV-1a 64 of every preceding byte.
#include <cmath>
#include <cstring>

#include "gausshand/core/file_util.h"
#include "gausshand/forest/forest.h"

namespace gausshand {
namespace {

constexpr char kMagic[8] = {'G', 'H', 'F', 'O', 'R', 'E', 'S', 'T'};
constexpr uint32_t kVersion = 1;
constexpr uint32_t kMaxTrees = 64;
constexpr uint32_t kMaxNodesPerTree = 1u << 24;
constexpr uint32_t kMaxDescriptionBytes = 1u << 20;

template <typename T>
void Put(std::string* out, T value) {
  char buf[sizeof(T)];
  std::memcpy(buf, &value, sizeof(T));  // the project targets little-endian machines
  out->append(buf, sizeof(T));
}

class Reader {
 public:
  Reader(const std::string& bytes, size_t end) : bytes_(bytes), end_(end) {}
  template <typename T>
  bool Get(T* value) {
    if (pos_ + sizeof(T) > end_) return false;
    std::memcpy(value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool GetBytes(size_t n, std::string* s) {
    if (pos_ + n > end_) return false;
    s->assign(bytes_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  size_t remaining() const { return end_ - pos_; }
  size_t pos() const { return pos_; }

 private:
  const std::string& bytes_;
  size_t end_;
  size_t pos_ = 0;
};

}  // namespace

uint64_t ForestChecksum(const char* data, size_t size) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a 64
  for (size_t i = 0; i < size; ++i) {
    h ^= static_cast<uint8_t>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

std::string RandomForest::Serialize() const {
  std::string out;
  out.append(kMagic, 8);
  Put<uint32_t>(&out, kVersion);
  Put<uint32_t>(&out, kNumParts);
  Put<uint32_t>(&out, static_cast<uint32_t>(trees_.size()));
  Put<float>(&out, kForestBackgroundDepthM);
  Put<uint32_t>(&out, static_cast<uint32_t>(metadata_.description.size()));
  out += metadata_.description;
  for (const ForestTree& tree : trees_) {
    Put<uint32_t>(&out, static_cast<uint32_t>(tree.nodes.size()));
    Put<uint32_t>(&out, static_cast<uint32_t>(tree.num_leaves()));
    for (const ForestNode& n : tree.nodes) {
      Put<float>(&out, n.u_x);
      Put<float>(&out, n.u_y);
      Put<float>(&out, n.v_x);
      Put<float>(&out, n.v_y);
      Put<float>(&out, n.threshold_m);
      Put<int32_t>(&out, n.left);
      Put<int32_t>(&out, n.leaf);
    }
    for (float p : tree.leaves) {
      const float c = std::min(1.0f, std::max(0.0f, p));
      Put<uint16_t>(&out, static_cast<uint16_t>(std::lround(c * 65535.0f)));
    }
  }
  Put<uint64_t>(&out, ForestChecksum(out.data(), out.size()));
  return out;
}

Status RandomForest::Parse(const std::string& bytes, const std::string& name, RandomForest* forest) {
  auto fail = [&](const std::string& m) { return Status::Error(name + ": " + m); };
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0)
    return fail("not a gausshand forest file (magic \"GHFOREST\" missing)");
  if (bytes.size() < 8 + 4 + 8) return fail("truncated header");
  const size_t body = bytes.size() - 8;
  Reader r(bytes, body);
  std::string magic;
  r.GetBytes(8, &magic);
  uint32_t version = 0, num_parts = 0, num_trees = 0, description_bytes = 0;
  float background = 0;
  if (!r.Get(&version)) return fail("truncated header (version)");
  if (version != kVersion)
    return fail("unsupported version " + std::to_string(version) + " (this build reads version 1)");
  if (!r.Get(&num_parts) || !r.Get(&num_trees) || !r.Get(&background) || !r.Get(&description_bytes))
    return fail("truncated header");
  uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body, 8);
  if (stored != ForestChecksum(bytes.data(), body))
    return fail("checksum mismatch (file corrupt or truncated)");
  if (num_parts != static_cast<uint32_t>(kNumParts))
    return fail("num_parts is " + std::to_string(num_parts) + ", expected " + std::to_string(kNumParts));
  if (num_trees == 0 || num_trees > kMaxTrees)
    return fail("num_trees " + std::to_string(num_trees) + " out of range 1.." + std::to_string(kMaxTrees));
  if (background != kForestBackgroundDepthM)
    return fail("background_depth_m is " + std::to_string(background) + ", expected " +
                std::to_string(kForestBackgroundDepthM));
  if (description_bytes > kMaxDescriptionBytes) return fail("description longer than 1 MiB");
  ForestMetadata metadata;
  if (!r.GetBytes(description_bytes, &metadata.description)) return fail("truncated description");

  std::vector<ForestTree> trees(num_trees);
  for (uint32_t t = 0; t < num_trees; ++t) {
    const std::string where = "tree " + std::to_string(t);
    uint32_t num_nodes = 0, num_leaves = 0;
    if (!r.Get(&num_nodes) || !r.Get(&num_leaves)) return fail(where + ": truncated tree header");
    if (num_nodes == 0 || num_nodes > kMaxNodesPerTree)
      return fail(where + ": num_nodes " + std::to_string(num_nodes) + " out of range");
    if (num_leaves == 0 || num_leaves > num_nodes)
      return fail(where + ": num_leaves " + std::to_string(num_leaves) + " out of range 1..num_nodes");
    const size_t need = static_cast<size_t>(num_nodes) * 28 + static_cast<size_t>(num_leaves) * kNumParts * 2;
    if (r.remaining() < need) return fail(where + ": truncated (nodes or leaves missing)");
    ForestTree& tree = trees[t];
    tree.nodes.resize(num_nodes);
    for (ForestNode& n : tree.nodes) {
      r.Get(&n.u_x);
      r.Get(&n.u_y);
      r.Get(&n.v_x);
      r.Get(&n.v_y);
      r.Get(&n.threshold_m);
      r.Get(&n.left);
      r.Get(&n.leaf);
    }
    tree.leaves.resize(static_cast<size_t>(num_leaves) * kNumParts);
    for (uint32_t l = 0; l < num_leaves; ++l) {
      uint16_t q[kNumParts] = {};
      double sum = 0;
      for (int p = 0; p < kNumParts; ++p) {
        r.Get(&q[p]);
        sum += q[p];
      }
      if (sum <= 0) return fail(where + " leaf " + std::to_string(l) + ": distribution has zero mass");
      for (int p = 0; p < kNumParts; ++p)
        tree.leaves[static_cast<size_t>(l) * kNumParts + p] = static_cast<float>(q[p] / sum);
    }
  }
  if (r.remaining() != 0) return fail(std::to_string(r.remaining()) + " unexpected bytes after the last tree");
  RandomForest parsed(std::move(trees), std::move(metadata));
  const Status valid = parsed.Validate();
  if (!valid.ok()) return fail(valid.message());
  *forest = std::move(parsed);
  return Status::Ok();
}

Status RandomForest::Save(const std::string& path) const {
  GH_RETURN_IF_ERROR(Validate().WithContext(path));
  return WriteFileAtomically(path, Serialize());
}

Status RandomForest::Load(const std::string& path, RandomForest* forest) {
  std::string bytes;
  GH_RETURN_IF_ERROR(ReadFile(path, &bytes));
  return Parse(bytes, path, forest);
}

}  // namespace gausshand
