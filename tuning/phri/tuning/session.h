// Everything a tuning run needs, wired together: the spec (profile file + user spec), the robot
// file (identified φ) and its identification report, the simulation banks (tuning and held-out),
// the baseline and the TuningProblem. Used by `phri tune` and `phri tune-report`.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "phri/config/config_io.h"
#include "phri/config/controller_config.h"
#include "phri/tuning/bank_evaluator.h"
#include "phri/tuning/certification.h"
#include "phri/tuning/export.h"
#include "phri/tuning/sim_evaluator.h"
#include "phri/tuning/tuning_problem.h"
#include "phri/tuning/tuning_spec.h"
#include "phri/tuning/validation.h"

namespace phri::tuning {

/// The shipped profile file of `name` (share/tuning/profiles/<name>.yaml) or a path.
std::string ResolveProfileFile(const std::string& name_or_path);
/// Names of the shipped profiles.
std::vector<std::string> ProfileNames();

/// DefaultTuningSpec, then the profile file (unless empty), then the spec file (unless empty).
TuningSpec LoadTuningSpec(const std::string& profile, const std::string& spec_file);

/// The robot file: a complete configuration, or a partial one over the paper preset that sets
/// at least robot.phi1..phi6 (e.g. only `robot:`), read for the ROS 2 node `node`. "" gives the
/// paper preset. Throws ConfigError.
ControllerConfig LoadRobotConfig(const std::string& path,
                                 const std::string& node = kConfigNodeName);

/// `base` with every decision variable (free or fixed) at the paper's value: the candidate the
/// costs are normalised by.
ControllerConfig PaperBaseline(const ControllerConfig& base, const TuningSpec& spec);

struct TuningSessionOptions {
  std::string profile;                 // name or file; "" = defaults only
  std::string spec_file;               // "" = none
  std::string robot_file;              // "" = the paper preset's robot
  std::string report_file;             // identification report; "" = look next to the robot file
  std::string node = kConfigNodeName;  // the ROS 2 node the robot file is read for
  std::optional<std::uint64_t> seed;   // overrides the spec's optimiser seed
  std::optional<int> max_evaluations;  // total budget, split over the stages (SetTotalBudget)
  std::optional<int> threads;          // overrides the spec
};

class TuningSession {
 public:
  /// Loads and checks everything and evaluates the baseline. Throws with a precise message
  /// (SpecError, ConfigError, ScenarioLoadError, std::invalid_argument, std::runtime_error).
  explicit TuningSession(const TuningSessionOptions& options);

  const TuningSpec& spec() const { return spec_; }
  const std::string& profile() const { return profile_; }
  const ControllerConfig& base() const { return base_; }
  const ControllerConfig& baseline() const { return baseline_; }
  const IdentificationInfo& identification() const { return identification_; }
  const TuningProblem& problem() const { return *problem_; }
  const SimulationBank& bank() const { return *bank_; }
  int threads() const { return threads_; }

  /// Tuner options from the spec (stages including Pareto ones, seed, checkpoint_every).
  TunerOptions MakeTunerOptions() const;

  bool has_held_out() const { return !spec_.held_out.empty(); }
  /// Baseline and `candidate` on the held-out bank (built on first use). Throws
  /// std::logic_error when there is no held-out bank.
  BankComparison CompareHeldOut(const ControllerConfig& candidate);
  std::vector<std::string> HeldOutLabels();

  bool has_validation() const { return spec_.validation.runs > 0; }
  /// The tuning problem on the validation bank (validation.h; built on first use: the same
  /// space, base, baseline and cost). Throws std::logic_error when validation is off.
  const TuningProblem& ValidationProblem();
  /// The search's best candidates scored on the validation bank, and the pick.
  ValidationResult Validate(const std::vector<EvaluationRecord>& history);
  /// The sensitivity table at x on the validation bank.
  std::vector<SensitivityRow> SensitivityAt(std::span<const double> x);

  /// `candidate` and the paper's gains on a certification bank (certification.h) drawn for this
  /// session: the spec's people, payloads and constraints, the robot's φ̂ and identification
  /// covariance, the base configuration's footprint. `options.threads` ≤ 0 takes the session's.
  CertificationOutcome Certify(const ControllerConfig& candidate,
                               CertificationOptions options) const;
  /// Its summary for a manifest (CertificationSummaryJson); `config_file` is the file exported.
  std::string CertificationSummary(const CertificationOutcome& certification,
                                   const std::string& config_file) const;

  /// Context for the checkpoint's "extra" field (profile, spec and robot files).
  std::string CheckpointContextJson() const;

 private:
  // The spec's tuning bank: its scenario runs, then bank.generated_runs generated ones.
  SimulationBank MakeTrainingBank() const;

  TuningSpec spec_;
  std::string profile_;
  ControllerConfig base_;
  ControllerConfig baseline_;
  IdentificationInfo identification_;
  std::vector<PlantVariant> plants_;
  std::shared_ptr<const SimulationBank> bank_;
  std::unique_ptr<TuningProblem> problem_;
  std::shared_ptr<const SimulationBank> held_out_bank_;
  std::unique_ptr<BankEvaluator> held_out_evaluator_;
  std::unique_ptr<TuningProblem> validation_problem_;
  int threads_ = 1;
};

}  // namespace phri::tuning
