// The per-sample log of a closed-loop simulation: one row per controller sample, kept in memory
// as a struct of vectors (preallocated by the simulator, so recording never allocates), and its
// CSV form. Column meanings and units: docs/simulation.md, "Log columns".
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace phri {

struct SimulationLog {
  // Plant state at the sample.
  std::vector<double> t;          // [s]
  std::vector<double> x, y, psi;  // [m], [m], [rad] (ψ not wrapped)
  std::vector<double> u, omega;   // [m/s], [rad/s] robot velocity u_R, ω_R
  // Controller output computed at the sample (held until the next one).
  std::vector<double> u_d, omega_d;      // v_D sent to the robot
  std::vector<double> u_vifh, omega_b;   // eq. 1, ω_B
  std::vector<double> u_obj, omega_obj;  // eq. 4–5 (u_obj after the brake-only clamp)
  std::vector<double> f_n, f_t;          // eq. 2–3 (normalised)
  std::vector<double> f_h, theta_err;    // filtered f_H [N], θ̃ [rad]
  std::vector<double> u_err, rho_err;    // ũ [m/s] (eq. 9), ρ̃ [m] (eq. 11)
  std::vector<double> u_rc, omega_rc;    // v_C (eq. 13–14)
  std::vector<double> clearance;         // [m] footprint ↔ map distance
  // The person and diagnostics.
  std::vector<double> f_human;    // [N] force the person applies (true f_H, before the sensor)
  std::vector<double> bar_angle;  // [rad] true bar angle β
  std::vector<double> u_wanted;   // [m/s] the person's wanted speed
  std::vector<double> waypoint;   // index of the person's current waypoint
  std::vector<double> f_n_alt, f_t_alt;  // f_N, f_T with the other Gaussian-zone setting, when
                                         // SimulationOptions::compare_gaussian_zone (else NaN)
  std::vector<double> status;            // ControllerStatus as a number (0 = ok)
  std::vector<double> monitor_scale;     // collision monitor's factor on v_D (1 = not limited)

  using Column = std::vector<double> SimulationLog::*;
  struct ColumnInfo {
    const char* name;
    Column column;
  };
  /// Every column in CSV order.
  static const std::array<ColumnInfo, 29>& Columns();

  std::size_t size() const { return t.size(); }
  void Clear();  // keeps the capacity
  void Reserve(std::size_t rows);
  /// The column with this CSV name, or nullptr.
  const std::vector<double>* Find(const std::string& name) const;
};

/// CSV text: a header of column names, then one row per sample, every number with round-trip
/// precision (so equal logs give byte-identical files).
std::string LogToCsv(const SimulationLog& log);
/// Writes LogToCsv atomically (throws std::runtime_error naming the path on failure).
void WriteLogCsv(const std::string& path, const SimulationLog& log);

/// Reads a log written by WriteLogCsv. Every column must be present (in any order; extra columns
/// are an error too); throws std::runtime_error naming the file, line and column on a problem.
SimulationLog ParseLogCsv(const std::string& text, const std::string& source);
SimulationLog ReadLogCsv(const std::string& path);

}  // namespace phri
