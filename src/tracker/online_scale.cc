// The hand's size while tracking (OnlineScaleOptions, docs/tracking.md "Hand size").
#include <algorithm>
#include <cmath>

#include "tracker_impl.h"

namespace gausshand {
namespace {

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
  auto fail = [&](const char* m) { return Invalid(error, std::string("online scale options: ") + m); };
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
  if (settled_interval < 1 || settled_after < 0) return fail("need settled_interval >= 1 and settled_after >= 0");
  if (!(coverage_weight >= 0 && std::isfinite(coverage_weight))) return fail("coverage_weight must be >= 0");
  if (!(finger_coverage_weight >= 0 && std::isfinite(finger_coverage_weight)))
    return fail("finger_coverage_weight must be >= 0");
  if (!(min_finger > 0 && max_finger >= min_finger && std::isfinite(max_finger) && min_finger <= 1 &&
        max_finger >= 1))
    return fail("need 0 < min_finger <= 1 <= max_finger");
  return true;
}

void Tracker::Impl::UpdateShape(TrackResult* r) {
  const OnlineScaleOptions& so = options.online_scale;
  const int interval = scale.averaged >= so.settled_after ? so.settled_interval : so.interval;
  if (!so.enabled || !r->tracked || r->similarity_confidence < so.min_confidence ||
      ++scale.frames_since_measurement < interval)
    return;
  scale.frames_since_measurement = 0;
  if (so.finger_lengths && scale.finger_next && scale.averaged >= so.min_averaged) {
    r->scale_measured = MeasureFinger(r->dofs, scale.next_finger, &r->evaluations);
    scale.next_finger = (scale.next_finger + 1) % kNumFingers;
  } else {
    r->scale_measured = MeasureScale(r->dofs, &r->evaluations);
  }
  scale.finger_next = !scale.finger_next;
  bool rebuild = std::abs(scale.hand_scale / model_scale - 1.0) > so.rebuild_change;
  for (int f = 0; f < kNumFingers; ++f)
    rebuild = rebuild || std::abs(scale.finger_lengths[f] / model_fingers[f] - 1.0) > so.rebuild_change;
  if (rebuild) SetModelShape(scale.hand_scale, scale.finger_lengths);
}

void Tracker::Impl::SetModelShape(double scale, const std::array<double, kNumFingers>& fingers) {
  const double ratio = scale / model_scale;
  if (has_pose && ratio != 1.0) {
    // The next frame starts from the same hand, the palm where it was. (Finger lengths
    // change no DOF: the joint angles stay.)
    if (has_previous) previous = tracker_internal::RescaleAboutPalm(skeleton, previous, ratio);
    last = tracker_internal::RescaleAboutPalm(skeleton, last, ratio);
  }
  model = scale == 1.0 ? base_model : ScaleModel(base_model, scale);
  for (int f = 0; f < kNumFingers; ++f)
    if (fingers[f] != 1.0) model = ScaleFingerModel(model, f, fingers[f]);
  model_fingers = fingers;
  skeleton = Skeleton(model.skeleton);
  if (guide) guide->SetSkeleton(skeleton);  // the IK fits the tracked hand's size
  auto rebuilt = std::make_unique<Energy>(model, options.energy);
  // The new energy gets the last frame's data, which LastModelProjection evaluates.
  if (has_frame) rebuilt->ShareFrame(*energy);
  energy = std::move(rebuilt);
  scale_energy_lo.reset();
  finger_workers.clear();
  scale_energy_mid.reset();
  finger_energy_mid.reset();
  scale_energy_hi.reset();
  model_scale = scale;
}

// The energy options of a shape measurement: E_cov weighed by `coverage_weight` times E_sim.
EnergyOptions Tracker::Impl::ScaleEnergyOptions(double coverage_weight) const {
  EnergyOptions eo = options.energy;
  eo.coverage_weight = coverage_weight * eo.similarity_weight;
  return eo;
}

// Refines each of three candidate shapes (energies[k] from starts[k]) alike: refine_evaluations
// each, without E_smo, whose prediction was made with the current shape; their final
// energies in e. False when one is not finite.
bool Tracker::Impl::RefineCandidates(const Dofs starts[3], Energy* const energies[3],
                                     int* evaluations, double e[3]) {
  OptimizerOptions refine = options.optimizer;
  refine.max_evaluations = options.online_scale.refine_evaluations;
  for (int k = 0; k < 3; ++k) energies[k]->ShareFrame(*energy);  // this frame's data, computed once by TrackHand
  // Independent: one energy each (TrackerOptions::num_threads).
  OptimizationSummary s[3];
#pragma omp parallel for num_threads(options.num_threads) if (options.num_threads > 1)
  for (int k = 0; k < 3; ++k) s[k] = MaximizeEnergy(refine, starts[k], nullptr, energies[k]);
  for (int k = 0; k < 3; ++k) {
    *evaluations += s[k].evaluations;
    if (!std::isfinite(s[k].energy)) return false;
    e[k] = s[k].energy;
  }
  return true;
}

// One measurement of the hand's scale on this frame (OnlineScaleOptions); false when the
// energies give none.
bool Tracker::Impl::MeasureScale(const Dofs& pose, int* evaluations) {
  const OnlineScaleOptions& o = options.online_scale;
  if (!scale_energy_lo) {
    const EnergyOptions eo = ScaleEnergyOptions(o.coverage_weight);
    scale_energy_lo = std::make_unique<Energy>(ScaleModel(model, 1.0 - o.step), eo);
    scale_energy_mid = std::make_unique<Energy>(model, eo);
    scale_energy_hi = std::make_unique<Energy>(ScaleModel(model, 1.0 + o.step), eo);
  }
  double e[3];
  Energy* energies[3] = {scale_energy_lo.get(), scale_energy_mid.get(), scale_energy_hi.get()};
  const Dofs starts[3] = {tracker_internal::RescaleAboutPalm(skeleton, pose, 1.0 - o.step), pose,
                          tracker_internal::RescaleAboutPalm(skeleton, pose, 1.0 + o.step)};
  if (!RefineCandidates(starts, energies, evaluations, e)) return false;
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
bool Tracker::Impl::MeasureFinger(const Dofs& pose, int f, int* evaluations) {
  const OnlineScaleOptions& o = options.online_scale;
  const EnergyOptions eo = ScaleEnergyOptions(o.finger_coverage_weight);
  if (!finger_energy_mid) finger_energy_mid = std::make_unique<Energy>(model, eo);
  Energy shorter(ScaleFingerModel(model, f, 1.0 - o.step), eo);
  Energy longer(ScaleFingerModel(model, f, 1.0 + o.step), eo);
  Energy* energies[3] = {&shorter, finger_energy_mid.get(), &longer};
  double e[3];
  const Dofs starts[3] = {pose, pose, pose};
  if (!RefineCandidates(starts, energies, evaluations, e)) return false;
  const double curvature = e[0] - 2.0 * e[1] + e[2];
  if (!(curvature < 0.0)) return false;
  const double x = std::clamp((e[0] - e[2]) / (2.0 * curvature), -1.0, 1.0);
  UpdateLogAverage(o, model_fingers[f] * (1.0 + o.step * x), -curvature, o.min_finger, o.max_finger,
                   &scale.finger_lengths[f], &scale.finger_information[f]);
  return true;
}

}  // namespace gausshand
