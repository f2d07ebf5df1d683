#include "gausshand/image/plane_removal.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "gausshand/core/status.h"

namespace gausshand {
namespace {

// splitmix64: a small deterministic generator (the same trials on every machine).
struct Random {
  uint64_t state;
  uint64_t Next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  size_t Below(size_t n) { return static_cast<size_t>(Next() % n); }
};

struct Sample {
  Eigen::Vector3d point;
  Eigen::Vector3d ray;  // unit viewing direction
  double area_m2;       // area the sample stands for, facing the camera
};

// Area of the samples within `inlier_m` of the plane (n, d), each divided by the cosine
// between the plane's normal and its ray (a surface seen obliquely covers more metres).
double InlierArea(const std::vector<Sample>& samples, const std::vector<size_t>& pool, size_t step,
                  const Eigen::Vector3d& n, double d, double inlier_m) {
  double area = 0.0;
  for (size_t k = 0; k < pool.size(); k += step) {
    const Sample& s = samples[pool[k]];
    if (std::abs(n.dot(s.point) + d) > inlier_m) continue;
    area += s.area_m2 / std::max(0.2, std::abs(n.dot(s.ray)));
  }
  return area * static_cast<double>(step);
}

// Depth samples on a grid of sample_stride pixels (at 320 px width), in the depth range.
std::vector<Sample> SampleDepth(const Camera& camera, const PlaneRemovalOptions& options, const DepthImage& depth) {
  const int stride = std::max(1, options.sample_stride * depth.width / 320);
  const double pixel_area = static_cast<double>(stride) * stride / (camera.fx * camera.fy);
  std::vector<Sample> samples;
  for (int y = stride / 2; y < depth.height; y += stride)
    for (int x = stride / 2; x < depth.width; x += stride) {
      const double z = depth.at(x, y);
      if (!(z >= options.min_depth_m && z <= options.max_depth_m)) continue;
      const Eigen::Vector3d p = camera.Unproject(x, y, z);
      samples.push_back({p, p.normalized(), pixel_area * z * z});
    }

  return samples;
}

// Up to max_planes planes by RANSAC on the samples not yet explained (trials scored on every
// 3rd sample), each above min_area_m2, refitted to its inliers by least squares. This and
// DropSmallRegions are always inlined: as calls, RemoveLargePlanes takes 3.6 % more
// instructions (callgrind, BM_PlaneRemoval_WallTableObjects), inlined 1.7 %.
[[gnu::always_inline]] inline std::vector<RemovedPlane> FindPlanes(const std::vector<Sample>& samples, const PlaneRemovalOptions& options) {
  std::vector<RemovedPlane> planes;
  std::vector<char> used(samples.size(), 0);
  Random rng{options.seed};
  std::vector<size_t> pool;
  for (int k = 0; k < options.max_planes; ++k) {
    pool.clear();
    for (size_t i = 0; i < samples.size(); ++i)
      if (!used[i]) pool.push_back(i);
    if (pool.size() < 3) break;
    double best_area = 0.0;
    Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
    double best_d = 0.0;
    for (int it = 0; it < options.iterations; ++it) {
      const Sample& a = samples[pool[rng.Below(pool.size())]];
      const Sample& b = samples[pool[rng.Below(pool.size())]];
      const Sample& c = samples[pool[rng.Below(pool.size())]];
      Eigen::Vector3d n = (b.point - a.point).cross(c.point - a.point);
      const double norm = n.norm();
      // Three samples closer than a few centimetres, or on a line, give no plane.
      if (!(norm > 1e-4)) continue;
      n /= norm;
      const double d = -n.dot(a.point);
      // Trials are scored on every 3rd sample; the chosen plane on all of them.
      const double area = InlierArea(samples, pool, 3, n, d, options.inlier_m);
      if (area > best_area) {
        best_area = area;
        best_n = n;
        best_d = d;
      }
    }
    if (!(best_area > 0.0) ||
        !(InlierArea(samples, pool, 1, best_n, best_d, options.inlier_m) >= options.min_area_m2))
      break;
    // Least-squares refit to the inliers: the normal is the covariance's smallest
    // eigenvector.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int count = 0;
    for (size_t i = 0; i < samples.size(); ++i)
      if (!used[i] && std::abs(best_n.dot(samples[i].point) + best_d) <= options.inlier_m) {
        mean += samples[i].point;
        ++count;
      }
    if (count >= 3) {
      mean /= count;
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (size_t i = 0; i < samples.size(); ++i)
        if (!used[i] && std::abs(best_n.dot(samples[i].point) + best_d) <= options.inlier_m) {
          const Eigen::Vector3d q = samples[i].point - mean;
          cov += q * q.transpose();
        }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      Eigen::Vector3d n = eig.eigenvectors().col(0);
      if (n.dot(best_n) < 0) n = -n;
      if (n.allFinite() && n.norm() > 0.5) {
        best_n = n.normalized();
        best_d = -best_n.dot(mean);
      }
    }
    RemovedPlane plane;
    plane.normal = best_n;
    plane.offset_m = best_d;
    plane.area_m2 = InlierArea(samples, pool, 1, best_n, best_d, options.inlier_m);
    for (size_t i = 0; i < samples.size(); ++i)
      if (std::abs(best_n.dot(samples[i].point) + best_d) <= options.inlier_m) used[i] = 1;
    planes.push_back(plane);
  }
  return planes;
}

constexpr uint8_t kHole = 255;  // label of a pixel without depth (max_planes <= 250)

// Clears from `on` its connected regions whose pixels on a plane cover less than
// min_region_m2.
[[gnu::always_inline]] inline void DropSmallRegions(const Camera& camera, const PlaneRemovalOptions& options, const DepthImage& depth,
                      const std::vector<RemovedPlane>& planes, const std::vector<uint8_t>& label,
                      std::vector<uint8_t>* on_mask) {
  const int w = depth.width, h = depth.height, np = static_cast<int>(planes.size());
  std::vector<uint8_t>& on = *on_mask;
  // A plane is infinite, other objects are not: where it passes through one (a torso's
  // front face through the head before it) it meets it in a patch or a band that is not
  // part of the plane's own wide region. Connected regions of the opened region (8
  // neighbours, holes included) whose pixels on a plane cover less than min_region_m2 are
  // kept.
  // Labelled by runs along the rows (8-neighbour runs of consecutive rows joined by
  // union-find), each run's area summed as it is found.
  {
    struct Run {
      int y, x0, x1;  // [x0, x1] on row y
      int parent;
      double area_m2;
    };
    std::vector<Run> runs;
    std::vector<float> u(w), row_dot(np);
    for (int x = 0; x < w; ++x) u[x] = static_cast<float>((x - camera.cx) / camera.fx);
    const float inv_fxfy = static_cast<float>(1.0 / (camera.fx * camera.fy));
    auto root = [&](int r) {
      while (runs[r].parent != r) r = runs[r].parent = runs[runs[r].parent].parent;
      return r;
    };
    int previous_begin = 0, previous_end = 0;  // runs of the previous row
    for (int y = 0; y < h; ++y) {
      const float v = static_cast<float>((y - camera.cy) / camera.fy);
      for (int k = 0; k < np; ++k)
        row_dot[k] = static_cast<float>(planes[k].normal.y() * v + planes[k].normal.z());
      const uint8_t* o = on.data() + static_cast<size_t>(y) * w;
      const uint8_t* l = label.data() + static_cast<size_t>(y) * w;
      const float* z = depth.data.data() + static_cast<size_t>(y) * w;
      const int row_begin = static_cast<int>(runs.size());
      int scan = previous_begin;
      for (int x = 0; x < w;) {
        if (!o[x]) {
          ++x;
          continue;
        }
        const int x0 = x;
        float area = 0.0f;
        // z^2 / (fx fy) over the cosine between the plane's normal and the ray (u, v, 1),
        // the cosine taken once per 8 pixels.
        float factor = 0.0f;
        int factor_label = 0;
        for (; x < w && o[x]; ++x) {
          if (l[x] == 0 || l[x] == kHole) continue;
          if (l[x] != factor_label || (x & 7) == 0) {
            const int k = l[x] - 1;
            const float ray_norm = std::sqrt(u[x] * u[x] + v * v + 1.0f);
            const float dot = std::abs(row_dot[k] + static_cast<float>(planes[k].normal.x()) * u[x]);
            factor = inv_fxfy * ray_norm / std::max(0.2f * ray_norm, dot);
            factor_label = l[x];
          }
          area += z[x] * z[x] * factor;
        }
        const int id = static_cast<int>(runs.size());
        runs.push_back({y, x0, x - 1, id, area});
        // Runs of the previous row touching [x0 - 1, x]: joined.
        while (scan < previous_end && runs[scan].x1 < x0 - 1) ++scan;
        for (int r = scan; r < previous_end && runs[r].x0 <= x; ++r) {
          const int a = root(r), b = root(id);
          if (a != b) runs[std::max(a, b)].parent = std::min(a, b);
        }
      }
      previous_begin = row_begin;
      previous_end = static_cast<int>(runs.size());
    }
    for (size_t r = 0; r < runs.size(); ++r) {
      const int a = root(static_cast<int>(r));
      if (a != static_cast<int>(r)) runs[a].area_m2 += runs[r].area_m2;
    }
    for (size_t r = 0; r < runs.size(); ++r) {
      if (runs[root(static_cast<int>(r))].area_m2 >= options.min_region_m2) continue;
      std::fill(on.begin() + static_cast<size_t>(runs[r].y) * w + runs[r].x0,
                on.begin() + static_cast<size_t>(runs[r].y) * w + runs[r].x1 + 1, 0);
    }
  }
}

}  // namespace

bool PlaneRemovalOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    return Invalid(error, std::string("plane removal options: ") + m);
  };
  if (sample_stride < 1) return fail("sample_stride must be >= 1");
  if (iterations < 1) return fail("iterations must be >= 1");
  if (!(inlier_m > 0 && std::isfinite(inlier_m))) return fail("inlier_m must be positive");
  if (!(min_area_m2 > 0 && std::isfinite(min_area_m2))) return fail("min_area_m2 must be positive");
  if (max_planes < 0 || max_planes > 250) return fail("max_planes must be in 0..250");
  if (opening_px < 0 || opening_px > 16) return fail("opening_px must be in 0..16");
  if (!(min_region_m2 >= 0 && std::isfinite(min_region_m2))) return fail("min_region_m2 must be >= 0");
  if (!(min_depth_m >= 0 && max_depth_m > min_depth_m && std::isfinite(max_depth_m)))
    return fail("need 0 <= min_depth_m < max_depth_m");
  return true;
}

std::vector<RemovedPlane> RemoveLargePlanes(const Camera& camera, const PlaneRemovalOptions& options,
                                            DepthImage* depth, DepthImage* removed_depth) {
  GH_CHECK(depth != nullptr, "depth is null");
  std::string error;
  GH_CHECK(options.IsValid(&error), error);
  GH_CHECK(depth->width == camera.width && depth->height == camera.height, "depth size differs from the camera");
  std::vector<RemovedPlane> planes;
  if (removed_depth != nullptr && (removed_depth->width != depth->width || removed_depth->height != depth->height))
    *removed_depth = DepthImage(depth->width, depth->height, 0.0f);
  if (options.max_planes == 0 || depth->empty()) return planes;

  const std::vector<Sample> samples = SampleDepth(camera, options, *depth);
  if (samples.size() < 3) return planes;
  planes = FindPlanes(samples, options);
  // One pass over the pixels for all planes: n . x + d with x = z (u', v', 1),
  // u' = (x - cx) / fx, v' = (y - cy) / fy, in float (millimetres matter, not more).
  const int np = static_cast<int>(planes.size());
  if (np == 0) return planes;
  std::vector<float> per_x(np), row(np), offset(np);
  const float zmin = static_cast<float>(options.min_depth_m), zmax = static_cast<float>(options.max_depth_m);
  const float tol = static_cast<float>(options.inlier_m);
  for (int k = 0; k < np; ++k) {
    per_x[k] = static_cast<float>(planes[k].normal.x() / camera.fx);
    offset[k] = static_cast<float>(planes[k].offset_m);
  }
  std::vector<float> xs(depth->width);
  for (int x = 0; x < depth->width; ++x) xs[x] = static_cast<float>(x);
  const int w = depth->width, h = depth->height;
  // label: 1 + the plane a pixel lies on, 0 for none, kHole for no depth (or outside the
  // depth range).
  std::vector<uint8_t> label(static_cast<size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int k = 0; k < np; ++k)
      row[k] = static_cast<float>(planes[k].normal.y() * (y - camera.cy) / camera.fy + planes[k].normal.z() -
                                  planes[k].normal.x() * camera.cx / camera.fx);
    const float* z = depth->data.data() + static_cast<size_t>(y) * w;
    uint8_t* l = label.data() + static_cast<size_t>(y) * w;
    // Bitwise & rather than && in the per-pixel loops: without branches they vectorize.
    for (int x = 0; x < w; ++x) l[x] = ((z[x] >= zmin) & (z[x] <= zmax)) ? 0 : kHole;
    for (int k = np - 1; k >= 0; --k) {  // the largest plane wins where two meet
      const float r = row[k], px = per_x[k], o = offset[k];
      const uint8_t id = static_cast<uint8_t>(k + 1);
      for (int x = 0; x < w; ++x) {
        const float zz = z[x];
        const bool on_plane = (zz >= zmin) & (zz <= zmax) & (std::abs(zz * (r + px * xs[x]) + o) <= tol);
        l[x] = on_plane ? id : l[x];
      }
    }
  }
  // Opening (erosion, then dilation, by a square of side 2 opening_px + 1) of the pixels on
  // a plane: another surface that crosses the plane (a ball, a head in front of a wall) is
  // on it only along a thin band, which must not cut that surface in two; a plane itself
  // is wide. Only pixels on a plane are removed.
  const int rad = options.opening_px;
  std::vector<uint8_t> on(label.size()), tmp(label.size());
  // Pixels without depth (or outside the depth range) do not stop the erosion: a far or
  // oblique plane is seen as scattered pixels among sensor holes, and those must go too.
  // The erosion's centre must lie on a plane, so a hole alone seeds nothing.
  for (size_t i = 0; i < label.size(); ++i) on[i] = label[i] != 0;
  // A binary erosion or dilation by a window of 2 rad + 1 along the rows (horizontal) or
  // the columns, with running counts of the ones in the window. Outside the image counts as
  // on the plane for erosion (a plane runs off the edge) and as off it for dilation. The
  // column pass keeps one count per column and walks the rows in memory order.
  std::vector<uint8_t> padded(static_cast<size_t>(w) + 2 * rad + 1);  // + 1: read after the last output
  std::vector<int> counts(w);
  auto filter = [&](const std::vector<uint8_t>& in, std::vector<uint8_t>* out, bool horizontal, bool erode) {
    const uint8_t outside = erode ? 1 : 0;
    const int full = 2 * rad + 1;
    if (horizontal) {
      std::fill(padded.begin(), padded.begin() + rad, outside);
      std::fill(padded.end() - rad - 1, padded.end(), outside);
      for (int y = 0; y < h; ++y) {
        const uint8_t* src = in.data() + static_cast<size_t>(y) * w;
        uint8_t* dst = out->data() + static_cast<size_t>(y) * w;
        std::copy(src, src + w, padded.begin() + rad);
        int ones = 0;
        for (int i = 0; i < full; ++i) ones += padded[i];
        for (int x = 0; x < w; ++x) {
          dst[x] = erode ? ones == full : ones > 0;
          ones += padded[x + full] - padded[x];
        }
      }
      return;
    }
    auto row = [&](int y) { return in.data() + static_cast<size_t>(y) * w; };
    std::fill(counts.begin(), counts.end(), 0);
    for (int y = -rad; y <= rad; ++y) {
      if (y < 0 || y >= h) {
        for (int x = 0; x < w; ++x) counts[x] += outside;
      } else {
        const uint8_t* r = row(y);
        for (int x = 0; x < w; ++x) counts[x] += r[x];
      }
    }
    for (int y = 0; y < h; ++y) {
      uint8_t* dst = out->data() + static_cast<size_t>(y) * w;
      if (erode) {
        for (int x = 0; x < w; ++x) dst[x] = counts[x] == full;
      } else {
        for (int x = 0; x < w; ++x) dst[x] = counts[x] > 0;
      }
      const int enter = y + rad + 1, leave = y - rad;
      if (enter < h) {
        const uint8_t* r = row(enter);
        for (int x = 0; x < w; ++x) counts[x] += r[x];
      } else {
        for (int x = 0; x < w; ++x) counts[x] += outside;
      }
      if (leave >= 0) {
        const uint8_t* r = row(leave);
        for (int x = 0; x < w; ++x) counts[x] -= r[x];
      } else {
        for (int x = 0; x < w; ++x) counts[x] -= outside;
      }
    }
  };
  if (rad > 0) {
    filter(on, &tmp, true, true);
    filter(tmp, &on, false, true);
    for (size_t i = 0; i < label.size(); ++i) on[i] = on[i] & (label[i] != 0) & (label[i] != kHole);
    filter(on, &tmp, true, false);
    filter(tmp, &on, false, false);
  }
  // The opened region: pixels on a plane and the holes among them.
  for (size_t i = 0; i < label.size(); ++i) on[i] = on[i] & (label[i] != 0);
  DropSmallRegions(camera, options, *depth, planes, label, &on);
  std::vector<int> removed(np, 0);
  for (size_t i = 0; i < label.size(); ++i) {
    if (!on[i] || label[i] == 0 || label[i] == kHole) continue;
    if (removed_depth != nullptr) removed_depth->data[i] = depth->data[i];
    depth->data[i] = 0.0f;
    ++removed[label[i] - 1];
  }
  for (int k = 0; k < np; ++k) planes[k].removed_pixels = removed[k];
  return planes;
}

}  // namespace gausshand
