#include "phri/sim/simulation_log.h"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "phri/util/atomic_file.h"
#include "phri/util/number_format.h"

namespace phri {

const std::array<SimulationLog::ColumnInfo, 29>& SimulationLog::Columns() {
  using L = SimulationLog;
  static const std::array<ColumnInfo, 29> kColumns = {{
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
      {"monitor_scale", &L::monitor_scale},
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

namespace {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

}  // namespace

SimulationLog ParseLogCsv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  auto fail = [&](int line_number, const std::string& message) {
    throw std::runtime_error(source + ":" + std::to_string(line_number) + ": " + message);
  };
  if (!std::getline(in, line)) fail(1, "empty file, expected a simulation log header");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = SplitCsvLine(line);
  SimulationLog log;
  std::vector<std::vector<double>*> columns;
  for (const std::string& name : header) {
    std::vector<double>* column = nullptr;
    for (const auto& c : SimulationLog::Columns()) {
      if (name == c.name) column = &(log.*c.column);
    }
    if (!column) fail(1, "unknown column '" + name + "'");
    for (const auto* seen : columns) {
      if (seen == column) fail(1, "column '" + name + "' appears twice");
    }
    columns.push_back(column);
  }
  for (const auto& c : SimulationLog::Columns()) {
    bool found = false;
    for (const std::string& name : header) found = found || name == c.name;
    if (!found) fail(1, std::string("missing column '") + c.name + "'");
  }
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> fields = SplitCsvLine(line);
    if (fields.size() != header.size()) {
      fail(line_number, "expected " + std::to_string(header.size()) + " fields, got " +
                            std::to_string(fields.size()));
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const char* begin = fields[i].c_str();
      char* end = nullptr;
      errno = 0;
      const double value = std::strtod(begin, &end);
      if (end == begin || *end != '\0') {
        fail(line_number,
             "column '" + header[i] + "': expected a number, got \"" + fields[i] + "\"");
      }
      columns[i]->push_back(value);
    }
  }
  return log;
}

SimulationLog ReadLogCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseLogCsv(text.str(), path);
}

}  // namespace phri
