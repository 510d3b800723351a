// A validated log: named signals on one time axis, in SI units.
//
// Convention (docs/datasets.md): the command in row k (u_ref, omega_ref) is applied from t_k to
// t_{k+1} (zero-order hold); measurements in row k (u, omega, …) are taken at t_k. Time is
// strictly increasing but need not be uniform: the simulator holds each command between the
// actual timestamps.
#pragma once

#include <cstddef>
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

  /// How many leading rows carry a recorded command (u_ref, omega_ref). Either size() (every
  /// row; also what 0 means, for datasets built by hand) or size() − 1: a log whose measured
  /// arrays are one sample longer than the commands (N commands, N + 1 measurements, as in the
  /// Wall3 log). Then the last row's command is a copy of the one before and is never applied:
  /// the command of row k acts on [t_k, t_{k+1}], so commands 0..N−1 cover [t_0, t_N], the
  /// whole log. A free-run simulation therefore always spans [t.front(), t.back()].
  size_t num_commands = 0;

  /// What the loader did that the user should know (commands padded, f_h derived, time made
  /// from a sample time, columns ignored, segment kept), one sentence each, for the CLI to print.
  std::vector<std::string> notes;

  size_t size() const { return t.size(); }
  bool Has(const std::string& name) const { return signals.count(name) > 0; }
  /// Throws std::out_of_range naming the signal and the source when absent.
  const std::vector<double>& Get(const std::string& name) const;

  /// num_commands with 0 read as size().
  size_t CommandCount() const { return num_commands == 0 ? t.size() : num_commands; }
  /// True when the last row's command is padding (CommandCount() == size() − 1).
  bool LastCommandPadded() const { return CommandCount() + 1 == t.size(); }

  /// Structural invariants: at least 2 rows, t finite and strictly increasing, every signal
  /// the length of t with finite values, num_commands 0, size() or size() − 1, and a padded
  /// last command equal to the one before. Says which one fails, naming the source.
  bool IsValid(std::string* error = nullptr) const;
};

}  // namespace phri
