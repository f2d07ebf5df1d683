#include "gausshand/image/quadtree.h"

#include <algorithm>
#include <cmath>

namespace gausshand {
namespace {

bool IsPowerOfTwo(int v) { return v > 0 && (v & (v - 1)) == 0; }

struct CellStats {
  int count = 0;
  float zmin = 0, zmax = 0;
  double zsum = 0, xsum = 0, ysum = 0;
};

CellStats ComputeStats(const DepthImage& depth, const Image<uint8_t>& mask, int x0, int y0,
                       int size) {
  CellStats s;
  s.zmin = 1e9f;
  s.zmax = -1e9f;
  const int x1 = std::min(x0 + size, depth.width), y1 = std::min(y0 + size, depth.height);
  for (int y = std::max(y0, 0); y < y1; ++y) {
    const uint8_t* m = &mask.data[static_cast<size_t>(y) * depth.width];
    const float* z = &depth.data[static_cast<size_t>(y) * depth.width];
    for (int x = std::max(x0, 0); x < x1; ++x) {
      if (!m[x]) continue;
      ++s.count;
      s.zmin = std::min(s.zmin, z[x]);
      s.zmax = std::max(s.zmax, z[x]);
      s.zsum += z[x];
      s.xsum += x;
      s.ysum += y;
    }
  }
  return s;
}

void Recurse(const DepthImage& depth, const Image<uint8_t>& mask, const QuadtreeOptions& o, int x0,
             int y0, int size, ImageGaussians* out) {
  const CellStats s = ComputeStats(depth, mask, x0, y0, size);
  if (s.count == 0) return;
  const int area = size * size;
  const bool spread = s.zmax - s.zmin > o.max_depth_spread_m;
  const bool partial = s.count < area;
  if (size > o.min_cell_px && (spread || partial)) {
    const int half = size / 2;
    Recurse(depth, mask, o, x0, y0, half, out);
    Recurse(depth, mask, o, x0 + half, y0, half, out);
    Recurse(depth, mask, o, x0, y0 + half, half, out);
    Recurse(depth, mask, o, x0 + half, y0 + half, half, out);
    return;
  }
  if (s.count < o.min_valid_fraction * area) return;
  ImageGaussian g;
  g.mean_px = Eigen::Vector2d(s.xsum / s.count, s.ysum / s.count);
  g.sigma_px = o.sigma_scale * size;
  g.depth_m = s.zsum / s.count;
  g.x = x0;
  g.y = y0;
  g.size_px = size;
  g.pixel_count = s.count;
  out->gaussians.push_back(g);
  out->self_overlap += M_PI * g.sigma_px * g.sigma_px;
}

}  // namespace

bool QuadtreeOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { return Invalid(error, std::string("quadtree options: ") + m); };
  if (!IsPowerOfTwo(max_cell_px) || !IsPowerOfTwo(min_cell_px) || min_cell_px > max_cell_px ||
      max_cell_px > 256)
    return fail("min_cell_px <= max_cell_px must be powers of two <= 256");
  if (!(max_depth_spread_m > 0)) return fail("max_depth_spread_m must be positive");
  if (!(min_valid_fraction > 0 && min_valid_fraction <= 1)) return fail("min_valid_fraction must be in (0, 1]");
  if (!(sigma_scale > 0 && sigma_scale < 4)) return fail("sigma_scale must be in (0, 4)");
  return true;
}

void DecomposeDepth(const DepthImage& depth, const HandSegmentation& seg, const QuadtreeOptions& o,
                    ImageGaussians* out) {
  GH_CHECK(out != nullptr, "quadtree output is null");
  std::string error;
  GH_CHECK(o.IsValid(&error), error);
  out->gaussians.clear();
  out->part_probabilities.clear();
  out->self_overlap = 0.0;
  if (!seg.found) return;
  GH_CHECK(seg.mask.width == depth.width && seg.mask.height == depth.height,
           "segmentation mask does not match the depth image");
  const int s = o.max_cell_px;
  const int gx0 = (seg.x_begin / s) * s, gy0 = (seg.y_begin / s) * s;
  for (int y = gy0; y < seg.y_end; y += s)
    for (int x = gx0; x < seg.x_end; x += s) Recurse(depth, seg.mask, o, x, y, s, out);
}

Status AttachPartProbabilities(const PartProbabilityImage& probabilities,
                               const HandSegmentation& seg, ImageGaussians* out) {
  GH_CHECK(out != nullptr, "output is null");
  if (probabilities.width != seg.mask.width || probabilities.height != seg.mask.height ||
      probabilities.data.size() != static_cast<size_t>(probabilities.width) * probabilities.height * kNumParts)
    return Status::Error("part probabilities: image is " + std::to_string(probabilities.width) + "x" +
                         std::to_string(probabilities.height) + " with " +
                         std::to_string(probabilities.data.size()) + " values, expected " +
                         std::to_string(seg.mask.width) + "x" + std::to_string(seg.mask.height) + "x" +
                         std::to_string(kNumParts));
  out->part_probabilities.resize(out->gaussians.size());
  const int w = seg.mask.width, h = seg.mask.height;
  for (size_t i = 0; i < out->gaussians.size(); ++i) {
    const ImageGaussian& g = out->gaussians[i];
    std::array<double, kNumParts> sum{};
    for (int y = std::max(g.y, 0); y < std::min(g.y + g.size_px, h); ++y) {
      for (int x = std::max(g.x, 0); x < std::min(g.x + g.size_px, w); ++x) {
        const size_t p = static_cast<size_t>(y) * w + x;
        if (!seg.mask.data[p]) continue;
        for (int k = 0; k < kNumParts; ++k) sum[k] += probabilities.data[p * kNumParts + k];
      }
    }
    double total = 0;
    for (double v : sum) total += v;
    for (int k = 0; k < kNumParts; ++k)
      out->part_probabilities[i][k] =
          total > 0 ? static_cast<float>(sum[k] / total) : 1.0f / kNumParts;
  }
  return Status::Ok();
}

}  // namespace gausshand
