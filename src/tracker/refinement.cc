// The refinement after the late fusion: the whole-hand contact hypothesis and the per-finger
// hypotheses (TrackerOptions, docs/tracking.md).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <omp.h>

#include "tracker_impl.h"

namespace gausshand {

void Tracker::Impl::TryContact(const Prediction& prediction, OptimizationSummary* best, TrackResult* r) {
  if (!prediction.valid || options.contact_hypothesis_interval <= 0 ||
      frame_counter % static_cast<unsigned>(options.contact_hypothesis_interval) != 0)
    return;
  int finger = 0;
  Dofs contact;
  if (!tracker_internal::ContactStart(skeleton, best->dofs, &finger, &contact)) return;
  // E_smo's prediction of the thumb and that finger moves with the contact start.
  Dofs p = prediction.dofs;
  p.segment<4>(FingerDof(0)) = contact.segment<4>(FingerDof(0));
  p.segment<4>(FingerDof(finger)) = contact.segment<4>(FingerDof(finger));
  const OptimizationSummary c = MaximizeEnergy(options.optimizer, contact, &p, energy.get());
  r->evaluations += c.evaluations;
  if (c.energy > best->energy + options.finger_min_gain) {
    *best = c;
    r->best_hypothesis_source += "+contact";
  }
}

void Tracker::Impl::RetryFingers(const TrackingGuidance& guidance, const Prediction& prediction,
                                 OptimizationSummary* best, TrackResult* r) {
  const Dofs* predicted = prediction.get();
  struct Candidate {
    Dofs dofs;
    Dofs prediction;
    double energy;
  };
  std::vector<Candidate> candidates;
  auto consider = [&](int f, const Dofs& c) {
    // E_smo's prediction of the changed finger is the candidate's: the jump itself costs
    // nothing and the data decide.
    Dofs p = predicted ? *predicted : Dofs::Zero();
    p.segment<4>(FingerDof(f)) = c.segment<4>(FingerDof(f));
    const double e = energy->Evaluate(c, predicted ? &p : nullptr, nullptr, nullptr);
    ++r->evaluations;
    candidates.push_back({c, p, e});
  };
  const double kMinChange = 0.3;  // radians (sum over the finger's DOFs): else not a new start
  auto changed = [&](int f, const Dofs& c) {
    double d = 0;
    for (int q = 0; q < 4; ++q) d += std::abs(c[FingerDof(f, q)] - best->dofs[FingerDof(f, q)]);
    return d > kMinChange;
  };
  for (int f = 0; f < kNumFingers; ++f) {
    if (f > 0) {
      for (const std::array<double, 4>& proposal : options.finger_proposals) {
        Dofs c = best->dofs;
        for (int q = 0; q < 4; ++q)
          if (q != 1) c[FingerDof(f, q)] = proposal[q];
        if (changed(f, c)) consider(f, c);
      }
    } else {
      for (const std::array<double, 4>& proposal : options.thumb_proposals) {
        Dofs c = best->dofs;
        for (int q = 0; q < 4; ++q) c[FingerDof(0, q)] = proposal[q];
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
          if (q != 1) c[FingerDof(f, q)] = best->dofs[FingerDof(nb, q)];
        if (changed(f, c)) consider(f, c);
      }
      for (const std::array<double, 4>& proposal : options.finger_proposals) {
        Dofs c = best->dofs;
        for (int q = 0; q < 4; ++q) c[FingerDof(f, q)] = proposal[q];
        if (changed(f, c)) consider(f, c);
      }
    }
    if (options.finger_hypotheses_from_guidance) {
      for (const Hypothesis& h : guidance.hypotheses) {
        if (!AllFinite(h.dofs)) continue;
        Dofs c = best->dofs;
        c.segment<4>(FingerDof(f)) = h.dofs.segment<4>(FingerDof(f));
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
    // The best candidates within finger_max_deficit of the fused energy, best first.
    std::vector<const Candidate*> chosen;
    const int n = std::min<int>(options.finger_refinements, static_cast<int>(order.size()));
    for (int k = 0; k < n && candidates[order[k]].energy >= best->energy - options.finger_max_deficit; ++k)
      chosen.push_back(&candidates[order[k]]);
    // Refined independently (TrackerOptions::num_threads): on the calling thread with the
    // tracker's energy, on each other thread with an energy of its own over the same frame
    // (the same model and options, so the same results).
    const int threads = std::max(1, std::min<int>(options.num_threads, static_cast<int>(chosen.size())));
    while (static_cast<int>(finger_workers.size()) < threads - 1)
      finger_workers.push_back(std::make_unique<Energy>(model, options.energy));
    for (int t = 0; t + 1 < threads; ++t) finger_workers[t]->ShareFrame(*energy);
    std::vector<OptimizationSummary> refined(chosen.size());
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (threads > 1)
    for (int k = 0; k < static_cast<int>(chosen.size()); ++k) {
      const int t = threads > 1 ? omp_get_thread_num() : 0;
      Energy* e = t == 0 ? energy.get() : finger_workers[t - 1].get();
      refined[k] = MaximizeEnergy(refine, chosen[k]->dofs, predicted ? &chosen[k]->prediction : nullptr, e);
    }
    OptimizationSummary winner;
    double e_win = best->energy + options.finger_min_gain;
    bool found = false;
    for (const OptimizationSummary& s : refined) {
      r->evaluations += s.evaluations;
      if (s.energy > e_win) {
        e_win = s.energy;
        winner = s;
        found = true;
      }
    }
    if (found) {
      *best = winner;
      r->best_hypothesis_source += "+finger_reset";
    }
  }
}

}  // namespace gausshand
