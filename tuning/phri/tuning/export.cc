#include "phri/tuning/export.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "phri/config/config_io.h"
#include "phri/tuning/hash.h"
#include "phri/util/atomic_file.h"
#include "phri/util/number_format.h"
#include "phri/version.h"

namespace phri::tuning {
namespace {

using nlohmann::json;

json Finite(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json Optional(const std::optional<double>& v) { return v ? Finite(*v) : json(nullptr); }

std::optional<double> NumberAt(const json& j, const char* a, const char* b) {
  if (!j.contains(a) || !j.at(a).is_object() || !j.at(a).contains(b)) return std::nullopt;
  const json& v = j.at(a).at(b);
  if (!v.is_number()) return std::nullopt;
  return v.get<double>();
}

json CostToJson(const CostBreakdown& baseline, const CostBreakdown& tuned) {
  json terms = json::array();
  for (int i = 0; i < kNumTerms; ++i) {
    const auto k = static_cast<std::size_t>(i);
    terms.push_back({{"name", TermName(i)},
                     {"unit", TermUnit(i)},
                     {"group", IsComfortTerm(i) ? "comfort" : "error"},
                     {"baseline", Finite(baseline.raw[k])},
                     {"tuned", Finite(tuned.raw[k])},
                     {"ratio", Finite(baseline.raw[k] > 0 ? tuned.raw[k] / baseline.raw[k]
                                                          : tuned.normalised[k])}});
  }
  auto stats = [](const CostBreakdown& b) {
    return json{{"ok", b.ok},
                {"feasible", b.feasible},
                {"message", b.message},
                {"comfort", Finite(b.comfort)},
                {"error", Finite(b.error)},
                {"total", Finite(b.total)},
                {"num_runs", b.num_runs},
                {"collision_runs", b.collision_runs},
                {"goal_missed_runs", b.goal_missed_runs},
                {"min_clearance_m", Finite(b.min_clearance_m)},
                {"max_speed", Finite(b.max_speed)},
                {"tracking_error_u", Finite(b.tracking_error_u)},
                {"design_margin", Finite(b.design_margin)}};
  };
  return {{"terms", terms}, {"baseline", stats(baseline)}, {"tuned", stats(tuned)}};
}

std::string ConfigHeader(const ExportInput& in, const EvaluationRecord& chosen,
                         const std::string& manifest_file) {
  std::ostringstream h;
  h << "Tuned by phri tune " << kVersion << " (git " << kGitCommit << ") for profile '"
    << in.profile << "'.\n";
  h << "Evaluation #" << chosen.id << ": comfort " << FormatShortest(chosen.cost.comfort)
    << ", error " << FormatShortest(chosen.cost.error) << " (1 = the paper's gains).\n";
  if (!manifest_file.empty()) h << "Provenance: " << manifest_file << "\n";
  return h.str();
}

}  // namespace

std::string UtcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

IdentificationInfo ReadIdentification(const std::string& robot_file,
                                      const std::string& report_file) {
  IdentificationInfo info;
  info.robot_file = robot_file;
  info.robot_sha256 = Sha256File(robot_file);
  std::string report = report_file;
  if (report.empty()) {
    const std::filesystem::path p(robot_file);
    for (const std::string suffix : {".report.json", "_report.json"}) {
      const std::filesystem::path candidate = p.parent_path() / (p.stem().string() + suffix);
      if (std::filesystem::exists(candidate)) {
        report = candidate.string();
        break;
      }
    }
  }
  if (report.empty()) {
    info.notes.push_back("no identification report next to the robot file: fit % unknown");
    return info;
  }
  info.report_file = report;
  std::ifstream in(report, std::ios::binary);
  if (!in) throw std::runtime_error(report + ": cannot read the identification report");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(report + ": not a JSON identification report (" + e.what() + ")");
  }
  info.fit_percent_u = NumberAt(j, "fit_percent", "u");
  info.fit_percent_omega = NumberAt(j, "fit_percent", "omega");
  info.validation_fit_percent_u = NumberAt(j, "validation_fit_percent", "u");
  info.validation_fit_percent_omega = NumberAt(j, "validation_fit_percent", "omega");
  auto read_matrix = [&](const json& m, Matrix6* out) {
    if (!m.is_array() || m.size() != 6) return false;
    for (int i = 0; i < 6; ++i) {
      if (!m[i].is_array() || m[i].size() != 6) return false;
      for (int k = 0; k < 6; ++k) {
        (*out)(i, k) =
            m[i][k].is_number() ? m[i][k].get<double>() : std::numeric_limits<double>::quiet_NaN();
      }
    }
    return true;
  };
  Matrix6 cov;
  if (j.contains("covariance") && read_matrix(j.at("covariance"), &cov)) {
    info.covariance = cov;
  } else if (j.contains("phi_std") && j.contains("correlation") && j.at("phi_std").is_array() &&
             j.at("phi_std").size() == 6) {
    Matrix6 corr;
    if (read_matrix(j.at("correlation"), &corr)) {
      for (int i = 0; i < 6; ++i) {
        for (int k = 0; k < 6; ++k) {
          const json& si = j.at("phi_std")[i];
          const json& sk = j.at("phi_std")[k];
          const double a = si.is_number() ? si.get<double>() : 0.0;
          const double b = sk.is_number() ? sk.get<double>() : 0.0;
          const double r = i == k ? 1.0 : corr(i, k);
          cov(i, k) = std::isfinite(r) ? a * b * r : 0.0;
        }
      }
      info.covariance = cov;
    }
  }
  if (!info.covariance) info.notes.push_back(report + " gives no φ covariance");
  return info;
}

const EvaluationRecord& ChosenRecord(const ExportInput& input) {
  const int id = input.chosen_id >= 0 ? input.chosen_id : input.summary->best_id;
  if (id < 0 || id >= static_cast<int>(input.summary->history.size())) {
    throw std::invalid_argument("evaluation #" + std::to_string(id) +
                                " does not exist (the run has " +
                                std::to_string(input.summary->history.size()) + " evaluations)");
  }
  return input.summary->history[static_cast<std::size_t>(id)];
}

std::string BuildManifestJson(const ExportInput& in, const std::string& controller_file,
                              const std::string& controller_sha256) {
  const EvaluationRecord& chosen = ChosenRecord(in);
  const TuningProblem& problem = *in.problem;
  const ControllerConfig config = problem.ConfigAt(chosen.x);
  json variables = json::array();
  for (const DecisionVariable& v : problem.space().variables()) {
    variables.push_back({{"key", v.key},
                         {"value", GetField(config, v.key)},
                         {"baseline", GetField(problem.baseline_config(), v.key)},
                         {"lower", v.lower},
                         {"upper", v.upper},
                         {"fixed", v.fixed},
                         {"unit", FindField(v.key)->unit}});
  }
  json bank = json::array();
  for (const RunSpec& r : problem.bank().runs())
    bank.push_back({{"label", r.label}, {"seed", r.seed}});
  json stages = json::array();
  for (const StageSummary& s : in.summary->stages) {
    stages.push_back({{"label", s.label},
                      {"algorithm", s.algorithm},
                      {"result", s.result},
                      {"evaluations", s.evaluations},
                      {"message", s.message}});
  }
  const IdentificationInfo& id = in.identification;
  json identification{
      {"robot_file", id.robot_file},
      {"robot_sha256", id.robot_sha256},
      {"report_file", id.report_file.empty() ? json(nullptr) : json(id.report_file)},
      {"fit_percent",
       {{"u", Optional(id.fit_percent_u)}, {"omega", Optional(id.fit_percent_omega)}}},
      {"validation_fit_percent",
       {{"u", Optional(id.validation_fit_percent_u)},
        {"omega", Optional(id.validation_fit_percent_omega)}}},
      {"covariance_used", in.spec->robustness.enabled && in.spec->robustness.phi_samples > 0 &&
                              id.covariance.has_value()},
      {"notes", id.notes},
      {"phi", config.robot.phi}};
  int budget = 0;
  for (const StageOptions& s : in.spec->AllStages()) budget += s.max_evaluations;
  json j{{"schema", kManifestSchema},
         {"phri_version", kVersion},
         {"git_commit", kGitCommit},
         {"created_utc", in.created_utc.empty() ? UtcNow() : in.created_utc},
         {"profile", in.profile},
         {"spec", json::parse(TuningSpecToJson(*in.spec))},
         {"algorithm", stages},
         {"budget", {{"max_evaluations", budget}, {"evaluations", in.summary->evaluations}}},
         {"seed", in.summary->seed},
         {"fingerprint", in.summary->fingerprint},
         {"termination", ToString(in.summary->termination)},
         {"termination_message", in.summary->message},
         {"time_s", Finite(in.summary->time_s)},
         {"chosen_id", chosen.id},
         {"best_id", in.summary->best_id},
         {"controller_file", controller_file},
         {"controller_sha256", controller_sha256.empty() ? json(nullptr) : json(controller_sha256)},
         {"variables", variables},
         {"bank", bank},
         {"cost", CostToJson(problem.baseline(), chosen.cost)},
         {"identification", identification}};
  if (!in.certification_json.empty()) {
    json certification = json::parse(in.certification_json);
    j["certified"] = certification.at("certified");
    j["certification"] = std::move(certification);
  }
  j["validation"] = in.validation_json.empty() ? json(nullptr) : json::parse(in.validation_json);
  j["sensitivity"] = in.sensitivity_json.empty() ? json(nullptr) : json::parse(in.sensitivity_json);
  if (in.held_out) {
    j["held_out"] = CostToJson(in.held_out->baseline, in.held_out->candidate);
    j["held_out"]["bank"] = in.held_out_labels;
  } else {
    j["held_out"] = nullptr;
  }
  return j.dump(2) + "\n";
}

std::vector<std::string> ValidateManifestJson(const std::string& text) {
  std::vector<std::string> problems;
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    return {std::string("not JSON: ") + e.what()};
  }
  if (!j.is_object()) return {"the manifest is not a JSON object"};
  if (j.value("schema", "") != kManifestSchema) {
    problems.push_back(std::string("schema must be '") + kManifestSchema + "'");
  }
  for (const char* key : {"phri_version", "git_commit", "created_utc", "profile", "spec",
                          "algorithm", "budget", "seed", "controller_file", "variables", "bank",
                          "cost", "identification", "termination", "chosen_id"}) {
    if (!j.contains(key) || j.at(key).is_null()) problems.push_back(std::string("missing ") + key);
  }
  if (j.contains("cost") && j.at("cost").is_object()) {
    const json& cost = j.at("cost");
    if (!cost.contains("terms") || cost.at("terms").size() != kNumTerms) {
      problems.push_back("cost.terms must list the " + std::to_string(kNumTerms) + " terms");
    } else {
      for (const json& t : cost.at("terms")) {
        for (const char* k : {"baseline", "tuned", "ratio"}) {
          if (!t.contains(k) || !t.at(k).is_number()) {
            problems.push_back("cost term " + t.value("name", std::string("?")) + ": " + k +
                               " must be a finite number");
          }
        }
      }
    }
    for (const char* side : {"baseline", "tuned"}) {
      for (const char* k : {"comfort", "error", "total"}) {
        if (!cost.contains(side) || !cost.at(side).contains(k) ||
            !cost.at(side).at(k).is_number()) {
          problems.push_back(std::string("cost.") + side + "." + k + " must be a finite number");
        }
      }
    }
  }
  if (j.contains("variables") && j.at("variables").is_array()) {
    for (const json& v : j.at("variables")) {
      if (!v.contains("value") || !v.at("value").is_number()) {
        problems.push_back("variable " + v.value("key", std::string("?")) + " has no value");
      }
    }
  }
  return problems;
}

void ExportTuningResult(const ExportInput& input, const std::string& controller_file,
                        const std::string& manifest_file) {
  const EvaluationRecord& chosen = ChosenRecord(input);
  if (!chosen.cost.ok || !chosen.cost.feasible) {
    throw std::runtime_error(
        "evaluation #" + std::to_string(chosen.id) + " is not a usable result (" +
        (chosen.cost.message.empty() ? "failed" : chosen.cost.message) + "): nothing exported");
  }
  const ControllerConfig config = input.problem->ConfigAt(chosen.x);
  std::string errors;
  if (!ValidateConfig(config, &errors)) {
    throw ConfigError({controller_file + ": the tuned configuration is invalid:", errors});
  }
  const std::vector<std::string> problems =
      ValidateManifestJson(BuildManifestJson(input, controller_file, ""));
  if (!problems.empty()) {
    std::string all = manifest_file + ": the manifest is invalid:";
    for (const std::string& p : problems) all += "\n  " + p;
    throw std::runtime_error(all);
  }
  SaveConfigFile(controller_file, config, ConfigHeader(input, chosen, manifest_file), input.node);
  const std::string manifest =
      BuildManifestJson(input, controller_file, Sha256File(controller_file));
  WriteFileAtomically(manifest_file, manifest);
}

}  // namespace phri::tuning
