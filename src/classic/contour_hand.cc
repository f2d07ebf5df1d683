#include "gausshand/classic/contour_hand.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "gausshand/core/statistics.h"

namespace gausshand {

struct ContourHandDetector::Buffers {
  cv::Mat binary;  // the slab (whole image), 0 / 255
  cv::Mat roi;     // dilated blob in its bounding box plus a margin
  cv::Mat filled;
  cv::Mat distance;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<int> histogram;
  std::vector<double> palm_depths;
};

namespace {

constexpr double kBinM = 0.005;  // histogram bin of the robust nearest depth

bool InRange(float z, const ContourHandOptions& o) {
  return std::isfinite(z) && z >= o.min_depth_m && z <= o.max_depth_m;
}

// The depth nearer than which at most near_pixels pixels lie (lower edge of that bin), over
// the pixels with `use` set (all when `region` is null).
double RobustNearest(const DepthImage& depth, const Image<uint8_t>* region,
                     const ContourHandOptions& o, std::vector<int>* histogram, int* valid) {
  const int bins = static_cast<int>(std::ceil((o.max_depth_m - o.min_depth_m) / kBinM)) + 1;
  histogram->assign(bins, 0);
  *valid = 0;
  for (size_t i = 0; i < depth.data.size(); ++i) {
    const float z = depth.data[i];
    if (!InRange(z, o) || (region != nullptr && region->data[i] == 0)) continue;
    ++(*histogram)[static_cast<int>((z - o.min_depth_m) / kBinM)];
    ++*valid;
  }
  int sum = 0;
  for (int b = 0; b < bins; ++b) {
    sum += (*histogram)[b];
    if (sum > std::min(o.near_pixels, *valid - 1)) return o.min_depth_m + b * kBinM;
  }
  return o.max_depth_m;
}

// Index of the largest contour by area, or -1.
int LargestContour(const std::vector<std::vector<cv::Point>>& contours) {
  int best = -1;
  double best_area = -1;
  for (size_t c = 0; c < contours.size(); ++c) {
    const double area = cv::contourArea(contours[c]);
    if (area > best_area) {
      best_area = area;
      best = static_cast<int>(c);
    }
  }
  return best;
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Names the tips (step 7 of the header): fills `finger` of each and returns the cost of the
// best assignment; `sign` +1 for the angles as measured, -1 mirrored.
double AssignFingers(const ContourHandOptions& o, double sign,
                     std::vector<ContourFingertip>* tips) {
  const int n = static_cast<int>(tips->size());
  // Tips by theta descending (the thumb's side first), fingers in increasing order.
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return sign * (*tips)[a].angle_rad > sign * (*tips)[b].angle_rad;
  });
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<int> best;
  // Every increasing subset of the 5 fingers of size n (bit masks).
  for (int mask = 0; mask < 32; ++mask) {
    if (__builtin_popcount(mask) != n) continue;
    double cost = 0;
    int t = 0;
    std::vector<int> fingers;
    for (int f = 0; f < 5; ++f) {
      if (!(mask & (1 << f))) continue;
      const ContourFingertip& tip = (*tips)[order[t++]];
      const double da = (sign * tip.angle_rad - o.finger_angle_rad[f]) / o.angle_sigma_rad;
      const double dr = (tip.distance_ratio - o.finger_distance_ratio[f]) / o.ratio_sigma;
      cost += da * da + dr * dr;
      fingers.push_back(f);
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = fingers;
    }
  }
  for (int t = 0; t < n; ++t) (*tips)[order[t]].finger = best[t];
  return best_cost;
}

// Step 7's evidence for a right hand, log-odds: the naming cost as a left hand minus that as
// a right one (both with the palm to the camera), times handedness_evidence_scale, clamped
// to +-max_handedness_evidence. The thumb sticks out on its own side of the hand axis, so it
// needs at least min_evidence_tips tips.
double HandednessEvidence(const ContourHandOptions& o, const std::vector<ContourFingertip>& tips) {
  if (static_cast<int>(tips.size()) < o.min_evidence_tips) return 0.0;
  std::vector<ContourFingertip> as_right = tips, as_left = tips;
  const double difference = AssignFingers(o, -1.0, &as_left) - AssignFingers(o, 1.0, &as_right);
  return std::clamp(o.handedness_evidence_scale * difference, -o.max_handedness_evidence,
                    o.max_handedness_evidence);
}

// Depth (metres) of the first valid slab pixel from `from` towards `to`, at most `steps`
// pixels; 0 when there is none.
double DepthAlong(const DepthImage& depth, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                  int steps, double near, const ContourHandOptions& o) {
  const Eigen::Vector2d d = (to - from).normalized();
  for (int s = 0; s <= steps; ++s) {
    const Eigen::Vector2d p = from + s * d;
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    if (!depth.Contains(x, y)) continue;
    const float z = depth.at(x, y);
    if (InRange(z, o) && z <= near + o.slab_m) return z;
  }
  return 0.0;
}

}  // namespace

bool ContourHandOptions::IsValid(std::string* error) const {
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m && max_depth_m <= 20))
    return Invalid(error, "min_depth_m, max_depth_m: need 0 < min < max <= 20");
  if (!(slab_m > 0)) return Invalid(error, "slab_m must be > 0");
  if (near_pixels < 0) return Invalid(error, "near_pixels must be >= 0");
  if (min_hand_pixels < 1) return Invalid(error, "min_hand_pixels must be >= 1");
  if (dilate_px < 0 || dilate_px > 10) return Invalid(error, "dilate_px must be in [0, 10]");
  if (!(wrist_cut_factor > 0)) return Invalid(error, "wrist_cut_factor must be > 0");
  if (!(k_m > 0)) return Invalid(error, "k_m must be > 0");
  if (!(max_tip_angle_rad > 0 && max_tip_angle_rad < 3.14159265358979323846))
    return Invalid(error, "max_tip_angle_rad must be in (0, pi)");
  if (!(min_tip_distance_factor >= 0))
    return Invalid(error, "min_tip_distance_factor must be >= 0");
  if (max_fingers < 0 || max_fingers > 5) return Invalid(error, "max_fingers must be in [0, 5]");
  if (!std::isfinite(tip_depth_offset_m) || !std::isfinite(palm_depth_offset_m) ||
      !std::isfinite(palm_axis_offset_factor))
    return Invalid(
        error, "tip_depth_offset_m, palm_depth_offset_m, palm_axis_offset_factor must be finite");
  for (int f = 0; f < 5; ++f)
    if (!std::isfinite(finger_angle_rad[f]) || !(finger_distance_ratio[f] > 0))
      return Invalid(error, "finger_angle_rad must be finite and finger_distance_ratio > 0");
  if (!(angle_sigma_rad > 0) || !(ratio_sigma > 0))
    return Invalid(error, "angle_sigma_rad, ratio_sigma must be > 0");
  if (!(naming_tolerance_rad > 0)) return Invalid(error, "naming_tolerance_rad must be > 0");
  if (!(handedness_evidence_scale >= 0)) return Invalid(error, "handedness_evidence_scale must be >= 0");
  if (!(max_handedness_evidence >= 0)) return Invalid(error, "max_handedness_evidence must be >= 0");
  if (min_evidence_tips < 1 || min_evidence_tips > 5) return Invalid(error, "min_evidence_tips must be in 1..5");
  return true;
}

ContourHandDetector::ContourHandDetector() : buffers_(std::make_unique<Buffers>()) {}
ContourHandDetector::~ContourHandDetector() = default;

void NameContourFingers(const ContourHandOptions& o, Handedness handedness, ContourHand* hand) {
  std::vector<ContourFingertip>& tips = hand->fingertips;
  hand->fingers_named = false;
  if (tips.empty()) return;
  const double side = handedness == Handedness::kRight ? 1.0 : -1.0;
  double used_sign = side;
  const double cost = AssignFingers(o, side, &tips);
  if (o.try_mirrored_naming && tips.size() >= 4) {
    std::vector<ContourFingertip> mirrored = tips;
    if (AssignFingers(o, -side, &mirrored) < cost) {
      tips = mirrored;
      used_sign = -side;
    }
  }
  hand->fingers_named = true;
  for (const ContourFingertip& t : tips)
    if (std::abs(used_sign * t.angle_rad - o.finger_angle_rad[t.finger]) > o.naming_tolerance_rad)
      hand->fingers_named = false;
  if (hand->fingers_named) {
    std::sort(tips.begin(), tips.end(), [](const ContourFingertip& a, const ContourFingertip& c) {
      return a.finger < c.finger;
    });
  } else {
    for (ContourFingertip& t : tips) t.finger = kUnnamedFinger;
    std::sort(tips.begin(), tips.end(), [](const ContourFingertip& a, const ContourFingertip& c) {
      return a.tip_px.x() < c.tip_px.x();
    });
  }
}

Status ContourHandDetector::Detect(const DepthImage& depth, const Camera& camera,
                                   const ContourHandOptions& o, ContourHand* out,
                                   const Image<uint8_t>* region) {
  std::string error;
  if (!o.IsValid(&error)) return Status::Error("contour hand options: " + error);
  if (depth.width != camera.width || depth.height != camera.height ||
      depth.data.size() != static_cast<size_t>(depth.width) * depth.height)
    return Status::Error("contour hand: depth image is " + std::to_string(depth.width) + "x" +
                         std::to_string(depth.height) + ", the camera '" + camera.name + "' is " +
                         std::to_string(camera.width) + "x" + std::to_string(camera.height));
  if (region != nullptr && (region->width != depth.width || region->height != depth.height ||
                            region->data.size() != depth.data.size()))
    return Status::Error("contour hand: region mask is " + std::to_string(region->width) + "x" +
                         std::to_string(region->height) + ", the depth image " +
                         std::to_string(depth.width) + "x" + std::to_string(depth.height));
  *out = ContourHand();
  Buffers& b = *buffers_;
  const int w = depth.width, h = depth.height;
  if (w < 3 || h < 3) {
    out->message = "image smaller than 3x3";
    return Status::Ok();
  }

  // 1. Binarization.
  int valid = 0;
  const double near = RobustNearest(depth, region, o, &b.histogram, &valid);
  out->near_depth_m = near;
  if (valid == 0) {
    out->message =
        region != nullptr ? "no valid depth in the region" : "no valid depth in the frame";
    return Status::Ok();
  }
  b.binary.create(h, w, CV_8U);
  int x0 = w, y0 = h, x1 = -1, y1 = -1, count = 0;
  for (int y = 0; y < h; ++y) {
    uint8_t* row = b.binary.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const float z = depth.data[i];
      const bool in = InRange(z, o) && z >= near - kBinM && z <= near + o.slab_m &&
                      (region == nullptr || region->data[i] != 0);
      row[x] = in ? 255 : 0;
      if (!in) continue;
      ++count;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  out->pixel_count = count;
  if (count < o.min_hand_pixels) {
    out->message = "no hand: " + std::to_string(count) + " pixels in the depth slab, need " +
                   std::to_string(o.min_hand_pixels);
    return Status::Ok();
  }

  // 2. Dilation and the largest blob, filled, in a box with a margin (offset x0, y0).
  const int margin = o.dilate_px + 2;
  x0 = std::max(0, x0 - margin), y0 = std::max(0, y0 - margin);
  x1 = std::min(w - 1, x1 + margin), y1 = std::min(h - 1, y1 + margin);
  const cv::Rect box(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  if (o.dilate_px > 0)
    cv::dilate(b.binary(box), b.roi, cv::Mat(), cv::Point(-1, -1), o.dilate_px);
  else
    b.binary(box).copyTo(b.roi);
  b.contours.clear();
  cv::findContours(b.roi, b.contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  int largest = LargestContour(b.contours);
  if (largest < 0) {
    out->message = "no contour";
    return Status::Ok();
  }
  b.filled = cv::Mat::zeros(box.size(), CV_8U);
  cv::drawContours(b.filled, b.contours, largest, cv::Scalar(255), cv::FILLED);

  // 3. Palm: the maximum of the distance transform.
  cv::distanceTransform(b.filled, b.distance, cv::DIST_L2, cv::DIST_MASK_5);
  double max_distance = 0;
  cv::Point max_at;
  cv::minMaxLoc(b.distance, nullptr, &max_distance, nullptr, &max_at);
  const Eigen::Vector2d centre(max_at.x + x0, max_at.y + y0);
  const double r = max_distance;
  out->palm_px = centre;
  out->palm_radius_px = r;

  // 4. Wrist direction from the blob's pixels on the image border, and the cut.
  Eigen::Vector2d border_sum = Eigen::Vector2d::Zero();
  int border_count = 0;
  for (int y = 0; y < box.height; ++y) {
    const uint8_t* row = b.filled.ptr<uint8_t>(y);
    const bool edge_row = y + y0 == 0 || y + y0 == h - 1;
    for (int x = 0; x < box.width; ++x) {
      if (row[x] == 0 || !(edge_row || x + x0 == 0 || x + x0 == w - 1)) continue;
      border_sum += Eigen::Vector2d(x + x0, y + y0);
      ++border_count;
    }
  }
  Eigen::Vector2d wrist(0, 1);
  if (border_count > 0 && (border_sum / border_count - centre).norm() > 1e-6) {
    wrist = (border_sum / border_count - centre).normalized();
    out->touches_border = true;
  }
  out->wrist_direction = wrist;
  const double cut = o.wrist_cut_factor * r;
  for (int y = 0; y < box.height; ++y) {
    uint8_t* row = b.filled.ptr<uint8_t>(y);
    for (int x = 0; x < box.width; ++x)
      if (row[x] != 0 && (Eigen::Vector2d(x + x0, y + y0) - centre).dot(wrist) > cut) row[x] = 0;
  }
  b.contours.clear();
  cv::findContours(b.filled, b.contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  largest = LargestContour(b.contours);
  if (largest < 0) {
    out->message = "no contour after the wrist cut";
    return Status::Ok();
  }
  const std::vector<cv::Point>& contour = b.contours[largest];
  const int n = static_cast<int>(contour.size());
  out->contour.reserve(n);
  for (const cv::Point& p : contour) out->contour.emplace_back(p.x + x0, p.y + y0);

  // 3D palm.
  b.palm_depths.clear();
  const int pr = std::max(1, static_cast<int>(r / 3));
  for (int y = static_cast<int>(centre.y()) - pr; y <= static_cast<int>(centre.y()) + pr; ++y)
    for (int x = static_cast<int>(centre.x()) - pr; x <= static_cast<int>(centre.x()) + pr; ++x)
      if (depth.Contains(x, y) && InRange(depth.at(x, y), o) && depth.at(x, y) <= near + o.slab_m)
        b.palm_depths.push_back(depth.at(x, y));
  const double palm_z =
      (b.palm_depths.empty() ? near : Median(b.palm_depths)) + o.palm_depth_offset_m;
  const Eigen::Vector2d palm_joint_px = centre - o.palm_axis_offset_factor * r * wrist;
  out->palm_m = camera.Unproject(palm_joint_px.x(), palm_joint_px.y(), palm_z);
  out->palm_radius_m = r * palm_z / camera.fx;
  out->found = true;

  // 5. k-curvature candidates.
  const int k =
      std::max(3, std::min(static_cast<int>(std::lround(o.k_m * camera.fx / near)), n / 8));
  out->k_px = k;
  if (n < 8 * 3) return Status::Ok();
  const double cos_max = std::cos(o.max_tip_angle_rad);
  const double min_distance = o.min_tip_distance_factor * r;
  std::vector<char> is_candidate(n, 0);
  for (int i = 0; i < n; ++i) {
    const cv::Point& p = contour[i];
    const cv::Point& a = contour[(i - k + n) % n];
    const cv::Point& c = contour[(i + k) % n];
    const Eigen::Vector2d pa(a.x - p.x, a.y - p.y), pc(c.x - p.x, c.y - p.y);
    const double norms = pa.norm() * pc.norm();
    if (norms <= 0 || pa.dot(pc) / norms < cos_max) continue;
    const Eigen::Vector2d pg(p.x + x0, p.y + y0);
    const double d = (pg - centre).norm();
    if (d < min_distance || (pg - centre).dot(wrist) > cut - 2) continue;
    // A tip sticks out: farther from the palm than both its neighbours (a valley is nearer).
    const Eigen::Vector2d c0(centre.x() - x0, centre.y() - y0);
    if (d <= (Eigen::Vector2d(a.x, a.y) - c0).norm() ||
        d <= (Eigen::Vector2d(c.x, c.y) - c0).norm())
      continue;
    const int mx = (a.x + c.x) / 2, my = (a.y + c.y) / 2;
    if (b.filled.at<uint8_t>(my, mx) == 0) continue;  // a valley, not a tip
    is_candidate[i] = 1;
    out->candidates.push_back(i);
  }
  if (out->candidates.empty()) return Status::Ok();

  // 6. Runs of candidates along the (closed) contour; a run's tip is its point farthest from
  // the palm centre. Start after a gap so no run is split at index 0.
  const int gap = std::max(1, k / 2);
  int start = 0;
  while (start < n && is_candidate[start]) ++start;
  if (start == n) return Status::Ok();  // every point a candidate: a tiny round blob
  std::vector<ContourFingertip> tips;
  int best = -1, since = gap + 1;
  double best_d = -1;
  auto flush = [&]() {
    if (best < 0) return;
    ContourFingertip t;
    t.tip_px = Eigen::Vector2d(contour[best].x + x0, contour[best].y + y0);
    tips.push_back(t);
    best = -1;
    best_d = -1;
  };
  for (int s = 1; s <= n; ++s) {
    const int i = (start + s) % n;
    if (!is_candidate[i]) {
      if (++since > gap) flush();
      continue;
    }
    since = 0;
    const double d = (Eigen::Vector2d(contour[i].x + x0, contour[i].y + y0) - centre).norm();
    if (d > best_d) {
      best_d = d;
      best = i;
    }
  }
  flush();
  for (ContourFingertip& t : tips) {
    const Eigen::Vector2d v = t.tip_px - centre;
    t.angle_rad = std::atan2(Cross(-wrist, v), (-wrist).dot(v));
    t.distance_ratio = v.norm() / std::max(r, 1e-9);
  }
  if (static_cast<int>(tips.size()) > o.max_fingers) {
    std::sort(tips.begin(), tips.end(), [](const ContourFingertip& a, const ContourFingertip& c) {
      return a.distance_ratio > c.distance_ratio;
    });
    tips.resize(o.max_fingers);
  }
  if (tips.empty()) return Status::Ok();

  // 7. Naming, and the shape evidence for left or right.
  out->fingertips = std::move(tips);
  NameContourFingers(o, o.handedness, out);
  out->right_log_odds = HandednessEvidence(o, out->fingertips);
  tips = std::move(out->fingertips);

  // 8. 3D tips.
  for (ContourFingertip& t : tips) {
    double z = DepthAlong(depth, t.tip_px, centre, k, near, o);
    if (z <= 0) z = palm_z - o.palm_depth_offset_m;
    z += o.tip_depth_offset_m;
    t.tip_m = camera.Unproject(t.tip_px.x(), t.tip_px.y(), z);
  }
  out->fingertips = std::move(tips);
  return Status::Ok();
}

}  // namespace gausshand
