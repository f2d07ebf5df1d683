#include "gausshand/forest/hand_region.h"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <vector>

namespace gausshand {

bool HandRegionOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) { return Invalid(error, "hand region options: " + m); };
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m && max_depth_m < 100))
    return fail("need 0 < min_depth_m < max_depth_m < 100");
  if (!(band_m > 0 && band_m < 10)) return fail("band_m must be in (0, 10)");
  if (nearest_min_pixels < 1) return fail("nearest_min_pixels must be >= 1");
  if (!(max_radius_m > 0)) return fail("max_radius_m must be > 0");
  if (!(jump_m > 0)) return fail("jump_m must be > 0");
  if (min_region_pixels < 1) return fail("min_region_pixels must be >= 1");
  return true;
}

namespace {

void FinishRegion(HandRegion* region) {
  const Image<uint8_t>& m = region->mask;
  int x0 = m.width, y0 = m.height, x1 = 0, y1 = 0, n = 0;
  for (int y = 0; y < m.height; ++y) {
    const uint8_t* row = &m.data[static_cast<size_t>(y) * m.width];
    for (int x = 0; x < m.width; ++x) {
      if (!row[x]) continue;
      ++n;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x + 1);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y + 1);
    }
  }
  region->num_pixels = n;
  if (n == 0) {
    region->x0 = region->y0 = region->x1 = region->y1 = 0;
  } else {
    region->x0 = x0;
    region->y0 = y0;
    region->x1 = x1;
    region->y1 = y1;
  }
}

// Keeps the 4-connected component of the mask (depth jumps below jump_m) with the most
// pixels in the nearest-surface band [near_lo, near_hi].
void KeepNearestComponent(const DepthImage& depth, float near_lo, float near_hi, float jump_m,
                          HandRegion* region) {
  const int w = depth.width, h = depth.height;
  std::vector<int32_t> component(static_cast<size_t>(w) * h, -1);
  std::vector<int32_t> stack;
  int best = -1, best_near = 0, num = 0;
  for (int start = 0; start < w * h; ++start) {
    if (!region->mask.data[start] || component[start] >= 0) continue;
    int near_count = 0;
    stack.assign(1, start);
    component[start] = num;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const float d = depth.data[i];
      if (d >= near_lo && d <= near_hi) ++near_count;
      const int x = i % w, y = i / w;
      const int nb[4] = {x > 0 ? i - 1 : -1, x + 1 < w ? i + 1 : -1, y > 0 ? i - w : -1, y + 1 < h ? i + w : -1};
      for (int j : nb) {
        if (j < 0 || !region->mask.data[j] || component[j] >= 0) continue;
        if (std::fabs(depth.data[j] - d) >= jump_m) continue;
        component[j] = num;
        stack.push_back(j);
      }
    }
    if (near_count > best_near) {
      best_near = near_count;
      best = num;
    }
    ++num;
  }
  for (int i = 0; i < w * h; ++i)
    if (region->mask.data[i] && component[i] != best) region->mask.data[i] = 0;
}

}  // namespace

Status FindHandRegion(const DepthImage& depth, const Camera& camera,
                      const HandRegionOptions& options, HandRegion* region, const Image<uint8_t>* within) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (depth.empty() || depth.data.size() != static_cast<size_t>(depth.width) * depth.height)
    return Status::Error("hand region: empty or malformed depth image");
  if (depth.width != camera.width || depth.height != camera.height)
    return Status::Error("hand region: depth image is " + std::to_string(depth.width) + "x" +
                         std::to_string(depth.height) + " but camera '" + camera.name + "' is " +
                         std::to_string(camera.width) + "x" + std::to_string(camera.height));
  if (within != nullptr && (within->width != depth.width || within->height != depth.height ||
                            within->data.size() != depth.data.size()))
    return Status::Error("hand region: the restricting mask does not match the depth image");
  *region = HandRegion();
  region->mask = Image<uint8_t>(depth.width, depth.height, 0);
  auto allowed = [&](size_t i) { return within == nullptr || within->data[i] != 0; };

  // Robust nearest depth from a 5 mm histogram.
  constexpr double kBinM = 0.005;
  const int num_bins = static_cast<int>(std::ceil((options.max_depth_m - options.min_depth_m) / kBinM)) + 1;
  std::vector<int> histogram(num_bins, 0);
  const float dmin = static_cast<float>(options.min_depth_m);
  const float dmax = static_cast<float>(options.max_depth_m);
  for (size_t i = 0; i < depth.data.size(); ++i) {
    const float d = depth.data[i];
    if (!(d >= dmin && d <= dmax) || !allowed(i)) continue;
    ++histogram[static_cast<int>((d - dmin) / kBinM)];
  }
  int cumulative = 0, nearest_bin = -1;
  for (int b = 0; b < num_bins; ++b) {
    cumulative += histogram[b];
    if (cumulative >= options.nearest_min_pixels) {
      nearest_bin = b;
      break;
    }
  }
  if (nearest_bin < 0) return Status::Error("hand region: no hand (too few valid depth pixels)");
  const double nearest = options.min_depth_m + nearest_bin * kBinM;
  region->nearest_depth_m = nearest;

  // Centre of the nearest surface: mean 3D point of the pixels within 2 cm of it.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int centre_count = 0;
  const float near_lo = static_cast<float>(nearest - 0.01), near_hi = static_cast<float>(nearest + 0.02);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float d = depth.at(x, y);
      if (d >= near_lo && d <= near_hi && d >= dmin && allowed(static_cast<size_t>(y) * depth.width + x)) {
        centre += camera.Unproject(x, y, d);
        ++centre_count;
      }
    }
  if (centre_count == 0) return Status::Error("hand region: no hand (no nearest surface)");
  centre /= centre_count;

  const float lo = static_cast<float>(std::max(options.min_depth_m, nearest - 0.02));
  const float hi = static_cast<float>(std::min(options.max_depth_m, nearest + options.band_m));
  const double r2 = options.max_radius_m * options.max_radius_m;
  const double inv_fx = 1.0 / camera.fx, inv_fy = 1.0 / camera.fy;
  for (int y = 0; y < depth.height; ++y) {
    const float* row = &depth.data[static_cast<size_t>(y) * depth.width];
    uint8_t* mrow = &region->mask.data[static_cast<size_t>(y) * depth.width];
    const double ry = (y - camera.cy) * inv_fy;
    for (int x = 0; x < depth.width; ++x) {
      const float d = row[x];
      if (!(d >= lo && d <= hi) || !allowed(static_cast<size_t>(y) * depth.width + x)) continue;
      const double px = (x - camera.cx) * inv_fx * d - centre.x();
      const double py = ry * d - centre.y();
      const double pz = d - centre.z();
      if (px * px + py * py + pz * pz <= r2) mrow[x] = 1;
    }
  }
  if (options.connected) KeepNearestComponent(depth, near_lo, near_hi, static_cast<float>(options.jump_m), region);
  FinishRegion(region);
  if (region->num_pixels < options.min_region_pixels) {
    std::fill(region->mask.data.begin(), region->mask.data.end(), 0);
    FinishRegion(region);
    return Status::Error("hand region: no hand (only " + std::to_string(region->num_pixels) +
                         " pixels in the depth band)");
  }
  return Status::Ok();
}

Status HandRegionFromMask(const DepthImage& depth, const Image<uint8_t>& mask, HandRegion* region) {
  if (depth.empty() || depth.width != mask.width || depth.height != mask.height ||
      mask.data.size() != depth.data.size())
    return Status::Error("hand region: mask size does not match the depth image");
  *region = HandRegion();
  region->mask = Image<uint8_t>(depth.width, depth.height, 0);
  double nearest = 1e9;
  for (size_t i = 0; i < depth.data.size(); ++i) {
    const float d = depth.data[i];
    if (mask.data[i] && d > 0 && std::isfinite(d)) {
      region->mask.data[i] = 1;
      nearest = std::min(nearest, static_cast<double>(d));
    }
  }
  FinishRegion(region);
  region->nearest_depth_m = region->num_pixels > 0 ? nearest : 0.0;
  return Status::Ok();
}

}  // namespace gausshand
