#include "phri/tuning/cost.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "phri/model/kinematic_controller.h"
#include "phri/util/enum_names.h"
#include "phri/util/number_format.h"

namespace phri::tuning {
namespace {

constexpr std::array<const char*, kNumTerms> kTermNames = {
    "rms_force", "force_impulse", "human_energy", "jerk",        "ise_u",
    "iae_u",     "ise_theta",     "iae_theta",    "time_to_goal"};
constexpr std::array<const char*, kNumTerms> kTermUnits = {"N", "N·s",    "J",     "m²/s⁵", "m²/s",
                                                           "m", "rad²·s", "rad·s", "s"};
constexpr double kMaxViolation = 10.0;  // per constraint, so one cannot swamp the others

constexpr EnumName<Aggregation> kAggregationNames[] = {
    {Aggregation::kMean, "mean"},
    {Aggregation::kMeanPlusKappaStd, "mean_plus_kappa_std"},
    {Aggregation::kWorstCase, "worst_case"}};

// A measured value for people: four significant digits, more only when four would print it
// equal to the limit it is compared with (a speed of 0.70004 against 0.7).
std::string Measured(double value, double limit) {
  for (int digits = 4; digits < 17; ++digits) {
    const std::string text = FormatSignificant(value, digits);
    if (text != FormatSignificant(limit, digits)) return text;
  }
  return FormatShortest(value);
}

// q_ρ tanh(k_Nρ): the largest velocity tracking error eq. 26 allows.
double DesignBound(const ControllerConfig& config, const ConstraintOptions& constraints) {
  return KinematicDesignBound(config.kinematic.q_rho, constraints.k_n_rho);  // eq. 25
}

bool AllFinite(const TermArray& a) {
  return std::all_of(a.begin(), a.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

const char* TermName(Term term) { return kTermNames[static_cast<std::size_t>(term)]; }
const char* TermName(int term) { return kTermNames[static_cast<std::size_t>(term)]; }
const char* TermUnit(int term) { return kTermUnits[static_cast<std::size_t>(term)]; }

std::optional<Term> TermFromName(const std::string& name) {
  for (int i = 0; i < kNumTerms; ++i) {
    if (name == kTermNames[static_cast<std::size_t>(i)]) return static_cast<Term>(i);
  }
  return std::nullopt;
}

bool IsComfortTerm(int term) { return term <= static_cast<int>(Term::kJerk); }

bool CostWeights::IsValid(std::string* error) const {
  double comfort_sum = 0.0, error_sum = 0.0;
  for (int i = 0; i < kNumTerms; ++i) {
    const double w = term[static_cast<std::size_t>(i)];
    if (!std::isfinite(w) || w < 0.0) {
      if (error) {
        *error =
            std::string("weight of ") + TermName(i) + " = " + FormatShortest(w) + " must be ≥ 0";
      }
      return false;
    }
    (IsComfortTerm(i) ? comfort_sum : error_sum) += w;
  }
  if (!(comfort_sum > 0.0) || !(error_sum > 0.0)) {
    if (error) *error = "the comfort weights and the error weights must each sum to > 0";
    return false;
  }
  if (!(comfort_share >= 0.0 && comfort_share <= 1.0)) {
    if (error) *error = "comfort_share = " + FormatShortest(comfort_share) + " must be in [0, 1]";
    return false;
  }
  return true;
}

bool ConstraintOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!std::isfinite(min_clearance_m)) return fail("min_clearance_m must be finite");
  if (!std::isfinite(max_speed)) return fail("max_speed must be finite");
  if (!std::isfinite(max_monitor_fraction) || !std::isfinite(max_monitor_excess)) {
    return fail("max_monitor_fraction, max_monitor_excess must be finite");
  }
  if (!(k_n_rho > 0.0) || !std::isfinite(k_n_rho)) {
    return fail("k_n_rho = " + FormatShortest(k_n_rho) + " must be > 0");
  }
  if (!(penalty > 0.0) || !std::isfinite(penalty)) return fail("penalty must be finite and > 0");
  if (!std::isfinite(max_comfort_ratio) || !std::isfinite(max_error_ratio)) {
    return fail("max_comfort_ratio, max_error_ratio must be finite");
  }
  // The worst infeasible cost is min(J, penalty) + penalty (1 + 7 · kMaxViolation).
  const double worst_infeasible = penalty * (2.0 + 7.0 * kMaxViolation);
  if (!(failure_penalty > worst_infeasible) || !std::isfinite(failure_penalty)) {
    return fail("failure_penalty = " + FormatShortest(failure_penalty) +
                " must be finite and above every infeasible cost (" +
                FormatShortest(worst_infeasible) + ")");
  }
  return true;
}

const char* ToString(Aggregation aggregation) { return NameOf(kAggregationNames, aggregation); }

std::optional<Aggregation> AggregationFromName(const std::string& name) {
  return ValueNamed(kAggregationNames, name);
}

bool AggregationOptions::IsValid(std::string* error) const {
  if (!(kappa >= 0.0) || !std::isfinite(kappa)) {
    if (error) *error = "kappa = " + FormatShortest(kappa) + " must be finite and ≥ 0";
    return false;
  }
  return true;
}

bool IsUsableRun(const RunMetrics& m) {
  return m.ok && AllFinite(m.terms) && std::isfinite(m.max_speed) && !std::isnan(m.min_clearance_m);
}

double AggregateValues(std::span<const double> values, const AggregationOptions& options) {
  if (values.empty()) return 0.0;
  double sum = 0.0, worst = -std::numeric_limits<double>::infinity();
  for (double v : values) {  // in order: deterministic sums
    sum += v;
    worst = std::max(worst, v);
  }
  const double n = static_cast<double>(values.size());
  const double mean = sum / n;
  switch (options.mode) {
    case Aggregation::kMean:
      return mean;
    case Aggregation::kWorstCase:
      return worst;
    case Aggregation::kMeanPlusKappaStd: {
      double ss = 0.0;
      for (double v : values) ss += (v - mean) * (v - mean);
      return mean + options.kappa * std::sqrt(ss / n);
    }
  }
  return mean;
}

std::vector<double> MonitorFractions(std::span<const RunMetrics> runs) {
  std::vector<double> out;
  out.reserve(runs.size());
  for (const RunMetrics& r : runs) out.push_back(r.monitor_limited_fraction);
  return out;
}

TermArray AggregateTerms(std::span<const RunMetrics> runs, const AggregationOptions& options) {
  TermArray out{};
  std::vector<double> values;
  values.reserve(runs.size());
  for (int i = 0; i < kNumTerms; ++i) {
    const auto k = static_cast<std::size_t>(i);
    values.clear();
    for (const RunMetrics& r : runs) {  // run order: deterministic sums
      if (r.ok) values.push_back(r.terms[k]);
    }
    out[k] = AggregateValues(values, options);
  }
  return out;
}

std::vector<ConstraintCheck> CheckConstraints(const CostBreakdown& b,
                                              const ControllerConfig& config,
                                              const ConstraintOptions& constraints) {
  std::vector<ConstraintCheck> out;
  auto check = [&](const char* name, double value, double limit, double v,
                   const std::string& text) {
    const bool violated = v > 0.0;
    out.push_back({name, value, limit, violated ? v : 0.0, violated ? text : std::string()});
  };
  const double n = b.num_runs;
  if (constraints.no_collision) {
    check(
        "no_collision", b.collision_runs, 0.0, b.collision_runs / n,
        std::to_string(b.collision_runs) + " of " + std::to_string(b.num_runs) + " runs collided");
  }
  if (constraints.goal_in_time) {
    check("goal_in_time", b.goal_missed_runs, 0.0, b.goal_missed_runs / n,
          std::to_string(b.goal_missed_runs) + " of " + std::to_string(b.num_runs) +
              " runs missed the goal in time");
  }
  if (constraints.min_clearance_m > 0.0) {
    const double c = std::max(b.min_clearance_m, 0.0);
    check("min_clearance_m", b.min_clearance_m, constraints.min_clearance_m,
          (constraints.min_clearance_m - c) / constraints.min_clearance_m,
          "minimum clearance " + Measured(b.min_clearance_m, constraints.min_clearance_m) +
              " m < " + FormatShortest(constraints.min_clearance_m) + " m");
  }
  // An upper limit: v = (value − limit) / limit.
  auto at_most = [&](const char* name, double value, double limit, const std::string& text) {
    check(name, value, limit, (value - limit) / limit, text);
  };
  if (constraints.max_speed > 0.0) {
    at_most("max_speed", b.max_speed, constraints.max_speed,
            "speed " + Measured(b.max_speed, constraints.max_speed) + " m/s > limit " +
                FormatShortest(constraints.max_speed) + " m/s");
  }
  if (constraints.max_monitor_fraction > 0.0) {
    at_most(
        "max_monitor_fraction", b.monitor_limited_fraction, constraints.max_monitor_fraction,
        "the collision monitor limited " +
            Measured(100.0 * b.monitor_limited_fraction, 100.0 * constraints.max_monitor_fraction) +
            " % of a run > " + FormatShortest(100.0 * constraints.max_monitor_fraction) + " %");
  }
  if (constraints.max_monitor_excess > 0.0) {
    at_most("max_monitor_excess", b.monitor_excess, constraints.max_monitor_excess,
            "the collision monitor limited " +
                Measured(100.0 * b.monitor_excess, 100.0 * constraints.max_monitor_excess) +
                " % more of a run than with the paper's gains > " +
                FormatShortest(100.0 * constraints.max_monitor_excess) + " %");
  }
  if (constraints.max_comfort_ratio > 0.0) {
    at_most("max_comfort_ratio", b.comfort, constraints.max_comfort_ratio,
            "comfort cost " + Measured(b.comfort, constraints.max_comfort_ratio) + " > " +
                FormatShortest(constraints.max_comfort_ratio) + " x the paper's");
  }
  if (constraints.max_error_ratio > 0.0) {
    at_most("max_error_ratio", b.error, constraints.max_error_ratio,
            "error cost " + Measured(b.error, constraints.max_error_ratio) + " > " +
                FormatShortest(constraints.max_error_ratio) + " x the paper's");
  }
  const double q_l = DesignBound(config, constraints);  // q_ρL (eq. 25)
  if (constraints.design_condition && std::isfinite(b.tracking_error_u)) {
    check("design_condition", b.tracking_error_u, q_l, (b.tracking_error_u - q_l) / q_l,
          "eq. 26: q_rho tanh(k_N) = " + Measured(q_l, b.tracking_error_u) +
              " m/s <= |delta_rho| = " + Measured(b.tracking_error_u, q_l) + " m/s");
  }
  return out;
}

CostModel::CostModel(CostWeights weights, ConstraintOptions constraints,
                     AggregationOptions aggregation, TermArray normalisers,
                     std::vector<double> baseline_monitor_fractions)
    : weights_(weights),
      constraints_(constraints),
      aggregation_(aggregation),
      normalisers_(normalisers),
      baseline_monitor_fractions_(std::move(baseline_monitor_fractions)) {
  for (int i = 0; i < kNumTerms; ++i) {
    double& n = normalisers_[static_cast<std::size_t>(i)];
    if (!(n > 0.0) || !std::isfinite(n)) {
      notes_.push_back(std::string("term ") + TermName(i) + " is " + FormatShortest(n) +
                       " at the baseline; it is used unnormalised (divided by 1)");
      n = 1.0;
    }
  }
}

double CostModel::TotalFrom(double comfort, double error, double penalty, bool ok,
                            double comfort_share, const ConstraintOptions& constraints) {
  if (!ok) return constraints.failure_penalty;
  const double j = comfort_share * comfort + (1.0 - comfort_share) * error;
  if (!std::isfinite(j)) return constraints.failure_penalty;
  return std::min(j, constraints.penalty) + penalty;
}

double CostModel::TotalWithShare(const CostBreakdown& b, double comfort_share) const {
  return TotalFrom(b.comfort, b.error, b.penalty, b.ok, comfort_share, constraints_);
}

CostBreakdown CostModel::Failure(const std::string& message) const {
  CostBreakdown b;
  b.ok = false;
  b.feasible = false;
  b.message = message;
  b.penalty = constraints_.failure_penalty;
  b.total = constraints_.failure_penalty;
  b.comfort = b.error = 0.0;
  b.tracking_error_u = b.design_margin = std::numeric_limits<double>::quiet_NaN();
  return b;
}

CostBreakdown CostModel::Evaluate(std::span<const RunMetrics> runs,
                                  const ControllerConfig& config) const {
  CostBreakdown b;
  b.num_runs = static_cast<int>(runs.size());
  if (runs.empty()) return Failure("the scenario bank is empty");
  if (!baseline_monitor_fractions_.empty() && baseline_monitor_fractions_.size() != runs.size()) {
    return Failure("the baseline has " + std::to_string(baseline_monitor_fractions_.size()) +
                   " runs, the candidate " + std::to_string(runs.size()));
  }
  std::string failures;
  b.min_clearance_m = std::numeric_limits<double>::infinity();
  b.tracking_error_u = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const RunMetrics& m = runs[r];
    if (!IsUsableRun(m)) {
      ++b.failed_runs;
      if (failures.empty()) {
        failures = "run " + std::to_string(r) + ": " +
                   (m.ok ? std::string("non-finite metrics") : m.failure);
      }
      continue;
    }
    if (m.collisions > 0) ++b.collision_runs;
    if (!m.reached_goal) ++b.goal_missed_runs;
    b.min_clearance_m = std::min(b.min_clearance_m, m.min_clearance_m);
    b.max_speed = std::max(b.max_speed, m.max_speed);
    b.monitor_limited_fraction = std::max(b.monitor_limited_fraction, m.monitor_limited_fraction);
    const double base = baseline_monitor_fractions_.empty() ? 0.0 : baseline_monitor_fractions_[r];
    b.monitor_excess = std::max(b.monitor_excess, m.monitor_limited_fraction - base);
    if (std::isfinite(m.tracking_error_u)) {
      b.tracking_error_u = std::isnan(b.tracking_error_u)
                               ? m.tracking_error_u
                               : std::max(b.tracking_error_u, m.tracking_error_u);
    }
  }
  if (b.failed_runs > 0) {
    CostBreakdown f = Failure(std::to_string(b.failed_runs) + " of " + std::to_string(b.num_runs) +
                              " runs failed (first: " + failures + ")");
    f.num_runs = b.num_runs;
    f.failed_runs = b.failed_runs;
    return f;
  }

  b.raw = AggregateTerms(runs, aggregation_);
  double comfort_w = 0.0, error_w = 0.0;
  for (int i = 0; i < kNumTerms; ++i) {
    const auto k = static_cast<std::size_t>(i);
    b.normalised[k] = b.raw[k] / normalisers_[k];
    const double w = weights_.term[k];
    if (IsComfortTerm(i)) {
      b.comfort += w * b.normalised[k];
      comfort_w += w;
    } else {
      b.error += w * b.normalised[k];
      error_w += w;
    }
  }
  b.comfort /= comfort_w;
  b.error /= error_w;
  if (!std::isfinite(b.comfort) || !std::isfinite(b.error)) {
    return Failure("the cost is not finite (a term overflowed)");
  }

  // Hard constraints.
  b.design_margin = KinematicDesignMargin(config.kinematic.q_rho, constraints_.k_n_rho,
                                          b.tracking_error_u);  // eq. 26; NaN when unmeasured
  double violation = 0.0;
  std::string words;
  for (const ConstraintCheck& c : CheckConstraints(b, config, constraints_)) {
    if (c.holds()) continue;
    violation += std::min(c.violation, kMaxViolation);
    if (!words.empty()) words += "; ";
    words += c.text;
  }
  b.ok = true;
  b.feasible = violation == 0.0;
  b.penalty = b.feasible ? 0.0 : constraints_.penalty * (1.0 + violation);
  b.message = words;
  b.total = TotalFrom(b.comfort, b.error, b.penalty, true, weights_.comfort_share, constraints_);
  return b;
}

}  // namespace phri::tuning
