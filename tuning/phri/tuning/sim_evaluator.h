// The simulator-backed evaluator: each run of the bank is one closed-loop simulation
// (phri/sim/simulator.h) of a scenario, a simulated person and a robot plant.
//
// The bank (MakeSimulationBank) is scenarios × operators × operator samples × plant variants:
//  - operator sample 0 is the profile as written (skipped when include_nominal is false); sample
//    k > 0 multiplies preferred_speed,
//    speed_gain, feedforward, push_strength, pull_strength, reaction_time and heading_gain by
//    independent log-normal factors exp(spread · z), z ~ N(0, 1) clipped to ±2.5 (people differ;
//    anchors.md: "sample the simulated person rather than fixing one"), drawn from the bank seed,
//    the operator and k — the same person on every scenario and every plant;
//  - plant variant 0 is the scenario's own plant (its `robot.phi` when it sets one, e.g. a loaded
//    robot, else the user's identified φ); variants > 0 (robustness.h) replace the plant of the
//    scenarios that do not set their own (a scenario with its own plant runs on it only);
//  - the sensor-noise seed of a run depends on the bank seed, the scenario, the operator and the
//    sample, not on the plant: plant variants meet the same noise.
// Every candidate runs the same list (common random numbers).
//
// RunMetrics from a SimulationSummary: the nine terms are rms_force_n, force_impulse_ns,
// human_energy_j, jerk_cost, ise_u, iae_u, ise_theta, iae_theta and the time to the goal
// (duration_s when the goal was reached, else the time limit). The observed velocity tracking
// error of eq. 18–19 is δ_ρ,k = u_RC,k − u_R,k at the controller samples (u_RC the kinematic
// controller's reference, u_R the robot's velocity), and tracking_error_u is the 95th percentile
// of |δ_ρ,k| over the samples after the person starts pushing: the bound the design condition
// eq. 26 (q_ρ tanh(k_Nρ) > |δ_ρ|) is checked against. A percentile rather than the maximum,
// because the maximum is set by the one sample where the person starts pushing (a step the
// compensator cannot follow within T), which eq. 26's ultimate-boundedness argument does not
// need. Integrator failures and rejected inputs are failed runs; collisions and time-outs are
// measured (and make the candidate infeasible).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"
#include "phri/sim/simulator.h"
#include "phri/tuning/bank_evaluator.h"
#include "phri/tuning/robustness.h"
#include "phri/tuning/tuning_spec.h"

namespace phri::tuning {

struct SimulationBank {
  std::vector<Scenario> scenarios;
  std::vector<OperatorProfile> operators;  // as loaded
  std::vector<PlantVariant> plants;
  std::vector<RunSpec> runs;
  std::vector<OperatorProfile> run_operators;  // the (sampled) person of each run
  SimulationOptions options;                   // base options; seed set per run
};

/// Loads the scenarios and operators of `bank` (names resolved in share/scenarios and
/// share/operators, or file paths) and lists the runs. Throws std::runtime_error /
/// ScenarioLoadError naming the file, or std::invalid_argument for an invalid bank.
SimulationBank MakeSimulationBank(const BankSpec& bank, const std::vector<PlantVariant>& plants);

/// The factor by which the slowest plant of `bank`'s runs (a payload or φ variant, or a scenario's
/// own plant) stretches the velocity lag φ1/φ4 (eq. 33) of `controller_phi`, at least 1: the
/// collision monitor's monitor.payload_factor that covers every run.
double HeaviestPlantLagFactor(const RobotParams& controller_phi, const SimulationBank& bank);

/// A seed derived from `seed` and `parts` (SplitMix64 steps): the seeds of a bank's people and
/// runs.
std::uint64_t CombineSeed(std::uint64_t seed, std::initializer_list<std::uint64_t> parts);

/// The person parameters SampleOperator varies, in this order: preferred_speed, speed_gain,
/// feedforward, push_strength, pull_strength, reaction_time, heading_gain.
inline constexpr std::size_t kSampledPersonParameters = 7;
using PersonCorrelation =
    std::array<std::array<double, kSampledPersonParameters>, kSampledPersonParameters>;
/// Their correlation in log space (docs/tuning-method.md, "People").
const PersonCorrelation& SampledPersonCorrelation();

/// The sampled person (sample 0 = `profile`): each parameter of kSampledPersonParameters times
/// exp(spread · z_i), z = L g with g ~ N(0, I), L the Cholesky factor of
/// SampledPersonCorrelation(), each z_i clipped to ±2.5.
OperatorProfile SampleOperator(const OperatorProfile& profile, double spread, std::uint64_t seed,
                               int operator_index, int sample);

/// RunMetrics of one simulation; `log` gives the tracking error (may be null: NaN then).
RunMetrics MetricsFromSimulation(const SimulationSummary& summary, const SimulationLog* log,
                                 double time_limit, double person_start_time);

/// A factory of per-thread simulator evaluators over `bank` (shared, read-only).
RunEvaluatorFactory SimulationEvaluatorFactory(std::shared_ptr<const SimulationBank> bank);

}  // namespace phri::tuning
