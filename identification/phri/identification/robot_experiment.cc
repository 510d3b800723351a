#include "phri/identification/robot_experiment.h"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace phri::identification {

bool RobotExperiment::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = "experiment '" + name + "': " + message;
    return false;
  };
  const size_t n = t.size();
  if (n < 3) return fail("needs at least 3 samples, has " + std::to_string(n));
  if (u.size() != n || omega.size() != n) {
    return fail("u and omega must have one value per sample time (" + std::to_string(n) +
                "), have " + std::to_string(u.size()) + " and " + std::to_string(omega.size()));
  }
  if (u_ref.size() != omega_ref.size() || u_ref.size() + 1 < n) {
    return fail(
        "u_ref and omega_ref must have the same length, at least N - 1 = " + std::to_string(n - 1) +
        "; have " + std::to_string(u_ref.size()) + " and " + std::to_string(omega_ref.size()));
  }
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(u[k]) || !std::isfinite(omega[k])) {
      return fail("non-finite value in row " + std::to_string(k));
    }
    if (k > 0 && !(t[k] > t[k - 1])) {
      return fail("t is not strictly increasing at row " + std::to_string(k));
    }
    if (k + 1 < n && (!std::isfinite(u_ref[k]) || !std::isfinite(omega_ref[k]))) {
      return fail("non-finite command in row " + std::to_string(k));
    }
  }
  return true;
}

RobotSimulationInput RobotExperiment::SimulationInput(const Vector2& initial_velocity) const {
  RobotSimulationInput input;
  input.t = t;
  input.u_ref = u_ref;
  input.omega_ref = omega_ref;
  input.initial_velocity = initial_velocity;
  return input;
}

RobotExperiment ExperimentFromLog(RobotLog log) {
  RobotExperiment e;
  e.name = std::move(log.source);
  e.t = std::move(log.t);
  e.u_ref = std::move(log.u_ref);
  e.omega_ref = std::move(log.omega_ref);
  e.u = std::move(log.u);
  e.omega = std::move(log.omega);
  std::string error;
  if (!e.IsValid(&error)) throw std::invalid_argument(error);
  return e;
}

}  // namespace phri::identification
