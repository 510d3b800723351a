#include "phri/sim/simulation_log.h"

#include "phri/util/atomic_file.h"
#include "phri/util/number_format.h"

namespace phri::sim {

const std::array<SimulationLog::ColumnInfo, 28>& SimulationLog::Columns() {
  using L = SimulationLog;
  static const std::array<ColumnInfo, 28> kColumns = {{
      {"t", &L::t},
      {"x", &L::x},
      {"y", &L::y},
      {"psi", &L::psi},
      {"u", &L::u},
      {"omega", &L::omega},
      {"u_d", &L::u_d},
      {"omega_d", &L::omega_d},
      {"u_vifh", &L::u_vifh},
      {"omega_b", &L::omega_b},
      {"u_obj", &L::u_obj},
      {"omega_obj", &L::omega_obj},
      {"f_n", &L::f_n},
      {"f_t", &L::f_t},
      {"f_h", &L::f_h},
      {"theta_err", &L::theta_err},
      {"u_err", &L::u_err},
      {"clearance", &L::clearance},
      {"rho_err", &L::rho_err},
      {"u_rc", &L::u_rc},
      {"omega_rc", &L::omega_rc},
      {"f_human", &L::f_human},
      {"bar_angle", &L::bar_angle},
      {"u_wanted", &L::u_wanted},
      {"waypoint", &L::waypoint},
      {"f_n_alt", &L::f_n_alt},
      {"f_t_alt", &L::f_t_alt},
      {"status", &L::status},
  }};
  return kColumns;
}

void SimulationLog::Clear() {
  for (const ColumnInfo& c : Columns()) {
    (this->*c.column).clear();
  }
}

void SimulationLog::Reserve(std::size_t rows) {
  for (const ColumnInfo& c : Columns()) {
    (this->*c.column).reserve(rows);
  }
}

const std::vector<double>* SimulationLog::Find(const std::string& name) const {
  for (const ColumnInfo& c : Columns()) {
    if (name == c.name) return &(this->*c.column);
  }
  return nullptr;
}

std::string LogToCsv(const SimulationLog& log) {
  std::string out;
  out.reserve(log.size() * 28 * 12 + 512);
  bool first = true;
  for (const auto& c : SimulationLog::Columns()) {
    if (!first) out += ',';
    out += c.name;
    first = false;
  }
  out += '\n';
  for (std::size_t i = 0; i < log.size(); ++i) {
    first = true;
    for (const auto& c : SimulationLog::Columns()) {
      if (!first) out += ',';
      out += FormatShortest((log.*c.column)[i]);
      first = false;
    }
    out += '\n';
  }
  return out;
}

void WriteLogCsv(const std::string& path, const SimulationLog& log) {
  WriteFileAtomically(path, LogToCsv(log));
}

}  // namespace phri::sim
