#include "gausshand/forest/forest.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace gausshand {

int ForestTree::Depth() const {
  if (nodes.empty()) return 0;
  std::vector<int> depth(nodes.size(), 0);
  int max_depth = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const ForestNode& n = nodes[i];
    if (n.is_leaf()) continue;
    depth[n.left] = depth[n.left + 1] = depth[i] + 1;
    max_depth = std::max(max_depth, depth[i] + 1);
  }
  return max_depth;
}

bool ClassifyOptions::IsValid(std::string* error) const {
  if (stride < 1 || stride > 8) return Invalid(error, "classify options: stride must be in 1..8");
  if (num_threads < 1) return Invalid(error, "classify options: num_threads must be >= 1");
  if (max_trees < 0) return Invalid(error, "classify options: max_trees must be >= 0");
  return true;
}

int RandomForest::TotalNodes() const {
  int n = 0;
  for (const ForestTree& t : trees_) n += static_cast<int>(t.nodes.size());
  return n;
}

int RandomForest::TotalLeaves() const {
  int n = 0;
  for (const ForestTree& t : trees_) n += t.num_leaves();
  return n;
}

Status RandomForest::Validate() const {
  if (trees_.empty()) return Status::Error("forest has no trees");
  for (size_t t = 0; t < trees_.size(); ++t) {
    const ForestTree& tree = trees_[t];
    const std::string where = "tree " + std::to_string(t);
    const int num_nodes = static_cast<int>(tree.nodes.size());
    if (num_nodes == 0) return Status::Error(where + " has no nodes");
    if (tree.leaves.size() % kNumParts != 0)
      return Status::Error(where + ": leaf table size is not a multiple of the part count");
    const int num_leaves = tree.num_leaves();
    for (int i = 0; i < num_nodes; ++i) {
      const ForestNode& n = tree.nodes[i];
      const std::string node = where + " node " + std::to_string(i);
      if (n.is_leaf()) {
        if (n.left != -1) return Status::Error(node + ": invalid child index " + std::to_string(n.left));
        if (n.leaf < 0 || n.leaf >= num_leaves)
          return Status::Error(node + ": leaf index " + std::to_string(n.leaf) + " out of range [0, " +
                               std::to_string(num_leaves) + ")");
        continue;
      }
      if (n.left <= i || n.left >= num_nodes - 1)
        return Status::Error(node + ": child index " + std::to_string(n.left) + " out of range (" +
                             std::to_string(i) + ", " + std::to_string(num_nodes - 1) + ")");
      if (!std::isfinite(n.threshold_m)) return Status::Error(node + ": threshold is not finite");
      for (float o : {n.u_x, n.u_y, n.v_x, n.v_y})
        if (!std::isfinite(o) || std::fabs(o) > kForestMaxOffsetM)
          return Status::Error(node + ": offset is not finite or exceeds 1 m");
    }
    // Every node except the root must be the child of exactly one split.
    std::vector<uint8_t> parents(num_nodes, 0);
    for (int i = 0; i < num_nodes; ++i) {
      const ForestNode& n = tree.nodes[i];
      if (n.is_leaf()) continue;
      if (++parents[n.left] > 1 || ++parents[n.left + 1] > 1)
        return Status::Error(where + " node " + std::to_string(i) + ": child shared by two splits");
    }
    for (int i = 1; i < num_nodes; ++i)
      if (parents[i] != 1) return Status::Error(where + " node " + std::to_string(i) + " is unreachable");
    for (int l = 0; l < num_leaves; ++l) {
      double sum = 0;
      for (int p = 0; p < kNumParts; ++p) {
        const float v = tree.leaves[static_cast<size_t>(l) * kNumParts + p];
        if (!std::isfinite(v) || v < 0)
          return Status::Error(where + " leaf " + std::to_string(l) + ": probability is negative or not finite");
        sum += v;
      }
      if (std::fabs(sum - 1.0) > 1e-3)
        return Status::Error(where + " leaf " + std::to_string(l) + ": probabilities sum to " +
                             std::to_string(sum) + ", not 1");
    }
  }
  return Status::Ok();
}

void MakeProbeImage(const DepthImage& depth, const HandRegion& region, Image<float>* probe) {
  if (probe->width != depth.width || probe->height != depth.height) {
    *probe = Image<float>(depth.width, depth.height, kForestBackgroundDepthM);
  } else {
    std::fill(probe->data.begin(), probe->data.end(), kForestBackgroundDepthM);
  }
  if (region.empty()) return;
  for (int y = region.y0; y < region.y1; ++y) {
    const size_t row = static_cast<size_t>(y) * depth.width;
    for (int x = region.x0; x < region.x1; ++x) {
      const float d = depth.data[row + x];
      if (region.mask.data[row + x] && d > 0 && d < kForestBackgroundDepthM) probe->data[row + x] = d;
    }
  }
}

namespace {

// Leaf distribution of `tree` at pixel (x, y) with depth d_m.
inline const float* TreeLeaf(const ForestTree& tree, const Image<float>& probe, float fx, int x,
                             int y, float d_m) {
  const ForestNode* nodes = tree.nodes.data();
  const float s = fx / d_m;
  int i = 0;
  while (nodes[i].left >= 0) {
    const ForestNode& n = nodes[i];
    const float f = EvaluateForestFeature(probe, s, x, y, n.u_x, n.u_y, n.v_x, n.v_y);
    i = n.left + (f >= n.threshold_m ? 1 : 0);
  }
  return &tree.leaves[static_cast<size_t>(nodes[i].leaf) * kNumParts];
}

}  // namespace

void RandomForest::ClassifyPixel(const Image<float>& probe, double fx, int x, int y,
                                 float* distribution) const {
  std::fill(distribution, distribution + kNumParts, 0.0f);
  const float d = probe.at(x, y);
  if (trees_.empty()) return;
  for (const ForestTree& tree : trees_) {
    const float* leaf = TreeLeaf(tree, probe, static_cast<float>(fx), x, y, d);
    for (int p = 0; p < kNumParts; ++p) distribution[p] += leaf[p];
  }
  const float inv = 1.0f / static_cast<float>(trees_.size());
  for (int p = 0; p < kNumParts; ++p) distribution[p] *= inv;
}

Status RandomForest::Classify(const DepthImage& depth, const Camera& camera, const HandRegion& region,
                              const ClassifyOptions& options, PartMap* part_map) const {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (trees_.empty()) return Status::Error("classify: the forest has no trees");
  if (depth.empty() || depth.data.size() != static_cast<size_t>(depth.width) * depth.height)
    return Status::Error("classify: empty or malformed depth image");
  if (region.mask.width != depth.width || region.mask.height != depth.height)
    return Status::Error("classify: hand region mask size does not match the depth image");
  if (!(camera.fx > 0)) return Status::Error("classify: camera fx must be positive");

  PartMap& out = *part_map;
  out.width = depth.width;
  out.height = depth.height;
  out.roi_x = region.x0;
  out.roi_y = region.y0;
  out.roi_width = region.x1 - region.x0;
  out.roi_height = region.y1 - region.y0;
  out.probabilities.assign(static_cast<size_t>(out.roi_width) * out.roi_height * kNumParts, 0.0f);
  if (out.labels.width != depth.width || out.labels.height != depth.height)
    out.labels = LabelImage(depth.width, depth.height, kPartBackground);
  else
    std::fill(out.labels.data.begin(), out.labels.data.end(), static_cast<uint8_t>(kPartBackground));
  if (out.classified.width != depth.width || out.classified.height != depth.height)
    out.classified = Image<uint8_t>(depth.width, depth.height, 0);
  else
    std::fill(out.classified.data.begin(), out.classified.data.end(), 0);
  if (region.empty()) return Status::Ok();

  Image<float> probe;
  MakeProbeImage(depth, region, &probe);
  const int used_trees = options.max_trees > 0 ? std::min(options.max_trees, num_trees()) : num_trees();
  const float inv_trees = 1.0f / static_cast<float>(used_trees);
  const float fx = static_cast<float>(camera.fx);
  const int stride = options.stride;
  const int rows = (out.roi_height + stride - 1) / stride;

  // Row by row: the blocks' representatives (each block's first region pixel) are walked
  // down each tree together, one level at a time, so that the memory reads of many
  // independent walks overlap (a single walk is a chain of dependent cache misses through a
  // tree of megabytes). Results do not depend on the order: each block sums its trees' leaves
  // in tree order, as one walk at a time would.
#pragma omp parallel for schedule(dynamic, 4) num_threads(options.num_threads) if (options.num_threads > 1)
  for (int r = 0; r < rows; ++r) {
    const int y = out.roi_y + r * stride;
    struct Walk {
      int x, y, bx;  // the representative pixel; bx: the block's first column
      float d, scale;
      int node;
      float acc[kNumParts];
    };
    std::vector<Walk> walks;
    walks.reserve(static_cast<size_t>(out.roi_width / stride + 1));
    for (int x = out.roi_x; x < out.roi_x + out.roi_width; x += stride) {
      int sx = -1, sy = -1;
      for (int by = y; by < std::min(y + stride, out.roi_y + out.roi_height) && sx < 0; ++by)
        for (int bx = x; bx < std::min(x + stride, out.roi_x + out.roi_width); ++bx)
          if (probe.data[static_cast<size_t>(by) * probe.width + bx] < kForestBackgroundDepthM) {
            sx = bx;
            sy = by;
            break;
          }
      if (sx < 0) continue;
      Walk w;
      w.x = sx;
      w.y = sy;
      w.bx = x;
      w.d = probe.data[static_cast<size_t>(sy) * probe.width + sx];
      w.scale = fx / w.d;
      std::fill(w.acc, w.acc + kNumParts, 0.0f);
      walks.push_back(w);
    }
    for (int t = 0; t < used_trees; ++t) {
      const ForestTree& tree = trees_[t];
      const ForestNode* nodes = tree.nodes.data();
      for (Walk& w : walks) w.node = 0;
      for (bool moving = true; moving;) {
        moving = false;
        for (Walk& w : walks) {
          const ForestNode& n = nodes[w.node];
          if (n.left < 0) continue;
          const float f = EvaluateForestFeature(probe, w.scale, w.x, w.y, n.u_x, n.u_y, n.v_x, n.v_y);
          w.node = n.left + (f >= n.threshold_m ? 1 : 0);
          moving = true;
        }
      }
      for (Walk& w : walks) {
        const float* leaf = &tree.leaves[static_cast<size_t>(nodes[w.node].leaf) * kNumParts];
        for (int p = 0; p < kNumParts; ++p) w.acc[p] += leaf[p];
      }
    }
    for (Walk& w : walks) {
      float* acc = w.acc;
      int best = 0;
      for (int p = 0; p < kNumParts; ++p) {
        acc[p] *= inv_trees;
        if (acc[p] > acc[best]) best = p;
      }
      for (int by = y; by < std::min(y + stride, out.roi_y + out.roi_height); ++by)
        for (int bx = w.bx; bx < std::min(w.bx + stride, out.roi_x + out.roi_width); ++bx) {
          const size_t i = static_cast<size_t>(by) * probe.width + bx;
          if (!(probe.data[i] < kForestBackgroundDepthM)) continue;
          float* dst = &out.probabilities[(static_cast<size_t>(by - out.roi_y) * out.roi_width +
                                           (bx - out.roi_x)) * kNumParts];
          std::copy(acc, acc + kNumParts, dst);
          out.labels.data[i] = static_cast<uint8_t>(best);
          out.classified.data[i] = 1;
        }
    }
  }
  return Status::Ok();
}

}  // namespace gausshand
