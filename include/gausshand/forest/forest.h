// A per-pixel random forest that classifies depth pixels into hand parts (core/parts.h),
// after Shotton et al., "Real-Time Human Pose Recognition in Parts from Single Depth
// Images" (CVPR 2011), as used for hands by Sridhar et al. (CVPR 2015).
//
// Feature: for a pixel x with depth d(x) (metres) and a split's two offsets u, v (metres,
// lateral at the pixel's depth), f(x) = d(x + u fx / d(x)) - d(x + v fx / d(x)), where fx
// is the camera's focal length in pixels; the offsets therefore mean the same physical
// distance at any depth and for any camera (Shotton's "pixel metres" divided by the focal
// length). A probe that falls outside the image, on an invalid pixel or outside the hand
// region reads kForestBackgroundDepthM. A split sends x left when f(x) < threshold.
// Leaves hold a distribution over the kNumParts parts; the forest's output is the mean of
// its trees' leaf distributions.
//
// Files ("GHFOREST", version 1, little-endian) are described in docs/forest.md; the loader
// validates every field and names the file and the problem on failure.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "gausshand/core/parts.h"
#include "gausshand/core/status.h"
#include "gausshand/forest/hand_region.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

// Depth (metres) read by probes outside the image, on invalid pixels or off the region.
constexpr float kForestBackgroundDepthM = 10.0f;
// Largest offset magnitude (metres, per coordinate) a forest file may contain.
constexpr float kForestMaxOffsetM = 1.0f;

// One node of a tree. A split node has children at indices `left` and `left + 1`
// (both greater than its own index); a leaf has left == -1 and a valid `leaf` index.
struct ForestNode {
  float u_x = 0, u_y = 0, v_x = 0, v_y = 0;  // offsets, metres (v = 0: probe at x itself)
  float threshold_m = 0;
  int32_t left = -1;
  int32_t leaf = -1;
  bool is_leaf() const { return left < 0; }
};

struct ForestTree {
  std::vector<ForestNode> nodes;  // nodes[0] is the root
  // Leaf distributions, leaves.size() == num_leaves * kNumParts, each row sums to 1.
  std::vector<float> leaves;
  int num_leaves() const { return static_cast<int>(leaves.size() / kNumParts); }
  int Depth() const;  // longest root-to-leaf path (root alone: 0)
};

// Per-pixel part probabilities over the region's bounding box, and the arg-max labels.
struct PartMap {
  int width = 0, height = 0;  // full image size
  int roi_x = 0, roi_y = 0, roi_width = 0, roi_height = 0;
  // roi_width * roi_height * kNumParts, row-major over the box; all zero where a pixel was
  // not classified (outside the region).
  std::vector<float> probabilities;
  LabelImage labels;  // full size; kPartBackground outside the region
  Image<uint8_t> classified;  // full size; 1 where a pixel was classified

  // Probabilities at (x, y) (kNumParts floats), or nullptr when not classified.
  const float* At(int x, int y) const {
    if (x < roi_x || y < roi_y || x >= roi_x + roi_width || y >= roi_y + roi_height) return nullptr;
    if (!classified.at(x, y)) return nullptr;
    return &probabilities[(static_cast<size_t>(y - roi_y) * roi_width + (x - roi_x)) * kNumParts];
  }
};

struct ClassifyOptions {
  // Classify every stride-th pixel in x and y and copy the result to the skipped
  // neighbours (1 = every pixel). The probes still read full-resolution depth.
  int stride = 1;
  // OpenMP threads (1 = single core, the budgeted case).
  int num_threads = 1;
  // Use only the first `max_trees` trees (0 = all).
  int max_trees = 0;

  bool IsValid(std::string* error) const;
};

struct ForestMetadata {
  // Free text describing how the forest was trained (command line, data); stored in files.
  std::string description;
};

class RandomForest {
 public:
  RandomForest() = default;
  RandomForest(std::vector<ForestTree> trees, ForestMetadata metadata)
      : trees_(std::move(trees)), metadata_(std::move(metadata)) {}

  const std::vector<ForestTree>& trees() const { return trees_; }
  const ForestMetadata& metadata() const { return metadata_; }
  bool empty() const { return trees_.empty(); }
  int num_trees() const { return static_cast<int>(trees_.size()); }
  int TotalNodes() const;
  int TotalLeaves() const;

  // Classifies the pixels of `region` in `depth` (metres; camera gives fx). Precondition:
  // a non-empty forest, sizes agreeing. Errors for mismatched sizes or invalid options.
  Status Classify(const DepthImage& depth, const Camera& camera, const HandRegion& region,
                  const ClassifyOptions& options, PartMap* part_map) const;

  // Distribution (kNumParts, summing to 1) at pixel (x, y) of a probe image (see
  // MakeProbeImage), whose depth must be valid; for training and tests.
  void ClassifyPixel(const Image<float>& probe, double fx, int x, int y, float* distribution) const;

  // Checks the structure: child indices, leaf indices, finite values, normalized leaves.
  Status Validate() const;

  // Binary serialization ("GHFOREST" v1) and its inverse; Parse validates everything and
  // prefixes errors with `name` (the file path).
  std::string Serialize() const;
  static Status Parse(const std::string& bytes, const std::string& name, RandomForest* forest);
  // File helpers: Save writes atomically.
  Status Save(const std::string& path) const;
  static Status Load(const std::string& path, RandomForest* forest);

 private:
  std::vector<ForestTree> trees_;
  ForestMetadata metadata_;
};

// The image the features read: `depth` where the region mask is set and the depth valid,
// kForestBackgroundDepthM elsewhere.
void MakeProbeImage(const DepthImage& depth, const HandRegion& region, Image<float>* probe);

// Pixel offset of a probe: offset_m * scale (scale = fx / d(x), pixels per metre),
// rounded half away from zero. Training and inference both use this.
inline int ForestProbeOffset(float offset_m, float scale) {
  const float p = offset_m * scale;
  return static_cast<int>(p + (p >= 0.0f ? 0.5f : -0.5f));
}

// The checksum that ends a forest file (docs/forest.md): FNV-1a 64 of the `size` bytes before
// it. Parse rejects a file whose last 8 bytes differ from ForestChecksum of the rest.
uint64_t ForestChecksum(const char* data, size_t size);

// Depth read by a probe at pixel (px, py) of a probe image.
inline float ForestProbeRead(const Image<float>& probe, int px, int py) {
  if (static_cast<unsigned>(px) >= static_cast<unsigned>(probe.width) ||
      static_cast<unsigned>(py) >= static_cast<unsigned>(probe.height))
    return kForestBackgroundDepthM;
  return probe.data[static_cast<size_t>(py) * probe.width + px];
}

// Evaluates the depth-difference feature of a split with offsets u, v (metres) at pixel
// (x, y) of a probe image, where scale = fx / d(x) with d(x) > 0 the pixel's depth.
inline float EvaluateForestFeature(const Image<float>& probe, float scale, int x, int y,
                                   float u_x, float u_y, float v_x, float v_y) {
  return ForestProbeRead(probe, x + ForestProbeOffset(u_x, scale), y + ForestProbeOffset(u_y, scale)) -
         ForestProbeRead(probe, x + ForestProbeOffset(v_x, scale), y + ForestProbeOffset(v_y, scale));
}

}  // namespace gausshand
