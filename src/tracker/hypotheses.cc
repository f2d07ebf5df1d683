#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "gausshand/core/rotation.h"
#include "gausshand/detection/pose_fit.h"
#include "tracker_impl.h"

namespace gausshand {
namespace tracker_internal {
namespace {

// Angle (radians, image plane) that turns "fingers up" (image -y) onto the long axis of the
// segmented blob, towards its longer end (the fingers reach farther from the blob's centre
// than the wrist, whose forearm is cut); *both_ways when the two ends are too alike to
// tell. False when the blob is too small or round to have an axis.
bool BlobAxisAngle(const HandSegmentation& seg, double* angle, bool* both_ways) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (int y = seg.y_begin; y < seg.y_end; ++y) {
    for (int x = seg.x_begin; x < seg.x_end; ++x) {
      if (!seg.mask.at(x, y)) continue;
      n += 1;
      sx += x;
      sy += y;
      sxx += static_cast<double>(x) * x;
      sxy += static_cast<double>(x) * y;
      syy += static_cast<double>(y) * y;
    }
  }
  if (n < 50) return false;
  const double mx = sx / n, my = sy / n;
  const double cxx = sxx / n - mx * mx, cxy = sxy / n - mx * my, cyy = syy / n - my * my;
  const double diff = cxx - cyy;
  const double spread = std::sqrt(diff * diff + 4 * cxy * cxy);
  if (spread < 0.2 * (cxx + cyy)) return false;  // nearly round: no reliable axis
  const double theta = 0.5 * std::atan2(2 * cxy, diff);  // major axis direction (x, y)
  double dx = std::cos(theta), dy = std::sin(theta);
  // Robust extents (2nd and 98th percentiles) on both sides of the centre.
  std::vector<double> t;
  t.reserve(static_cast<size_t>(n));
  for (int y = seg.y_begin; y < seg.y_end; ++y)
    for (int x = seg.x_begin; x < seg.x_end; ++x)
      if (seg.mask.at(x, y)) t.push_back((x - mx) * dx + (y - my) * dy);
  const size_t lo = t.size() / 50, hi = t.size() - 1 - t.size() / 50;
  std::nth_element(t.begin(), t.begin() + lo, t.end());
  const double t_lo = t[lo];
  std::nth_element(t.begin(), t.begin() + hi, t.end());
  const double t_hi = t[hi];
  const double reach_plus = t_hi, reach_minus = -t_lo;
  if (reach_minus > reach_plus) {
    dx = -dx;
    dy = -dy;
  }
  *both_ways = std::max(reach_plus, reach_minus) < 1.15 * std::min(reach_plus, reach_minus);
  // R_z(phi) (0, -1) = (sin phi, -cos phi) = (dx, dy).
  *angle = std::atan2(dx, -dy);
  return true;
}

// `pose` turned by `angle` about the camera's optical axis through `pivot_m`.
Dofs TurnInImagePlane(const Dofs& pose, const Eigen::Vector3d& pivot_m, double angle) {
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Dofs d = pose;
  d.segment<3>(3) = LogSO3(Rz * ExpSO3(pose.segment<3>(3)));
  d.head<3>() = pivot_m + Rz * (pose.head<3>() - pivot_m);
  return d;
}

// An upright start with the fingers spread and the thumb out (about the synthesizer's
// `adbadd` spread).
Dofs SpreadOpen(const Dofs& upright) {
  Dofs d = upright;
  const double abduction[kNumFingers] = {0.0, 0.28, 0.05, -0.23, -0.35};
  for (int f = 1; f < kNumFingers; ++f) d[FingerDof(f, 1)] = abduction[f];
  d[FingerDof(0, 0)] = -0.17;
  d[FingerDof(0, 1)] = 0.7;
  return d;
}

// `pose` moved in the image plane (x, y) so that the centroid of its model Gaussians,
// weighted by their size (what a view of the hand sees most of), lies on `target_m` (the
// blob's centroid): the palm on the blob's centroid is off by centimetres for an open hand
// with spread fingers, whose centroid lies towards the fingers.
Dofs CentredOnBlob(const HandModel& model, const Skeleton& skeleton, const Dofs& pose,
                   const Eigen::Vector3d& target_m) {
  PoseKinematics kin;
  skeleton.Compute(pose, &kin);
  std::vector<WorldGaussian> g;
  PoseGaussians(model, kin, &g);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weight = 0.0;
  for (const WorldGaussian& w : g) {
    if (w.part == kPartForearm) continue;
    const double a = w.covariance.trace();
    sum += a * w.mean;
    weight += a;
  }
  if (!(weight > 0)) return pose;
  Dofs d = pose;
  const Eigen::Vector3d shift = target_m - sum / weight;
  d[0] += shift.x();
  d[1] += shift.y();
  return d;
}

}  // namespace

Dofs ConstantVelocity(const Dofs& last, const Dofs& previous) {
  Dofs p = last + (last - previous);
  const Eigen::Matrix3d Rl = ExpSO3(last.segment<3>(3)), Rp = ExpSO3(previous.segment<3>(3));
  p.segment<3>(3) = LogSO3(Rl * Rp.transpose() * Rl);
  return p;
}

Eigen::Vector3d PalmCentre(const Skeleton& skeleton, const Dofs& pose) {
  PoseKinematics kin;
  skeleton.Compute(pose, &kin);
  return 0.5 * (kin.world_from_bone[8].translation() + kin.world_from_bone[9].translation());
}

// The skeleton grows about its root (the translation DOFs), so the root moves along the
// root-to-palm vector.
Dofs RescaleAboutPalm(const Skeleton& skeleton, const Dofs& pose, double ratio) {
  Dofs out = pose;
  out.head<3>() += (1.0 - ratio) * (PalmCentre(skeleton, pose) - pose.head<3>());
  return out;
}

void BlobHypotheses(const HandModel& model, const Skeleton& skeleton, const HandSegmentation& hand,
                    bool open_hand_starts, std::vector<Hypothesis>* out) {
  // The palm facing the camera with the fingers up, and the same turned in the image plane
  // so the fingers lie along the blob's long axis (with open_hand_starts each with the
  // fingers together and spread, each moved so that its model's centroid lies on the
  // blob's). They do not depend on the part labels, so they are tried beside the detection
  // hypotheses too (labels can put the wrist on the fingers) and compete by energy.
  const Eigen::Vector3d palm = hand.centroid_m + Eigen::Vector3d(0, 0, 0.01);
  const Dofs upright = CanonicalFacingPose(skeleton, palm);
  // With open_hand_starts, each direction also with the fingers spread: a real open palm is
  // seldom held with the fingers together, and a start with them together converges to a
  // bunched fit.
  std::vector<Dofs> starts = {upright};
  if (open_hand_starts) starts.push_back(SpreadOpen(upright));
  auto Centre = [&](const Dofs& d) { return open_hand_starts ? CentredOnBlob(model, skeleton, d, palm) : d; };
  for (const Dofs& s : starts) out->push_back({Centre(s), "blob"});
  double angle = 0.0;
  bool both_ways = true;
  if (BlobAxisAngle(hand, &angle, &both_ways)) {
    // The axis is biased by the thumb: also try +-20 degrees around it.
    std::vector<double> directions = {angle};
    if (both_ways) directions.push_back(angle + M_PI);
    for (double a : directions) {
      for (double offset : {0.0, -0.35, 0.35}) {
        const double turn = std::remainder(a + offset, 2.0 * M_PI);
        if (std::abs(turn) > 0.2)
          for (const Dofs& s : starts) out->push_back({Centre(TurnInImagePlane(s, palm, turn)), "blob_axis"});
      }
    }
  }
}

bool ContactStart(const Skeleton& skeleton, const Dofs& pose, int* finger, Dofs* out) {
  const HandJoints j = ComputeJoints(skeleton, pose);
  const Eigen::Vector3d thumb_tip = j.positions[kThumbTip];
  constexpr double kInContact = 0.025;  // metres: that finger already touches the thumb
  int best = -1;
  double best_distance = 0.0;
  for (int f = 1; f < kNumFingers; ++f) {
    const int knuckle = kIndexProximal + 5 * (f - 1);  // proximal, intermediate, distal, tip follow
    const Eigen::Vector3d& tip = j.positions[knuckle + 3];
    double length = 0.0;
    for (int k = knuckle; k < knuckle + 3; ++k) length += (j.positions[k + 1] - j.positions[k]).norm();
    const double d = (thumb_tip - j.positions[knuckle]).norm();
    if ((tip - thumb_tip).norm() < kInContact || d > 0.9 * length) continue;
    if (best < 0 || d < best_distance) {
      best = f;
      best_distance = d;
    }
  }
  if (best < 0) return false;
  Dofs start = pose;
  const int q = FingerDof(best);  // MCP flexion, abduction, PIP, DIP
  start[q] = 0.75;
  start[q + 2] = 0.95;
  start[q + 3] = 0.55;
  const int first_free = kIndexIntermediate + 5 * (best - 1);  // its intermediate, distal, tip
  std::vector<PointTarget> targets;
  for (int k = 0; k < kNumJoints; ++k) {
    if (k >= first_free && k < first_free + 3) continue;
    targets.push_back(JointTarget(skeleton, k, j.positions[k], 1.0));
  }
  targets.push_back(JointTarget(skeleton, first_free + 2, thumb_tip, 2.0));
  PoseFitOptions o;
  o.max_iterations = 15;
  o.prior = pose;
  PoseFitSummary summary;
  if (!FitPoseToPoints(skeleton, targets, o, &start, &summary).ok() || !AllFinite(start)) return false;
  *finger = best;
  *out = start;
  return true;
}

}  // namespace tracker_internal

Dofs CanonicalFacingPose(const Skeleton& skeleton, const Eigen::Vector3d& palm_center_m) {
  PoseKinematics kin;
  skeleton.Compute(Dofs::Zero(), &kin);
  const Eigen::Vector3d fingers = skeleton.Fingertip(kin, 2).normalized();  // wrist at origin
  Eigen::Vector3d back = kin.world_from_bone[8].linear().col(1);            // OpenXR +Y: back of hand
  back = (back - back.dot(fingers) * fingers).normalized();
  Eigen::Matrix3d from, to;
  from << fingers, back, fingers.cross(back);
  to.col(0) = Eigen::Vector3d(0, -1, 0);
  to.col(1) = Eigen::Vector3d(0, 0, 1);
  to.col(2) = to.col(0).cross(to.col(1));
  const Eigen::Matrix3d R = to * from.transpose();
  Dofs d = Dofs::Zero();
  for (int f = 1; f < kNumFingers; ++f) {
    d[FingerDof(f, 0)] = 0.15;
    d[FingerDof(f, 2)] = 0.2;
    d[FingerDof(f, 3)] = 0.1;
  }
  d.segment<3>(3) = LogSO3(R);
  d.head<3>() = palm_center_m - R * tracker_internal::PalmCentre(skeleton, Dofs::Zero());
  return d;
}

std::vector<Hypothesis> Tracker::Impl::MakeHypotheses(const Prediction& prediction,
                                                     const TrackingGuidance& guidance) const {
  std::vector<Hypothesis> hypotheses;
  if (has_pose) {
    hypotheses.push_back({last, "previous"});
    if (has_previous && options.constant_velocity_hypothesis)
      hypotheses.push_back({prediction.dofs, "constant_velocity"});
  }
  for (const Hypothesis& h : guidance.hypotheses)
    if (AllFinite(h.dofs)) hypotheses.push_back(h);
  // No pose, or the last frame was lost: starts on the blob.
  if (!has_pose || lost_frames > 0) {
    if (options.views == TrackingViews::kColor)
      ColorStartHypotheses(&hypotheses);
    else
      tracker_internal::BlobHypotheses(model, skeleton, segmentation, options.open_hand_starts, &hypotheses);
  }
  return hypotheses;
}

OptimizationSummary Tracker::Impl::Fuse(std::vector<Hypothesis>* hypotheses, const Prediction& prediction,
                                        TrackResult* r) {
  const int max_optimized = has_pose ? options.max_optimized_hypotheses
                                     : options.max_optimized_start_hypotheses + (options.open_hand_starts ? 2 : 0);
  if (static_cast<int>(hypotheses->size()) > max_optimized) {
    // Keep the best starting energies (stable order on ties).
    std::vector<double> start(hypotheses->size());
    for (size_t k = 0; k < hypotheses->size(); ++k) start[k] = energy->Evaluate((*hypotheses)[k].dofs, prediction.get(), nullptr, nullptr);
    std::vector<int> order(hypotheses->size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return start[a] > start[b]; });
    std::vector<Hypothesis> kept;
    for (int k = 0; k < max_optimized; ++k) kept.push_back((*hypotheses)[order[k]]);
    hypotheses->swap(kept);
  }
  const FusionSummary fusion = OptimizeHypotheses(options.optimizer, *hypotheses, prediction.get(), energy.get());
  r->best_hypothesis = fusion.best;
  r->best_hypothesis_source = (*hypotheses)[fusion.best].source;
  for (const OptimizationSummary& s : fusion.results) r->evaluations += s.evaluations;
  return fusion.results[fusion.best];
}

}  // namespace gausshand
