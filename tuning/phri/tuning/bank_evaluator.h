// Parallel evaluation of a candidate on the scenario bank.
//
// The bank is a fixed list of runs (scenario × operator sample × plant variant), each with its
// own seed, fixed before the search starts: every candidate meets the same people, the same noise
// and the same robots (common random numbers), so the objective is a deterministic function of
// the candidate and differences between candidates are not noise.
//
// Each of the N threads owns one RunEvaluator (its own simulator state: CVODES memory, buffers);
// runs are handed out by the current RunExecutor (distributed.h: an atomic counter over this
// process's threads, or a queue over MPI ranks), and every result is stored at its run's index,
// so the vector returned — and every sum over it, taken in run order — is bit-identical whatever
// N is and however the runs were scheduled. That needs each RunEvaluator::Evaluate to depend
// only on (config, run), not on what the same evaluator ran before.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"
#include "phri/tuning/cost.h"

namespace phri::tuning {

/// One run of the bank. The indices mean what the evaluator that made the bank says
/// (sim_evaluator.h: scenario, operator, operator sample, plant variant).
struct RunSpec {
  int index = 0;
  std::string label;  // e.g. "paper_corridor/elderly#2/phi#1"
  int scenario = 0;
  int operator_profile = 0;
  int operator_sample = 0;        // 0 = the profile as written; > 0 = sampled person
  int plant_variant = 0;          // 0 = the nominal robot; > 0 = sampled φ / payload
  std::uint64_t seed = 0;         // sensor noise and person sampling of this run
  int command_delay_samples = 0;  // controller latency: samples before a command is applied
};

/// Per-thread evaluator of single runs. May throw; BankEvaluator turns exceptions and
/// non-finite metrics into failed runs (a RunFault or std::bad_alloc ends the evaluation).
class RunEvaluator {
 public:
  virtual ~RunEvaluator() = default;
  virtual RunMetrics Evaluate(const ControllerConfig& config, const RunSpec& run) = 0;
};

using RunEvaluatorFactory = std::function<std::unique_ptr<RunEvaluator>()>;

class BankEvaluator {
 public:
  /// Makes `num_threads` evaluators (≤ 0: std::thread::hardware_concurrency(); never more than
  /// the number of runs). Throws std::invalid_argument on an empty bank or a null factory, and
  /// whatever the factory throws.
  BankEvaluator(std::vector<RunSpec> runs, const RunEvaluatorFactory& factory, int num_threads);
  ~BankEvaluator();
  BankEvaluator(const BankEvaluator&) = delete;
  BankEvaluator& operator=(const BankEvaluator&) = delete;

  /// Every run of the bank for `config`, in run order. An exception of a run becomes a failed
  /// RunMetrics with the message, except a fault of the process (RunFault, std::bad_alloc:
  /// distributed.h), which ends the evaluation with RunFault naming the rank and the run.
  /// PHRI_INJECT_FAULT=RANK:EVALUATION (tests) makes the first run of rank RANK's
  /// EVALUATION-th bank evaluation or later (counted from 1 in this process) such a fault.
  std::vector<RunMetrics> EvaluateAll(const ControllerConfig& config);
  /// EvaluateAll of each configuration, as ONE batch of K × N runs for the executor (so that
  /// K candidates keep K times as many ranks busy); each result is what EvaluateAll gives.
  std::vector<std::vector<RunMetrics>> EvaluateMany(const std::vector<ControllerConfig>& configs);

  const std::vector<RunSpec>& runs() const { return runs_; }
  int num_threads() const { return static_cast<int>(workers_.size()); }

 private:
  std::vector<std::vector<RunMetrics>> Evaluate(std::span<const ControllerConfig* const> configs);

  std::vector<RunSpec> runs_;
  std::vector<std::unique_ptr<RunEvaluator>> workers_;
};

/// A fault to inject, for the tests of the fault handling (tests/mpi): the first run this
/// process executes on rank `rank` in its `evaluation`-th bank evaluation or later (counted from
/// 1 over all banks) throws RunFault, once per process. rank < 0: none.
struct InjectedFault {
  int rank = -1;
  long evaluation = 0;
};

/// Process-wide, as the evaluations are counted over all banks; set it before the first bank
/// evaluation. The `phri` program sets it from PHRI_INJECT_FAULT=RANK:EVALUATION.
void SetInjectedFault(const InjectedFault& fault);

/// "RANK:EVALUATION" (EVALUATION ≥ 1) as an InjectedFault; any other text gives none.
InjectedFault ParseInjectedFault(const std::string& text);

/// Evaluates one run (what BankEvaluator does for each run): whatever the run throws becomes a
/// failed run, except RunFault and std::bad_alloc, thrown again as RunFault with the run's
/// index, label and seed ("run 3 (door/healthy#1, seed 42): …").
RunMetrics EvaluateRunSafely(RunEvaluator& evaluator, const ControllerConfig& config,
                             const RunSpec& run);

}  // namespace phri::tuning
