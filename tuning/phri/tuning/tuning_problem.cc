#include "phri/tuning/tuning_problem.h"

#include <exception>
#include <stdexcept>
#include <type_traits>

#include "phri/tuning/distributed.h"
#include "phri/tuning/hash.h"

namespace phri::tuning {
namespace {

void AppendConfig(const ControllerConfig& config, std::string* text) {
  VisitConfigFields(config, [&](const char* key, const auto& field, const auto&, auto, auto,
                                const char*, const char*) {
    using Field = std::decay_t<decltype(field)>;
    *text += key;
    *text += '=';
    if constexpr (std::is_same_v<Field, std::array<double, 2>>) {
      *text += DoubleBitsHex(field[0]) + "," + DoubleBitsHex(field[1]);
    } else if constexpr (std::is_same_v<Field, double>) {
      *text += DoubleBitsHex(field);
    } else {
      *text += std::to_string(static_cast<long long>(field));
    }
    *text += ';';
  });
}

void AppendDouble(double v, std::string* text) {
  *text += DoubleBitsHex(v);
  *text += ';';
}

}  // namespace

bool CostOptions::IsValid(std::string* error) const {
  return weights.IsValid(error) && constraints.IsValid(error) && aggregation.IsValid(error);
}

TuningProblem::TuningProblem(DecisionSpace space, ControllerConfig base, ControllerConfig baseline,
                             std::shared_ptr<BankEvaluator> bank, CostOptions cost)
    : space_(std::move(space)),
      base_(std::move(base)),
      baseline_config_(std::move(baseline)),
      bank_(std::move(bank)),
      cost_(cost) {
  std::string error;
  if (!cost_.IsValid(&error)) throw std::invalid_argument("cost options: " + error);
  if (!bank_) throw std::invalid_argument("TuningProblem needs a bank evaluator");
  if (!ValidateConfig(baseline_config_, &error)) {
    throw std::invalid_argument("the baseline configuration is invalid:\n" + error);
  }
  const std::vector<RunMetrics> runs = bank_->EvaluateAll(baseline_config_);
  std::string failures;
  for (const RunMetrics& r : runs) {
    if (!r.ok) failures += "\n  " + r.failure;
  }
  if (!failures.empty()) {
    throw std::invalid_argument(
        "the baseline (the paper's gains) fails on the scenario bank, so there is nothing to "
        "normalise the cost by:" +
        failures);
  }
  cost_model_ =
      std::make_unique<CostModel>(cost_.weights, cost_.constraints, cost_.aggregation,
                                  AggregateTerms(runs, cost_.aggregation), MonitorFractions(runs));
  baseline_ = cost_model_->Evaluate(runs, baseline_config_);

  std::string text = "phri.tuning.problem/1;";
  for (const DecisionVariable& v : space_.variables()) {
    text += v.key + (v.fixed ? ":fixed:" : ":free:");
    AppendDouble(v.lower, &text);
    AppendDouble(v.upper, &text);
    AppendDouble(v.value.value_or(0.0), &text);
  }
  for (double s : space_.start()) AppendDouble(s, &text);
  AppendConfig(base_, &text);
  AppendConfig(baseline_config_, &text);
  for (double w : cost_.weights.term) AppendDouble(w, &text);
  AppendDouble(cost_.weights.comfort_share, &text);
  const ConstraintOptions& c = cost_.constraints;
  text += std::to_string(c.no_collision) + std::to_string(c.goal_in_time) +
          std::to_string(c.design_condition) + ";";
  for (double v :
       {c.min_clearance_m, c.max_speed, c.max_monitor_fraction, c.max_monitor_excess,
        c.max_comfort_ratio, c.max_error_ratio, c.k_n_rho, c.penalty, c.failure_penalty}) {
    AppendDouble(v, &text);
  }
  text += ToString(cost_.aggregation.mode);
  AppendDouble(cost_.aggregation.kappa, &text);
  for (const RunSpec& r : bank_->runs()) text += r.label + "#" + std::to_string(r.seed) + ";";
  for (double n : cost_model_->normalisers()) AppendDouble(n, &text);
  fingerprint_ = Sha256Hex(text);
}

CostBreakdown TuningProblem::EvaluateConfig(const ControllerConfig& config) const {
  try {
    std::string error;
    if (!ValidateConfig(config, &error)) {
      return cost_model_->Failure("invalid configuration: " + error);
    }
    const std::vector<RunMetrics> runs = bank_->EvaluateAll(config);
    return cost_model_->Evaluate(runs, config);
  } catch (const RunFault&) {
    throw;  // the process's fault, not the candidate's: it ends the search
  } catch (const std::exception& e) {
    return cost_model_->Failure(std::string("evaluation failed: ") + e.what());
  } catch (...) {
    return cost_model_->Failure("evaluation failed: unknown exception");
  }
}

CostBreakdown TuningProblem::Evaluate(std::span<const double> x) const {
  try {
    return EvaluateConfig(space_.ToConfig(x, base_));
  } catch (const RunFault&) {
    throw;
  } catch (const std::exception& e) {
    return cost_model_->Failure(std::string("evaluation failed: ") + e.what());
  }
}

std::vector<CostBreakdown> TuningProblem::EvaluateMany(
    const std::vector<std::vector<double>>& xs) const {
  std::vector<CostBreakdown> out(xs.size());
  std::vector<ControllerConfig> configs;
  std::vector<std::size_t> valid;  // which of xs the configs are
  for (std::size_t k = 0; k < xs.size(); ++k) {
    try {
      ControllerConfig c = space_.ToConfig(xs[k], base_);
      std::string error;
      if (!ValidateConfig(c, &error)) {
        out[k] = cost_model_->Failure("invalid configuration: " + error);
        continue;
      }
      configs.push_back(std::move(c));
      valid.push_back(k);
    } catch (const std::exception& e) {
      out[k] = cost_model_->Failure(std::string("evaluation failed: ") + e.what());
    }
  }
  if (configs.empty()) return out;
  try {
    const std::vector<std::vector<RunMetrics>> runs = bank_->EvaluateMany(configs);
    for (std::size_t j = 0; j < valid.size(); ++j) {
      out[valid[j]] = cost_model_->Evaluate(runs[j], configs[j]);
    }
  } catch (const RunFault&) {
    throw;
  } catch (const std::exception& e) {
    for (std::size_t k : valid) {
      out[k] = cost_model_->Failure(std::string("evaluation failed: ") + e.what());
    }
  }
  return out;
}

BankComparison CompareOnBank(BankEvaluator& bank, const ControllerConfig& baseline,
                             const ControllerConfig& candidate, const CostOptions& cost) {
  const std::vector<RunMetrics> base_runs = bank.EvaluateAll(baseline);
  const CostModel model(cost.weights, cost.constraints, cost.aggregation,
                        AggregateTerms(base_runs, cost.aggregation), MonitorFractions(base_runs));
  BankComparison out;
  out.baseline = model.Evaluate(base_runs, baseline);
  out.candidate = model.Evaluate(bank.EvaluateAll(candidate), candidate);
  return out;
}

}  // namespace phri::tuning
