// A cheap analytic stand-in for the closed-loop simulator, for the tuner's tests: every term is a
// quadratic bowl in the log of the decision variables around a known optimum, scaled per run, so
// the optimum of the tuning problem is known exactly.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "phri/config/presets.h"
#include "phri/sim/random.h"
#include "phri/tuning/bank_evaluator.h"
#include "phri/tuning/cost.h"
#include "phri/tuning/decision_space.h"
#include "phri/tuning/tuning_problem.h"

namespace phri::test {

struct SyntheticOptions {
  /// Optimum (linear values) of each key; terms are 1 + Σ_k (ln v_k − ln v*_k)².
  std::map<std::string, double> optimum = {
      {"human.damping", 0.6}, {"human.mass", 0.05}, {"kinematic.k_rho", 1.2}};
  /// damping above this throws; mass below this returns NaN terms (failure injection).
  double throw_above_damping = std::numeric_limits<double>::infinity();
  double nan_below_mass = 0.0;
  /// damping above this throws std::bad_alloc (a fault of the process, not of the candidate).
  double bad_alloc_above_damping = std::numeric_limits<double>::infinity();
  /// k_rho above this collides (constraint).
  double collide_above_k_rho = std::numeric_limits<double>::infinity();
};

class SyntheticEvaluator : public tuning::RunEvaluator {
 public:
  explicit SyntheticEvaluator(SyntheticOptions options) : options_(std::move(options)) {}

  tuning::RunMetrics Evaluate(const ControllerConfig& config, const tuning::RunSpec& run) override {
    ++calls_;  // per-thread state that must not leak into the result
    const double d = config.human.damping;
    if (d > options_.throw_above_damping) throw std::runtime_error("synthetic divergence");
    if (d > options_.bad_alloc_above_damping) throw std::bad_alloc();
    tuning::RunMetrics m;
    double bowl = 0.0;
    for (const auto& [key, best] : options_.optimum) {
      const double e = std::log(tuning::GetField(config, key)) - std::log(best);
      bowl += e * e;
    }
    // A per-run factor and a seeded "noise" that is fixed per run (common random numbers).
    Random rng(run.seed, 3);
    const double scale = 1.0 + 0.1 * run.index + 0.01 * rng.Uniform();
    for (int i = 0; i < tuning::kNumTerms; ++i) {
      m.terms[static_cast<std::size_t>(i)] = scale * (1.0 + (i + 1) * 0.1 * bowl) + 0.001 * i;
    }
    if (config.human.mass < options_.nan_below_mass) {
      m.terms[2] = std::numeric_limits<double>::quiet_NaN();
    }
    m.reached_goal = true;
    m.collisions = config.kinematic.k_rho > options_.collide_above_k_rho ? 1 : 0;
    m.min_clearance_m = 0.5;
    m.max_speed = 0.5;
    m.tracking_error_u = 0.1;
    return m;
  }

 private:
  SyntheticOptions options_;
  long calls_ = 0;
};

/// Every field of two configurations has the same bits (ControllerConfig has no usable ==).
inline bool SameConfig(const ControllerConfig& a, const ControllerConfig& b) {
  std::vector<double> va, vb;
  auto collect = [](std::vector<double>* out) {
    return
        [out](const char*, const auto& field, const auto&, auto, auto, const char*, const char*) {
          using Field = std::decay_t<decltype(field)>;
          if constexpr (std::is_same_v<Field, std::array<double, 2>>) {
            out->push_back(field[0]);
            out->push_back(field[1]);
          } else {
            out->push_back(static_cast<double>(field));
          }
        };
  };
  VisitConfigFields(a, collect(&va));
  VisitConfigFields(b, collect(&vb));
  if (va.size() != vb.size()) return false;
  for (std::size_t i = 0; i < va.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(va[i]) != std::bit_cast<std::uint64_t>(vb[i])) return false;
  }
  return true;
}

inline tuning::RunEvaluatorFactory SyntheticFactory(SyntheticOptions options = {}) {
  return [options] { return std::make_unique<SyntheticEvaluator>(options); };
}

inline std::vector<tuning::RunSpec> SyntheticRuns(int n) {
  std::vector<tuning::RunSpec> runs;
  for (int i = 0; i < n; ++i) {
    tuning::RunSpec r;
    r.label = "synthetic#" + std::to_string(i);
    r.seed = 1000 + static_cast<std::uint64_t>(i);
    runs.push_back(r);
  }
  return runs;
}

/// Three free variables around the synthetic optimum.
inline std::vector<tuning::DecisionVariable> SyntheticVariables() {
  return {{"human.damping", 0.2, 5.0, false, std::nullopt},
          {"human.mass", 0.02, 0.5, false, std::nullopt},
          {"kinematic.k_rho", 0.1, 2.5, false, std::nullopt}};
}

/// A tuning problem on `runs` synthetic runs at `threads` threads: the paper's gains as the
/// baseline and the start, `variables` free, the default cost.
inline tuning::TuningProblem SyntheticProblem(
    int threads, SyntheticOptions synthetic = {}, int runs = 5,
    std::vector<tuning::DecisionVariable> variables = SyntheticVariables()) {
  const ControllerConfig paper = PaperPreset();
  auto bank = std::make_shared<tuning::BankEvaluator>(SyntheticRuns(runs),
                                                      SyntheticFactory(synthetic), threads);
  return tuning::TuningProblem(tuning::DecisionSpace(std::move(variables), paper), paper, paper,
                               bank, tuning::CostOptions{});
}

}  // namespace phri::test
