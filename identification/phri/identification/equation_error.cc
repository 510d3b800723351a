#include "phri/identification/equation_error.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <vector>

namespace phri::identification {
namespace {

constexpr int kP = RobotParams::kSize;

// The command acting at time τ with delay d under zero-order hold: the last one issued at or
// before τ − d, or the pre-start command.
Vector2 CommandAt(const RobotExperiment& e, double tau, double delay, const Vector2& before) {
  const double issued = tau - delay;
  const size_t last = std::min(e.u_ref.size(), e.t.size() - 1);  // commands that are applied
  auto it = std::upper_bound(e.t.begin(), e.t.begin() + last, issued);
  if (it == e.t.begin()) return before;
  const size_t k = static_cast<size_t>(it - e.t.begin()) - 1;
  return {e.u_ref[k], e.omega_ref[k]};
}

}  // namespace

bool EquationErrorOptions::IsValid(std::string* error) const {
  if (!(delay >= 0.0) || !std::isfinite(delay)) {
    if (error) *error = "EquationErrorOptions: delay must be finite and >= 0";
    return false;
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    if (error) *error = "EquationErrorOptions: rank_tolerance must be in (0, 1)";
    return false;
  }
  std::string params_error;
  if (!fallback.IsValid(&params_error)) {
    if (error) *error = "EquationErrorOptions: fallback: " + params_error;
    return false;
  }
  return true;
}

EquationErrorResult FitEquationError(std::span<const RobotExperiment> experiments,
                                     const EquationErrorOptions& options) {
  EquationErrorResult result;
  result.phi = options.fallback;
  std::string error;
  if (!options.IsValid(&error)) {
    result.message = error;
    return result;
  }
  int rows = 0;
  for (const RobotExperiment& e : experiments) {
    if (!e.IsValid(&error)) {
      result.message = error;
      return result;
    }
    rows += static_cast<int>(e.size()) - 1;
  }
  if (rows == 0) {
    result.message = "no experiments";
    return result;
  }

  // Stacked regressor: rows 2m (u equation), 2m + 1 (ω equation) for each midpoint m.
  Eigen::MatrixXd Y(2 * rows, kP);
  Eigen::VectorXd b(2 * rows);
  int m = 0;
  for (const RobotExperiment& e : experiments) {
    for (size_t k = 0; k + 1 < e.size(); ++k, ++m) {
      const double dt = e.t[k + 1] - e.t[k];
      const Vector2 v0(e.u[k], e.omega[k]), v1(e.u[k + 1], e.omega[k + 1]);
      const double mid = 0.5 * (e.t[k] + e.t[k + 1]);
      Y.middleRows<2>(2 * m) = RobotRegressor(0.5 * (v0 + v1), (v1 - v0) / dt);
      b.segment<2>(2 * m) = CommandAt(e, mid, options.delay, options.command_before_start);
    }
  }

  // Fixed parameters move to the right-hand side; undetermined ones join them at the fallback
  // value, and the problem is solved again, until every free column is determined.
  std::array<bool, kP> held = options.fixed;
  RobotParams phi = options.fallback;
  for (int i = 0; i < kP; ++i) {
    if (options.fixed[i]) phi.phi[i] = options.fixed_values.phi[i];
  }
  std::vector<std::string> notes;
  for (int pass = 0; pass < kP + 1; ++pass) {
    std::vector<int> free;
    for (int i = 0; i < kP; ++i) {
      if (!held[i]) free.push_back(i);
    }
    Eigen::VectorXd rhs = b;
    for (int i = 0; i < kP; ++i) {
      if (held[i]) rhs -= Y.col(i) * phi.phi[i];
    }
    if (free.empty()) break;
    Eigen::MatrixXd A(Y.rows(), static_cast<int>(free.size()));
    Eigen::VectorXd scale(A.cols());
    bool newly_held = false;
    for (int j = 0; j < A.cols(); ++j) {
      A.col(j) = Y.col(free[j]);
      scale[j] = A.col(j).norm();
    }
    const double max_scale = scale.maxCoeff();
    for (int j = 0; j < A.cols(); ++j) {
      if (!(scale[j] > 1e-12 * std::max(max_scale, 1e-300))) {
        held[free[j]] = true;  // column vanishes: the data say nothing about this parameter
        newly_held = true;
      }
    }
    if (newly_held) continue;
    for (int j = 0; j < A.cols(); ++j) A.col(j) /= scale[j];
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();
    for (int r = 0; r < s.size(); ++r) {
      if (s[r] < options.rank_tolerance * s[0]) {
        // A null direction: hold the parameter that dominates it.
        Eigen::Index worst = 0;
        svd.matrixV().col(r).cwiseAbs().maxCoeff(&worst);
        held[free[worst]] = true;
        newly_held = true;
      }
    }
    if (newly_held) continue;
    const Eigen::VectorXd x = svd.solve(rhs).cwiseQuotient(scale);
    for (int j = 0; j < A.cols(); ++j) phi.phi[free[j]] = x[j];
    break;
  }
  for (int i = 0; i < kP; ++i) {
    result.determined[i] = !held[i];
    if (held[i] && !options.fixed[i]) {
      notes.push_back(std::string(RobotParams::kNames[i]) +
                      " not determined by the data (fallback value used)");
    }
  }
  for (int i = 0; i < 2; ++i) {
    if (!(phi.phi[i] > 0.0)) {
      notes.push_back(std::string(RobotParams::kNames[i]) + " came out " +
                      std::to_string(phi.phi[i]) + " <= 0 (fallback value used)");
      phi.phi[i] = options.fallback.phi[i];
      result.determined[i] = false;
    }
  }
  const Eigen::VectorXd residual = b - Y * phi.ToVector();
  double su = 0.0, sw = 0.0;
  for (int r = 0; r < rows; ++r) {
    su += residual[2 * r] * residual[2 * r];
    sw += residual[2 * r + 1] * residual[2 * r + 1];
  }
  result.residual_rms = Vector2(std::sqrt(su / rows), std::sqrt(sw / rows));
  result.num_rows = rows;
  result.phi = phi;
  result.ok = true;
  for (size_t i = 0; i < notes.size(); ++i) result.message += (i ? "; " : "") + notes[i];
  return result;
}

}  // namespace phri::identification
