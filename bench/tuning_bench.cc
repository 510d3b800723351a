// One tuning evaluation: every run of a simulation bank (tuning/phri/tuning/sim_evaluator.h) for
// one candidate configuration (the paper preset), on 1 and 2 threads. Bank: 5 shipped scenarios
// × 2 operators (healthy, elderly) × 2 people each (the profile and one sampled person) = 20
// closed-loop runs. Throughput = runs per second; 2 threads vs 1 is the tuning scaling target.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "bench_util.h"
#include "phri/config/controller_config.h"
#include "phri/tuning/bank_evaluator.h"
#include "phri/tuning/robustness.h"
#include "phri/tuning/session.h"
#include "phri/tuning/sim_evaluator.h"
#include "phri/tuning/tuner.h"

namespace phri::bench {
namespace {

std::shared_ptr<const tuning::SimulationBank> BenchBank() {
  tuning::BankSpec spec;
  spec.scenarios = {"paper_corridor", "door", "l_turn", "cluttered", "open_floor_load"};
  spec.operators = {"healthy", "elderly"};
  spec.operator_samples = 2;
  spec.seed = 1;
  const std::vector<tuning::PlantVariant> plants = {{"nominal", RobotParams::Pioneer3AT()}};
  return std::make_shared<const tuning::SimulationBank>(tuning::MakeSimulationBank(spec, plants));
}

void BM_TuningBankEvaluation(benchmark::State& state) {
  bench::ResetPeakMemory();
  const auto bank = BenchBank();
  tuning::BankEvaluator evaluator(bank->runs, tuning::SimulationEvaluatorFactory(bank),
                                  static_cast<int>(state.range(0)));
  const ControllerConfig config;
  int failed = 0;
  for (auto _ : state) {
    const std::vector<tuning::RunMetrics> metrics = evaluator.EvaluateAll(config);
    failed = 0;
    for (const auto& m : metrics) failed += m.ok ? 0 : 1;
    benchmark::DoNotOptimize(metrics.data());
  }
  const double runs = static_cast<double>(bank->runs.size());
  state.counters["runs"] = runs;
  state.counters["threads"] = evaluator.num_threads();
  state.counters["failed_runs"] = failed;
  state.counters["runs_per_s"] =
      benchmark::Counter(runs, benchmark::Counter::kIsIterationInvariantRate);
  bench::ReportPeakMemory(state);
}
// Real (wall-clock) time: with 2 threads the CPU time of the calling thread says nothing.
BENCHMARK(BM_TuningBankEvaluation)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// A short full tuning run, as `phri tune --profile healthy --max-evaluations 40` does it:
// loading the profile and the bank, the baseline, then the optimiser stages within a budget of
// 40 evaluations (split over the stages), on 1 and 2 threads. Reports the evaluations per second
// and the best J (the same for both thread counts: results do not depend on them).
void BM_TuningShortRun(benchmark::State& state) {
  bench::ResetPeakMemory();
  tuning::TuningSessionOptions options;
  options.profile = "healthy";
  options.max_evaluations = 40;
  options.threads = static_cast<int>(state.range(0));
  tuning::TuningSummary summary;
  for (auto _ : state) {
    tuning::TuningSession session(options);
    summary = tuning::Tune(session.problem(), session.MakeTunerOptions());
    benchmark::DoNotOptimize(summary.best_x.data());
  }
  if (!summary.usable()) state.SkipWithError(summary.message.c_str());
  state.counters["evaluations"] = summary.evaluations;
  state.counters["best_J"] = summary.best.total;
  state.counters["evaluations_per_s"] =
      benchmark::Counter(summary.evaluations, benchmark::Counter::kIsIterationInvariantRate);
  bench::ReportPeakMemory(state);
}
BENCHMARK(BM_TuningShortRun)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace phri::bench
