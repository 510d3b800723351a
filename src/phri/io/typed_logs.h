// Typed views of a loaded Dataset, built once after loading so that identification reads named
// members instead of looking signals up by name: RobotLog for robot identification (eq. 33–36),
// InteractionLog for the person's (eq. 1 and phri/sim/person.h). A missing signal is refused
// here, naming the source and the signal.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "phri/io/dataset.h"

namespace phri {

/// What robot identification reads: the commands and the measured velocities.
struct RobotLog {
  std::string source;
  std::vector<double> t;  // N sample times [s], strictly increasing
  /// The recorded commands [m/s, rad/s], Dataset::CommandCount() of them (N, or N − 1 when the
  /// last row's command is padding, which is dropped); command k acts on [t_k, t_{k+1}).
  std::vector<double> u_ref, omega_ref;
  std::vector<double> u, omega;  // measured at t_k [m/s, rad/s], N each

  size_t size() const { return t.size(); }
};

/// Takes t, u_ref, omega_ref, u, omega. Throws std::invalid_argument naming the source and the
/// first missing signal.
RobotLog RobotLogFromDataset(const Dataset& dataset);

/// What the person fit reads from an interaction log (each signal the length of t).
struct InteractionLog {
  std::string source;
  std::vector<double> t;
  std::vector<double> x, y, psi;  // robot pose [m, m, rad]
  std::vector<double> u;          // measured u_R [m/s]
  std::vector<double> force;      // the person's force f_H [N] (sensor, > 0 push)
  std::vector<double> bar_angle;  // [rad]
  // Present in a phri simulate log: the admittance's input and output (eq. 1).
  std::vector<double> admittance_force, admittance_angle, u_vifh;
  std::vector<std::string> notes;  // which column was used for what

  size_t size() const { return t.size(); }
};

/// Needs t, u, x, y, psi, bar_angle and a force — `force_column` if not empty, else f_human (a
/// phri simulate log: the person's force before the sensor filter), else f_h, else f_push −
/// f_pull — and at least 20 samples. The admittance's signals are taken when u_vifh, theta_err
/// and f_h are all present. Throws std::runtime_error naming the source and the missing signal.
InteractionLog InteractionLogFromDataset(const Dataset& dataset,
                                         const std::string& force_column = "");

/// f_H = f_Ht − f_Hr: push minus pull, sample by sample (paper, section 2).
std::vector<double> HumanForce(const std::vector<double>& push, const std::vector<double>& pull);

}  // namespace phri
