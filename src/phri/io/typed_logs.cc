#include "phri/io/typed_logs.h"

#include <stdexcept>

#include "phri/model/admittance.h"

namespace phri {

RobotLog RobotLogFromDataset(const Dataset& dataset) {
  RobotLog log;
  log.source = dataset.source;
  try {
    log.t = dataset.t;
    log.u = dataset.Get("u");
    log.omega = dataset.Get("omega");
    log.u_ref = dataset.Get("u_ref");
    log.omega_ref = dataset.Get("omega_ref");
  } catch (const std::out_of_range& error) {
    throw std::invalid_argument(std::string(error.what()) +
                                " (robot identification needs u_ref, omega_ref, u, omega)");
  }
  const size_t commands = dataset.CommandCount();
  if (commands < log.u_ref.size()) {
    log.u_ref.resize(commands);
    log.omega_ref.resize(commands);
  }
  return log;
}

InteractionLog InteractionLogFromDataset(const Dataset& dataset, const std::string& force_column) {
  InteractionLog log;
  log.source = dataset.source;
  log.t = dataset.t;
  auto need = [&](const std::string& name) -> const std::vector<double>& {
    if (!dataset.Has(name)) {
      std::string have;
      for (const auto& [key, values] : dataset.signals) have += (have.empty() ? "" : ", ") + key;
      throw std::runtime_error(dataset.source + ": signal '" + name +
                               "' missing (the person fit needs t, u, x, y, psi, bar_angle and a "
                               "force; the log has: " +
                               have + ")");
    }
    return dataset.Get(name);
  };
  log.u = need("u");
  log.x = need("x");
  log.y = need("y");
  log.psi = need("psi");
  log.bar_angle = need("bar_angle");
  if (!force_column.empty()) {
    log.force = need(force_column);
    log.notes.push_back("person force: column '" + force_column + "' (--force-column)");
  } else if (dataset.Has("f_human")) {
    log.force = dataset.Get("f_human");
    log.notes.push_back(
        "person force: column 'f_human' (a phri simulate log: the force before the sensor "
        "filter)");
  } else if (dataset.Has("f_h")) {
    log.force = dataset.Get("f_h");
    log.notes.push_back("person force: column 'f_h'");
  } else if (dataset.Has("f_push") && dataset.Has("f_pull")) {
    log.force = HumanForce(dataset.Get("f_push"), dataset.Get("f_pull"));
    log.notes.push_back("person force: f_push - f_pull");
  } else {
    need("f_h");  // throws, naming the alternatives' first
  }
  if (dataset.Has("u_vifh") && dataset.Has("theta_err") && dataset.Has("f_h")) {
    log.u_vifh = dataset.Get("u_vifh");
    log.admittance_angle = dataset.Get("theta_err");
    log.admittance_force = dataset.Get("f_h");
    log.notes.push_back(
        "admittance output: u_vifh from f_h cos theta_err (the controller's own signals)");
  }
  if (log.size() < 20) {
    throw std::runtime_error(dataset.source + ": " + std::to_string(log.size()) +
                             " samples; the person fit needs at least 20");
  }
  return log;
}

std::vector<double> HumanForce(const std::vector<double>& push, const std::vector<double>& pull) {
  std::vector<double> f_h(push.size());
  for (size_t k = 0; k < push.size(); ++k) f_h[k] = HumanForce(push[k], pull[k]);
  return f_h;
}

}  // namespace phri
