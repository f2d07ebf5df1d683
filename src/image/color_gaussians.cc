#include "gausshand/image/color_gaussians.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "image/mask_filter.h"

namespace gausshand {
namespace {

bool IsPowerOfTwo(int v) { return v > 0 && (v & (v - 1)) == 0; }

constexpr int kSums = 10;  // count, x, y, r, g, b, rr, gg, bb, skin
constexpr float kInv255 = 1.0f / 255.0f;

// Bounding box and pixel count of a mask.
void SetBox(ColorRegion* r) {
  r->x_begin = r->mask.width;
  r->y_begin = r->mask.height;
  r->x_end = r->y_end = 0;
  r->pixel_count = 0;
  for (int y = 0; y < r->mask.height; ++y) {
    const uint8_t* row = &r->mask.data[static_cast<size_t>(y) * r->mask.width];
    for (int x = 0; x < r->mask.width; ++x) {
      if (!row[x]) continue;
      ++r->pixel_count;
      r->x_begin = std::min(r->x_begin, x);
      r->x_end = std::max(r->x_end, x + 1);
      r->y_begin = std::min(r->y_begin, y);
      r->y_end = std::max(r->y_end, y + 1);
    }
  }
  if (r->pixel_count == 0) r->x_begin = r->y_begin = 0;
}

// Closing by `close_px`, then dilation by `margin_px`, of region->mask; box recomputed.
void CloseAndDilate(int close_px, int margin_px, ColorRegion* region) {
  std::vector<uint8_t> scratch;
  Image<uint8_t> tmp;
  if (close_px > 0) {
    image_internal::FilterMask(region->mask, close_px, true, &scratch, &tmp);
    image_internal::FilterMask(tmp, close_px, false, &scratch, &region->mask);
  }
  if (margin_px > 0) {
    image_internal::FilterMask(region->mask, margin_px, true, &scratch, &tmp);
    std::swap(tmp, region->mask);
  }
  SetBox(region);
}

struct TreeContext {
  const float* sums;
  int cells_x;  // min cells per grid row
  int min_cell;
  const ColorQuadtreeOptions* options;
  int gx0, gy0;  // grid origin, pixels
  ColorImageGaussians* out;
};

// Cell of side `size` pixels at min-cell coordinates (cx, cy).
void Recurse(const TreeContext& t, int cx, int cy, int size) {
  const int n = size / t.min_cell;
  double s[kSums] = {};
  for (int j = 0; j < n; ++j) {
    const float* row = t.sums + (static_cast<size_t>(cy + j) * t.cells_x + cx) * kSums;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < kSums; ++k) s[k] += row[i * kSums + k];
  }
  const double count = s[0];
  if (count == 0) return;
  const ColorQuadtreeOptions& o = *t.options;
  const double area = static_cast<double>(size) * size;
  if (size > o.min_cell_px) {
    double variance = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double mean = s[3 + c] / count;
      variance += std::max(0.0, s[6 + c] / count - mean * mean);
    }
    if (count < area || variance > o.max_color_spread * o.max_color_spread) {
      const int half = size / 2, step = half / t.min_cell;
      Recurse(t, cx, cy, half);
      Recurse(t, cx + step, cy, half);
      Recurse(t, cx, cy + step, half);
      Recurse(t, cx + step, cy + step, half);
      return;
    }
  }
  if (count < o.min_valid_fraction * area) return;
  ColorImageGaussian g;
  g.mean_px = Eigen::Vector2d(s[1] / count, s[2] / count);
  g.sigma_px = o.sigma_scale * size;
  g.color = Eigen::Vector3d(s[3], s[4], s[5]) / count;
  g.skin = s[9] / count;
  g.x = t.gx0 + cx * t.min_cell;
  g.y = t.gy0 + cy * t.min_cell;
  g.size_px = size;
  g.pixel_count = static_cast<int>(count);
  t.out->gaussians.push_back(g);
  t.out->self_overlap += M_PI * g.sigma_px * g.sigma_px;
}

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

bool RegionProjectionOptions::IsValid(std::string* error) const {
  if (!(occlusion_margin_m >= 0 && occlusion_margin_m < 1))
    return Invalid(error, "region projection options: occlusion_margin_m must be in [0, 1)");
  if (!(splat_scale >= 0.5 && splat_scale <= 8))
    return Invalid(error, "region projection options: splat_scale must be in [0.5, 8]");
  if (close_px < 0 || close_px > 32 || margin_px < 0 || margin_px > 64)
    return Invalid(error, "region projection options: close_px must be in [0, 32], margin_px in [0, 64]");
  return true;
}

bool SkinRegionOptions::IsValid(std::string* error) const {
  if (!(threshold > 0 && threshold <= 1)) return Invalid(error, "skin region options: threshold must be in (0, 1]");
  if (max_components < 1) return Invalid(error, "skin region options: max_components must be >= 1");
  if (min_component_pixels < 1) return Invalid(error, "skin region options: min_component_pixels must be >= 1");
  if (margin_px < 0 || margin_px > 64) return Invalid(error, "skin region options: margin_px must be in [0, 64]");
  return true;
}

bool ColorQuadtreeOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { return Invalid(error, std::string("colour quadtree options: ") + m); };
  if (!IsPowerOfTwo(max_cell_px) || !IsPowerOfTwo(min_cell_px) || min_cell_px > max_cell_px || max_cell_px > 256)
    return fail("min_cell_px <= max_cell_px must be powers of two <= 256");
  if (!(max_color_spread > 0)) return fail("max_color_spread must be positive");
  if (!(min_valid_fraction > 0 && min_valid_fraction <= 1)) return fail("min_valid_fraction must be in (0, 1]");
  if (!(sigma_scale > 0 && sigma_scale < 4)) return fail("sigma_scale must be in (0, 4)");
  return true;
}

Status ProjectDepthRegionToView(const DepthImage& depth, const Image<uint8_t>& hand_mask,
                                const Camera& depth_camera, const Camera& color_camera,
                                const RegionProjectionOptions& options, ColorRegion* out) {
  GH_CHECK(out != nullptr, "region output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (!depth_camera.IsValid(&error)) return Status::Error("region projection: " + error);
  if (!color_camera.IsValid(&error)) return Status::Error("region projection: " + error);
  const int w = depth_camera.width, h = depth_camera.height;
  if (depth.width != w || depth.height != h || depth.data.size() != static_cast<size_t>(w) * h)
    return Status::Error("region projection: depth image is " + SizeText(depth.width, depth.height) +
                         ", camera " + depth_camera.name + " " + SizeText(w, h));
  if (hand_mask.width != w || hand_mask.height != h || hand_mask.data.size() != depth.data.size())
    return Status::Error("region projection: hand mask is " + SizeText(hand_mask.width, hand_mask.height) +
                         ", depth image " + SizeText(w, h));
  const int cw = color_camera.width, ch = color_camera.height;
  out->mask.width = cw;
  out->mask.height = ch;
  out->mask.data.assign(static_cast<size_t>(cw) * ch, 0);
  // The hand's box in the depth image, grown by half its size on each side: the depth
  // pixels that may hide the hand from a view beside the depth camera.
  int x0 = w, y0 = h, x1 = 0, y1 = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (hand_mask.at(x, y) && depth.at(x, y) > 0) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x + 1);
        y1 = std::max(y1, y + 1);
      }
  if (x1 <= x0) {
    SetBox(out);
    return Status::Ok();
  }
  const int grow_x = (x1 - x0) / 2, grow_y = (y1 - y0) / 2;
  x0 = std::max(0, x0 - grow_x);
  y0 = std::max(0, y0 - grow_y);
  x1 = std::min(w, x1 + grow_x);
  y1 = std::min(h, y1 + grow_y);

  constexpr float kFar = std::numeric_limits<float>::infinity();
  std::vector<float> hand_z(out->mask.data.size(), kFar), other_z(out->mask.data.size(), kFar);
  const Eigen::Isometry3d color_from_depth = CameraFromDepth(depth_camera, color_camera);
  const double f_ratio = 0.5 * (color_camera.fx + color_camera.fy) / (0.5 * (depth_camera.fx + depth_camera.fy));
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const float z = depth.at(x, y);
      if (!(z > 0)) continue;
      const Eigen::Vector3d p = color_from_depth * depth_camera.Unproject(x, y, z);
      if (p.z() < 0.01) continue;
      const Eigen::Vector2d uv = color_camera.Project(p);
      const double half = 0.5 * options.splat_scale * f_ratio * z / p.z();
      const int u0 = std::max(0, static_cast<int>(std::ceil(uv.x() - half)));
      const int u1 = std::min(cw - 1, static_cast<int>(std::floor(uv.x() + half)));
      const int v0 = std::max(0, static_cast<int>(std::ceil(uv.y() - half)));
      const int v1 = std::min(ch - 1, static_cast<int>(std::floor(uv.y() + half)));
      std::vector<float>& zbuf = hand_mask.at(x, y) ? hand_z : other_z;
      const float zc = static_cast<float>(p.z());
      for (int v = v0; v <= v1; ++v)
        for (int u = u0; u <= u1; ++u) {
          float& cell = zbuf[static_cast<size_t>(v) * cw + u];
          cell = std::min(cell, zc);
        }
    }
  const float margin = static_cast<float>(options.occlusion_margin_m);
  for (size_t i = 0; i < hand_z.size(); ++i)
    out->mask.data[i] = hand_z[i] < kFar && !(other_z[i] < hand_z[i] - margin);
  CloseAndDilate(options.close_px, options.margin_px, out);
  return Status::Ok();
}

Status FindSkinRegion(const ColorImage& image, const SkinModel& skin, const SkinRegionOptions& options,
                      ColorRegion* out, Image<float>* probability) {
  GH_CHECK(out != nullptr, "region output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (image.empty() || image.data.size() != static_cast<size_t>(image.width) * image.height)
    return Status::Error("skin region: empty or inconsistent colour image (" + SizeText(image.width, image.height) + ")");
  Image<float> local;
  Image<float>* p = probability != nullptr ? probability : &local;
  skin.ProbabilityImage(image, p);
  const int w = image.width, h = image.height;
  const float threshold = static_cast<float>(options.threshold);
  // 4-connected components of the skin pixels (flood fill with an explicit stack).
  std::vector<int> label(p->data.size(), -1), stack, sizes;
  for (size_t start = 0; start < p->data.size(); ++start) {
    if (label[start] >= 0 || p->data[start] < threshold) continue;
    const int id = static_cast<int>(sizes.size());
    sizes.push_back(0);
    label[start] = id;
    stack.push_back(static_cast<int>(start));
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      ++sizes[id];
      const int x = i % w, y = i / w;
      const int neighbours[4] = {x > 0 ? i - 1 : -1, x + 1 < w ? i + 1 : -1, y > 0 ? i - w : -1, y + 1 < h ? i + w : -1};
      for (int n : neighbours)
        if (n >= 0 && label[n] < 0 && p->data[n] >= threshold) {
          label[n] = id;
          stack.push_back(n);
        }
    }
  }
  std::vector<int> order(sizes.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return sizes[a] > sizes[b] || (sizes[a] == sizes[b] && a < b); });
  std::vector<uint8_t> keep(sizes.size(), 0);
  for (size_t k = 0; k < order.size() && static_cast<int>(k) < options.max_components; ++k)
    if (sizes[order[k]] >= options.min_component_pixels) keep[order[k]] = 1;
  out->mask.width = w;
  out->mask.height = h;
  out->mask.data.resize(label.size());
  for (size_t i = 0; i < label.size(); ++i) out->mask.data[i] = label[i] >= 0 && keep[label[i]];
  CloseAndDilate(0, options.margin_px, out);
  return Status::Ok();
}

Status ColorDecomposer::Decompose(const ColorImage& image, const ColorRegion& region, const SkinModel& skin,
                                  const ColorQuadtreeOptions& options, ColorImageGaussians* out) {
  GH_CHECK(out != nullptr, "colour Gaussians output is null");
  out->gaussians.clear();
  out->self_overlap = 0.0;
  out->width = image.width;
  out->height = image.height;
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (image.empty() || image.data.size() != static_cast<size_t>(image.width) * image.height)
    return Status::Error("colour quadtree: empty or inconsistent colour image (" + SizeText(image.width, image.height) + ")");
  if (region.mask.width != image.width || region.mask.height != image.height ||
      region.mask.data.size() != image.data.size())
    return Status::Error("colour quadtree: region mask is " + SizeText(region.mask.width, region.mask.height) +
                         ", image " + SizeText(image.width, image.height));
  const int x_begin = std::max(0, region.x_begin), y_begin = std::max(0, region.y_begin);
  const int x_end = std::min(image.width, region.x_end), y_end = std::min(image.height, region.y_end);
  if (region.pixel_count <= 0 || x_end <= x_begin || y_end <= y_begin) return Status::Ok();
  const int root = options.max_cell_px, m = options.min_cell_px;
  const int gx0 = (x_begin / root) * root, gy0 = (y_begin / root) * root;
  const int gx1 = ((x_end + root - 1) / root) * root, gy1 = ((y_end + root - 1) / root) * root;
  const int cells_x = (gx1 - gx0) / m, cells_y = (gy1 - gy0) / m;
  sums_.assign(static_cast<size_t>(cells_x) * cells_y * kSums, 0.0f);
  for (int y = y_begin; y < y_end; ++y) {
    const size_t row = static_cast<size_t>(y) * image.width;
    float* cell_row = &sums_[static_cast<size_t>((y - gy0) / m) * cells_x * kSums];
    for (int x = x_begin; x < x_end; ++x) {
      if (!region.mask.data[row + x]) continue;
      const Rgb c = image.data[row + x];
      const float r = c.r * kInv255, g = c.g * kInv255, b = c.b * kInv255;
      float* s = cell_row + static_cast<size_t>((x - gx0) / m) * kSums;
      s[0] += 1.0f;
      s[1] += static_cast<float>(x);
      s[2] += static_cast<float>(y);
      s[3] += r;
      s[4] += g;
      s[5] += b;
      s[6] += r * r;
      s[7] += g * g;
      s[8] += b * b;
      s[9] += skin.SkinProbability(c);
    }
  }
  TreeContext t{sums_.data(), cells_x, m, &options, gx0, gy0, out};
  const int step = root / m;
  for (int cy = 0; cy < cells_y; cy += step)
    for (int cx = 0; cx < cells_x; cx += step) Recurse(t, cx, cy, root);
  return Status::Ok();
}

Status DecomposeColor(const ColorImage& image, const ColorRegion& region, const SkinModel& skin,
                      const ColorQuadtreeOptions& options, ColorImageGaussians* out) {
  ColorDecomposer decomposer;
  return decomposer.Decompose(image, region, skin, options, out);
}

}  // namespace gausshand
