// Per-frame pose optimization: maximizes the tracking energy (energy/energy.h) from one or
// several starting poses (hypotheses) and keeps the best by energy ("late fusion",
// Sridhar et al. CVPR 2015, Sec. 6).
//
// The solver is gradient ascent with a diagonal Gauss-Newton-like preconditioner and step
// control: the search direction is p = D^-1 g with g = dE/d(theta) and
// D_kk = sum_i |d m_i / d theta_k|^2 (how far DOF k moves the model Gaussians' means), the
// step is scaled so that the model's means move by a root-mean-square distance `motion`
// (metres), a step is accepted only if it raises E (then `motion` grows), otherwise it is
// retried shorter. Optional L-BFGS memory (on the preconditioned problem) accelerates it.
// Rotation DOFs 3-5 step as a left-multiplied increment (ApplyStep); finger DOFs are
// clamped into their limits after each step when `clamp_to_limits`. The number of energy
// evaluations is bounded (`max_evaluations`), so a frame's cost is bounded; everything is
// deterministic (no randomness, no threads).
#pragma once

#include <string>
#include <vector>

#include "gausshand/energy/energy.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct OptimizerOptions {
  int max_evaluations = 30;         // energy+gradient evaluations per hypothesis
  double initial_motion_m = 0.004;  // RMS motion of the model means of the first step
  double max_motion_m = 0.02;       // largest RMS motion of one step
  double min_motion_m = 2e-5;       // stop when steps shrink below this
  double motion_increase = 1.6;     // after an accepted step
  double motion_decrease = 0.35;    // after a rejected one
  int lbfgs_memory = 5;             // 0 = plain preconditioned gradient ascent
  bool clamp_to_limits = true;
  bool IsValid(std::string* error) const;
};

struct OptimizationSummary {
  Dofs dofs = Dofs::Zero();
  double energy = 0.0;   // E at dofs
  EnergyTerms terms;
  double initial_energy = 0.0;
  int evaluations = 0;
  int accepted_steps = 0;
};

// Maximizes energy->Evaluate(., prediction, ., .) from `initial`; `prediction` is the pose
// E_smo pulls towards (null: no smoothness term). Precondition: energy->SetFrame was called.
OptimizationSummary MaximizeEnergy(const OptimizerOptions& options, const Dofs& initial,
                                   const Dofs* prediction, Energy* energy);

// A starting pose and where it came from ("previous", "constant_velocity", "detection", ...).
struct Hypothesis {
  Dofs dofs = Dofs::Zero();
  std::string source;
};

struct FusionSummary {
  int best = -1;  // index into results (-1 when there were no hypotheses)
  std::vector<OptimizationSummary> results;  // one per hypothesis, same order
};

// Optimizes every hypothesis (MaximizeEnergy, all against the same `prediction`, null: no
// E_smo) and keeps the one with the highest final energy (ties: the earlier one).
FusionSummary OptimizeHypotheses(const OptimizerOptions& options,
                                 const std::vector<Hypothesis>& hypotheses, const Dofs* prediction,
                                 Energy* energy);


}  // namespace gausshand
