// Output-error identification (IdentifyRobot, default options: equation-error start, Ceres over
// CVODES sensitivities, residual-based weights with one reweighting pass, delay 0, measured
// initial state) on the real Wall3 log and on synthetic 100 Hz logs of 10 s to 1 h made in memory
// by the generator of `phri generate` (steps excitation, noise σ_u = 0.005 m/s, σ_ω = 0.01 rad/s).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bench_util.h"
#include "common/data_dir.h"
#include "phri/identification/robot_experiment.h"
#include "phri/identification/robot_identification.h"
#include "phri/io/dataset_loader.h"
#include "phri/io/typed_logs.h"
#include "phri/synthetic/robot_log_generator.h"

namespace phri::bench {

using identification::ExperimentFromLog;
using identification::IdentifyRobot;
using identification::RobotExperiment;
using identification::RobotIdentificationOptions;
using identification::RobotIdentificationSummary;

namespace {

void ReportIdentification(benchmark::State& state, const RobotIdentificationSummary& summary,
                          size_t samples) {
  if (!summary.success) state.SkipWithError(summary.message.c_str());
  state.counters["samples"] = static_cast<double>(samples);
  state.counters["fit_u_pct"] = summary.estimation.fit_percent.u;
  state.counters["fit_w_pct"] = summary.estimation.fit_percent.omega;
  state.counters["iterations"] = summary.num_iterations;
  state.counters["fits"] = summary.num_fits;
  bench::ReportPeakMemory(state);
}

void BM_IdentifyWall3(benchmark::State& state) {
  bench::ResetPeakMemory();
  const std::optional<std::string> wall3 = bench::DataFileOrSkip(state, test::kWall3Log);
  if (!wall3) return;
  const std::vector<RobotExperiment> data = {
      ExperimentFromLog(RobotLogFromDataset(LoadDataset(*wall3, bench::Wall3LoadOptions())))};
  RobotIdentificationOptions options;
  if (state.range(0) != 0) options.integrator = RobotSimulationOptions::Integrator::kCvodes;
  RobotIdentificationSummary summary;
  for (auto _ : state) {
    summary = IdentifyRobot(data, options);
    benchmark::DoNotOptimize(summary.phi);
  }
  ReportIdentification(state, summary, data.front().size());
}
// Argument 1: CVODES (Adams, fixed point) instead of the default integrator.
BENCHMARK(BM_IdentifyWall3)->ArgName("cvodes")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Synthetic log of state.range(0) seconds at 100 Hz (true φ: the Pioneer 3AT set), `phri
// generate`'s default excitation (multi-level random steps held 0.5–3 s), or with the second
// argument 1 a multisine, whose command changes at every sample (CVODES restarts at each). A third
// argument 1 identifies with CVODES (Adams, fixed point) instead of the default integrator.
void BM_IdentifySynthetic100Hz(benchmark::State& state) {
  bench::ResetPeakMemory();
  RobotLogOptions log;
  log.excitation.type = state.range(1) != 0 ? ExcitationType::kMultisine : ExcitationType::kSteps;
  log.excitation.rate_hz = 100.0;
  log.excitation.duration_s = static_cast<double>(state.range(0));
  log.noise_u = 0.005;
  log.noise_omega = 0.01;
  log.seed = 1;
  const std::vector<RobotExperiment> data = {
      ExperimentFromLog(RobotLogFromDataset(GenerateRobotLog(log)))};
  RobotIdentificationOptions options;
  if (state.range(2) != 0) options.integrator = RobotSimulationOptions::Integrator::kCvodes;
  RobotIdentificationSummary summary;
  for (auto _ : state) {
    summary = IdentifyRobot(data, options);
    benchmark::DoNotOptimize(summary.phi);
  }
  ReportIdentification(state, summary, data.front().size());
  // Largest relative error of φ against the true set (recovery check, not a timing).
  double worst = 0.0;
  const RobotParams truth = RobotParams::Pioneer3AT();
  for (int i = 0; i < RobotParams::kSize; ++i) {
    worst = std::max(worst, std::abs(summary.phi.phi[i] / truth.phi[i] - 1.0));
  }
  state.counters["max_rel_phi_err"] = worst;
}
BENCHMARK(BM_IdentifySynthetic100Hz)
    ->ArgNames({"seconds", "multisine", "cvodes"})
    ->Args({10, 0, 0})
    ->Args({60, 0, 0})
    ->Args({600, 0, 0})
    ->Args({3600, 0, 0})
    ->Args({60, 1, 0})
    ->Args({3600, 1, 0})
    ->Args({60, 0, 1})
    ->Args({3600, 0, 1})
    ->Args({60, 1, 1})
    ->Args({3600, 1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace phri::bench
