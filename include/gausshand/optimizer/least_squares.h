// Damped least squares: the one Levenberg-Marquardt / Gauss-Newton loop of the project, used
// by the IK fit of a pose to detections (detection/pose_fit.h), model fitting (both the
// per-frame pose refinement and the joint shape-and-poses fit, fitting/model_fitting.h) and
// motion retargeting (synth/motion.h). The per-frame tracker maximizes its energy with its
// own gradient solver (optimizer/optimizer.h), not with this one.
//
// A problem is a cost c(x) = sum of squared residuals (any fixed factor is the problem's
// choice) on parameters x of any type, with a local parametrization: the problem linearizes
// at x into the normal equations A = J^T J, g = J^T r (plus terms of its own, e.g. priors),
// and `Plus(x, delta)` is the manifold step (a rotation stepped as a left increment, DOFs
// clamped into their limits, a step clipped to a trust region). One iteration:
//
//   1. (A, g, c) = Linearize(x); the problem may re-compute correspondences here (ICP-like
//      fits); c is then the cost with those correspondences.
//   2. Up to `max_attempts` times: solve (A + D(lambda)) delta = -g with
//      D_kk = lambda (A_kk + diagonal_floor) (Marquardt) or lambda (Levenberg), plus the
//      problem's fixed regularization `extra_diagonal` (not scaled by lambda). A solution
//      that is not finite, or a point Plus rejects, multiplies lambda by
//      `damping_increase_invalid`. Otherwise x' = Plus(x, delta); with `monotonic` the step
//      is accepted when c(x') < c (lambda = max(lambda * damping_decrease /
//      damping_decrease_divisor, min_damping)),
//      else rejected (lambda *= damping_increase); without it every step is accepted
//      (damped Gauss-Newton with a fixed lambda).
//   3. Stop when no attempt was accepted (kNoImprovingStep), the relative decrease
//      (c - c') / c of an accepted step is below `function_tolerance`, |delta| is below
//      `parameter_tolerance`, or after `max_iterations` iterations.
//
// Each iteration starts from min(lambda, iteration_start_max_damping), and lambda stays in
// [min_damping, max_damping]. Everything is deterministic; the loop allocates only the
// normal equations' matrices (none for a fixed-size problem). The loop is a template on the
// parameter type and the size (Eigen::Dynamic or a compile-time size such as kNumDofs), so a
// fixed-size problem keeps fixed-size Eigen matrices.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "gausshand/core/status.h"

namespace gausshand {

// How the damping enters the normal equations.
enum class DampingForm {
  kMarquardt,  // A_kk + lambda (A_kk + diagonal_floor): scale-invariant
  kLevenberg,  // A_kk + lambda
};

struct LeastSquaresOptions {
  int max_iterations = 50;    // linearizations
  int max_attempts = 10;      // damped solves per iteration before giving up
  double initial_damping = 1e-3;
  double damping_increase = 10.0;          // lambda *= this after a rejected step
  double damping_increase_invalid = 10.0;  // ... after a non-finite solve or a rejected Plus
  // After an accepted step lambda = lambda * damping_decrease / damping_decrease_divisor (a
  // fraction such as 1/3 is then exact: lambda / 3 and lambda * (1.0 / 3) differ in the last
  // bit, which the tracking that follows a pose fit can amplify).
  double damping_decrease = 0.3;
  double damping_decrease_divisor = 1.0;
  double min_damping = 1e-7;               // lower bound after a decrease
  double max_damping = std::numeric_limits<double>::infinity();  // upper bound after an increase
  // Each iteration starts from at most this damping (infinity: it continues from the last
  // one). Useful when the linearization changes between iterations (re-found
  // correspondences), so that a step that failed on the last ones says little.
  double iteration_start_max_damping = std::numeric_limits<double>::infinity();
  DampingForm damping_form = DampingForm::kMarquardt;
  double diagonal_floor = 1e-12;  // Marquardt: added to A_kk so that a zero column is damped
  // true: a step is kept only when it lowers the cost (Levenberg-Marquardt); false: every
  // finite step is kept and lambda does not change (damped Gauss-Newton; no cost evaluated
  // except once at the end, for the summary).
  bool monotonic = true;
  double function_tolerance = 0.0;   // stop when (c - c') / c of an accepted step is below
  double parameter_tolerance = 0.0;  // stop when |delta| of an accepted step is below
  bool IsValid(std::string* error) const;
};

enum class LeastSquaresTermination {
  kMaxIterations,       // max_iterations reached
  kFunctionTolerance,   // an accepted step lowered the cost by less than function_tolerance
  kParameterTolerance,  // an accepted step was shorter than parameter_tolerance
  kNoImprovingStep,     // max_attempts damped steps, none lowered the cost: a local minimum
};

// "max_iterations", "function_tolerance", "parameter_tolerance", "no_improving_step".
const char* TerminationName(LeastSquaresTermination termination);

struct LeastSquaresSummary {
  double initial_cost = 0.0;  // at the first linearization
  double final_cost = 0.0;    // at the returned parameters (last linearization's correspondences)
  int iterations = 0;         // linearizations
  int accepted_steps = 0;
  int cost_evaluations = 0;   // Evaluate calls (candidates, and the final one when not monotonic)
  LeastSquaresTermination termination = LeastSquaresTermination::kMaxIterations;
  // True unless the iteration limit stopped the loop.
  bool converged() const { return termination != LeastSquaresTermination::kMaxIterations; }
};

// What happened in one iteration, for OnIteration.
struct LeastSquaresIteration {
  int iteration = 0;         // 0-based
  double start_cost = 0.0;   // the linearization's cost
  double cost = 0.0;         // after the iteration (start_cost when no step was accepted)
  bool accepted = false;
  double damping = 0.0;      // after the iteration
};

// A least-squares problem on parameters of type `Parameters` with a tangent space of
// dimension `N` (Eigen::Dynamic: NumTangent() says).
template <class Parameters, int N = Eigen::Dynamic>
class LeastSquaresProblem {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;

  // The linear model at x: (J^T J + any regularization) delta = -(J^T r + ...).
  struct NormalEquations {
    Matrix A;
    Vector g;
    // Empty, or NumTangent() fixed terms added to A_kk after the damping (e.g. 1 on
    // parameters held fixed, whose columns of J are zero).
    Eigen::VectorXd extra_diagonal;
  };

  virtual ~LeastSquaresProblem() = default;
  // Tangent dimension (only read when N is Eigen::Dynamic).
  virtual int NumTangent() const { return N; }
  // The cost at x and the normal equations there (A sized NumTangent() square).
  virtual double Linearize(const Parameters& x, NormalEquations* equations) = 0;
  // The cost at x, with the correspondences of the last Linearize.
  virtual double Evaluate(const Parameters& x) = 0;
  // x (+) delta into *out; false when delta does not give a valid point.
  virtual bool Plus(const Parameters& x, const Vector& delta, Parameters* out) = 0;
  // Called after every iteration with the parameters it ended at (records, progress).
  virtual void OnIteration(const Parameters& /*x*/, const LeastSquaresIteration& /*iteration*/) {}
};

// Minimizes problem's cost from *x; *x is the result. An error only for invalid options.
template <class Parameters, int N>
Status MinimizeLeastSquares(const LeastSquaresOptions& options,
                            LeastSquaresProblem<Parameters, N>* problem, Parameters* x,
                            LeastSquaresSummary* summary);

// ---- implementation ----

template <class Parameters, int N>
Status MinimizeLeastSquares(const LeastSquaresOptions& options,
                            LeastSquaresProblem<Parameters, N>* problem, Parameters* x,
                            LeastSquaresSummary* summary) {
  using Problem = LeastSquaresProblem<Parameters, N>;
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("least squares options: " + error);
  LeastSquaresSummary s;
  typename Problem::NormalEquations eq;
  typename Problem::Matrix damped;
  typename Problem::Vector delta;
  Parameters candidate = *x;
  double damping = options.initial_damping;
  double cost = std::numeric_limits<double>::quiet_NaN();
  bool stopped = false;
  for (int it = 0; it < options.max_iterations && !stopped; ++it) {
    damping = std::min(damping, options.iteration_start_max_damping);
    cost = problem->Linearize(*x, &eq);
    if (it == 0) s.initial_cost = cost;
    s.iterations = it + 1;
    LeastSquaresIteration report;
    report.iteration = it;
    report.start_cost = cost;
    const bool extra = eq.extra_diagonal.size() > 0;
    for (int attempt = 0; attempt < options.max_attempts && !report.accepted; ++attempt) {
      damped = eq.A;
      for (int k = 0; k < damped.rows(); ++k) {
        const double d = options.damping_form == DampingForm::kMarquardt
                             ? damping * (eq.A(k, k) + options.diagonal_floor)
                             : damping;
        damped(k, k) += extra ? d + eq.extra_diagonal[k] : d;
      }
      delta = damped.ldlt().solve(-eq.g);
      if (!delta.allFinite() || !problem->Plus(*x, delta, &candidate)) {
        damping = std::min(damping * options.damping_increase_invalid, options.max_damping);
        continue;
      }
      if (!options.monotonic) {
        std::swap(*x, candidate);
        report.accepted = true;
        ++s.accepted_steps;
        if (delta.norm() < options.parameter_tolerance) {
          s.termination = LeastSquaresTermination::kParameterTolerance;
          stopped = true;
        }
        break;
      }
      const double c = problem->Evaluate(candidate);
      ++s.cost_evaluations;
      if (c < cost) {
        const double decrease = (cost - c) / std::max(cost, 1e-300);
        std::swap(*x, candidate);
        cost = c;
        damping = std::max(damping * options.damping_decrease / options.damping_decrease_divisor,
                           options.min_damping);
        report.accepted = true;
        ++s.accepted_steps;
        if (decrease < options.function_tolerance) {
          s.termination = LeastSquaresTermination::kFunctionTolerance;
          stopped = true;
        } else if (delta.norm() < options.parameter_tolerance) {
          s.termination = LeastSquaresTermination::kParameterTolerance;
          stopped = true;
        }
      } else {
        damping = std::min(damping * options.damping_increase, options.max_damping);
      }
    }
    report.cost = cost;
    report.damping = damping;
    problem->OnIteration(*x, report);
    if (!report.accepted) {
      s.termination = LeastSquaresTermination::kNoImprovingStep;
      stopped = true;
    }
  }
  if (!options.monotonic && s.iterations > 0) {
    cost = problem->Evaluate(*x);
    ++s.cost_evaluations;
  }
  s.final_cost = cost;
  if (summary != nullptr) *summary = s;
  return Status::Ok();
}

}  // namespace gausshand
