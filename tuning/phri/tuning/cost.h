// The tuning cost: measured terms of closed-loop runs, normalised by their value at the paper's
// gains, weighted into a comfort cost and an error cost, plus hard constraints as large finite
// penalties (docs/tuning-method.md, "Cost").
//
// For a candidate configuration, every run r of the bank (scenario × operator sample × plant
// variant) gives raw terms t_i(r). Each term is aggregated over the runs in run order,
//   mean:              T_i = (1/R) Σ_r t_i(r)
//   mean_plus_kappa_std: T_i = mean + κ · std (population std; robust tuning)
//   worst_case:        T_i = max_r t_i(r)
// then normalised, n_i = T_i / T_i(baseline), so that the paper's gains score 1 on every term.
//   comfort C = Σ_{comfort} w_i n_i / Σ_{comfort} w_i,   error E = Σ_{error} w_i n_i / Σ_{error}
//   w_i J = s·C + (1 − s)·E   (s = comfort_share)
// Hard constraints, each with a violation v_k ≥ 0 (0 = satisfied):
//   collision         fraction of runs with a collision
//   goal_in_time      fraction of runs that did not reach the goal within the time limit
//   min_clearance     (c_min − min_r clearance) / c_min
//   max_speed         (max_r speed − u_max) / u_max
//   max_comfort_ratio (C − c_max) / c_max   (ε-constraint on the normalised comfort cost)
//   max_error_ratio   (E − e_max) / e_max   (ε-constraint on the normalised error cost)
//   design_condition  eq. 26: q_ρ tanh(k_Nρ) > |δ_ρ|, with |δ_ρ| the observed velocity tracking
//                     error (RunMetrics::tracking_error_u, the worst run);
//                     v = (|δ_ρ| − q_ρ tanh(k_Nρ)) / (q_ρ tanh(k_Nρ))
// An infeasible candidate costs  min(J, penalty) + penalty · (1 + Σ_k min(v_k, 10)), so it is
// always worse than any feasible one yet still tells the optimiser which way feasibility lies. A
// failed evaluation (a run threw, returned non-finite numbers, or the configuration is invalid)
// costs `failure_penalty`. Nothing here ever returns NaN or infinity.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"

namespace phri::tuning {

enum class Term : int {
  kRmsForce = 0,  // [N] √(∫f_H² dt / T)            comfort
  kForceImpulse,  // [N·s] ∫|f_H| dt                 comfort
  kHumanEnergy,   // [J] ∫max(0, f_H u_R) dt         comfort
  kJerk,          // [m²/s⁵] ½ ∫ u⃛² dt               comfort
  kIseU,          // [m²/s] ∫ũ² dt                    error
  kIaeU,          // [m] ∫|ũ| dt                      error
  kIseTheta,      // [rad²·s] ∫θ̃² dt                  error
  kIaeTheta,      // [rad·s] ∫|θ̃| dt                  error
  kTimeToGoal,    // [s] time of the run (the limit if the goal was not reached)  error
};
inline constexpr int kNumTerms = 9;
using TermArray = std::array<double, kNumTerms>;

/// "rms_force", "force_impulse", "human_energy", "jerk", "ise_u", "iae_u", "ise_theta",
/// "iae_theta", "time_to_goal" (the keys of the spec files and the manifest).
const char* TermName(Term term);
const char* TermName(int term);
const char* TermUnit(int term);
/// The term with this name, or nullopt.
std::optional<Term> TermFromName(const std::string& name);
bool IsComfortTerm(int term);

/// What one closed-loop run measured.
struct RunMetrics {
  bool ok = true;       // false: the run failed (reason in `failure`); the other fields unused
  std::string failure;  // why

  TermArray terms{};  // raw values, in the units of Term
  bool reached_goal = true;
  int collisions = 0;
  double min_clearance_m = std::numeric_limits<double>::infinity();
  double max_speed = 0.0;  // [m/s] max |u_R|
  /// Share of the run's duration during which the collision monitor limited the command.
  double monitor_limited_fraction = 0.0;
  double monitor_limited_s = 0.0;  // [s] that time
  /// Observed velocity tracking error |δ_ρ| = |u_RC − u_R| [m/s] of eq. 18 (a high percentile
  /// over the run, see sim_evaluator.h); NaN when the evaluator does not measure it (then the
  /// design condition is not checked).
  double tracking_error_u = std::numeric_limits<double>::quiet_NaN();
};

struct CostWeights {
  /// Weight of each term inside its group (comfort or error); ≥ 0, each group's sum > 0.
  TermArray term = {1, 1, 1, 1, 1, 1, 1, 1, 1};
  /// s of J = s C + (1 − s) E, in [0, 1].
  double comfort_share = 0.5;

  bool IsValid(std::string* error = nullptr) const;
};

struct ConstraintOptions {
  bool no_collision = true;
  bool goal_in_time = true;
  double min_clearance_m = 0.0;  // [m] ≤ 0: not checked
  double max_speed = 0.0;        // [m/s] ≤ 0: not checked
  /// Largest share of any run's duration the collision monitor may limit the command (gains
  /// must not lean on the backstop); ≤ 0: not checked.
  double max_monitor_fraction = 0.0;
  /// Largest share of any run's duration the monitor may limit the candidate beyond what it
  /// limits the paper's gains on the same run (a narrow door limits any gains; gains that lean on
  /// the backstop are limited longer than the paper's); ≤ 0: not checked.
  double max_monitor_excess = 0.0;
  /// ε-constraints on the normalised group costs (1 = the paper's gains); ≤ 0: not checked.
  /// E.g. max_error_ratio = 1.1: "no more than 10 % more control error than the paper".
  double max_comfort_ratio = 0.0;
  double max_error_ratio = 0.0;
  bool design_condition = true;  // eq. 26
  double k_n_rho = 1.0;          // k_Nρ of eq. 25–26 (> 0)
  double penalty = 1e3;          // added to an infeasible candidate (× (1 + Σ v))
  double failure_penalty = 1e6;  // cost of a failed evaluation

  bool IsValid(std::string* error = nullptr) const;
};

enum class Aggregation { kMean, kMeanPlusKappaStd, kWorstCase };
const char* ToString(Aggregation aggregation);  // "mean", "mean_plus_kappa_std", "worst_case"
std::optional<Aggregation> AggregationFromName(const std::string& name);

struct AggregationOptions {
  Aggregation mode = Aggregation::kMean;
  double kappa = 1.0;  // for kMeanPlusKappaStd, ≥ 0

  bool IsValid(std::string* error = nullptr) const;
};

/// Everything the cost says about one candidate.
struct CostBreakdown {
  bool ok = false;        // every run succeeded and every number is finite
  bool feasible = false;  // ok and every constraint holds
  std::string message;    // failure reason, or the violated constraints in words ("" if feasible)

  TermArray raw{};         // aggregated raw terms T_i
  TermArray normalised{};  // n_i = T_i / T_i(baseline)
  double comfort = 0.0;    // C
  double error = 0.0;      // E
  double penalty = 0.0;    // 0 when feasible; failure_penalty when not ok
  double total = 0.0;      // J (+ penalty): what the optimiser minimises

  // Constraint statistics over the runs.
  int num_runs = 0;
  int failed_runs = 0;
  int collision_runs = 0;
  int goal_missed_runs = 0;
  double min_clearance_m = 0.0;
  double max_speed = 0.0;
  double monitor_limited_fraction = 0.0;  // worst run's share of time limited by the monitor
  /// Worst run's share limited by the monitor above the baseline's on the same run (0 without a
  /// baseline).
  double monitor_excess = 0.0;
  double tracking_error_u = 0.0;  // worst |δ_ρ| (NaN if unmeasured)
  double design_margin = 0.0;     // q_ρ tanh(k_Nρ) − |δ_ρ| (NaN if unmeasured)
};

/// A run that counts: it succeeded and every metric is a number (the others are failed runs).
bool IsUsableRun(const RunMetrics& run);

/// The collision monitor's share of each run (CostModel's baseline for max_monitor_excess).
std::vector<double> MonitorFractions(std::span<const RunMetrics> runs);

/// Terms aggregated over runs (in run order; identical inputs give bit-identical outputs).
/// Only ok runs contribute; all zero when none is ok.
TermArray AggregateTerms(std::span<const RunMetrics> runs, const AggregationOptions& options);
/// One term's values aggregated as AggregateTerms does (summed in the order given); 0 when empty.
double AggregateValues(std::span<const double> values, const AggregationOptions& options);

/// One hard constraint of ConstraintOptions, checked on a breakdown's statistics.
struct ConstraintCheck {
  std::string name;    // the spec key: no_collision, goal_in_time, min_clearance_m, …
  double value = 0.0;  // what was measured (runs that collided, clearance [m], C, |δ_ρ| …)
  double limit = 0.0;  // what the spec allows (0 runs, c_min, u_max, c_max, q_ρ tanh(k_Nρ) …)
  double violation = 0.0;  // v ≥ 0 of the table above; 0 = holds
  std::string text;        // the violation in words; "" when it holds

  bool holds() const { return !(violation > 0.0); }
};

/// The constraints `constraints` turns on, in a fixed order (no_collision, goal_in_time,
/// min_clearance_m, max_speed, max_monitor_fraction, max_monitor_excess, max_comfort_ratio,
/// max_error_ratio, design_condition — the last only when |δ_ρ| was measured), checked on the
/// statistics and C, E of an ok breakdown; `config` gives q_ρ for eq. 26.
std::vector<ConstraintCheck> CheckConstraints(const CostBreakdown& b,
                                              const ControllerConfig& config,
                                              const ConstraintOptions& constraints);

class CostModel {
 public:
  /// `normalisers`: T_i at the baseline. A non-positive or non-finite normaliser is replaced by 1
  /// (the term is then used unnormalised; see notes()). `baseline_monitor_fractions`: the
  /// monitor's share of each run with the baseline (the paper's gains), in the order of the runs
  /// Evaluate is given, for max_monitor_excess (empty: the baseline counts as never limited).
  CostModel(CostWeights weights, ConstraintOptions constraints, AggregationOptions aggregation,
            TermArray normalisers, std::vector<double> baseline_monitor_fractions = {});

  /// The cost of a candidate whose runs gave `runs`; `config` supplies q_ρ for eq. 26.
  CostBreakdown Evaluate(std::span<const RunMetrics> runs, const ControllerConfig& config) const;
  /// The breakdown of a candidate that could not be evaluated at all.
  CostBreakdown Failure(const std::string& message) const;

  /// J with another comfort share (Pareto sweep), from a breakdown.
  double TotalWithShare(const CostBreakdown& b, double comfort_share) const;
  static double TotalFrom(double comfort, double error, double penalty, bool ok,
                          double comfort_share, const ConstraintOptions& constraints);

  const CostWeights& weights() const { return weights_; }
  const ConstraintOptions& constraints() const { return constraints_; }
  const AggregationOptions& aggregation() const { return aggregation_; }
  const TermArray& normalisers() const { return normalisers_; }
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  CostWeights weights_;
  ConstraintOptions constraints_;
  AggregationOptions aggregation_;
  TermArray normalisers_;
  std::vector<double> baseline_monitor_fractions_;
  std::vector<std::string> notes_;
};

}  // namespace phri::tuning
