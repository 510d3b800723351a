// The one Ceres set-up of the identification fits (robot output error, apparent admittance,
// simulated person): solver options, the interruption callback, the summary the callers read.
// The callers build their ceres::Problem (cost functions, manifolds, bounds). Not installed:
// Ceres is a private dependency of the library.
#pragma once

#include <ceres/ceres.h>

#include <limits>
#include <span>
#include <string>
#include <vector>

#include "phri/identification/interruption.h"

namespace phri::identification::internal {

/// The callers set the iterations and tolerances from their own options (the robot's public
/// RobotIdentificationOptions, the person's PersonSolverOptions); unset, they are Ceres' defaults.
struct LeastSquaresOptions {
  int max_num_iterations = ceres::Solver::Options{}.max_num_iterations;
  double function_tolerance = ceres::Solver::Options{}.function_tolerance;
  double gradient_tolerance = ceres::Solver::Options{}.gradient_tolerance;
  double parameter_tolerance = ceres::Solver::Options{}.parameter_tolerance;
  int num_threads = 1;
  /// With bounds Ceres runs a projected line search in every iteration, one more evaluation of
  /// the Jacobian; off, the trust-region step projected onto the bounds is taken as it is.
  bool line_search_on_bounds = true;
  /// Ceres' per-iteration log on stdout (the callers' solver_progress option).
  bool progress = false;
  /// Polled after every iteration; the solve then throws FitInterrupted naming `what`.
  const FitInterruption* interruption = nullptr;
  std::string what = "identification";
  /// Called after every iteration, before the interruption (not owned).
  std::vector<ceres::IterationCallback*> callbacks;
};

struct LeastSquaresResult {
  bool usable = false;     // Ceres' solution usable and its cost finite
  bool converged = false;  // termination CONVERGENCE
  std::string termination;
  std::string message;
  int iterations = 0;
  double initial_cost = std::numeric_limits<double>::infinity();
  double final_cost = std::numeric_limits<double>::infinity();  // +inf when not usable
};

/// Dense-QR Levenberg–Marquardt on `problem`. Throws FitInterrupted when stopped from outside.
LeastSquaresResult SolveLeastSquares(ceres::Problem* problem, const LeastSquaresOptions& options);

/// Sets the finite entries of `lower`, `upper` as bounds of `block`, skipping the indices where
/// `skip` is true (held parameters; `skip` may be empty).
void SetFiniteBounds(ceres::Problem* problem, double* block, std::span<const double> lower,
                     std::span<const double> upper, std::span<const bool> skip = {});

}  // namespace phri::identification::internal
