// The tuning spec: what to search, how to score it, on which runs, with which optimiser. Read from
// YAML files layered over built-in defaults (DefaultTuningSpec): `phri tune --profile elderly`
// reads share/tuning/profiles/elderly.yaml over the defaults, `--spec FILE` a user's file over
// that. Every section and key is optional; unknown keys are errors ("file:line: key: …"). The
// format, with every default, is share/tuning/default.yaml, docs/tuning-spec.md (generated from
// the declarations below and in tuning_spec.cc) and docs/tuning-method.md.
//
//   name: elderly
//   description: …
//   variables:                       # merged by key into the default list
//     human.mass: {lower: 0.02, upper: 0.5}
//     human.damping: {lower: 0.2, upper: 5.0, start: 1.0}
//     obstacle.d_l: {fixed: true, value: 1.0}   # or just `fixed` / `free`
//   only_listed_variables: false     # true: the listed variables replace the default list
//   cost:
//     comfort_share: 0.5             # s of J = s C + (1 − s) E
//     weights: {rms_force: 1, force_impulse: 1, human_energy: 1, jerk: 1,
//               ise_u: 1, iae_u: 1, ise_theta: 1, iae_theta: 1, time_to_goal: 1}
//     aggregation: mean              # mean | mean_plus_kappa_std | worst_case
//     kappa: 1.0
//   constraints: {no_collision: true, goal_in_time: true, min_clearance_m: 0.03, max_speed: 0.7,
//                 max_monitor_fraction: 0.25,   # share of a run the collision monitor may limit
//                 max_comfort_ratio: 0, max_error_ratio: 0,   # ε-constraints, 0 = off
//                 design_condition: true, k_n_rho: 1.0, penalty: 1000, failure_penalty: 1e6}
//   bank:                            # the runs every candidate is scored on
//     scenarios: [paper_corridor]
//     operators: [healthy]
//     operator_samples: 3            # per operator: the profile as written + 2 sampled people
//     include_nominal: true          # false: 3 sampled people (held-out banks)
//     operator_spread: 0.15          # relative σ of the sampled person's parameters
//     seed: 1
//     duration_s: 0                  # > 0 overrides each scenario's time limit
//   held_out: {…same keys…}          # for the report only, never seen by the optimiser
//   validation: {runs: 30, seed: 1}  # generated scenes, other people: picks the exported point
//   robustness: {enabled: false, phi_samples: 4, payload_factors: [1.3], seed: 7,
//                covariance_scale: 1.0}
//   optimizer:
//     seed: 1
//     threads: 0                     # 0: one per core
//     checkpoint_every: 1
//     stages:
//       - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 120}
//       - {label: local, algorithm: LN_BOBYQA, max_evaluations: 80}
//   pareto: {comfort_shares: [0.1, 0.9], evaluations: 20, algorithm: LN_BOBYQA}
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "phri/tuning/decision_space.h"
#include "phri/tuning/robustness.h"
#include "phri/tuning/tuner.h"
#include "phri/tuning/tuning_problem.h"

namespace phri::tuning {

/// A spec file that cannot be used; what() is "file:line: key: expected …, got …".
class SpecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The bounds a spec key's value must lie in (inclusive unless open); none by default.
struct SpecBounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool hi_open = false;
  bool Contains(double v) const { return v >= lo && (hi_open ? v < hi : v <= hi); }
};

struct BankSpec {
  std::vector<std::string> scenarios;  // names in share/scenarios (without .yaml) or file paths
  std::vector<std::string> operators;  // names in share/operators or file paths
  int operator_samples = 1;            // people per operator profile, ≥ 1
  bool include_nominal = true;         // the first person is the profile as written; false: all
                                       // are sampled (held-out people not seen in tuning)
  double operator_spread = 0.15;       // relative σ of a sampled person's parameters, [0, 1)
  std::uint64_t seed = 1;              // of the sampled people and the sensor noise
  double duration_s = 0.0;             // > 0 overrides the scenarios' time limits
  /// Tuning bank only: runs on generated scenes of every scenario family added to the scenario
  /// runs, drawn as the certification bank draws (people, payloads, φ, latency) from this bank's
  /// seed tagged for training, so they are other scenes and people than the validation and test
  /// banks' (0: none).
  int generated_runs = 0;

  bool empty() const { return scenarios.empty() || operators.empty(); }
  /// Every field within its declared bounds (VisitBankFields).
  bool IsValid(std::string* error = nullptr) const;
};

// clang-format off
/// The single declaration of a bank's keys: `visit(key, field, bounds, description)`, in file
/// order. It drives reading, BankSpec::IsValid and the spec's JSON.
template <class Bank, class Visitor>
void VisitBankFields(Bank& b, Visitor&& visit) {
  visit("scenarios", b.scenarios, SpecBounds{}, "names in share/scenarios or file paths");
  visit("operators", b.operators, SpecBounds{}, "names in share/operators or file paths");
  visit("operator_samples", b.operator_samples, SpecBounds{1, 1000}, "people per operator profile");
  visit("include_nominal", b.include_nominal, SpecBounds{}, "the first person is the profile as written");
  visit("operator_spread", b.operator_spread, SpecBounds{0, 1, /*hi_open=*/true}, "relative σ of a sampled person's parameters");
  visit("seed", b.seed, SpecBounds{}, "of the sampled people and the sensor noise");
  visit("duration_s", b.duration_s, SpecBounds{0}, "> 0 overrides the scenarios' time limits");
  visit("generated_runs", b.generated_runs, SpecBounds{0, 100000}, "tuning bank only: runs on generated scenes of every family");
}
// clang-format on

struct ParetoSpec {
  std::vector<double> comfort_shares;  // extra local stages, one per share; empty = front from
                                       // the main run's evaluations only
  int evaluations = 20;                // per share
  std::string algorithm = "LN_BOBYQA";
};

/// The validation bank (validation.h): generated scenes, people and plants of its own seed,
/// disjoint from the tuning, held-out and certification banks; it picks the exported point among
/// the search's best candidates and gives the sensitivity table.
struct ValidationSpec {
  int runs = 30;           // 0: no validation (the best point on the tuning bank is exported)
  std::uint64_t seed = 1;  // tagged before use, so it never gives the certification bank's draws

  /// Every field within its declared bounds (VisitValidationFields).
  bool IsValid(std::string* error = nullptr) const;
};

/// The single declaration of the validation section's keys (as VisitBankFields).
template <class Validation, class Visitor>
void VisitValidationFields(Validation& v, Visitor&& visit) {
  visit("runs", v.runs, SpecBounds{0, 100000}, "generated runs (0: no validation)");
  visit("seed", v.seed, SpecBounds{}, "of the validation bank");
}

struct TuningSpec {
  std::string name = "default";
  std::string description;
  std::vector<DecisionVariable> variables = DefaultDecisionVariables();
  CostOptions cost;
  BankSpec bank;
  BankSpec held_out;
  ValidationSpec validation;
  RobustnessOptions robustness;
  std::vector<StageOptions> stages = TunerOptions::DefaultStages();
  ParetoSpec pareto;
  std::uint64_t seed = 1;
  int threads = 0;
  int checkpoint_every = 1;
  std::vector<std::string> sources;  // files applied, in order

  bool IsValid(std::string* error = nullptr) const;
  /// Every stage: the main ones, then one per Pareto share.
  std::vector<StageOptions> AllStages() const;
  /// Sets the budget of all stages to `total` evaluations: each Pareto share gets a tenth (at
  /// most half of the budget over all shares, each ≥ 1), the main stages share the rest in the
  /// spec's proportions (each ≥ 1).
  void SetTotalBudget(int total);
};

/// The built-in defaults: the 10 gains free, obstacle parameters fixed, equal weights,
/// comfort_share 0.5, bank paper_corridor × healthy, GN_DIRECT_L (120) then LN_BOBYQA (80).
TuningSpec DefaultTuningSpec();

/// Applies a spec file over `spec`. Throws SpecError.
void ApplyTuningSpecFile(TuningSpec* spec, const std::string& path);
void ApplyTuningSpecYaml(TuningSpec* spec, const std::string& text, const std::string& source);

/// The spec as JSON (for the manifest and the checkpoint's context).
std::string TuningSpecToJson(const TuningSpec& spec);

/// The markdown of docs/tuning-spec.md: every key of a spec file with its type, default and
/// description, from the same declarations that read it (`phri config docs --tuning-spec`).
std::string TuningSpecDocsMarkdown();

}  // namespace phri::tuning
