// Robot model open-loop over N samples (CVODES, with and without sensitivities) and one
// runtime controller cycle.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <vector>

#include "bench_util.h"
#include "phri/control/controller.h"
#include "phri/model/dual.h"
#include "phri/model/robot_dynamics.h"
#include "phri/model/robot_simulation.h"

namespace phri::bench {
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
  bench::ResetPeakMemory();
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
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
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

// What the CVODES callbacks of identification evaluate at each right-hand side: v̇ (eq. 33) and
// its Jacobians ∂v̇/∂v and ∂v̇/∂φ, on 64 states of the command log.
void BM_RobotDynamicsAndJacobians(benchmark::State& state) {
  const CommandLog log(64);
  const RobotParams p = RobotParams::Pioneer3AT();
  for (auto _ : state) {
    for (size_t k = 0; k < log.t.size(); ++k) {
      const Vector2 v(log.u[k], log.w[k]), v_d(log.w[k], log.u[k]);
      benchmark::DoNotOptimize(RobotAcceleration(p, v, v_d));
      benchmark::DoNotOptimize(RobotAccelerationJacobianVelocity(p, v));
      benchmark::DoNotOptimize(RobotAccelerationJacobianParams(p, v, v_d));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(log.t.size()));
}
BENCHMARK(BM_RobotDynamicsAndJacobians);

// The same with both Jacobians as the Dual derivatives of the one definition of eq. 33–34
// (RobotAccelerationOf): the cost the closed forms of robot_dynamics.cc save.
void BM_RobotDynamicsAndJacobiansDual(benchmark::State& state) {
  const CommandLog log(64);
  const RobotParams p = RobotParams::Pioneer3AT();
  using D2 = Dual<2>;
  using D6 = Dual<RobotParams::kSize>;
  for (auto _ : state) {
    for (size_t k = 0; k < log.t.size(); ++k) {
      const double u = log.u[k], w = log.w[k], u_d = log.w[k], w_d = log.u[k];
      benchmark::DoNotOptimize(RobotAcceleration(p, Vector2(u, w), Vector2(u_d, w_d)));
      benchmark::DoNotOptimize(
          RobotAccelerationOf(p.phi, D2::Variable(u, 0), D2::Variable(w, 1), 0.0, 0.0));
      std::array<D6, RobotParams::kSize> phi;
      for (int j = 0; j < RobotParams::kSize; ++j) phi[j] = D6::Variable(p.phi[j], j);
      benchmark::DoNotOptimize(RobotAccelerationOf(phi, u, w, u_d, w_d));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(log.t.size()));
}
BENCHMARK(BM_RobotDynamicsAndJacobiansDual);

// The integrator settings for identification, side by side: cost per sample, steps per sample and
// the error against a reference run at rtol 1e-12 (velocity: max |Δv|; sensitivities: max |Δs|
// relative to max |s|). Args: sensitivities (0/1), solver (0 BDF + Newton, 1 Adams + Newton,
// 2 Adams + fixed point, all CVODES; 3 Dormand–Prince 5(4)), -log10(rtol), sensitivity error
// control (0/1, CVODES module only), sensitivities as CVODES's module (1) or as an augmented
// system (0; the only way for Dormand–Prince). 501 samples of the command log at 10 Hz.
void BM_RobotOpenLoopSettings(benchmark::State& state) {
  bench::ResetPeakMemory();
  const CommandLog log(501);
  RobotSimulationOptions options;
  options.param_sensitivities = state.range(0) != 0;
  const int solver = static_cast<int>(state.range(1));
  options.method = solver == 0 ? CvodesMethod::kBdf : CvodesMethod::kAdams;
  options.iteration = solver == 2 ? CvodesIteration::kFixedPoint : CvodesIteration::kNewton;
  if (solver == 3) options.integrator = RobotSimulationOptions::Integrator::kDormandPrince;
  options.relative_tolerance = std::pow(10.0, -static_cast<double>(state.range(2)));
  options.absolute_tolerance = 1e-2 * options.relative_tolerance;
  options.sensitivity_error_control = state.range(3) != 0;
  options.sensitivity_integration =
      state.range(4) != 0 ? RobotSimulationOptions::SensitivityIntegration::kCvodesModule
                          : RobotSimulationOptions::SensitivityIntegration::kAugmentedSystem;

  RobotSimulationOptions reference = options;
  reference.integrator = RobotSimulationOptions::Integrator::kCvodes;
  reference.method = CvodesMethod::kBdf;
  reference.iteration = CvodesIteration::kNewton;
  reference.relative_tolerance = 1e-12;
  reference.absolute_tolerance = 1e-14;
  reference.sensitivity_error_control = true;
  reference.sensitivity_integration = RobotSimulationOptions::SensitivityIntegration::kCvodesModule;
  RobotSimulator simulator;
  RobotSimulationResult exact, result;
  simulator.Simulate(RobotParams::Pioneer3AT(), log.Input(), reference, &exact);
  for (auto _ : state) {
    simulator.Simulate(RobotParams::Pioneer3AT(), log.Input(), options, &result);
    benchmark::DoNotOptimize(result.velocity.data());
  }
  if (!result.ok() || !exact.ok()) {
    state.SkipWithError((result.message + exact.message).c_str());
    return;
  }
  state.counters["steps_per_sample"] = static_cast<double>(result.num_steps) / 500.0;
  state.counters["max_velocity_err"] = (result.velocity - exact.velocity).cwiseAbs().maxCoeff();
  if (options.param_sensitivities) {
    state.counters["max_sens_rel_err"] =
        (result.dvelocity_dphi - exact.dvelocity_dphi).cwiseAbs().maxCoeff() /
        exact.dvelocity_dphi.cwiseAbs().maxCoeff();
  }
  state.SetItemsProcessed(state.iterations() * 501);
  bench::ReportPeakMemory(state);
}
BENCHMARK(BM_RobotOpenLoopSettings)
    ->ArgNames({"sens", "solver", "rtol_exp", "errcon", "module"})
    ->ArgsProduct({{0}, {0, 1, 2}, {6, 8}, {1}, {0}})
    ->ArgsProduct({{1}, {0, 1, 2}, {6, 8}, {0, 1}, {1}})
    ->ArgsProduct({{1}, {0, 1, 2}, {6, 8}, {1}, {0}})
    ->ArgsProduct({{0, 1}, {3}, {6, 8, 10}, {1}, {0}})
    ->Unit(benchmark::kMillisecond);

void BM_ControllerUpdate(benchmark::State& state) {
  bench::ResetPeakMemory();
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
  bench::ReportPeakMemory(state);
}
BENCHMARK(BM_ControllerUpdate);

}  // namespace
}  // namespace phri::bench
