// Closed-loop paper_corridor run (real-time factor) and one laser scan on the cluttered scenario
// map (beams per second).
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "bench_util.h"
#include "phri/config/controller_config.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"
#include "phri/sim/simulator.h"
#include "phri/world/laser_scanner.h"

namespace phri::bench {
namespace {

const std::string kShare = PHRI_SOURCE_DIR "/share";

// One full closed-loop run (until the goal, a collision or the time limit) of the shipped
// paper_corridor scenario with the healthy operator and the default (paper) configuration. The
// Simulator is reused across iterations, as a tuning worker does. dormand_prince:1 is the default
// integrator (phri's Runge–Kutta 5(4)), dormand_prince:0 CVODES (Adams, fixed point) at the same
// tolerances.
void BM_ClosedLoopPaperCorridor(benchmark::State& state) {
  bench::ResetPeakMemory();
  Simulator simulator(LoadScenario(kShare + "/scenarios/paper_corridor.yaml"));
  const OperatorProfile person = LoadOperatorProfile(kShare + "/operators/healthy.yaml");
  const ControllerConfig config;
  SimulationOptions options;
  options.integrator = state.range(0) != 0 ? RobotSimulationOptions::Integrator::kDormandPrince
                                           : RobotSimulationOptions::Integrator::kCvodes;
  SimulationSummary summary;
  for (auto _ : state) {
    summary = simulator.Run(config, person, options);
    benchmark::DoNotOptimize(summary.duration_s);
  }
  if (summary.termination == Termination::kIntegratorFailure ||
      summary.termination == Termination::kInvalidInput) {
    state.SkipWithError(summary.message.c_str());
  }
  // Simulated seconds per wall-clock second (kIsIterationInvariantRate: × iterations / time).
  state.counters["real_time_factor"] =
      benchmark::Counter(summary.duration_s, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["sim_s"] = summary.duration_s;
  state.counters["samples"] = summary.samples;
  state.counters["integrator_steps"] = static_cast<double>(summary.integrator_steps);
  state.counters["reached_goal"] = summary.reached_goal ? 1 : 0;
  bench::ReportPeakMemory(state);
}
BENCHMARK(BM_ClosedLoopPaperCorridor)
    ->ArgName("dormand_prince")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

// One 181-beam scan of the cluttered scenario's map from poses along its route (a fixed set of
// 64 poses between the start and the waypoints, cycled), with the default laser geometry.
void BM_LaserScanCluttered(benchmark::State& state) {
  bench::ResetPeakMemory();
  const Scenario scenario = LoadScenario(kShare + "/scenarios/cluttered.yaml");
  LaserScanner scanner;
  const int beams = scanner.geometry().num_beams;
  std::vector<double> ranges(beams);
  std::vector<Pose2> poses;
  Point from{scenario.start.x, scenario.start.y};
  for (const auto& waypoint : scenario.route) {
    const Point to = waypoint.point;
    for (int i = 0; i < 16; ++i) {
      const double s = i / 16.0;
      Pose2 p;
      p.x = from.x + s * (to.x - from.x);
      p.y = from.y + s * (to.y - from.y);
      p.psi = std::atan2(to.y - from.y, to.x - from.x) + 0.3 * std::sin(i);
      poses.push_back(p);
    }
    from = to;
  }
  const bool brute_force = state.range(0) != 0;
  size_t k = 0;
  for (auto _ : state) {
    const Pose2& pose = poses[k++ % poses.size()];
    if (brute_force) {
      scanner.ScanBruteForce(scenario.map, pose, ranges);
    } else {
      scanner.Scan(scenario.map, pose, ranges);
    }
    benchmark::DoNotOptimize(ranges.data());
  }
  state.SetItemsProcessed(state.iterations() * beams);
  state.counters["beams_per_s"] =
      benchmark::Counter(beams, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["primitives"] = scenario.map.num_primitives();
  state.counters["edges"] = static_cast<double>(scenario.map.edges().size());
  bench::ReportPeakMemory(state);
}
BENCHMARK(BM_LaserScanCluttered)->ArgName("brute_force")->Arg(0)->Arg(1);

}  // namespace
}  // namespace phri::bench
