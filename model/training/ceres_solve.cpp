#include "model/training/ceres_solve.hpp"

#include <ceres/ceres.h>

namespace gyrogate::model::training {

Expected<SolveOutcome> solve_dense(ceres::Problem& problem, const SolveTolerances& tolerances) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = tolerances.max_iterations;
  solver.function_tolerance = tolerances.function_tolerance;
  solver.gradient_tolerance = tolerances.gradient_tolerance;
  solver.parameter_tolerance = tolerances.parameter_tolerance;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary result;
  ceres::Solve(solver, &problem, &result);
  SolveOutcome out;
  out.initial_cost = result.initial_cost;
  out.final_cost = result.final_cost;
  out.iterations = static_cast<int>(result.iterations.size());
  out.termination =
      std::string(ceres::TerminationTypeToString(result.termination_type)) + ": " + result.message;
  if (result.termination_type == ceres::FAILURE || !result.IsSolutionUsable()) {
    return Error{"ceres", out.termination};
  }
  return out;
}

}  // namespace gyrogate::model::training
