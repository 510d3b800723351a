// A validated log: named signals on one time axis, in SI units.
//
// Convention (docs/datasets.md): the command in row k (u_ref, omega_ref) is applied from t_k to
// t_{k+1} (zero-order hold); measurements in row k (u, omega, …) are taken at t_k. Time is
// strictly increasing but need not be uniform.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace phri {

struct Dataset {
  /// Where the data came from (file path, with segment if trimmed), for messages and manifests.
  std::string source;
  std::vector<double> t;  // [s], strictly increasing
  /// Signals by canonical name, each the same length as t. Robot logs: u_ref, omega_ref
  /// [m/s, rad/s], u, omega [m/s, rad/s], optionally x, y, psi [m, m, rad]. Interaction logs add
  /// f_push, f_pull or f_h [N] and bar_angle [rad].
  std::map<std::string, std::vector<double>> signals;

  size_t size() const { return t.size(); }
  bool Has(const std::string& name) const { return signals.count(name) > 0; }
  /// Throws std::out_of_range naming the signal and the source when absent.
  const std::vector<double>& Get(const std::string& name) const;
};

}  // namespace phri
