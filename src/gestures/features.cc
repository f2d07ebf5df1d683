#include "gausshand/gestures/features.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace gausshand {
namespace {

constexpr double kPi = 3.14159265358979323846;

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (na < 1e-12 || nb < 1e-12) return 0.0;
  const double c = std::clamp(a.dot(b) / (na * nb), -1.0, 1.0);
  return std::acos(c);
}

std::vector<std::string> MakeFeatureNames() {
  std::vector<std::string> n;
  const auto& fingers = FingerNames();
  for (const auto& f : fingers) n.push_back("curl_rad." + f);
  for (const auto& f : fingers) n.push_back("bend_rad." + f);
  for (const auto& f : fingers) n.push_back("extension." + f);
  for (const auto& f : fingers) n.push_back("extended." + f);
  for (const auto& f : fingers) {
    n.push_back("direction." + f + ".lateral");
    n.push_back("direction." + f + ".forward");
    n.push_back("direction." + f + ".normal");
  }
  for (const auto& f : fingers) {
    n.push_back("direction_camera." + f + ".x");
    n.push_back("direction_camera." + f + ".y");
    n.push_back("direction_camera." + f + ".z");
  }
  for (const auto& f : fingers) {
    n.push_back("direction_image." + f + ".x");
    n.push_back("direction_image." + f + ".y");
  }
  for (int f = 1; f < kNumFingers; ++f) n.push_back("tip_distance." + fingers[f]);
  for (int f = 1; f < kNumFingers; ++f) n.push_back("tip_distance_norm." + fingers[f]);
  for (const auto& f : fingers) n.push_back("tip_to_palm_norm." + f);
  n.push_back("spread.thumb_index");
  n.push_back("spread.index_middle");
  n.push_back("spread.middle_ring");
  n.push_back("spread.ring_little");
  n.push_back("thumb.out_norm");
  n.push_back("thumb_tip.lateral");
  n.push_back("thumb_tip.forward");
  n.push_back("thumb_tip.normal");
  n.push_back("extended_count");
  n.push_back("openness");
  n.push_back("palm_length_m");
  n.push_back("palm.position.x");
  n.push_back("palm.position.y");
  n.push_back("palm.position.z");
  n.push_back("palm.normal.x");
  n.push_back("palm.normal.y");
  n.push_back("palm.normal.z");
  n.push_back("palm.forward.x");
  n.push_back("palm.forward.y");
  n.push_back("palm.forward.z");
  n.push_back("palm.facing_camera");
  return n;
}

// First joint of each finger's chain: thumb metacarpal, then the metacarpals.
constexpr std::array<int, kNumFingers> kChainStart = {kThumbMetacarpal, kIndexMetacarpal,
                                                      kMiddleMetacarpal, kRingMetacarpal,
                                                      kLittleMetacarpal};
constexpr std::array<int, kNumFingers> kChainLength = {4, 5, 5, 5, 5};  // joints incl. tip

}  // namespace

bool FeatureOptions::IsValid(std::string* error) const {
  if (!(extended_threshold > 0 && extended_threshold < 1))
    return Invalid(error, "extended_threshold must be in (0, 1)");
  if (!(thumb_extended_threshold > 0 && thumb_extended_threshold < 1))
    return Invalid(error, "thumb_extended_threshold must be in (0, 1)");
  if (!std::isfinite(thumb_lateral_threshold))
    return Invalid(error, "thumb_lateral_threshold must be finite");
  if (!(thumb_max_bend_rad > 0 && thumb_max_bend_rad <= kPi))
    return Invalid(error, "thumb_max_bend_rad must be in (0, pi]");
  if (!(finger_max_bend_rad > 0 && finger_max_bend_rad <= kPi))
    return Invalid(error, "finger_max_bend_rad must be in (0, pi]");
  return true;
}

const std::array<std::string, kNumFingers>& FingerNames() {
  static const std::array<std::string, kNumFingers> names = {"thumb", "index", "middle", "ring",
                                                             "little"};
  return names;
}

const std::vector<std::string>& FeatureNames() {
  static const std::vector<std::string> names = MakeFeatureNames();
  return names;
}

int FeatureIndex(const std::string& name) {
  static const std::unordered_map<std::string, int> index = [] {
    std::unordered_map<std::string, int> m;
    const auto& n = FeatureNames();
    for (size_t i = 0; i < n.size(); ++i) m[n[i]] = static_cast<int>(i);
    return m;
  }();
  auto it = index.find(name);
  return it == index.end() ? -1 : it->second;
}

Status ComputePoseFeatures(const HandJoints& joints, Handedness handedness,
                           const FeatureOptions& options, PoseFeatures* out) {
  GH_CHECK(out != nullptr, "features output is null");
  std::string error;
  GH_CHECK(options.IsValid(&error), error);
  const auto& p = joints.positions;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!p[j].allFinite())
      return Status::Error("pose features: joint " + JointNames()[j] + " is not finite");
  }
  PoseFeatures& f = *out;
  // Palm frame.
  const Eigen::Vector3d forward_raw = p[kMiddleProximal] - p[kWrist];
  const double palm_length = forward_raw.norm();
  if (palm_length < 1e-4)
    return Status::Error("pose features: wrist and middle knuckle coincide");
  const Eigen::Vector3d forward = forward_raw / palm_length;
  Eigen::Vector3d lateral = p[kIndexProximal] - p[kLittleProximal];
  lateral -= lateral.dot(forward) * forward;
  if (lateral.norm() < 1e-5)
    return Status::Error("pose features: index and little knuckles coincide");
  lateral.normalize();
  // For the right hand (thumb towards +lateral, fingers +forward), the palm side is
  // lateral x forward; the mirror image flips it.
  const double sign = handedness == Handedness::kRight ? 1.0 : -1.0;
  const Eigen::Vector3d normal = sign * lateral.cross(forward);
  f.palm.position_m = p[kPalm];
  f.palm.camera_from_palm.col(0) = lateral;
  f.palm.camera_from_palm.col(1) = forward;
  f.palm.camera_from_palm.col(2) = normal;
  f.palm.palm_length_m = palm_length;
  const Eigen::Matrix3d palm_from_camera = f.palm.camera_from_palm.transpose();

  // Fingers.
  const double thumb_out = (p[kThumbTip] - p[kIndexProximal]).norm() / palm_length;
  const Eigen::Vector3d thumb_tip = palm_from_camera * (p[kThumbTip] - p[kPalm]) / palm_length;
  f.extended_count = 0;
  f.openness = 0.0;
  for (int k = 0; k < kNumFingers; ++k) {
    const int s = kChainStart[k];
    const int n = kChainLength[k];
    double curl = 0.0;
    for (int i = 1; i + 1 < n; ++i)
      curl += AngleBetween(p[s + i] - p[s + i - 1], p[s + i + 1] - p[s + i]);
    f.curl_rad[k] = curl;
    // Extension uses one angle over long baselines (the first bone's direction against
    // the direction from the second joint to the tip), which joint noise barely moves.
    const double bend = AngleBetween(p[s + 1] - p[s], p[s + n - 1] - p[s + 1]);
    f.bend_rad[k] = bend;
    const double max_bend = k == 0 ? options.thumb_max_bend_rad : options.finger_max_bend_rad;
    f.extension[k] = std::clamp(1.0 - bend / max_bend, 0.0, 1.0);
    if (k == 0) {
      f.extended[k] = f.extension[k] > options.thumb_extended_threshold &&
                      thumb_tip.x() > options.thumb_lateral_threshold;
    } else {
      f.extended[k] = f.extension[k] > options.extended_threshold;
    }
    const int base = k == 0 ? s : s + 1;  // thumb: metacarpal joint; fingers: proximal
    Eigen::Vector3d d = p[s + n - 1] - p[base];
    d = d.norm() > 1e-9 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::Zero();
    f.direction_camera[k] = d;
    f.direction_palm[k] = palm_from_camera * d;
    f.tip_distance_m[k] = k == 0 ? 0.0 : (p[FingertipJoints()[k]] - p[kThumbTip]).norm();
    f.extended_count += f.extended[k] ? 1 : 0;
    f.openness += f.extension[k] / kNumFingers;
  }

  // Flat values, FeatureNames() order.
  std::vector<double>& v = f.values;
  v.clear();
  v.reserve(FeatureNames().size());
  for (int k = 0; k < kNumFingers; ++k) v.push_back(f.curl_rad[k]);
  for (int k = 0; k < kNumFingers; ++k) v.push_back(f.bend_rad[k]);
  for (int k = 0; k < kNumFingers; ++k) v.push_back(f.extension[k]);
  for (int k = 0; k < kNumFingers; ++k) v.push_back(f.extended[k] ? 1.0 : 0.0);
  for (int k = 0; k < kNumFingers; ++k)
    for (int a = 0; a < 3; ++a) v.push_back(f.direction_palm[k][a]);
  for (int k = 0; k < kNumFingers; ++k)
    for (int a = 0; a < 3; ++a) v.push_back(f.direction_camera[k][a]);
  for (int k = 0; k < kNumFingers; ++k) {
    const Eigen::Vector2d d = f.direction_camera[k].head<2>();
    const double norm = d.norm();
    v.push_back(norm > 1e-9 ? d.x() / norm : 0.0);
    v.push_back(norm > 1e-9 ? d.y() / norm : 0.0);
  }
  for (int k = 1; k < kNumFingers; ++k) v.push_back(f.tip_distance_m[k]);
  for (int k = 1; k < kNumFingers; ++k) v.push_back(f.tip_distance_m[k] / palm_length);
  for (int k = 0; k < kNumFingers; ++k)
    v.push_back((p[FingertipJoints()[k]] - p[kPalm]).norm() / palm_length);
  for (int k = 0; k + 1 < kNumFingers; ++k)
    v.push_back(AngleBetween(f.direction_palm[k], f.direction_palm[k + 1]));
  v.push_back(thumb_out);
  for (int a = 0; a < 3; ++a) v.push_back(thumb_tip[a]);
  v.push_back(f.extended_count);
  v.push_back(f.openness);
  v.push_back(palm_length);
  for (int a = 0; a < 3; ++a) v.push_back(p[kPalm][a]);
  for (int a = 0; a < 3; ++a) v.push_back(normal[a]);
  for (int a = 0; a < 3; ++a) v.push_back(forward[a]);
  v.push_back(-normal.z());
  GH_CHECK(v.size() == FeatureNames().size(), "feature table out of sync");
  return Status::Ok();
}

}  // namespace gausshand
