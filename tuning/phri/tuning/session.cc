#include "phri/tuning/session.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "phri/config/config_io.h"
#include "phri/util/number_format.h"
#include "phri/util/share_path.h"

namespace phri::tuning {

// Tags the tuning bank's seed for its generated runs ("train").
constexpr std::uint64_t kTrainingTag = 0x747261696eull;

std::string ResolveProfileFile(const std::string& name_or_path) {
  return ResolveShareFile(name_or_path, "tuning/profiles", ".yaml", CurrentExecutablePath());
}

std::vector<std::string> ProfileNames() {
  return ListShareNames("tuning/profiles", ".yaml", CurrentExecutablePath());
}

TuningSpec LoadTuningSpec(const std::string& profile, const std::string& spec_file) {
  TuningSpec spec = DefaultTuningSpec();
  if (!profile.empty()) ApplyTuningSpecFile(&spec, ResolveProfileFile(profile));
  if (!spec_file.empty()) ApplyTuningSpecFile(&spec, spec_file);
  return spec;
}

ControllerConfig LoadRobotConfig(const std::string& path, const std::string& node) {
  if (path.empty()) return PaperPreset();
  try {
    return LoadConfigFile(path, node);
  } catch (const ConfigError& complete_error) {
    // Not a complete file: perhaps a partial one (only the robot section).
    ControllerConfig config = PaperPreset();
    std::vector<std::string> keys;
    try {
      ApplyConfigOverlay(config, path, &keys, node);
    } catch (const ConfigError&) {
      throw complete_error;  // the complete-file message is the more helpful one
    }
    // A robot file that does not give the robot would silently tune the paper's Pioneer 3AT.
    std::string missing;
    for (const std::string_view key : RobotParams::kNames) {
      const std::string name = "robot." + std::string(key);
      if (std::find(keys.begin(), keys.end(), name) == keys.end()) {
        missing += (missing.empty() ? "" : ", ") + name;
      }
    }
    if (!missing.empty()) {
      throw ConfigError({path + ": missing key " + missing +
                         " (a robot file is a complete configuration, or a partial one that sets "
                         "at least robot.phi1..phi6)"});
    }
    return config;
  }
}

ControllerConfig PaperBaseline(const ControllerConfig& base, const TuningSpec& spec) {
  ControllerConfig baseline = base;
  const ControllerConfig paper = PaperPreset();
  for (const DecisionVariable& v : spec.variables)
    SetField(&baseline, v.key, GetField(paper, v.key));
  return baseline;
}

SimulationBank TuningSession::MakeTrainingBank() const {
  SimulationBank bank = MakeSimulationBank(spec_.bank, plants_);
  if (spec_.bank.generated_runs <= 0) return bank;
  // Generated scenes of every family, drawn as the certification bank's are (people, payloads,
  // φ draws, latency) from the tuning bank's seed tagged for training: the search sees the kinds
  // of scene the validation and test banks hold, never their instances.
  CertificationOptions options;
  options.runs = spec_.bank.generated_runs;
  options.seed = CombineSeed(spec_.bank.seed, {kTrainingTag});
  options.threads = threads_;
  const CertificationBank generated = MakeCertificationBank(
      spec_, base_.robot, identification_.covariance, MonitorFootprint(base_), options);
  const SimulationBank& g = *generated.simulation;
  const int scenario_offset = static_cast<int>(bank.scenarios.size());
  bank.scenarios.insert(bank.scenarios.end(), g.scenarios.begin(), g.scenarios.end());
  for (std::size_t r = 0; r < g.runs.size(); ++r) {
    RunSpec run = g.runs[r];
    run.index = static_cast<int>(bank.runs.size());
    run.scenario += scenario_offset;
    run.plant_variant = 0;  // the generated scenario carries its plant
    bank.runs.push_back(std::move(run));
    bank.run_operators.push_back(g.run_operators[r]);
  }
  return bank;
}

TuningSession::TuningSession(const TuningSessionOptions& options) {
  spec_ = LoadTuningSpec(options.profile, options.spec_file);
  profile_ = options.profile.empty() ? spec_.name : options.profile;
  if (options.seed) spec_.seed = *options.seed;
  if (options.max_evaluations) spec_.SetTotalBudget(*options.max_evaluations);
  if (options.threads) spec_.threads = *options.threads;
  std::string error;
  if (!spec_.IsValid(&error)) throw SpecError("tuning spec: " + error);
  threads_ = spec_.threads > 0
                 ? spec_.threads
                 : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  base_ = LoadRobotConfig(options.robot_file, options.node);
  baseline_ = PaperBaseline(base_, spec_);
  if (!options.robot_file.empty()) {
    identification_ = ReadIdentification(options.robot_file, options.report_file);
  } else {
    identification_.robot_file = "";
    identification_.notes.push_back("no robot file: the paper's Pioneer 3AT φ");
  }
  plants_ = MakePlantVariants(base_.robot, identification_.covariance, spec_.robustness);
  bank_ = std::make_shared<const SimulationBank>(MakeTrainingBank());
  if (has_held_out()) {
    held_out_bank_ =
        std::make_shared<const SimulationBank>(MakeSimulationBank(spec_.held_out, plants_));
  }
  // The collision monitor's stopping distance must hold for the heaviest robot the gains are
  // tried on (and exported for): a payload or a slower φ sample coasts longer than φ says.
  double lag_factor = HeaviestPlantLagFactor(base_.robot, *bank_);
  if (held_out_bank_) {
    lag_factor = std::max(lag_factor, HeaviestPlantLagFactor(base_.robot, *held_out_bank_));
  }
  if (base_.monitor.enabled && lag_factor > base_.monitor.payload_factor) {
    const double raised = std::min(std::ceil(lag_factor * 100.0) / 100.0, 10.0);
    identification_.notes.push_back(
        "monitor.payload_factor raised from " + FormatShortest(base_.monitor.payload_factor) +
        " to " + FormatShortest(raised) +
        ": the banks' slowest plant coasts that much longer than the robot file's phi1/phi4");
    base_.monitor.payload_factor = raised;
    baseline_ = PaperBaseline(base_, spec_);
  }
  auto evaluator =
      std::make_shared<BankEvaluator>(bank_->runs, SimulationEvaluatorFactory(bank_), threads_);
  problem_ = std::make_unique<TuningProblem>(DecisionSpace(spec_.variables, baseline_), base_,
                                             baseline_, evaluator, spec_.cost);
}

TunerOptions TuningSession::MakeTunerOptions() const {
  TunerOptions o;
  o.stages = spec_.AllStages();
  o.seed = spec_.seed;
  o.checkpoint_every = spec_.checkpoint_every;
  o.checkpoint_extra_json = CheckpointContextJson();
  return o;
}

BankComparison TuningSession::CompareHeldOut(const ControllerConfig& candidate) {
  if (!has_held_out()) throw std::logic_error("the spec has no held_out bank");
  if (!held_out_evaluator_) {
    held_out_bank_ =
        std::make_shared<const SimulationBank>(MakeSimulationBank(spec_.held_out, plants_));
    held_out_evaluator_ = std::make_unique<BankEvaluator>(
        held_out_bank_->runs, SimulationEvaluatorFactory(held_out_bank_), threads_);
  }
  return CompareOnBank(*held_out_evaluator_, baseline_, candidate, spec_.cost);
}

std::vector<std::string> TuningSession::HeldOutLabels() {
  std::vector<std::string> labels;
  if (!has_held_out()) return labels;
  if (!held_out_bank_) {
    held_out_bank_ =
        std::make_shared<const SimulationBank>(MakeSimulationBank(spec_.held_out, plants_));
  }
  for (const RunSpec& r : held_out_bank_->runs) labels.push_back(r.label);
  return labels;
}

const TuningProblem& TuningSession::ValidationProblem() {
  if (!has_validation()) throw std::logic_error("the spec's validation bank is off");
  if (!validation_problem_) {
    const CertificationBank bank = MakeValidationBank(
        spec_, base_.robot, identification_.covariance, MonitorFootprint(base_), threads_);
    auto evaluator = std::make_shared<BankEvaluator>(
        bank.simulation->runs, SimulationEvaluatorFactory(bank.simulation), threads_);
    validation_problem_ =
        std::make_unique<TuningProblem>(problem_->space(), base_, baseline_, evaluator, spec_.cost);
  }
  return *validation_problem_;
}

ValidationResult TuningSession::Validate(const std::vector<EvaluationRecord>& history) {
  ValidationResult result = ValidateCandidates(ValidationProblem(), history);
  result.seed = spec_.validation.seed;
  return result;
}

std::vector<SensitivityRow> TuningSession::SensitivityAt(std::span<const double> x) {
  return Sensitivity(ValidationProblem(), x);
}

std::string TuningSession::CheckpointContextJson() const {
  const nlohmann::json j{{"profile", profile_},
                         {"spec_sources", spec_.sources},
                         {"robot_file", identification_.robot_file},
                         {"robot_sha256", identification_.robot_sha256}};
  return j.dump();
}

CertificationOutcome TuningSession::Certify(const ControllerConfig& candidate,
                                            CertificationOptions options) const {
  if (options.threads <= 0) options.threads = threads_;
  CertificationOutcome out{options,
                           MakeCertificationBank(spec_, base_.robot, identification_.covariance,
                                                 MonitorFootprint(base_), options),
                           {}};
  BankEvaluator evaluator(out.bank.simulation->runs,
                          SimulationEvaluatorFactory(out.bank.simulation), options.threads);
  out.result = tuning::Certify(evaluator, problem_->baseline_config(), candidate, spec_.cost,
                               options.bootstrap);
  return out;
}

std::string TuningSession::CertificationSummary(const CertificationOutcome& certification,
                                                const std::string& config_file) const {
  CertificationReportInput report;
  report.profile = profile_;
  report.spec_sources = spec_.sources;
  report.config_file = config_file;
  report.identification_report = identification_.report_file;
  report.bank = &certification.bank;
  report.result = &certification.result;
  report.cost = &spec_.cost;
  report.bootstrap = certification.options.bootstrap;
  return CertificationSummaryJson(report);
}

}  // namespace phri::tuning
