#include "gausshand/detection/fingertips.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

namespace gausshand {

bool FingertipDetectionOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    return Invalid(error, "fingertip detection options: " + m);
  };
  if (!(tip_bandwidth_m > 0 && palm_bandwidth_m > 0)) return fail("bandwidths must be > 0");
  if (max_iterations < 1 || max_seeds < 1) return fail("max_iterations and max_seeds must be >= 1");
  if (!(min_probability >= 0 && min_probability < 1)) return fail("min_probability must be in [0, 1)");
  if (pixel_stride < 1) return fail("pixel_stride must be >= 1");
  if (!(full_tip_mass_m2 > 0 && full_palm_mass_m2 > 0)) return fail("full masses must be > 0");
  if (!(min_confidence >= 0 && min_confidence <= 1)) return fail("min_confidence must be in [0, 1]");
  if (!(tip_end_band_m > 0)) return fail("tip_end_band_m must be > 0");
  if (!(tip_extension_m >= 0 && tip_extension_m <= 0.03)) return fail("tip_extension_m must be in [0, 0.03] m");
  if (!(min_tip_separation_m >= 0)) return fail("min_tip_separation_m must be >= 0");
  return true;
}

int HandDetections::NumFingertips() const {
  int n = 0;
  for (const PartDetection& d : fingertips) n += d.found ? 1 : 0;
  return n;
}

namespace {

struct WeightedPoint {
  Eigen::Vector3d x;
  double w;
};

// Mean shift with a Gaussian kernel (sigma h, truncated at 3h) from `start`.
Eigen::Vector3d MeanShift(const std::vector<WeightedPoint>& points, Eigen::Vector3d start, double h,
                          int max_iterations) {
  const double inv2h2 = 1.0 / (2 * h * h), cut2 = 9 * h * h;
  for (int it = 0; it < max_iterations; ++it) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double wsum = 0;
    for (const WeightedPoint& p : points) {
      const double d2 = (p.x - start).squaredNorm();
      if (d2 > cut2) continue;
      const double k = p.w * std::exp(-d2 * inv2h2);
      sum += k * p.x;
      wsum += k;
    }
    if (wsum <= 0) break;
    const Eigen::Vector3d next = sum / wsum;
    const double moved = (next - start).norm();
    start = next;
    if (moved < 1e-4 * h) break;
  }
  return start;
}

double MassWithin(const std::vector<WeightedPoint>& points, const Eigen::Vector3d& c, double radius,
                  int* count) {
  double m = 0;
  int n = 0;
  const double r2 = radius * radius;
  for (const WeightedPoint& p : points)
    if ((p.x - c).squaredNorm() <= r2) {
      m += p.w;
      ++n;
    }
  if (count) *count = n;
  return m;
}

// The densest mode of `points` (largest mass within 2h) from up to max_seeds starts.
bool DensestMode(const std::vector<WeightedPoint>& points, double h, const FingertipDetectionOptions& o,
                 Eigen::Vector3d* mode, double* mass) {
  if (points.empty()) return false;
  // Seeds: the heaviest points, spread by taking every k-th of them sorted by weight.
  std::vector<int> order(points.size());
  for (size_t i = 0; i < points.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return points[a].w > points[b].w || (points[a].w == points[b].w && a < b);
  });
  const int seeds = std::min<int>(o.max_seeds, static_cast<int>(points.size()));
  const int step = std::max<int>(1, static_cast<int>(points.size()) / seeds);
  double best_mass = -1;
  std::vector<Eigen::Vector3d> modes;
  for (int s = 0; s < seeds; ++s) {
    const Eigen::Vector3d start = points[order[std::min<size_t>(s * step, points.size() - 1)]].x;
    bool near_known = false;
    for (const Eigen::Vector3d& m : modes)
      if ((m - start).norm() < 0.5 * h) near_known = true;
    if (near_known) continue;
    const Eigen::Vector3d m = MeanShift(points, start, h, o.max_iterations);
    modes.push_back(m);
    const double mm = MassWithin(points, m, 2 * h, nullptr);
    if (mm > best_mass) {
      best_mass = mm;
      *mode = m;
    }
  }
  *mass = best_mass;
  return best_mass > 0;
}

void Finish(const Camera& camera, PartDetection* d) {
  if (d->position_m.z() > 0) d->pixel = camera.Project(d->position_m);
}

Eigen::Vector3d PushAlongRay(const Eigen::Vector3d& x, double offset) {
  return x.norm() > 0 ? Eigen::Vector3d(x + offset * x.normalized()) : x;
}

using PartPoints = std::array<std::vector<WeightedPoint>, kNumParts>;

// Back-projected, weighted points per part (probability times the pixel's area).
void CollectPartPoints(const DepthImage& depth, const Camera& camera, const PartMap& part_map,
                       const FingertipDetectionOptions& options, PartPoints* points) {
  const int stride = options.pixel_stride;
  const double min_p = options.min_probability;
  for (int y = part_map.roi_y; y < part_map.roi_y + part_map.roi_height; y += stride)
    for (int x = part_map.roi_x; x < part_map.roi_x + part_map.roi_width; x += stride) {
      const float* p = part_map.At(x, y);
      if (!p) continue;
      const double d = depth.at(x, y);
      if (!(d > 0)) continue;
      const double area = (d / camera.fx) * (d / camera.fy) * stride * stride;
      const Eigen::Vector3d X = camera.Unproject(x, y, d);
      for (int part = kPartForearm; part < kNumParts; ++part)
        if (p[part] >= min_p) (*points)[part].push_back({X, p[part] * area});
    }
}

// Palm: densest mode, normal by weighted PCA around it, joint behind the surface. Returns
// the mode on the surface (zero when not found).
Eigen::Vector3d DetectPalm(const std::vector<WeightedPoint>& palm_points, const Camera& camera,
                           const FingertipDetectionOptions& options, HandDetections* detections) {
  Eigen::Vector3d palm_surface = Eigen::Vector3d::Zero();
  Eigen::Vector3d mode;
  double mass = 0;
  if (!DensestMode(palm_points, options.palm_bandwidth_m, options, &mode, &mass)) return palm_surface;
  PartDetection& palm = detections->palm;
  const double radius = 2.0 * options.palm_bandwidth_m;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double wsum = 0;
  int count = 0;
  for (const WeightedPoint& q : palm_points)
    if ((q.x - mode).norm() <= radius) {
      mean += q.w * q.x;
      wsum += q.w;
      ++count;
    }
  palm.mass_m2 = wsum;
  palm.num_pixels = count;
  palm.confidence = std::min(1.0, wsum / options.full_palm_mass_m2);
  if (wsum > 0 && count >= 3 && palm.confidence >= options.min_confidence) {
    mean /= wsum;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const WeightedPoint& q : palm_points)
      if ((q.x - mode).norm() <= radius) C += q.w * (q.x - mean) * (q.x - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
    Eigen::Vector3d n = eig.eigenvectors().col(0);
    if (n.dot(mean) > 0) n = -n;  // towards the camera
    detections->palm_normal = n;
    palm_surface = mode;
    palm.position_m = mode - options.palm_depth_offset_m * n;
    palm.found = true;
    Finish(camera, &palm);
  }
  return palm_surface;
}

// Forearm: weighted centroid.
void DetectForearm(const std::vector<WeightedPoint>& forearm_points, const Camera& camera,
                   const FingertipDetectionOptions& options, PartDetection* f) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double wsum = 0;
  for (const WeightedPoint& q : forearm_points) {
    sum += q.w * q.x;
    wsum += q.w;
  }
  f->mass_m2 = wsum;
  f->num_pixels = static_cast<int>(forearm_points.size());
  f->confidence = std::min(1.0, wsum / options.full_palm_mass_m2);
  if (wsum > 0 && f->confidence >= options.min_confidence) {
    f->position_m = sum / wsum;
    f->found = true;
    Finish(camera, f);
  }
}

// The finger's base part mode.
void DetectFingerBase(const std::vector<WeightedPoint>& base_points, const Camera& camera,
                      const FingertipDetectionOptions& options, PartDetection* base) {
  const double h = options.tip_bandwidth_m;
  Eigen::Vector3d mode;
  double mass = 0;
  if (!DensestMode(base_points, h, options, &mode, &mass)) return;
  int count = 0;
  base->mass_m2 = MassWithin(base_points, mode, 2 * h, &count);
  base->num_pixels = count;
  base->confidence = std::min(1.0, base->mass_m2 / options.full_tip_mass_m2);
  if (base->confidence >= options.min_confidence) {
    base->position_m = PushAlongRay(mode, options.base_depth_offset_m);
    base->found = true;
    Finish(camera, base);
  }
}

// The far end of the tip cluster along `dir` (unit): the weighted mean of the points
// within tip_end_band_m of the projection below which 97 % of the cluster mass lies, moved
// tip_extension_m further; `mode` when that band is empty.
Eigen::Vector3d TipFarEnd(const std::vector<const WeightedPoint*>& cluster, double cluster_mass,
                          const Eigen::Vector3d& mode, const Eigen::Vector3d& dir,
                          const FingertipDetectionOptions& options) {
  std::vector<std::pair<double, double>> proj;
  proj.reserve(cluster.size());
  for (const WeightedPoint* q : cluster) proj.push_back({(q->x - mode).dot(dir), q->w});
  std::sort(proj.begin(), proj.end());
  double acc = 0, s_end = proj.back().first;
  for (const auto& [s, w] : proj) {
    acc += w;
    if (acc >= 0.97 * cluster_mass) {
      s_end = s;
      break;
    }
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double wsum = 0;
  for (const WeightedPoint* q : cluster) {
    const double s = (q->x - mode).dot(dir);
    if (s >= s_end - options.tip_end_band_m && s <= s_end + options.tip_end_band_m) {
      sum += q->w * q->x;
      wsum += q->w;
    }
  }
  return wsum > 0 ? Eigen::Vector3d(sum / wsum + options.tip_extension_m * dir) : mode;
}

// The finger's tip part mode (tip centre), then the far end of its cluster (fingertip),
// along the direction from its base (or the palm) to the mode.
void DetectFingertip(int finger, const std::vector<WeightedPoint>& tip_points, const Eigen::Vector3d& palm_surface,
                     const Camera& camera, const FingertipDetectionOptions& options, HandDetections* detections) {
  const double h = options.tip_bandwidth_m;
  Eigen::Vector3d mode;
  double mass = 0;
  if (!DensestMode(tip_points, h, options, &mode, &mass)) return;
  const double cluster_radius = 3.0 * h;
  std::vector<const WeightedPoint*> cluster;
  double cluster_mass = 0;
  for (const WeightedPoint& q : tip_points)
    if ((q.x - mode).norm() <= cluster_radius) {
      cluster.push_back(&q);
      cluster_mass += q.w;
    }
  PartDetection& centre = detections->tip_centres[finger];
  centre.mass_m2 = cluster_mass;
  centre.num_pixels = static_cast<int>(cluster.size());
  centre.confidence = std::min(1.0, cluster_mass / options.full_tip_mass_m2);
  if (centre.confidence < options.min_confidence) return;
  centre.position_m = PushAlongRay(mode, options.tip_depth_offset_m);
  centre.found = true;
  Finish(camera, &centre);

  const PartDetection& base = detections->finger_bases[finger];
  Eigen::Vector3d reference = mode;
  if (base.found)
    reference = base.position_m;
  else if (detections->palm.found)
    reference = palm_surface;
  Eigen::Vector3d tip_surface = mode;
  if ((mode - reference).norm() > 1e-3)
    tip_surface = TipFarEnd(cluster, cluster_mass, mode, (mode - reference).normalized(), options);
  PartDetection& tip = detections->fingertips[finger];
  tip.mass_m2 = cluster_mass;
  tip.num_pixels = centre.num_pixels;
  tip.confidence = centre.confidence;
  tip.position_m = PushAlongRay(tip_surface, options.tip_depth_offset_m);
  tip.found = true;
  Finish(camera, &tip);
}

// Contradictory labels: two fingers' tips at the same place. Keep the more confident.
void DropCoincidentTips(const FingertipDetectionOptions& options, HandDetections* detections) {
  std::array<bool, kNumFingers> drop{};
  for (int a = 0; a < kNumFingers; ++a)
    for (int b = a + 1; b < kNumFingers; ++b) {
      const PartDetection& ta = detections->fingertips[a];
      const PartDetection& tb = detections->fingertips[b];
      if (!ta.found || !tb.found) continue;
      if ((ta.position_m - tb.position_m).norm() >= options.min_tip_separation_m) continue;
      // The finger whose own base part is nearer keeps the tip (a tip lies within a
      // finger's length of its base); without both bases, the more confident one.
      const PartDetection& ba = detections->finger_bases[a];
      const PartDetection& bb = detections->finger_bases[b];
      bool keep_a = ta.confidence >= tb.confidence;
      if (ba.found && bb.found)
        keep_a = (ta.position_m - ba.position_m).norm() <= (tb.position_m - bb.position_m).norm();
      drop[keep_a ? b : a] = true;
    }
  for (int f = 0; f < kNumFingers; ++f)
    if (drop[f]) {
      detections->fingertips[f].found = false;
      detections->tip_centres[f].found = false;
    }
}

// Move the palm estimate from the palm part's mode towards the fingers, in the palm plane.
void MovePalmTowardsFingers(const Camera& camera, const FingertipDetectionOptions& options,
                            HandDetections* detections) {
  Eigen::Vector3d towards = Eigen::Vector3d::Zero();
  int count = 0;
  for (const PartDetection& b : detections->finger_bases)
    if (b.found) {
      towards += b.position_m;
      ++count;
    }
  Eigen::Vector3d dir = Eigen::Vector3d::Zero();
  if (count > 0)
    dir = towards / count - detections->palm.position_m;
  else if (detections->forearm.found)
    dir = detections->palm.position_m - detections->forearm.position_m;
  const Eigen::Vector3d& n = detections->palm_normal;
  dir -= dir.dot(n) * n;
  if (dir.norm() > 1e-3) {
    detections->palm.position_m += options.palm_towards_fingers_m * dir.normalized();
    Finish(camera, &detections->palm);
  }
}

}  // namespace

Status DetectHandParts(const DepthImage& depth, const Camera& camera, const PartMap& part_map,
                       const FingertipDetectionOptions& options, HandDetections* detections) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (depth.width != part_map.width || depth.height != part_map.height ||
      part_map.classified.width != depth.width)
    return Status::Error("detect hand parts: part map size does not match the depth image");
  *detections = HandDetections();
  PartPoints points;
  CollectPartPoints(depth, camera, part_map, options, &points);
  const Eigen::Vector3d palm_surface = DetectPalm(points[kPartPalm], camera, options, detections);
  DetectForearm(points[kPartForearm], camera, options, &detections->forearm);
  for (int finger = 0; finger < kNumFingers; ++finger) {
    DetectFingerBase(points[BasePart(finger)], camera, options, &detections->finger_bases[finger]);
    DetectFingertip(finger, points[TipPart(finger)], palm_surface, camera, options, detections);
  }
  if (options.min_tip_separation_m > 0) DropCoincidentTips(options, detections);
  if (detections->palm.found && options.palm_towards_fingers_m > 0) MovePalmTowardsFingers(camera, options, detections);
  return Status::Ok();
}

}  // namespace gausshand
