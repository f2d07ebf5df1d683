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

}  // namespace

namespace {

// SetRegionBox for a mask whose pixels all lie in [x0, x1) x [y0, y1).
void SetRegionBoxWithin(int x0, int y0, int x1, int y1, ColorRegion* r) {
  const int w = r->mask.width;
  r->x_begin = w;
  r->y_begin = r->mask.height;
  r->x_end = r->y_end = 0;
  r->pixel_count = 0;
  for (int y = y0; y < y1; ++y) {
    const uint8_t* row = &r->mask.data[static_cast<size_t>(y) * w];
    int count = 0;
    for (int x = x0; x < x1; ++x) count += row[x];
    if (count == 0) continue;
    r->pixel_count += count;
    int first = x0, last = x1 - 1;
    while (!row[first]) ++first;
    while (!row[last]) --last;
    r->x_begin = std::min(r->x_begin, first);
    r->x_end = std::max(r->x_end, last + 1);
    r->y_begin = std::min(r->y_begin, y);
    r->y_end = y + 1;
  }
  if (r->pixel_count == 0) r->x_begin = r->y_begin = 0;
}

}  // namespace

void SetRegionBox(ColorRegion* r) {
  GH_CHECK(r != nullptr, "region is null");
  SetRegionBoxWithin(0, 0, r->mask.width, r->mask.height, r);
}

namespace {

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

Status RegionProjector::Project(const DepthImage& depth, const Image<uint8_t>& hand_mask,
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
  // The hand's box in the depth image and its farthest depth; a row is looked at from its
  // first to its last mask pixel only.
  int x0 = w, y0 = h, x1 = 0, y1 = 0;
  float far_z = 0.0f;
  for (int y = 0; y < h; ++y) {
    const uint8_t* m = &hand_mask.data[static_cast<size_t>(y) * w];
    const float* z = &depth.data[static_cast<size_t>(y) * w];
    const uint8_t* first = std::find_if(m, m + w, [](uint8_t v) { return v != 0; });
    if (first == m + w) continue;
    int last = w - 1;
    while (!m[last]) --last;
    for (int x = static_cast<int>(first - m); x <= last; ++x)
      if (m[x] && z[x] > 0) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x + 1);
        y1 = y + 1;
        far_z = std::max(far_z, z[x]);
      }
  }
  if (x1 <= x0) {
    SetRegionBox(out);
    return Status::Ok();
  }
  const int grow_x = (x1 - x0) / 2, grow_y = (y1 - y0) / 2;
  x0 = std::max(0, x0 - grow_x);
  y0 = std::max(0, y0 - grow_y);
  x1 = std::min(w, x1 + grow_x);
  y1 = std::min(h, y1 + grow_y);
  const float max_occluder_z = far_z + 0.1f;

  // Region of interest in the view: the box of the hand's splats, grown by the closing and
  // the margin; the z-buffers and filters cover only it.
  const Eigen::Isometry3d color_from_depth = CameraFromDepth(depth_camera, color_camera);
  const double f_ratio = 0.5 * (color_camera.fx + color_camera.fy) / (0.5 * (depth_camera.fx + depth_camera.fy));
  // p_colour = R (z ray(x, y)) + t with ray(x, y) = ((x - cx) / fx, (y - cy) / fy, 1), so
  // R ray = row_start(y) + x * x_step: one multiply-add per coordinate and pixel.
  const Eigen::Matrix3d R = color_from_depth.linear();
  const Eigen::Vector3d t = color_from_depth.translation();
  const Eigen::Vector3d x_step = R.col(0) / depth_camera.fx;
  Eigen::Vector3d row_start;  // R ray(0, y) without x's part, set per row
  auto splat_of = [&](int x, float z, bool hand, Splat* s) {
    const Eigen::Vector3d ray = row_start + x_step * (x - depth_camera.cx);
    const Eigen::Vector3d p = z * ray + t;
    if (p.z() < 0.01) return false;
    const double inv_z = 1.0 / p.z();
    const Eigen::Vector2d uv(color_camera.fx * p.x() * inv_z + color_camera.cx, color_camera.fy * p.y() * inv_z + color_camera.cy);
    const double half = 0.5 * options.splat_scale * f_ratio * z / p.z();
    s->u0 = std::max(0, static_cast<int>(std::ceil(uv.x() - half)));
    s->u1 = std::min(cw - 1, static_cast<int>(std::floor(uv.x() + half)));
    s->v0 = std::max(0, static_cast<int>(std::ceil(uv.y() - half)));
    s->v1 = std::min(ch - 1, static_cast<int>(std::floor(uv.y() + half)));
    s->z = static_cast<float>(p.z());
    s->hand = hand;
    return s->u0 <= s->u1 && s->v0 <= s->v1;
  };
  int ru0 = cw, rv0 = ch, ru1 = -1, rv1 = -1;
  splats_.clear();
  Splat s;
  for (int y = y0; y < y1; ++y) {
    const uint8_t* m = &hand_mask.data[static_cast<size_t>(y) * w];
    const float* zs = &depth.data[static_cast<size_t>(y) * w];
    row_start = R.col(2) + R.col(1) * ((y - depth_camera.cy) / depth_camera.fy);
    for (int x = x0; x < x1; ++x) {
      const float z = zs[x];
      const bool hand = m[x] != 0;
      if (!(z > 0) || (!hand && z > max_occluder_z) || !splat_of(x, z, hand, &s)) continue;
      splats_.push_back(s);
      if (!hand) continue;
      ru0 = std::min(ru0, s.u0);
      ru1 = std::max(ru1, s.u1);
      rv0 = std::min(rv0, s.v0);
      rv1 = std::max(rv1, s.v1);
    }
  }
  if (ru1 < ru0) {
    SetRegionBox(out);
    return Status::Ok();
  }
  const int grow = 2 * options.close_px + options.margin_px + 1;  // the filters never reach its edge
  ru0 = std::max(0, ru0 - grow);
  rv0 = std::max(0, rv0 - grow);
  ru1 = std::min(cw - 1, ru1 + grow);
  rv1 = std::min(ch - 1, rv1 + grow);
  const int rw = ru1 - ru0 + 1, rh = rv1 - rv0 + 1;
  constexpr float kFar = std::numeric_limits<float>::infinity();
  hand_z_.assign(static_cast<size_t>(rw) * rh, kFar);
  other_z_.assign(hand_z_.size(), kFar);
  for (const Splat& p : splats_) {
    std::vector<float>& zbuf = p.hand ? hand_z_ : other_z_;
    for (int v = std::max(p.v0, rv0); v <= std::min(p.v1, rv1); ++v)
      for (int u = std::max(p.u0, ru0); u <= std::min(p.u1, ru1); ++u) {
        float& cell = zbuf[static_cast<size_t>(v - rv0) * rw + (u - ru0)];
        cell = std::min(cell, p.z);
      }
  }
  const float margin = static_cast<float>(options.occlusion_margin_m);
  crop_.width = rw;
  crop_.height = rh;
  crop_.data.resize(hand_z_.size());
  for (size_t i = 0; i < hand_z_.size(); ++i) crop_.data[i] = hand_z_[i] < kFar && !(other_z_[i] < hand_z_[i] - margin);
  if (options.close_px > 0) {
    image_internal::FilterMask(crop_, options.close_px, true, &scratch_, &filtered_);
    image_internal::FilterMask(filtered_, options.close_px, false, &scratch_, &crop_);
  }
  if (options.margin_px > 0) {
    image_internal::FilterMask(crop_, options.margin_px, true, &scratch_, &filtered_);
    std::swap(crop_, filtered_);
  }
  for (int v = 0; v < rh; ++v)
    std::copy(&crop_.data[static_cast<size_t>(v) * rw], &crop_.data[static_cast<size_t>(v) * rw] + rw,
              &out->mask.data[static_cast<size_t>(v + rv0) * cw + ru0]);
  SetRegionBoxWithin(ru0, rv0, ru1 + 1, rv1 + 1, out);
  return Status::Ok();
}

Status ProjectDepthRegionToView(const DepthImage& depth, const Image<uint8_t>& hand_mask,
                                const Camera& depth_camera, const Camera& color_camera,
                                const RegionProjectionOptions& options, ColorRegion* out) {
  RegionProjector projector;
  return projector.Project(depth, hand_mask, depth_camera, color_camera, options, out);
}

Status SkinRegionFinder::Find(const ColorImage& image, const SkinModel& skin, const SkinRegionOptions& options,
                              ColorRegion* out, Image<float>* probability, const PixelWindow* window) {
  GH_CHECK(out != nullptr, "region output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (image.empty() || image.data.size() != static_cast<size_t>(image.width) * image.height)
    return Status::Error("skin region: empty or inconsistent colour image (" + SizeText(image.width, image.height) + ")");
  const int w = image.width, h = image.height;
  out->mask.width = w;
  out->mask.height = h;
  out->mask.data.assign(static_cast<size_t>(w) * h, 0);
  if (probability != nullptr) skin.ProbabilityImage(image, probability);
  // The region's pixels (window) and the pixels looked at (scan: the window grown by the
  // dilation, whose skin pixels can reach into it).
  int wx0 = 0, wy0 = 0, wx1 = w, wy1 = h;
  if (window != nullptr) {
    wx0 = std::max(0, window->x_begin);
    wy0 = std::max(0, window->y_begin);
    wx1 = std::min(w, window->x_end);
    wy1 = std::min(h, window->y_end);
  }
  if (wx1 <= wx0 || wy1 <= wy0) {
    SetRegionBox(out);
    return Status::Ok();
  }
  const int margin = options.margin_px;
  const int sx0 = std::max(0, wx0 - margin), sy0 = std::max(0, wy0 - margin);
  const int sx1 = std::min(w, wx1 + margin), sy1 = std::min(h, wy1 + margin);
  const int sw = sx1 - sx0, sh = sy1 - sy0;
  // Skin pixels: table level >= the threshold's level (the same test as
  // SkinProbability(c) >= threshold), found as runs of a row.
  const int level = skin.LevelOf(static_cast<float>(options.threshold));
  runs_.clear();
  row_runs_.assign(sh + 1, 0);
  for (int y = 0; y < sh; ++y) {
    row_runs_[y] = static_cast<int>(runs_.size());
    const size_t row = static_cast<size_t>(y + sy0) * w + sx0;
    int x = 0;
    auto is_skin = [&](int i) {
      return probability != nullptr ? probability->data[row + i] >= static_cast<float>(options.threshold)
                                    : skin.SkinLevel(image.data[row + i]) >= level;
    };
    while (x < sw) {
      while (x < sw && !is_skin(x)) ++x;
      if (x == sw) break;
      const int begin = x;
      while (x < sw && is_skin(x)) ++x;
      runs_.push_back({y, begin, x, static_cast<int>(runs_.size())});
    }
  }
  row_runs_[sh] = static_cast<int>(runs_.size());
  // 4-connected components: runs of neighbouring rows that overlap are joined (union-find,
  // the smaller index the root, so a component's root is its first run in raster order and
  // components are numbered in the order of their first pixel).
  auto root = [&](int i) {
    while (runs_[i].parent != i) i = runs_[i].parent = runs_[runs_[i].parent].parent;
    return i;
  };
  for (int y = 1; y < sh; ++y) {
    int a = row_runs_[y - 1];
    const int a_end = row_runs_[y];
    for (int b = row_runs_[y]; b < row_runs_[y + 1]; ++b) {
      while (a < a_end && runs_[a].x1 <= runs_[b].x0) ++a;
      for (int k = a; k < a_end && runs_[k].x0 < runs_[b].x1; ++k) {
        const int ra = root(k), rb = root(b);
        if (ra != rb) runs_[std::max(ra, rb)].parent = std::min(ra, rb);
      }
    }
  }
  // Every parent is a smaller index: in index order each run's parent's parent is its root.
  const int num_runs = static_cast<int>(runs_.size());
  sizes_.assign(num_runs, 0);
  for (Run& r : runs_) {
    r.parent = runs_[r.parent].parent;
    sizes_[r.parent] += r.x1 - r.x0;
  }
  order_.clear();
  for (int i = 0; i < num_runs; ++i)
    if (runs_[i].parent == i) order_.push_back(i);
  std::sort(order_.begin(), order_.end(),
            [&](int a, int b) { return sizes_[a] > sizes_[b] || (sizes_[a] == sizes_[b] && a < b); });
  keep_.assign(num_runs, 0);
  bool any = false;
  for (size_t k = 0; k < order_.size() && static_cast<int>(k) < options.max_components; ++k)
    if (sizes_[order_[k]] >= options.min_component_pixels) {
      keep_[order_[k]] = 1;
      any = true;
    }
  if (!any) {
    SetRegionBox(out);
    return Status::Ok();
  }
  // The kept runs' box grown by the dilation (in the scan box) is all the filter needs: a
  // dilation of zeros is zero.
  int kx0 = sw, ky0 = sh, kx1 = 0, ky1 = 0;
  for (const Run& r : runs_) {
    if (!keep_[r.parent]) continue;
    kx0 = std::min(kx0, r.x0);
    kx1 = std::max(kx1, r.x1);
    ky0 = std::min(ky0, r.y);
    ky1 = std::max(ky1, r.y + 1);
  }
  kx0 = std::max(0, kx0 - margin);
  ky0 = std::max(0, ky0 - margin);
  kx1 = std::min(sw, kx1 + margin);
  ky1 = std::min(sh, ky1 + margin);
  const int kw = kx1 - kx0, kh = ky1 - ky0;
  kept_.width = kw;
  kept_.height = kh;
  kept_.data.assign(static_cast<size_t>(kw) * kh, 0);
  for (const Run& r : runs_) {
    if (!keep_[r.parent]) continue;
    std::fill_n(&kept_.data[static_cast<size_t>(r.y - ky0) * kw + (r.x0 - kx0)], r.x1 - r.x0, uint8_t{1});
  }
  const Image<uint8_t>* region = &kept_;
  if (margin > 0) {
    image_internal::FilterMask(kept_, margin, true, &scratch_, &dilated_);
    region = &dilated_;
  }
  // Back into the view, cut to the window.
  const int ox0 = std::max(wx0, sx0 + kx0), oy0 = std::max(wy0, sy0 + ky0);
  const int ox1 = std::min(wx1, sx0 + kx1), oy1 = std::min(wy1, sy0 + ky1);
  for (int y = oy0; y < oy1; ++y)
    std::copy_n(&region->data[static_cast<size_t>(y - sy0 - ky0) * kw + (ox0 - sx0 - kx0)], std::max(0, ox1 - ox0),
                &out->mask.data[static_cast<size_t>(y) * w + ox0]);
  SetRegionBoxWithin(ox0, oy0, ox1, oy1, out);
  return Status::Ok();
}

Status FindSkinRegion(const ColorImage& image, const SkinModel& skin, const SkinRegionOptions& options,
                      ColorRegion* out, Image<float>* probability) {
  SkinRegionFinder finder;
  return finder.Find(image, skin, options, out, probability);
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
