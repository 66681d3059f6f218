// One Ceres solve as the project's fits run it: dense QR, one thread, silent, given tolerances.
#pragma once

#include <string>

#include "base/expected.hpp"

namespace ceres {
class Problem;
}

namespace gyrogate::model::training {

struct SolveTolerances {
  int max_iterations = 100;
  double function_tolerance = 1e-15;
  double gradient_tolerance = 1e-15;
  double parameter_tolerance = 1e-14;
};

struct SolveOutcome {
  double initial_cost = 0.0;  // Ceres' 0.5 * sum rho(r^2)
  double final_cost = 0.0;
  int iterations = 0;
  std::string termination;  // Ceres' termination type and message
};

// Solves `problem` in place. Fails (where "ceres", what the termination) when Ceres reports
// failure or the solution is not usable; the parameters may then have moved.
[[nodiscard]] Expected<SolveOutcome> solve_dense(ceres::Problem& problem,
                                                 const SolveTolerances& tolerances);

}  // namespace gyrogate::model::training
