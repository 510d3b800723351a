// One experiment for robot identification: a logged command sequence and the measured
// velocities, on one (possibly non-uniform) time axis.
#pragma once

#include <string>
#include <vector>

#include "phri/io/typed_logs.h"
#include "phri/model/robot_simulation.h"

namespace phri::identification {

struct RobotExperiment {
  std::string name;       // for messages and reports (usually the file path)
  std::vector<double> t;  // N sample times [s], strictly increasing
  /// Commands: at least N − 1 (row k acts on [t_k, t_{k+1}); a trailing extra one is ignored).
  std::vector<double> u_ref, omega_ref;
  /// Measurements at t_k, N each.
  std::vector<double> u, omega;

  size_t size() const { return t.size(); }
  /// N ≥ 3, lengths consistent, values finite, t strictly increasing; names the experiment.
  bool IsValid(std::string* error = nullptr) const;
  /// The simulator's view, starting from `initial_velocity`.
  RobotSimulationInput SimulationInput(const Vector2& initial_velocity) const;
  /// The first measured sample [u_0 ω_0].
  Vector2 FirstMeasurement() const { return {u.front(), omega.front()}; }
};

/// The experiment of a robot log (RobotLogFromDataset: its padded command, if any, already
/// dropped). Throws std::invalid_argument naming the source if the result is invalid.
RobotExperiment ExperimentFromLog(RobotLog log);

}  // namespace phri::identification
