// Closed-loop simulation of the paper's system (docs/simulation.md):
//
//   continuous plant (RK 5(4) or CVODES)        discrete controller (every sample_time T)
//   ─────────────────────────────────           ──────────────────────────────────────────
//   robot   v̇ = RobotAcceleration(φ, v, v_D)   laser scan of the map, force and bar-angle
//           ṗ = UnicycleRates(p, v)            sensors (+ seeded noise), odometry
//   person  ḟ_H, β̇ (phri/sim/person.h)         → phri::Controller::Update (the runtime class,
//   ∫f_H², ∫|f_H|, ∫max(0, f_H u) (metrics)       unchanged) → v_D, held (zero-order hold)
//
// At each sample the controller runs, its command is held, and the plant is integrated with a stop
// time at the next sample, so the integrator never steps across an input switch. The person's
// discrete decisions (waypoint switching) are taken at samples too. By default
// (SimulationOptions::integrator = kDormandPrince) the plant is integrated with phri's explicit
// Runge–Kutta 5(4) (phri/util/dormand_prince.h), which at a sample only takes a new first stage
// and keeps its step size; with kCvodes, CVODES is re-initialised there (CVodeReInit) and
// restarts at order 1 with a small step.
//
// Deterministic: the same scenario, operator, configuration and options (seed) give bit-identical
// summaries and logs. Fast: the integrators' memory, the laser buffers and the log are reused
// across runs of one Simulator; a run allocates only when it builds the controller, and a step
// never allocates.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "phri/config/controller_config.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"
#include "phri/model/robot_simulation.h"
#include "phri/sim/simulation_log.h"
#include "phri/util/cvodes_session.h"

namespace phri {

struct SimulationOptions {
  /// kDormandPrince (the default: phri's Runge–Kutta 5(4); `method` and `fixed_point_iteration`
  /// are not read) or kCvodes (`method`, `fixed_point_iteration` below), with the same
  /// tolerances. Dormand–Prince keeps its step size across the samples, where CVODES restarts at
  /// order 1 (docs/simulation.md).
  RobotSimulationOptions::Integrator integrator =
      RobotSimulationOptions::Integrator::kDormandPrince;
  /// Integrator tolerances for the plant (robot, person, metric integrals). At the defaults,
  /// Dormand–Prince stays closer to a 1e-10 reference than CVODES at 1e-5 / 1e-7 (the defaults
  /// before it) on 9 of the 10 shipped runs, and about as close on the tenth, in 4.4x fewer steps
  /// (bench/closed_loop_accuracy.py). At 1e-5 it is ten times farther on 3 of them: the person
  /// model's clamps are kinks inside a sample interval that its long steps cross. The closed loop
  /// amplifies larger errors (1e-4 gives speed differences of 1e-2 m/s where a waypoint switch
  /// moves by one sample).
  double relative_tolerance = 1e-6;
  double absolute_tolerance = 1e-8;
  /// With kCvodes. The plant is not stiff (time constants ≥ 0.1 s against T = 0.1 s): Adams is
  /// cheaper.
  CvodesMethod method = CvodesMethod::kAdams;
  /// With Adams: functional (fixed-point) iteration instead of Newton, so no Jacobian and no linear
  /// solve (the usual choice for non-stiff problems; several times faster here).
  bool fixed_point_iteration = true;
  long max_steps_per_sample = 5000;  // integrator steps allowed per sample interval

  double duration = 0.0;     // [s] > 0 overrides the scenario's time limit
  std::uint64_t seed = 1;    // sensor noise; same seed → same noise
  bool sensor_noise = true;  // false: exact sensors (ignores the noise of scenario and operator)
  std::optional<bool> gaussian_zone;  // overrides config.obstacle.gaussian_zone
  /// Also compute f_N, f_T with the other Gaussian-zone setting from the same scans (log columns
  /// f_n_alt, f_t_alt; Fig. 16–17 with and without the zone in one run). Off: NaN.
  bool compare_gaussian_zone = false;
  bool stop_on_collision = true;  // end the run at the first contact
  /// Controller samples between computing a command and applying it: 0, the command of sample k
  /// is held over [t_k, t_k+1] (the runtime node); d > 0, it is applied over [t_k+d, t_k+d+1]
  /// and zero before (transport delay, a late actuator). At most kMaxCommandDelaySamples.
  int command_delay_samples = 0;
  static constexpr int kMaxCommandDelaySamples = 4;

  bool IsValid(std::string* error = nullptr) const;
};

enum class Termination {
  kGoalReached,        // the robot's reference point entered the goal region
  kTimeOut,            // the time limit passed first
  kCollision,          // the footprint touched the map (stop_on_collision)
  kIntegratorFailure,  // the integrator failed; message says why
  kInvalidInput,       // options, configuration, scenario or operator rejected; message says why
};

const char* ToString(Termination termination);

struct SimulationSummary {
  Termination termination = Termination::kInvalidInput;
  std::string message;  // why the run ended, in words

  bool reached_goal = false;
  int collisions = 0;             // contact events (a run of touching samples counts once)
  double min_clearance_m = 0.0;   // [m] min over samples of the footprint ↔ map distance
  double duration_s = 0.0;        // [s] simulated time at the end
  double rms_force_n = 0.0;       // [N] √(∫f_H² dt / duration), f_H the person's true force
  double force_impulse_ns = 0.0;  // [N·s] ∫|f_H| dt
  double human_energy_j = 0.0;    // [J] ∫max(0, f_H u_R) dt
  double jerk_cost = 0.0;  // [m²/s⁵] ½ Σ j_k² T, j_k = (u_k − 2u_{k−1} + u_{k−2}) / T²
  double ise_u = 0.0;      // [m²/s] Σ ũ_k² T
  double iae_u = 0.0;      // [m] Σ |ũ_k| T
  double ise_theta = 0.0;  // [rad²·s] Σ θ̃_k² T
  double iae_theta = 0.0;  // [rad·s] Σ |θ̃_k| T
  double max_speed = 0.0;  // [m/s] max |u_R| over samples
  double path_length_m = 0.0;  // [m] ∫|u_R| dt
  int samples = 0;             // controller samples run (log rows)
  int controller_faults = 0;   // samples where the controller reported a status other than ok
  int give_ups = 0;            // steer_into waypoints the person gave up (took the detour)
  int step_backs = 0;          // times the person, held on the way, pulled back to try again
  /// [s] time the collision monitor limited the command (applied samples × T); a controller that
  /// leans on it all the time is a bad tuning.
  double monitor_limited_s = 0.0;
  /// [s] time the monitor's slow zone capped the forward speed (a narrow passage or an obstacle
  /// ahead): expected near obstacles, not a sign of a bad tuning, so counted apart.
  double monitor_slowed_s = 0.0;
  long integrator_steps = 0;  // the integrator's internal steps over the run

  /// One line: termination, duration, goal, clearance, effort.
  std::string BriefReport() const;
};

/// JSON object with every field above (numbers with round-trip precision).
std::string SummaryToJson(const SimulationSummary& summary);

class Simulator {
 public:
  /// Throws std::invalid_argument if the scenario is invalid.
  explicit Simulator(Scenario scenario);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  const Scenario& scenario() const;

  /// One closed-loop run from the scenario's start. Never throws: an invalid input or a solver
  /// failure is reported in the summary. `log` (optional) is cleared and filled, one row per
  /// controller sample.
  SimulationSummary Run(const ControllerConfig& config, const OperatorProfile& person,
                        const SimulationOptions& options, SimulationLog* log = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: one run with a temporary Simulator.
SimulationSummary Simulate(const ControllerConfig& config, const Scenario& scenario,
                           const OperatorProfile& person, const SimulationOptions& options = {},
                           SimulationLog* log = nullptr);

}  // namespace phri
