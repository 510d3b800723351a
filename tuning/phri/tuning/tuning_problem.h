// The objective the tuner minimises: decision vector → configuration → the bank's runs → cost.
//
// The baseline (the paper's gains on the user's robot) is evaluated once, on construction; its
// aggregated terms are the normalisers of the cost, so every normalised term is 1 there.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"
#include "phri/tuning/bank_evaluator.h"
#include "phri/tuning/cost.h"
#include "phri/tuning/decision_space.h"

namespace phri::tuning {

struct CostOptions {
  CostWeights weights;
  ConstraintOptions constraints;
  AggregationOptions aggregation;

  bool IsValid(std::string* error = nullptr) const;
};

class TuningProblem {
 public:
  /// `base`: the configuration every candidate starts from (the user's robot file: φ, limits,
  /// sensors); `baseline`: the reference candidate (base with the paper's gains). Evaluates the
  /// baseline on `bank`. Throws std::invalid_argument when the options are invalid, the baseline
  /// configuration fails ValidateConfig, or the baseline's runs fail (there is nothing to
  /// normalise by: fix the bank first).
  TuningProblem(DecisionSpace space, ControllerConfig base, ControllerConfig baseline,
                std::shared_ptr<BankEvaluator> bank, CostOptions cost);

  /// The cost of the candidate at x. An invalid configuration or a failing run gives a failed
  /// breakdown (failure_penalty); only a fault of the process that ran a run (RunFault,
  /// distributed.h) is thrown.
  CostBreakdown Evaluate(std::span<const double> x) const;
  /// Evaluate of each point, their runs as one batch (BankEvaluator::EvaluateMany): the same
  /// breakdowns, bit for bit, as one Evaluate after the other.
  std::vector<CostBreakdown> EvaluateMany(const std::vector<std::vector<double>>& xs) const;
  /// The cost of an explicit configuration on the bank (the same normalisers).
  CostBreakdown EvaluateConfig(const ControllerConfig& config) const;

  ControllerConfig ConfigAt(std::span<const double> x) const { return space_.ToConfig(x, base_); }

  const DecisionSpace& space() const { return space_; }
  const ControllerConfig& base() const { return base_; }
  const ControllerConfig& baseline_config() const { return baseline_config_; }
  const CostBreakdown& baseline() const { return baseline_; }
  const CostModel& cost_model() const { return *cost_model_; }
  const CostOptions& cost_options() const { return cost_; }
  BankEvaluator& bank() const { return *bank_; }

  /// A hash of everything that determines the objective: variables (keys, bounds, fixed values,
  /// start), base and baseline configurations, cost options, the bank (labels and seeds) and the
  /// baseline's terms. A checkpoint made with another fingerprint cannot be resumed.
  const std::string& fingerprint() const { return fingerprint_; }

 private:
  DecisionSpace space_;
  ControllerConfig base_;
  ControllerConfig baseline_config_;
  std::shared_ptr<BankEvaluator> bank_;
  CostOptions cost_;
  std::unique_ptr<CostModel> cost_model_;
  CostBreakdown baseline_;
  std::string fingerprint_;
};

/// The baseline and a candidate on another bank (held-out scenarios and operators), each
/// normalised by the baseline on that bank.
struct BankComparison {
  CostBreakdown baseline;
  CostBreakdown candidate;
};
BankComparison CompareOnBank(BankEvaluator& bank, const ControllerConfig& baseline,
                             const ControllerConfig& candidate, const CostOptions& cost);

}  // namespace phri::tuning
