// Robot model open-loop over N samples (CVODES, with and without sensitivities) and one
// runtime controller cycle.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "bench_util.h"
#include "phri/control/controller.h"
#include "phri/model/robot_simulation.h"

namespace phri {
namespace {

struct CommandLog {
  std::vector<double> t, u, w;
  explicit CommandLog(int n, double dt = 0.1) : t(n), u(n), w(n) {
    for (int k = 0; k < n; ++k) {
      t[k] = k * dt;
      u[k] = 0.2 * std::sin(0.7 * t[k]) + 0.1 * ((k / 17) % 2);
      w[k] = 1.5 * std::sin(0.35 * t[k]) * std::cos(0.9 * t[k]);
    }
  }
  RobotSimulationInput Input() const { return {t, u, w, Vector2::Zero(), {}}; }
};

void BM_RobotOpenLoop(benchmark::State& state) {
  const CommandLog log(static_cast<int>(state.range(0)));
  RobotSimulationOptions options;
  options.param_sensitivities = state.range(1) != 0;
  RobotSimulator simulator;
  RobotSimulationResult result;
  for (auto _ : state) {
    simulator.Simulate(RobotParams::Pioneer3AT(), log.Input(), options, &result);
    benchmark::DoNotOptimize(result.velocity.data());
  }
  if (!result.ok()) state.SkipWithError(result.message.c_str());
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
  bench::ReportPeakMemory(state);
}
BENCHMARK(BM_RobotOpenLoop)
    ->ArgNames({"samples", "sensitivities"})
    ->Args({501, 0})
    ->Args({501, 1})
    ->Args({36000, 0})
    ->Args({360000, 0})
    ->Args({360000, 1})
    ->Unit(benchmark::kMillisecond);

void BM_ControllerUpdate(benchmark::State& state) {
  Controller controller{ControllerConfig{}};
  std::vector<double> scan(181, 3.0);
  for (int i = 60; i < 120; ++i) scan[i] = 0.8;
  double t = 0.0;
  for (auto _ : state) {
    SensorFrame frame;
    frame.stamp = t;
    frame.f_push = 30.0;
    frame.bar_angle = 0.1;
    frame.ranges = scan;
    benchmark::DoNotOptimize(controller.Update(frame, t));
    t += 0.1;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ControllerUpdate);

}  // namespace
}  // namespace phri
