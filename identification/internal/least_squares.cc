#include "internal/least_squares.h"

#include <cmath>

#include "internal/ceres_interruption.h"

namespace phri::identification::internal {

LeastSquaresResult SolveLeastSquares(ceres::Problem* problem, const LeastSquaresOptions& options) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_num_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.num_threads = options.num_threads;
  if (!options.line_search_on_bounds) solver.max_num_line_search_step_size_iterations = 0;
  solver.logging_type = options.progress ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  solver.minimizer_progress_to_stdout = options.progress;
  solver.callbacks = options.callbacks;
  const FitInterruption none;
  const FitInterruption& interruption = options.interruption ? *options.interruption : none;
  FitInterruptionCallback interruption_callback(interruption);
  solver.callbacks.push_back(&interruption_callback);

  ceres::Solver::Summary summary;
  ceres::Solve(solver, problem, &summary);
  ThrowIfInterrupted(interruption, options.what);

  LeastSquaresResult result;
  result.usable = summary.IsSolutionUsable() && std::isfinite(summary.final_cost);
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.termination = ceres::TerminationTypeToString(summary.termination_type);
  result.message = summary.message;
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  if (result.usable) result.final_cost = summary.final_cost;
  return result;
}

void SetFiniteBounds(ceres::Problem* problem, double* block, std::span<const double> lower,
                     std::span<const double> upper, std::span<const bool> skip) {
  for (size_t i = 0; i < lower.size(); ++i) {
    if (i < skip.size() && skip[i]) continue;
    if (std::isfinite(lower[i]))
      problem->SetParameterLowerBound(block, static_cast<int>(i), lower[i]);
    if (std::isfinite(upper[i]))
      problem->SetParameterUpperBound(block, static_cast<int>(i), upper[i]);
  }
}

}  // namespace phri::identification::internal
