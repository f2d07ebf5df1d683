#include "gausshand/optimizer/optimizer.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "gausshand/core/status.h"

namespace gausshand {
namespace {

// D_kk = sum_i |d m_i / d theta_k|^2 at `dofs`.
Dofs MeanMobility(const Energy& energy, const Dofs& dofs) {
  PoseKinematics kin;
  energy.skeleton().Compute(dofs, &kin);
  std::vector<WorldGaussian> world;
  PoseGaussians(energy.model(), kin, &world);
  Dofs d = Dofs::Zero();
  Eigen::Matrix<double, 3, kNumDofs> J;
  for (const WorldGaussian& g : world) {
    energy.skeleton().PointJacobian(kin, g.bone, g.mean, &J);
    d += J.colwise().squaredNorm().transpose();
  }
  const double floor = 1e-6 * d.maxCoeff() + 1e-12;
  for (int k = 0; k < kNumDofs; ++k) d[k] = std::max(d[k], floor);
  return d;
}

}  // namespace

bool OptimizerOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { return Invalid(error, std::string("optimizer options: ") + m); };
  if (max_evaluations < 1 || max_evaluations > 100000) return fail("max_evaluations must be in [1, 100000]");
  if (!(min_motion_m > 0 && initial_motion_m >= min_motion_m && max_motion_m >= initial_motion_m &&
        max_motion_m < 1.0))
    return fail("need 0 < min_motion_m <= initial_motion_m <= max_motion_m < 1 m");
  if (!(motion_increase >= 1.0 && motion_increase < 10)) return fail("motion_increase must be in [1, 10)");
  if (!(motion_decrease > 0 && motion_decrease < 1)) return fail("motion_decrease must be in (0, 1)");
  if (lbfgs_memory < 0 || lbfgs_memory > 50) return fail("lbfgs_memory must be in [0, 50]");
  return true;
}

OptimizationSummary MaximizeEnergy(const OptimizerOptions& o, const Dofs& initial, const Dofs* prediction,
                                   Energy* energy) {
  GH_CHECK(energy != nullptr, "energy is null");
  std::string error;
  GH_CHECK(o.IsValid(&error), error);
  const Skeleton& skeleton = energy->skeleton();
  const double n_means = std::max<size_t>(1, energy->model().gaussians.size());
  OptimizationSummary s;
  Dofs x = o.clamp_to_limits ? skeleton.Clamp(initial) : initial;
  Dofs g;
  EnergyTerms terms;
  double e = energy->Evaluate(x, prediction, &g, &terms);
  s.evaluations = 1;
  s.initial_energy = e;
  const Dofs D = MeanMobility(*energy, x);
  const Dofs sqrt_d = D.cwiseSqrt();
  const Dofs inv_sqrt_d = sqrt_d.cwiseInverse();
  // L-BFGS on F(z) = -E, z = D^(1/2) theta.
  std::deque<std::pair<Dofs, Dofs>> memory;  // (s, y)
  Dofs h = -inv_sqrt_d.cwiseProduct(g);
  double motion = o.initial_motion_m;
  bool have_direction = false;
  Dofs dir_z;
  while (s.evaluations < o.max_evaluations && motion >= o.min_motion_m) {
    if (!have_direction) {
      // Two-loop recursion: dir = -H h.
      Dofs q = h;
      const int m = static_cast<int>(memory.size());
      std::vector<double> alpha(m);
      for (int k = m - 1; k >= 0; --k) {
        const double rho = 1.0 / memory[k].second.dot(memory[k].first);
        alpha[k] = rho * memory[k].first.dot(q);
        q -= alpha[k] * memory[k].second;
      }
      if (m > 0) q *= memory.back().first.dot(memory.back().second) / memory.back().second.squaredNorm();
      for (int k = 0; k < m; ++k) {
        const double rho = 1.0 / memory[k].second.dot(memory[k].first);
        const double beta = rho * memory[k].second.dot(q);
        q += (alpha[k] - beta) * memory[k].first;
      }
      dir_z = -q;
      if (dir_z.dot(h) >= 0) {  // not a descent direction for F: fall back to the gradient
        memory.clear();
        dir_z = -h;
      }
      have_direction = true;
      if (!(dir_z.squaredNorm() > 0)) break;
    }
    // Step in z with RMS mean motion |dz| / sqrt(n) capped by `motion`; quasi-Newton steps
    // may be shorter when their natural length is.
    const double natural = dir_z.norm() / std::sqrt(n_means);
    const double length = memory.empty() ? motion : std::min(motion, natural);
    const Dofs dz = dir_z * (length / natural);
    const Dofs step = inv_sqrt_d.cwiseProduct(dz);
    Dofs x_new = ApplyStep(x, step);
    if (o.clamp_to_limits) x_new = skeleton.Clamp(x_new);
    Dofs g_new;
    EnergyTerms terms_new;
    const double e_new = energy->Evaluate(x_new, prediction, &g_new, &terms_new);
    ++s.evaluations;
    if (e_new > e) {
      const Dofs h_new = -inv_sqrt_d.cwiseProduct(g_new);
      // Actual step (the clamp may have shortened it; rotation: the increment used).
      Dofs actual = x_new - x;
      actual.segment<3>(3) = step.segment<3>(3);
      const Dofs sz = sqrt_d.cwiseProduct(actual);
      const Dofs yz = h_new - h;
      if (o.lbfgs_memory > 0 && sz.dot(yz) > 1e-10 * sz.norm() * yz.norm()) {
        memory.emplace_back(sz, yz);
        if (static_cast<int>(memory.size()) > o.lbfgs_memory) memory.pop_front();
      }
      x = x_new;
      e = e_new;
      g = g_new;
      h = h_new;
      terms = terms_new;
      ++s.accepted_steps;
      motion = std::min(motion * o.motion_increase, o.max_motion_m);
      have_direction = false;
    } else {
      motion = std::min(motion, length) * o.motion_decrease;
      if (!memory.empty()) {  // a failed quasi-Newton step: restart from the gradient
        memory.clear();
        have_direction = false;
      }
    }
  }
  s.dofs = x;
  s.energy = e;
  s.terms = terms;
  return s;
}

FusionSummary OptimizeHypotheses(const OptimizerOptions& options,
                                 const std::vector<Hypothesis>& hypotheses, const Dofs* prediction,
                                 Energy* energy) {
  FusionSummary f;
  f.results.reserve(hypotheses.size());
  for (size_t k = 0; k < hypotheses.size(); ++k) {
    f.results.push_back(MaximizeEnergy(options, hypotheses[k].dofs, prediction, energy));
    if (f.best < 0 || f.results.back().energy > f.results[f.best].energy) f.best = static_cast<int>(k);
  }
  return f;
}

}  // namespace gausshand
