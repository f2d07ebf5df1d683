#include "gausshand/tracker/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numeric>
#include <vector>

#include "gausshand/core/rotation.h"
#include "gausshand/detection/pose_fit.h"
#include "gausshand/projection/projection.h"

namespace gausshand {
namespace {

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// last + (last - previous); rotation R_last R_prev^T R_last.
Dofs ConstantVelocity(const Dofs& last, const Dofs& previous) {
  Dofs p = last + (last - previous);
  const Eigen::Matrix3d Rl = ExpSO3(last.segment<3>(3)), Rp = ExpSO3(previous.segment<3>(3));
  p.segment<3>(3) = LogSO3(Rl * Rp.transpose() * Rl);
  return p;
}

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

// The palm centre of `pose` (the middle of the middle metacarpal, as CanonicalFacingPose).
Eigen::Vector3d PalmCentre(const Skeleton& skeleton, const Dofs& pose) {
  PoseKinematics kin;
  skeleton.Compute(pose, &kin);
  return 0.5 * (kin.world_from_bone[8].translation() + kin.world_from_bone[9].translation());
}

// `pose` for a skeleton `ratio` times the size of `skeleton`, with the same joint angles and
// the palm centre where it was: the skeleton grows about its root (the translation DOFs),
// so the root moves along the root-to-palm vector.
Dofs RescaleAboutPalm(const Skeleton& skeleton, const Dofs& pose, double ratio) {
  Dofs out = pose;
  out.head<3>() += (1.0 - ratio) * (PalmCentre(skeleton, pose) - pose.head<3>());
  return out;
}

// One measurement into a forgetting average in log scale (OnlineScaleOptions): the weight
// joins the average's information (older weights forgotten by `memory`), and the estimate
// moves towards the measurement by at most `max_rate` of the way, within [lo, hi].
void UpdateLogAverage(const OnlineScaleOptions& o, double measured, double weight, double lo, double hi,
                      double* estimate, double* information) {
  *information = o.memory * *information + weight;
  const double rate = std::min(o.max_rate, weight / *information);
  const double log_estimate = std::log(*estimate) + rate * (std::log(measured) - std::log(*estimate));
  *estimate = std::clamp(std::exp(log_estimate), lo, hi);
}

}  // namespace

bool OnlineScaleOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = std::string("online scale options: ") + m;
    return false;
  };
  if (interval < 1) return fail("interval must be >= 1");
  if (!(min_confidence >= 0 && min_confidence <= 1)) return fail("min_confidence must be in [0, 1]");
  if (!(step > 0 && step < 0.5)) return fail("step must be in (0, 0.5)");
  if (refine_evaluations < 1) return fail("refine_evaluations must be >= 1");
  if (!(memory >= 0 && memory < 1)) return fail("memory must be in [0, 1)");
  if (!(max_rate > 0 && max_rate <= 1)) return fail("max_rate must be in (0, 1]");
  if (!(min_scale > 0 && max_scale >= min_scale && std::isfinite(max_scale) && min_scale <= 1 &&
        max_scale >= 1))
    return fail("need 0 < min_scale <= 1 <= max_scale");
  if (!(rebuild_change >= 0 && std::isfinite(rebuild_change))) return fail("rebuild_change must be >= 0");
  if (min_averaged < 0 || seek_streak < 1) return fail("need min_averaged >= 0 and seek_streak >= 1");
  if (!(coverage_weight >= 0 && std::isfinite(coverage_weight))) return fail("coverage_weight must be >= 0");
  if (!(finger_coverage_weight >= 0 && std::isfinite(finger_coverage_weight)))
    return fail("finger_coverage_weight must be >= 0");
  if (!(min_finger > 0 && max_finger >= min_finger && std::isfinite(max_finger) && min_finger <= 1 &&
        max_finger >= 1))
    return fail("need 0 < min_finger <= 1 <= max_finger");
  return true;
}

bool DetectionGuidanceOptions::IsValid(std::string* /*error*/) const { return true; }

bool TrackerOptions::IsValid(std::string* error) const {
  if (!segmentation.IsValid(error) || !quadtree.IsValid(error) || !energy.IsValid(error) ||
      !optimizer.IsValid(error) || !detection.IsValid(error) || !online_scale.IsValid(error) ||
      !plane_removal.IsValid(error))
    return false;
  auto fail = [&](const char* m) {
    if (error) *error = std::string("tracker options: ") + m;
    return false;
  };
  if (!(confidence_low >= 0 && confidence_high > confidence_low && confidence_high <= 1))
    return fail("need 0 <= confidence_low < confidence_high <= 1");
  if (!confidence.IsValid(error)) return false;
  if (!(lost_confidence >= 0 && lost_confidence <= 1)) return fail("lost_confidence must be in [0, 1]");
  if (max_lost_frames < 0) return fail("max_lost_frames must be >= 0");
  if (max_optimized_hypotheses < 1) return fail("max_optimized_hypotheses must be >= 1");
  if (max_optimized_start_hypotheses < 1) return fail("max_optimized_start_hypotheses must be >= 1");
  if (!(search_window_margin_px >= 0)) return fail("search_window_margin_px must be >= 0");
  if (finger_reset_evaluations < 1) return fail("finger_reset_evaluations must be >= 1");
  if (finger_refinements < 1) return fail("finger_refinements must be >= 1");
  if (!(finger_max_deficit >= 0 && std::isfinite(finger_max_deficit)))
    return fail("finger_max_deficit must be >= 0");
  if (!(finger_min_gain >= 0 && std::isfinite(finger_min_gain))) return fail("finger_min_gain must be >= 0");
  if (max_working_width < 0) return fail("max_working_width must be >= 0 (0 = input resolution)");
  if (!downsample.IsValid(error)) return false;
  if (contact_hypothesis_interval < 0) return fail("contact_hypothesis_interval must be >= 0");
  for (const auto& p : finger_proposals)
    for (double v : p)
      if (!std::isfinite(v)) return fail("finger_proposals must be finite");
  for (const auto& p : thumb_proposals)
    for (double v : p)
      if (!std::isfinite(v)) return fail("thumb_proposals must be finite");
  return true;
}

Status ReduceToWorkingResolution(const Frame& frame, const TrackerOptions& options, Frame* working,
                                 bool* reduced) {
  GH_CHECK(working != nullptr && reduced != nullptr && working != &frame, "working frame output");
  *reduced = false;
  const int factor = DownsampleFactor(frame.depth.width, options.max_working_width);
  // A frame that has been through plane removal already (GuidedTrack's working frame, given
  // to FindHand and Track) carries removed_by_planes at its depth's size: not again.
  const bool planes_done = !frame.removed_by_planes.empty() && frame.removed_by_planes.width == frame.depth.width &&
                           frame.removed_by_planes.height == frame.depth.height;
  const bool remove_planes = options.plane_removal.max_planes > 0 && !(factor <= 1 && planes_done);
  if (factor <= 1 && !remove_planes) return Status::Ok();
  working->index = frame.index;
  working->time_s = frame.time_s;
  working->color_views.clear();
  if (factor > 1) {
    GH_RETURN_IF_ERROR(DownsampleDepth(frame.depth, frame.depth_camera, factor, options.downsample,
                                       &working->depth, &working->depth_camera));
    working->removed_by_planes = DepthImage();
  } else {
    GH_RETURN_IF_ERROR(frame.Validate());
    working->depth = frame.depth;
    working->depth_camera = frame.depth_camera;
    working->removed_by_planes = frame.removed_by_planes;
  }
  if (remove_planes)
    RemoveLargePlanes(working->depth_camera, options.plane_removal, &working->depth, &working->removed_by_planes);
  *reduced = true;
  return Status::Ok();
}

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
    d[6 + 4 * f] = 0.15;
    d[6 + 4 * f + 2] = 0.2;
    d[6 + 4 * f + 3] = 0.1;
  }
  d.segment<3>(3) = LogSO3(R);
  d.head<3>() = palm_center_m - R * PalmCentre(skeleton, Dofs::Zero());
  return d;
}

// The contact start of TrackerOptions::contact_hypothesis_interval: false when no finger
// qualifies or the IK fails; else *finger (1..4) and *out.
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
  const int q = 6 + 4 * best;  // MCP flexion, abduction, PIP, DIP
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

struct Tracker::Impl {
  HandModel base_model;  // as created (hand_scale 1)
  HandModel model;       // base_model scaled by model_scale
  TrackerOptions options;
  Skeleton skeleton;
  std::unique_ptr<Energy> energy;
  HandSegmenter segmenter;
  HandSegmentation segmentation;
  ImageGaussians image;
  bool has_pose = false;
  bool has_previous = false;
  Dofs last = Dofs::Zero();
  Dofs previous = Dofs::Zero();
  int lost_frames = 0;
  Dofs result_dofs = Dofs::Zero();
  bool has_result = false;
  std::vector<Hypothesis> hypotheses;
  unsigned frame_counter = 0;  // frames tracked (schedules the rotating finger candidates)
  Frame working;  // the input reduced to the working resolution (when it is wider)
  std::vector<WorldGaussian> confidence_work;  // MeasureFitCues' buffer

  // Online scale (OnlineScaleOptions): the estimate, the scale the model is built at, and
  // the energies of the two neighbouring candidate scales (built at model_scale).
  OnlineScaleState scale;
  double model_scale = 1.0;
  std::array<double, kNumFingers> model_fingers{1.0, 1.0, 1.0, 1.0, 1.0};  // finger factors built in
  Camera frame_camera;     // the camera of the last frame given to energy->SetFrame
  bool has_frame = false;  // energy has a frame (LastModelProjection evaluates it)
  std::unique_ptr<Energy> scale_energy_lo, scale_energy_mid, scale_energy_hi, finger_energy_mid;

  Impl(const HandModel& m, const TrackerOptions& o)
      : base_model(m), model(m), options(o), skeleton(m.skeleton),
        energy(std::make_unique<Energy>(m, o.energy)) {}

  void ResetState() {
    has_pose = false;
    has_previous = false;
    lost_frames = 0;
  }
  void SetModelScale(double scale) { SetModelShape(scale, model_fingers); }
  void SetModelShape(double scale, const std::array<double, kNumFingers>& fingers);
  EnergyOptions ScaleEnergyOptions(double coverage_weight) const;
  bool RefineCandidates(const Frame& frame, const Dofs starts[3], Energy* const energies[3], int* evaluations,
                        double e[3]);
  bool MeasureScale(const Frame& frame, const Dofs& pose, int* evaluations);
  bool MeasureFinger(const Frame& frame, const Dofs& pose, int finger, int* evaluations);

  TrackResult Track(const Frame& frame, const TrackingGuidance& guidance);
  // Hand finding with the wrist hint and search window of the track (predicted pose).
  Status Segment(const Frame& frame, const Dofs& predicted, HandSegmentation* out);
  void RetryFingers(const TrackingGuidance& guidance, const Dofs* predicted,
                    OptimizationSummary* best, TrackResult* r);
};

void Tracker::Impl::RetryFingers(const TrackingGuidance& guidance, const Dofs* predicted,
                                 OptimizationSummary* best, TrackResult* r) {
  struct Candidate {
    Dofs dofs;
    Dofs prediction;
    double energy;
  };
  std::vector<Candidate> candidates;
  auto consider = [&](int f, const Dofs& c) {
    Dofs p = predicted ? *predicted : Dofs::Zero();
    for (int q = 0; q < 4; ++q) p[6 + 4 * f + q] = c[6 + 4 * f + q];
    energy->SetPrediction(predicted ? &p : nullptr);
    const double e = energy->Evaluate(c, nullptr, nullptr);
    ++r->evaluations;
    candidates.push_back({c, p, e});
  };
  const double kMinChange = 0.3;  // radians (sum over the finger's DOFs): else not a new start
  auto changed = [&](int f, const Dofs& c) {
    double d = 0;
    for (int q = 0; q < 4; ++q) d += std::abs(c[6 + 4 * f + q] - best->dofs[6 + 4 * f + q]);
    return d > kMinChange;
  };
  for (int f = 0; f < kNumFingers; ++f) {
    if (f > 0) {
      for (const std::array<double, 4>& proposal : options.finger_proposals) {
        Dofs c = best->dofs;
        for (int q = 0; q < 4; ++q)
          if (q != 1) c[6 + 4 * f + q] = proposal[q];
        if (changed(f, c)) consider(f, c);
      }
    } else {
      for (const std::array<double, 4>& proposal : options.thumb_proposals) {
        Dofs c = best->dofs;
        for (int q = 0; q < 4; ++q) c[6 + q] = proposal[q];
        if (changed(0, c)) consider(0, c);
      }
    }
    // The rotating finger also tries its neighbours' flexion and the proposals with the
    // abduction reset (a finger crossed over its neighbour).
    const bool extra = options.finger_extra_candidates && f == 1 + static_cast<int>(frame_counter % 4);
    if (extra) {
      for (int nb : {f - 1, f + 1}) {
        if (nb < 1 || nb >= kNumFingers) continue;
        Dofs c = best->dofs;
        for (int q = 0; q < 4; ++q)
          if (q != 1) c[6 + 4 * f + q] = best->dofs[6 + 4 * nb + q];
        if (changed(f, c)) consider(f, c);
      }
      for (const std::array<double, 4>& proposal : options.finger_proposals) {
        Dofs c = best->dofs;
        for (int q = 0; q < 4; ++q) c[6 + 4 * f + q] = proposal[q];
        if (changed(f, c)) consider(f, c);
      }
    }
    if (options.finger_hypotheses_from_guidance && options.detection.use_hypotheses) {
      for (const Hypothesis& h : guidance.hypotheses) {
        if (!AllFinite(h.dofs)) continue;
        Dofs c = best->dofs;
        c.segment<4>(6 + 4 * f) = h.dofs.segment<4>(6 + 4 * f);
        if (changed(f, c)) consider(f, c);
      }
    }
  }
  if (!candidates.empty()) {
    std::vector<int> order(candidates.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return candidates[a].energy > candidates[b].energy; });
    OptimizerOptions refine = options.optimizer;
    refine.max_evaluations = options.finger_reset_evaluations;
    const int n = std::min<int>(options.finger_refinements, static_cast<int>(order.size()));
    OptimizationSummary winner;
    double e_win = best->energy + options.finger_min_gain;
    bool found = false;
    for (int k = 0; k < n; ++k) {
      const Candidate& c = candidates[order[k]];
      if (c.energy < best->energy - options.finger_max_deficit) break;
      energy->SetPrediction(predicted ? &c.prediction : nullptr);
      const OptimizationSummary refined = MaximizeEnergy(refine, c.dofs, energy.get());
      r->evaluations += refined.evaluations;
      if (refined.energy > e_win) {
        e_win = refined.energy;
        winner = refined;
        found = true;
      }
    }
    if (found) {
      *best = winner;
      r->best_hypothesis_source += "+finger_reset";
    }
  }
  energy->SetPrediction(predicted);
}

void Tracker::Impl::SetModelShape(double scale, const std::array<double, kNumFingers>& fingers) {
  const double ratio = scale / model_scale;
  if (has_pose && ratio != 1.0) {
    // The next frame starts from the same hand, the palm where it was. (Finger lengths
    // change no DOF: the joint angles stay.)
    if (has_previous) previous = RescaleAboutPalm(skeleton, previous, ratio);
    last = RescaleAboutPalm(skeleton, last, ratio);
  }
  model = scale == 1.0 ? base_model : ScaleModel(base_model, scale);
  for (int f = 0; f < kNumFingers; ++f)
    if (fingers[f] != 1.0) model = ScaleFingerModel(model, f, fingers[f]);
  model_fingers = fingers;
  skeleton = Skeleton(model.skeleton);
  energy = std::make_unique<Energy>(model, options.energy);
  // The new energy gets the last frame's data, which LastModelProjection evaluates.
  if (has_frame) energy->SetFrame(frame_camera, image, segmentation, nullptr);
  scale_energy_lo.reset();
  scale_energy_mid.reset();
  finger_energy_mid.reset();
  scale_energy_hi.reset();
  model_scale = scale;
}

// One measurement of the hand's scale on this frame (OnlineScaleOptions); false when the
// energies give none.
EnergyOptions Tracker::Impl::ScaleEnergyOptions(double coverage_weight) const {
  EnergyOptions eo = options.energy;
  eo.coverage_weight = coverage_weight * eo.similarity_weight;
  return eo;
}

// Refines each of three candidate shapes (energies[k] from starts[k]) alike: refine_evaluations
// each, without E_smo, whose prediction was made with the current shape; their final
// energies in e. False when one is not finite.
bool Tracker::Impl::RefineCandidates(const Frame& frame, const Dofs starts[3], Energy* const energies[3],
                                     int* evaluations, double e[3]) {
  OptimizerOptions refine = options.optimizer;
  refine.max_evaluations = options.online_scale.refine_evaluations;
  for (int k = 0; k < 3; ++k) {
    energies[k]->SetFrame(frame.depth_camera, image, segmentation, nullptr);
    const OptimizationSummary s = MaximizeEnergy(refine, starts[k], energies[k]);
    *evaluations += s.evaluations;
    if (!std::isfinite(s.energy)) return false;
    e[k] = s.energy;
  }
  return true;
}

bool Tracker::Impl::MeasureScale(const Frame& frame, const Dofs& pose, int* evaluations) {
  const OnlineScaleOptions& o = options.online_scale;
  if (!scale_energy_lo) {
    const EnergyOptions eo = ScaleEnergyOptions(o.coverage_weight);
    scale_energy_lo = std::make_unique<Energy>(ScaleModel(model, 1.0 - o.step), eo);
    scale_energy_mid = std::make_unique<Energy>(model, eo);
    scale_energy_hi = std::make_unique<Energy>(ScaleModel(model, 1.0 + o.step), eo);
  }
  double e[3];
  Energy* energies[3] = {scale_energy_lo.get(), scale_energy_mid.get(), scale_energy_hi.get()};
  const Dofs starts[3] = {RescaleAboutPalm(skeleton, pose, 1.0 - o.step), pose,
                          RescaleAboutPalm(skeleton, pose, 1.0 + o.step)};
  if (!RefineCandidates(frame, starts, energies, evaluations, e)) return false;
  // Vertex of the parabola through (-1, e0), (0, e1), (1, e2). Inside the bracket it is
  // one measurement, weighted by the parabola's curvature: the energy's information about
  // the scale in this pose (an open hand says more about the hand's length than a fist).
  // Beyond it (or with the energy rising towards one end) it says only which way the scale
  // lies: while the average is young (fewer than `min_averaged` measurements) or after
  // `seek_streak` such readings the same way in a row, the model steps there and the
  // average starts again from the new size; else the reading is ignored as an outlier.
  OnlineScaleState& st = scale;
  ++st.measurements;
  const double curvature = e[0] - 2.0 * e[1] + e[2];
  const bool rising_up = e[2] > e[1] && e[1] > e[0], rising_down = e[0] > e[1] && e[1] > e[2];
  const double x = curvature < 0.0 ? (e[0] - e[2]) / (2.0 * curvature) : 0.0;
  if ((curvature < 0.0 && std::abs(x) >= 1.0) || (!(curvature < 0.0) && (rising_up || rising_down))) {
    const int direction = curvature < 0.0 ? (x > 0 ? 1 : -1) : (rising_up ? 1 : -1);
    st.streak = st.streak * direction > 0 ? st.streak + direction : direction;
    if (st.averaged < o.min_averaged || std::abs(st.streak) >= o.seek_streak) {
      st.hand_scale = std::clamp(model_scale * (1.0 + o.step * direction), o.min_scale, o.max_scale);
      st.information = 0.0;
      st.averaged = 0;
      st.streak = 0;
    }
    return true;
  }
  st.streak = 0;
  if (!(curvature < 0.0)) return false;
  ++st.averaged;
  UpdateLogAverage(o, model_scale * (1.0 + o.step * x), -curvature, o.min_scale, o.max_scale, &st.hand_scale,
                   &st.information);
  return true;
}

// One measurement of finger f's length on this frame (OnlineScaleOptions::finger_lengths);
// false when the energies give none (no curvature: the finger's length is not seen).
bool Tracker::Impl::MeasureFinger(const Frame& frame, const Dofs& pose, int f, int* evaluations) {
  const OnlineScaleOptions& o = options.online_scale;
  const EnergyOptions eo = ScaleEnergyOptions(o.finger_coverage_weight);
  if (!finger_energy_mid) finger_energy_mid = std::make_unique<Energy>(model, eo);
  Energy shorter(ScaleFingerModel(model, f, 1.0 - o.step), eo);
  Energy longer(ScaleFingerModel(model, f, 1.0 + o.step), eo);
  Energy* energies[3] = {&shorter, finger_energy_mid.get(), &longer};
  double e[3];
  const Dofs starts[3] = {pose, pose, pose};
  if (!RefineCandidates(frame, starts, energies, evaluations, e)) return false;
  const double curvature = e[0] - 2.0 * e[1] + e[2];
  if (!(curvature < 0.0)) return false;
  const double x = std::clamp((e[0] - e[2]) / (2.0 * curvature), -1.0, 1.0);
  UpdateLogAverage(o, model_fingers[f] * (1.0 + o.step * x), -curvature, o.min_finger, o.max_finger,
                   &scale.finger_lengths[f], &scale.finger_information[f]);
  return true;
}

Tracker::Tracker() = default;
Tracker::~Tracker() = default;

Status Tracker::Create(const HandModel& model, const TrackerOptions& options,
                       std::unique_ptr<Tracker>* tracker) {
  GH_CHECK(tracker != nullptr, "tracker output is null");
  std::string error;
  if (!model.IsValid(&error)) return Status::Error("hand model '" + model.name + "': " + error);
  if (model.gaussians.empty()) return Status::Error("hand model '" + model.name + "': has no Gaussians");
  if (!options.IsValid(&error)) return Status::Error(error);
  std::unique_ptr<Tracker> t(new Tracker());
  t->impl_ = std::make_unique<Impl>(model, options);
  *tracker = std::move(t);
  return Status::Ok();
}

TrackResult Tracker::Track(const Frame& frame) { return impl_->Track(frame, TrackingGuidance()); }
TrackResult Tracker::Track(const Frame& frame, const TrackingGuidance& guidance) {
  return impl_->Track(frame, guidance);
}
void Tracker::Reset() { impl_->ResetState(); }
void Tracker::ResetShape() {
  impl_->scale = OnlineScaleState();
  const std::array<double, kNumFingers> ones{1.0, 1.0, 1.0, 1.0, 1.0};
  if (impl_->model_scale != 1.0 || impl_->model_fingers != ones) impl_->SetModelShape(1.0, ones);
}
double Tracker::hand_scale() const { return impl_->model_scale; }
std::array<double, kNumFingers> Tracker::finger_lengths() const { return impl_->model_fingers; }
Status Tracker::Initialize(const Dofs& dofs) {
  if (!AllFinite(dofs)) return Status::Error("Tracker::Initialize: pose has non-finite DOFs");
  impl_->ResetState();
  impl_->has_pose = true;
  impl_->last = dofs;
  return Status::Ok();
}
bool Tracker::has_pose() const { return impl_->has_pose; }
TrackerHistory Tracker::history() const {
  TrackerHistory h;
  h.has_pose = impl_->has_pose;
  h.has_previous = impl_->has_previous;
  h.last = impl_->last;
  h.previous = impl_->previous;
  h.lost_frames = impl_->lost_frames;
  h.scale = impl_->scale;
  return h;
}
Status Tracker::set_history(const TrackerHistory& h) {
  if ((h.has_pose && !AllFinite(h.last)) || (h.has_previous && !AllFinite(h.previous)))
    return Status::Error("Tracker::set_history: pose has non-finite DOFs");
  if (h.lost_frames < 0) return Status::Error("Tracker::set_history: lost_frames < 0");
  const OnlineScaleOptions& o = impl_->options.online_scale;
  const OnlineScaleState& sc = h.scale;
  if (!(sc.hand_scale >= o.min_scale && sc.hand_scale <= o.max_scale))
    return Status::Error("Tracker::set_history: hand_scale outside [min_scale, max_scale]");
  if (sc.measurements < 0 || sc.averaged < 0 || sc.frames_since_measurement < 0 ||
      !(sc.information >= 0 && std::isfinite(sc.information)))
    return Status::Error("Tracker::set_history: negative scale measurements or information");
  bool fingers_differ = false;
  for (int f = 0; f < kNumFingers; ++f) {
    if (!(sc.finger_lengths[f] >= o.min_finger && sc.finger_lengths[f] <= o.max_finger))
      return Status::Error("Tracker::set_history: a finger length outside [min_finger, max_finger]");
    if (!(sc.finger_information[f] >= 0 && std::isfinite(sc.finger_information[f])))
      return Status::Error("Tracker::set_history: negative or non-finite finger information");
    fingers_differ = fingers_differ ||
                     std::abs(sc.finger_lengths[f] / impl_->model_fingers[f] - 1.0) > o.rebuild_change;
  }
  if (sc.next_finger < 0 || sc.next_finger >= kNumFingers)
    return Status::Error("Tracker::set_history: next_finger outside 0..4");
  impl_->has_pose = h.has_pose;
  impl_->has_previous = h.has_pose && h.has_previous;
  impl_->last = h.last;
  impl_->previous = h.previous;
  impl_->lost_frames = h.lost_frames;
  impl_->has_result = h.has_pose;  // the last result is the restored pose, or none
  if (h.has_pose) impl_->result_dofs = h.last;
  impl_->scale = h.scale;
  if (h.scale.hand_scale != impl_->model_scale || fingers_differ) {
    // The history's poses belong to its scale: rebuild without moving them.
    impl_->has_pose = false;
    impl_->SetModelShape(h.scale.hand_scale,
                         fingers_differ ? h.scale.finger_lengths : impl_->model_fingers);
    impl_->has_pose = h.has_pose;
  }
  return Status::Ok();
}
const HandModel& Tracker::model() const { return impl_->model; }
const TrackerOptions& Tracker::options() const { return impl_->options; }
const HandSegmentation& Tracker::last_segmentation() const { return impl_->segmentation; }
const ImageGaussians& Tracker::last_image_gaussians() const { return impl_->image; }

void Tracker::LastModelProjection(std::vector<Eigen::Vector2d>* means_px,
                                  std::vector<double>* sigmas_px) const {
  means_px->clear();
  sigmas_px->clear();
  if (!impl_->has_result) return;
  std::vector<double> depths;
  impl_->energy->Evaluate(impl_->result_dofs, nullptr, nullptr);
  impl_->energy->LastProjection(means_px, sigmas_px, &depths);
}

Status Tracker::Impl::Segment(const Frame& frame, const Dofs& predicted, HandSegmentation* out) {
  WristHint hint;
  PixelWindow window;
  bool use_window = false;
  // A lost track's pose is not trusted to cut the forearm or to bound the search.
  const bool trust_pose = has_pose && lost_frames == 0;
  const bool use_hint = trust_pose && options.wrist_hint_from_pose;
  if (trust_pose) {
    PoseKinematics kin;
    skeleton.Compute(predicted, &kin);
    hint.wrist_m = kin.world_from_bone[0].translation();
    hint.direction = (kin.world_from_bone[9].translation() - hint.wrist_m).normalized();
    const HandJoints joints = ComputeJoints(skeleton, kin, model.joint_radii);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : joints.positions) centre += p;
    hint.hand_centre_m = centre / kNumJoints;  // the pose is in the depth camera's frame
    if (options.search_window_margin_px > 0) {
      // The predicted joints' image box, widened by the margin.
      const Camera& c = frame.depth_camera;
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      use_window = true;
      for (const Eigen::Vector3d& q : joints.positions) {
        if (q.z() < kMinProjectionDepthM) {
          use_window = false;
          break;
        }
        const Eigen::Vector2d u = c.Project(q);
        x0 = std::min(x0, u.x());
        y0 = std::min(y0, u.y());
        x1 = std::max(x1, u.x());
        y1 = std::max(y1, u.y());
      }
      const double m = options.search_window_margin_px;
      if (use_window && x1 - x0 < 4.0 * c.width && y1 - y0 < 4.0 * c.height) {
        window.x_begin = static_cast<int>(std::floor(x0 - m));
        window.y_begin = static_cast<int>(std::floor(y0 - m));
        window.x_end = static_cast<int>(std::ceil(x1 + m));
        window.y_end = static_cast<int>(std::ceil(y1 + m));
      } else {
        use_window = false;
      }
    }
  }
  return segmenter.Segment(frame.depth, frame.depth_camera, options.segmentation, use_hint ? &hint : nullptr, out,
                           use_window ? &window : nullptr,
                           frame.removed_by_planes.empty() ? nullptr : &frame.removed_by_planes);
}

Status Tracker::FindHand(const Frame& input, HandSegmentation* out) {
  GH_CHECK(out != nullptr, "FindHand output is null");
  GH_RETURN_IF_ERROR(input.Validate());
  Impl& m = *impl_;
  bool reduced = false;
  GH_RETURN_IF_ERROR(ReduceToWorkingResolution(input, m.options, &m.working, &reduced));
  const Frame& frame = reduced ? m.working : input;
  Dofs predicted = m.last;
  if (m.has_pose && m.has_previous && m.options.constant_velocity_hypothesis)
    predicted = ConstantVelocity(m.last, m.previous);
  return m.Segment(frame, predicted, out);
}

TrackResult Tracker::Impl::Track(const Frame& input, const TrackingGuidance& guidance) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuMs();
  TrackResult r;
  r.fingertips.fill(Eigen::Vector3d::Zero());
  r.joints.positions.fill(Eigen::Vector3d::Zero());  // defined even when nothing is tracked
  r.joints.orientations.fill(Eigen::Quaterniond::Identity());
  r.status = input.Validate();
  if (!r.status.ok()) {
    r.message = r.status.message();
    return r;
  }
  bool reduced = false;
  r.status = ReduceToWorkingResolution(input, options, &working, &reduced);
  if (!r.status.ok()) {
    r.message = r.status.message();
    return r;
  }
  const Frame& frame = reduced ? working : input;
  // Prediction for the wrist cut and E_smo.
  Dofs predicted = last;
  if (has_pose && has_previous && options.constant_velocity_hypothesis)
    predicted = ConstantVelocity(last, previous);

  // 1. Hand finding (segmentation).
  auto t = std::chrono::steady_clock::now();
  if (guidance.segmentation != nullptr) {
    const HandSegmentation& given = *guidance.segmentation;
    if (given.mask.width != frame.depth.width || given.mask.height != frame.depth.height) {
      r.status = Status::Error("tracking guidance: the segmentation is " + std::to_string(given.mask.width) + "x" +
                               std::to_string(given.mask.height) + ", the working frame " +
                               std::to_string(frame.depth.width) + "x" + std::to_string(frame.depth.height));
      r.message = r.status.message();
      return r;
    }
    segmentation = given;
  } else {
    r.status = Segment(frame, predicted, &segmentation);
  }
  r.timing_ms.segmentation = MsSince(t);
  if (!r.status.ok()) {
    r.message = r.status.message();
    return r;
  }
  r.hand_found = segmentation.found;
  if (!segmentation.found) {
    r.message = "no hand: " + segmentation.message;
    image.gaussians.clear();
    has_result = false;
    if (++lost_frames > options.max_lost_frames) ResetState();
    r.timing_ms.total = MsSince(t0);
    r.timing_ms.cpu_total = ThreadCpuMs() - cpu0;
    return r;
  }

  // 2. Quadtree.
  t = std::chrono::steady_clock::now();
  DecomposeDepth(frame.depth, segmentation, options.quadtree, &image);
  std::string notes;
  if (guidance.part_probabilities != nullptr) {
    if (options.detection.use_part_probabilities) {
      r.status = AttachPartProbabilities(*guidance.part_probabilities, segmentation, &image);
      if (!r.status.ok()) {
        r.message = r.status.message();
        return r;
      }
    } else {
      notes += "part probabilities ignored (detection.use_part_probabilities = false); ";
    }
  }
  r.timing_ms.quadtree = MsSince(t);
  r.num_image_gaussians = static_cast<int>(image.gaussians.size());

  // 3. Hypotheses and optimization.
  t = std::chrono::steady_clock::now();
  hypotheses.clear();
  if (has_pose) {
    hypotheses.push_back({last, "previous"});
    if (has_previous && options.constant_velocity_hypothesis)
      hypotheses.push_back({predicted, "constant_velocity"});
  }
  if (!guidance.hypotheses.empty()) {
    if (options.detection.use_hypotheses) {
      for (const Hypothesis& h : guidance.hypotheses)
        if (AllFinite(h.dofs)) hypotheses.push_back(h);
    } else {
      notes += "guidance hypotheses ignored (detection.use_hypotheses = false); ";
    }
  }
  if (!has_pose || lost_frames > 0) {
    // No pose (or the last frame was lost): the palm facing the camera with the fingers
    // up, and the same turned in the image plane so the fingers lie along the blob's long
    // axis. They do not depend on the part labels, so they are tried beside the detection
    // hypotheses too (labels can put the wrist on the fingers) and compete by energy.
    const Eigen::Vector3d palm = segmentation.centroid_m + Eigen::Vector3d(0, 0, 0.01);
    const Dofs upright = CanonicalFacingPose(skeleton, palm);
    hypotheses.push_back({upright, "blob"});
    double angle = 0.0;
    bool both_ways = true;
    if (BlobAxisAngle(segmentation, &angle, &both_ways)) {
      // The axis is biased by the thumb: also try +-20 degrees around it.
      std::vector<double> directions = {angle};
      if (both_ways) directions.push_back(angle + M_PI);
      for (double a : directions) {
        for (double offset : {0.0, -0.35, 0.35}) {
          const double turn = std::remainder(a + offset, 2.0 * M_PI);
          if (std::abs(turn) > 0.2) hypotheses.push_back({TurnInImagePlane(upright, palm, turn), "blob_axis"});
        }
      }
    }
  }
  energy->SetFrame(frame.depth_camera, image, segmentation, has_pose ? &predicted : nullptr);
  frame_camera = frame.depth_camera;
  has_frame = true;
  const int max_optimized = has_pose ? options.max_optimized_hypotheses : options.max_optimized_start_hypotheses;
  if (static_cast<int>(hypotheses.size()) > max_optimized) {
    // Keep the best starting energies (stable order on ties).
    std::vector<double> start(hypotheses.size());
    for (size_t k = 0; k < hypotheses.size(); ++k) start[k] = energy->Evaluate(hypotheses[k].dofs, nullptr, nullptr);
    std::vector<int> order(hypotheses.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return start[a] > start[b]; });
    std::vector<Hypothesis> kept;
    for (int k = 0; k < max_optimized; ++k) kept.push_back(hypotheses[order[k]]);
    hypotheses.swap(kept);
  }
  const FusionSummary fusion = OptimizeHypotheses(options.optimizer, hypotheses, energy.get());
  r.timing_ms.optimization = MsSince(t);
  OptimizationSummary best = fusion.results[fusion.best];
  r.best_hypothesis = fusion.best;
  r.best_hypothesis_source = hypotheses[fusion.best].source;
  for (const OptimizationSummary& s : fusion.results) r.evaluations += s.evaluations;
  ++frame_counter;
  if (has_pose && options.contact_hypothesis_interval > 0 &&
      frame_counter % static_cast<unsigned>(options.contact_hypothesis_interval) == 0) {
    int finger = 0;
    Dofs contact;
    if (ContactStart(skeleton, best.dofs, &finger, &contact)) {
      Dofs p = predicted;
      p.segment<4>(6) = contact.segment<4>(6);
      p.segment<4>(6 + 4 * finger) = contact.segment<4>(6 + 4 * finger);
      energy->SetPrediction(&p);
      const OptimizationSummary c = MaximizeEnergy(options.optimizer, contact, energy.get());
      energy->SetPrediction(&predicted);
      r.evaluations += c.evaluations;
      if (c.energy > best.energy + options.finger_min_gain) {
        best = c;
        r.best_hypothesis_source += "+contact";
      }
    }
  }
  if (options.finger_resets) RetryFingers(guidance, has_pose ? &predicted : nullptr, &best, &r);
  r.dofs = best.dofs;
  r.energy = best.terms;
  r.similarity_confidence =
      SimilarityConfidence(best.terms.similarity, options.confidence_low, options.confidence_high);
  PoseKinematics kin;
  skeleton.Compute(r.dofs, &kin);
  r.joints = ComputeJoints(skeleton, kin, model.joint_radii);
  // The confidence (tracker/confidence.h): the cues of the final pose, and its agreement
  // with the last pose when that was tracked.
  ConfidenceCues& cues = r.confidence_cues;
  cues.similarity = best.terms.similarity;
  cues.coverage = best.terms.coverage;
  cues.shape_score = segmentation.hand_score;
  for (const HandCandidate& c : segmentation.candidates)
    if (c.chosen) cues.shape_score -= options.segmentation.evidence.continuity_weight * c.evidence.continuity;
  cues.has_previous = has_pose && lost_frames == 0;
  if (cues.has_previous) {
    const HandJoints before = ComputeJoints(skeleton, last);
    double sum = 0.0;
    for (int k = 0; k < kNumJoints; ++k) sum += (r.joints.positions[k] - before.positions[k]).norm();
    cues.motion_mm = 1e3 * sum / kNumJoints;
  }
  MeasureFitCues(model, kin, frame.depth_camera, frame.depth, image, segmentation, options.confidence,
                 &confidence_work, &cues);
  r.confidence = ConfidenceFromCues(cues, options.confidence);
  for (int f = 0; f < kNumFingers; ++f) r.fingertips[f] = r.joints.positions[FingertipJoints()[f]];
  result_dofs = r.dofs;
  has_result = true;

  // 4. State.
  previous = last;
  has_previous = has_pose;
  last = r.dofs;
  has_pose = true;
  r.tracked = r.confidence >= options.lost_confidence;
  r.hand_scale = model_scale;
  const OnlineScaleOptions& so = options.online_scale;
  if (so.enabled && r.tracked && r.similarity_confidence >= so.min_confidence &&
      ++scale.frames_since_measurement >= so.interval) {
    scale.frames_since_measurement = 0;
    if (so.finger_lengths && scale.finger_next && scale.averaged >= so.min_averaged) {
      r.scale_measured = MeasureFinger(frame, r.dofs, scale.next_finger, &r.evaluations);
      scale.next_finger = (scale.next_finger + 1) % kNumFingers;
    } else {
      r.scale_measured = MeasureScale(frame, r.dofs, &r.evaluations);
    }
    scale.finger_next = !scale.finger_next;
    bool rebuild = std::abs(scale.hand_scale / model_scale - 1.0) > so.rebuild_change;
    for (int f = 0; f < kNumFingers; ++f)
      rebuild = rebuild || std::abs(scale.finger_lengths[f] / model_fingers[f] - 1.0) > so.rebuild_change;
    if (rebuild) SetModelShape(scale.hand_scale, scale.finger_lengths);
  }
  if (r.tracked) {
    lost_frames = 0;
  } else {
    notes += "low confidence " + std::to_string(r.confidence) + "; ";
    if (++lost_frames > options.max_lost_frames) ResetState();
  }
  r.message = notes;
  if (!r.tracked && r.message.empty()) r.message = "not tracked";
  r.timing_ms.total = MsSince(t0);
  r.timing_ms.cpu_total = ThreadCpuMs() - cpu0;
  return r;
}

}  // namespace gausshand
