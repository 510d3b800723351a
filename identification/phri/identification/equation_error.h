// Equation-error least squares for the robot model: eq. 33–34 are linear in φ,
//   v_D = Y(v, v̇) φ   (RobotRegressor),
// so φ follows from one linear least-squares problem once v̇ is estimated from the log.
//
// Derivatives: central differences at the midpoint of each sample interval,
//   v̇(t_{k+½}) ≈ (v_{k+1} − v_k) / (t_{k+1} − t_k),  v(t_{k+½}) ≈ (v_k + v_{k+1}) / 2,
// paired with the command that acts at t_{k+½} − d under zero-order hold (with d = 0: command k,
// which is held over the whole interval). Second-order accurate on non-uniform grids and never
// mixes two commands in one row, unlike a central difference at a sample, where the command
// switches. Still biased at 10 Hz (the model's time constants are a few samples): this is the
// start point and a reported baseline; the estimate is the output-error fit.
#pragma once

#include <array>
#include <span>
#include <string>

#include "phri/identification/robot_experiment.h"
#include "phri/model/robot_dynamics.h"

namespace phri::identification {

struct EquationErrorOptions {
  double delay = 0.0;  // [s] command delay (see robot_simulation.h)
  Vector2 command_before_start = Vector2::Zero();
  /// Parameters held at `fixed_values` (moved to the right-hand side).
  std::array<bool, RobotParams::kSize> fixed{};
  RobotParams fixed_values = RobotParams::Pioneer3AT();
  /// Values for parameters the data do not determine (their regressor columns vanish or are
  /// collinear), and for φ1, φ2 if least squares makes them ≤ 0.
  RobotParams fallback = RobotParams::Pioneer3AT();
  /// Singular values of the column-normalised regressor below this × the largest are null.
  double rank_tolerance = 1e-8;

  bool IsValid(std::string* error = nullptr) const;
};

struct EquationErrorResult {
  bool ok = false;
  std::string message;  // why not ok, or notes (parameters taken from the fallback)
  RobotParams phi;
  /// False for parameters the data did not determine (value from the fallback) or fixed ones.
  std::array<bool, RobotParams::kSize> determined{};
  int num_rows = 0;  // midpoints used (each gives a u and an ω equation)
  /// RMS of the equation residuals v_D − Y φ, [u_D, ω_D] units (m/s, rad/s).
  Vector2 residual_rms = Vector2::Zero();
};

EquationErrorResult FitEquationError(std::span<const RobotExperiment> experiments,
                                     const EquationErrorOptions& options = {});

}  // namespace phri::identification
