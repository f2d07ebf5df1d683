#include "gausshand/optimizer/least_squares.h"

namespace gausshand {

bool LeastSquaresOptions::IsValid(std::string* error) const {
  if (max_iterations < 0) return Invalid(error, "max_iterations must be >= 0");
  if (max_attempts < 1) return Invalid(error, "max_attempts must be >= 1");
  if (!(initial_damping >= 0 && std::isfinite(initial_damping)))
    return Invalid(error, "initial_damping must be finite and >= 0");
  if (!(damping_increase >= 1) || !(damping_increase_invalid >= 1))
    return Invalid(error, "damping_increase and damping_increase_invalid must be >= 1");
  if (!(damping_decrease > 0 && std::isfinite(damping_decrease)) ||
      !(damping_decrease_divisor > 0 && std::isfinite(damping_decrease_divisor)) ||
      !(damping_decrease <= damping_decrease_divisor))
    return Invalid(error, "damping_decrease / damping_decrease_divisor must be in (0, 1]");
  if (!(min_damping >= 0) || !(max_damping >= min_damping))
    return Invalid(error, "damping bounds must satisfy 0 <= min_damping <= max_damping");
  if (!(iteration_start_max_damping >= 0))
    return Invalid(error, "iteration_start_max_damping must be >= 0");
  if (!(diagonal_floor >= 0 && std::isfinite(diagonal_floor)))
    return Invalid(error, "diagonal_floor must be finite and >= 0");
  if (!(function_tolerance >= 0)) return Invalid(error, "function_tolerance must be >= 0");
  if (!(parameter_tolerance >= 0)) return Invalid(error, "parameter_tolerance must be >= 0");
  return true;
}

const char* TerminationName(LeastSquaresTermination termination) {
  switch (termination) {
    case LeastSquaresTermination::kMaxIterations:
      return "max_iterations";
    case LeastSquaresTermination::kFunctionTolerance:
      return "function_tolerance";
    case LeastSquaresTermination::kParameterTolerance:
      return "parameter_tolerance";
    case LeastSquaresTermination::kNoImprovingStep:
      return "no_improving_step";
  }
  return "unknown";
}

}  // namespace gausshand
