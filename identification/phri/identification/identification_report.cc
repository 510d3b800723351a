// RobotIdentificationSummary::ToJson — the `phri identify --report` file. Every field is listed in
// docs/identification.md; non-finite numbers (not available) are written as null.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "phri/identification/robot_identification.h"

namespace phri::identification {
namespace {

using nlohmann::json;

json Number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

json Pair(const OutputPair& p) { return {{"u", Number(p.u)}, {"omega", Number(p.omega)}}; }

json Params(const RobotParams& phi) {
  json a = json::array();
  for (double v : phi.phi) a.push_back(Number(v));
  return a;
}

json Statistics(const FitStatistics& f) {
  json j;
  j["ok"] = f.ok;
  if (!f.ok) j["message"] = f.message;
  j["num_samples"] = f.num_samples;
  j["fit_percent"] = Pair(f.fit_percent);
  j["mse"] = Pair(f.mse);
  j["aic"] = Number(f.aic);
  j["num_estimated"] = f.num_estimated;
  json acf;
  acf["band"] = Number(f.autocorrelation_band);
  json u = json::array(), w = json::array();
  for (double v : f.autocorrelation_u) u.push_back(Number(v));
  for (double v : f.autocorrelation_omega) w.push_back(Number(v));
  acf["u"] = u;
  acf["omega"] = w;
  acf["lags_outside_band"] = {{"u", f.lags_outside_band[0]}, {"omega", f.lags_outside_band[1]}};
  j["residual_autocorrelation"] = acf;
  return j;
}

json Experiments(const std::vector<ExperimentFit>& fits) {
  json a = json::array();
  for (const ExperimentFit& e : fits) {
    a.push_back(
        {{"name", e.name},
         {"num_samples", e.statistics.num_samples},
         {"initial_velocity", {Number(e.initial_velocity[0]), Number(e.initial_velocity[1])}},
         {"fit_percent", Pair(e.statistics.fit_percent)},
         {"mse", Pair(e.statistics.mse)}});
  }
  return a;
}

}  // namespace

std::string RobotIdentificationSummary::ToJson(int indent) const {
  constexpr int kP = RobotParams::kSize;
  const ParameterUncertainty& u = uncertainty;
  json j;
  j["success"] = success;
  j["termination"] = termination;
  j["message"] = message;
  json names = json::array();
  for (auto n : RobotParams::kNames) names.push_back(std::string(n));
  j["parameter_names"] = names;
  j["phi"] = Params(phi);
  json std_dev = json::array(), ci = json::array(), fixed_flags = json::array(),
       identifiable = json::array(), at_bound = json::array();
  for (int i = 0; i < kP; ++i) {
    std_dev.push_back(Number(u.stddev[i]));
    ci.push_back(std::isfinite(u.stddev[i]) ? json{u.ci95_lower[i], u.ci95_upper[i]}
                                            : json(nullptr));
    fixed_flags.push_back(fixed[i]);
    identifiable.push_back(u.identifiable[i]);
    at_bound.push_back(u.at_bound[i]);
  }
  j["phi_std"] = std_dev;
  j["ci95"] = ci;
  j["fixed"] = fixed_flags;
  j["identifiable"] = identifiable;
  j["not_identifiable"] = u.not_identifiable;
  j["at_bound"] = at_bound;
  json corr = json::array(), cov = json::array();
  for (int r = 0; r < kP; ++r) {
    json cr = json::array(), vr = json::array();
    for (int c = 0; c < kP; ++c) {
      cr.push_back(Number(u.correlation(r, c)));
      vr.push_back(Number(u.covariance(r, c)));
    }
    corr.push_back(cr);
    cov.push_back(vr);
  }
  j["correlation"] = corr;
  j["covariance"] = cov;
  j["uncertainty"] = {{"available", u.available},
                      {"message", u.message},
                      {"residual_variance", Number(u.residual_variance)},
                      {"degrees_of_freedom", u.degrees_of_freedom},
                      {"t_quantile", Number(u.t_quantile)},
                      {"condition_number", Number(u.condition_number)},
                      {"rank", u.rank},
                      {"num_free", u.num_free}};
  j["delay_s"] = Number(delay_s);
  j["delay_estimated"] = delay_estimated;
  json scan = json::array();
  for (const auto& p : delay_scan) scan.push_back({{"delay_s", p.delay}, {"cost", Number(p.cost)}});
  j["delay_scan"] = scan;
  j["initial_state"] = ToString(initial_state);
  j["output_sigma"] = {{"u", Number(output_sigma[0])}, {"omega", Number(output_sigma[1])}};
  j["output_sigma_source"] = output_sigma_source;
  j["fit_percent"] = Pair(estimation.fit_percent);
  j["validation_fit_percent"] = validation ? Pair(validation->fit_percent) : json(nullptr);
  j["estimation"] = Statistics(estimation);
  j["estimation"]["experiments"] = Experiments(experiments);
  if (validation) {
    j["validation"] = Statistics(*validation);
    j["validation"]["experiments"] = Experiments(validation_experiments);
  } else {
    j["validation"] = nullptr;
  }
  json baseline;
  baseline["equation_error"] = {{"ok", equation_error.ok},
                                {"message", equation_error.message},
                                {"phi", Params(equation_error.phi)},
                                {"fit_percent", Pair(equation_error_fit.fit_percent)},
                                {"mse", Pair(equation_error_fit.mse)},
                                {"equation_residual_rms",
                                 {{"u", Number(equation_error.residual_rms[0])},
                                  {"omega", Number(equation_error.residual_rms[1])}}}};
  for (const auto& b : baselines) {
    baseline[b.name] = {
        {"phi", Params(b.phi)},
        {"delay_s", b.delay},
        {"ok", b.statistics.ok},
        {"fit_percent", Pair(b.statistics.fit_percent)},
        {"mse", Pair(b.statistics.mse)},
        {"validation_fit_percent", b.validation ? Pair(b.validation->fit_percent) : json(nullptr)}};
  }
  j["baselines"] = baseline;
  j["solver"] = {{"num_fits", num_fits},
                 {"num_iterations", num_iterations},
                 {"initial_cost", Number(initial_cost)},
                 {"final_cost", Number(final_cost)},
                 {"time_s", time_s}};
  j["notes"] = notes;
  return j.dump(indent);
}

}  // namespace phri::identification
