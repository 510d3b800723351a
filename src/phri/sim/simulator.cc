#include "phri/sim/simulator.h"

#include <nvector/nvector_serial.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "phri/control/controller.h"
#include "phri/model/obstacle_field.h"
#include "phri/model/robot_dynamics.h"
#include "phri/sim/person.h"
#include "phri/sim/random.h"
#include "phri/util/dormand_prince.h"
#include "phri/util/number_format.h"
#include "phri/world/laser_scanner.h"

namespace phri {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Plant state layout.
enum StateIndex : int {
  kX = 0,
  kY,
  kPsi,
  kU,
  kOmega,
  kForce,     // f_H [N], the person's lagged force
  kBar,       // β [rad], the person's lagged bar angle
  kForceSq,   // ∫ f_H² dt
  kForceAbs,  // ∫ |f_H| dt
  kEnergy,    // ∫ max(0, f_H u) dt
  kPath,      // ∫ |u| dt
  kNumStates,
};

// Noise streams (one per sensor, so switching one off leaves the others unchanged).
enum NoiseStream : std::uint64_t { kLaserStream = 1, kForceStream = 2, kBarStream = 3 };

}  // namespace

bool SimulationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "SimulationOptions: " + m;
    return false;
  };
  if (!(relative_tolerance > 0.0) || !std::isfinite(relative_tolerance)) {
    return fail("relative_tolerance must be > 0");
  }
  if (!(absolute_tolerance > 0.0) || !std::isfinite(absolute_tolerance)) {
    return fail("absolute_tolerance must be > 0");
  }
  if (max_steps_per_sample <= 0) return fail("max_steps_per_sample must be > 0");
  if (command_delay_samples < 0 || command_delay_samples > kMaxCommandDelaySamples) {
    return fail("command_delay_samples must be in [0, " + std::to_string(kMaxCommandDelaySamples) +
                "]");
  }
  if (!(duration >= 0.0) || !std::isfinite(duration)) {
    return fail("duration must be >= 0 (0 = the scenario's limit)");
  }
  return true;
}

const char* ToString(Termination termination) {
  switch (termination) {
    case Termination::kGoalReached:
      return "goal_reached";
    case Termination::kTimeOut:
      return "time_out";
    case Termination::kCollision:
      return "collision";
    case Termination::kIntegratorFailure:
      return "integrator_failure";
    case Termination::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

std::string SimulationSummary::BriefReport() const {
  std::ostringstream out;
  out << ToString(termination) << " after " << duration_s << " s"
      << (reached_goal ? ", goal reached" : ", goal not reached") << ", " << collisions
      << " collision(s), min clearance " << min_clearance_m << " m, rms force " << rms_force_n
      << " N, max speed " << max_speed << " m/s, monitor limited " << monitor_limited_s
      << " s, slowed " << monitor_slowed_s << " s";
  if (!message.empty()) out << " (" << message << ")";
  return out.str();
}

std::string SummaryToJson(const SimulationSummary& s) {
  // Round-trip numbers; non-finite values (e.g. the clearance in an empty map) as null.
  auto number = [](double v) -> nlohmann::ordered_json {
    if (!std::isfinite(v)) return nullptr;
    return v;
  };
  nlohmann::ordered_json j;
  j["termination"] = ToString(s.termination);
  j["message"] = s.message;
  j["reached_goal"] = s.reached_goal;
  j["collisions"] = s.collisions;
  j["min_clearance_m"] = number(s.min_clearance_m);
  j["duration_s"] = number(s.duration_s);
  j["rms_force_n"] = number(s.rms_force_n);
  j["force_impulse_ns"] = number(s.force_impulse_ns);
  j["human_energy_j"] = number(s.human_energy_j);
  j["jerk_cost"] = number(s.jerk_cost);
  j["ise_u"] = number(s.ise_u);
  j["iae_u"] = number(s.iae_u);
  j["ise_theta"] = number(s.ise_theta);
  j["iae_theta"] = number(s.iae_theta);
  j["max_speed"] = number(s.max_speed);
  j["path_length_m"] = number(s.path_length_m);
  j["samples"] = s.samples;
  j["controller_faults"] = s.controller_faults;
  j["give_ups"] = s.give_ups;
  j["step_backs"] = s.step_backs;
  j["monitor_limited_s"] = number(s.monitor_limited_s);
  j["monitor_slowed_s"] = number(s.monitor_slowed_s);
  j["integrator_steps"] = s.integrator_steps;
  return j.dump(2) + "\n";
}

struct Simulator::Impl {
  explicit Impl(Scenario s) : scenario(std::move(s)) {}
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // CVODES right-hand side of the plant; user_data is the Impl.
  static int Rhs(sunrealtype t, N_Vector y_vector, N_Vector ydot_vector, void* user_data) {
    return static_cast<const Impl*>(user_data)->Evaluate(t, N_VGetArrayPointer(y_vector),
                                                         N_VGetArrayPointer(ydot_vector));
  }
  // Dormand–Prince right-hand side: the state carries the time as its last component
  // (DormandPrince's f(y) has no t; the person's rates read it).
  static bool RungeKuttaRhs(const double* y, double* dy, void* user_data) {
    dy[kNumStates] = 1.0;
    return static_cast<const Impl*>(user_data)->Evaluate(y[kNumStates], y, dy) == 0;
  }
  // dy = f(t, y) for the held command; 0, or 1 (recoverable) when it is not finite.
  int Evaluate(double t, const double* y, double* dy) const {
    const Pose2 pose{y[kX], y[kY], y[kPsi]};
    const Vector2 v(y[kU], y[kOmega]);
    const Vector2 accel = RobotAcceleration(plant, v, command);  // eq. 33
    const Eigen::Vector3d pose_rate = UnicycleRates(pose, v);
    dy[kX] = pose_rate[0];
    dy[kY] = pose_rate[1];
    dy[kPsi] = pose_rate[2];
    dy[kU] = accel[0];
    dy[kOmega] = accel[1];
    person.Rates(t, pose, y[kU], y[kForce], y[kBar], &dy[kForce], &dy[kBar]);
    const double f = y[kForce];
    dy[kForceSq] = f * f;
    dy[kForceAbs] = std::abs(f);
    dy[kEnergy] = std::max(0.0, f * y[kU]);
    dy[kPath] = std::abs(y[kU]);
    return std::isfinite(dy[kU]) && std::isfinite(dy[kForce]) ? 0 : 1;  // > 0: recoverable
  }

  SimulationSummary Run(const ControllerConfig& config, const OperatorProfile& profile,
                        const SimulationOptions& options, SimulationLog* log);

  Scenario scenario;
  CvodesSession session;
  DormandPrince runge_kutta;
  // Per-run state read by Rhs.
  RobotParams plant;
  Vector2 command = Vector2::Zero();
  SimulatedPerson person;
  // Reused buffers.
  LaserScanner scanner;
  std::vector<double> ranges;
};

SimulationSummary Simulator::Impl::Run(const ControllerConfig& base_config,
                                       const OperatorProfile& profile,
                                       const SimulationOptions& options, SimulationLog* log) {
  SimulationSummary summary;
  std::string error;
  auto invalid = [&](const std::string& message) {
    summary.termination = Termination::kInvalidInput;
    summary.message = message;
    return summary;
  };
  if (!options.IsValid(&error)) return invalid(error);
  if (!profile.IsValid(&error)) return invalid(error);

  ControllerConfig config = base_config;
  if (options.gaussian_zone) config.obstacle.gaussian_zone = *options.gaussian_zone;
  std::optional<Controller> controller;
  try {
    controller.emplace(config);
  } catch (const std::exception& e) {
    return invalid(e.what());
  }
  std::optional<ObstacleField> alternative_field;
  if (options.compare_gaussian_zone) {
    ControllerConfig::Obstacle other = config.obstacle;
    other.gaussian_zone = !other.gaussian_zone;
    alternative_field.emplace(other, config.laser, config.sample_time);
  }

  const LaserGeometry geometry{config.laser.num_beams, config.laser.max_range,
                               config.laser.mount_offset, LaserBeamAngle(config.laser, 0),
                               LaserBeamAngle(config.laser, config.laser.num_beams - 1)};
  if (scanner.geometry().num_beams != geometry.num_beams ||
      scanner.geometry().max_range != geometry.max_range ||
      scanner.geometry().mount_offset != geometry.mount_offset ||
      scanner.geometry().angle_min != geometry.angle_min ||
      scanner.geometry().angle_max != geometry.angle_max) {
    scanner = LaserScanner(geometry);
  }
  ranges.resize(geometry.num_beams);

  plant = scenario.plant_params.value_or(config.robot);
  person = SimulatedPerson(profile, scenario);
  command.setZero();
  // Commands computed but not yet applied (command_delay_samples > 0), oldest first at `next`.
  std::array<Vector2, SimulationOptions::kMaxCommandDelaySamples> pending;
  pending.fill(Vector2::Zero());
  std::size_t next = 0;

  const double dt = config.sample_time;
  const double duration = options.duration > 0.0 ? options.duration : scenario.duration;
  const long max_samples = static_cast<long>(std::floor(duration / dt + 1e-9));

  const bool noisy = options.sensor_noise;
  const double laser_std = noisy ? scenario.laser_noise_std : 0.0;
  const double force_std = noisy ? profile.force_noise_std : 0.0;
  const double bar_std = noisy ? profile.bar_angle_noise_std : 0.0;
  Random laser_noise(options.seed, kLaserStream);
  Random force_noise(options.seed, kForceStream);
  Random bar_noise(options.seed, kBarStream);

  double y0[kNumStates] = {};
  y0[kX] = scenario.start.x;
  y0[kY] = scenario.start.y;
  y0[kPsi] = scenario.start.psi;
  const bool runge_kutta_on =
      options.integrator == RobotSimulationOptions::Integrator::kDormandPrince;
  // Dormand–Prince: the state and the time (RungeKuttaRhs), copied out after each sample.
  double runge_kutta_state[kNumStates + 1] = {};
  if (runge_kutta_on) {
    std::copy(y0, y0 + kNumStates, runge_kutta_state);
    double absolute_tolerances[kNumStates + 1];
    std::fill(absolute_tolerances, absolute_tolerances + kNumStates + 1,
              options.absolute_tolerance);
    DormandPrince::Problem problem;
    problem.num_states = kNumStates + 1;
    problem.rhs = &Impl::RungeKuttaRhs;
    problem.user_data = this;
    problem.relative_tolerance = options.relative_tolerance;
    problem.absolute_tolerances = absolute_tolerances;
    problem.max_num_steps = options.max_steps_per_sample;
    if (!runge_kutta.Initialize(problem, 0.0, runge_kutta_state)) {
      summary.termination = Termination::kIntegratorFailure;
      summary.message = runge_kutta.last_error();
      return summary;
    }
  } else {
    CvodesProblem problem;
    problem.num_states = kNumStates;
    problem.rhs = &Impl::Rhs;
    problem.user_data = this;
    problem.method = options.method;
    // Fixed-point (functional) iteration for Adams on this non-stiff plant: no Jacobian, no
    // linear solve.
    problem.iteration = options.fixed_point_iteration && options.method == CvodesMethod::kAdams
                            ? CvodesIteration::kFixedPoint
                            : CvodesIteration::kNewton;
    problem.relative_tolerance = options.relative_tolerance;
    problem.absolute_tolerance = options.absolute_tolerance;
    problem.max_num_steps = options.max_steps_per_sample;
    if (!session.Initialize(problem, 0.0, y0)) {
      summary.termination = Termination::kIntegratorFailure;
      summary.message = session.last_error();
      return summary;
    }
  }

  if (log) {
    log->Clear();
    log->Reserve(static_cast<std::size_t>(max_samples) + 1);
  }

  const auto& sensors = config.sensors;
  const Point goal = scenario.goal.centre;
  double min_clearance = kInf;
  bool in_contact = false;
  double u_prev1 = 0.0, u_prev2 = 0.0;
  double ise_u = 0.0, iae_u = 0.0, ise_theta = 0.0, iae_theta = 0.0, jerk = 0.0;
  double max_speed = 0.0;
  double monitor_limited = 0.0, monitor_slowed = 0.0;
  Termination termination = Termination::kTimeOut;
  std::string message;
  long steps = 0;
  long k = 0;
  const double* y = runge_kutta_on ? runge_kutta_state : session.StateData();

  for (;; ++k) {
    const double t = static_cast<double>(k) * dt;
    const Pose2 pose{y[kX], y[kY], y[kPsi]};
    const double u = y[kU];

    // Geometry at the sample: clearance, collision, goal.
    const double clearance = scenario.map.Distance(scenario.footprint.At(pose));
    min_clearance = std::min(min_clearance, clearance);
    bool stop = false;
    if (clearance <= 0.0) {
      if (!in_contact) ++summary.collisions;
      in_contact = true;
      if (options.stop_on_collision) {
        termination = Termination::kCollision;
        std::ostringstream m;
        m << "footprint touched the map at t = " << t << " s, (x, y) = (" << pose.x << ", "
          << pose.y << ")";
        message = m.str();
        stop = true;
      }
    } else {
      in_contact = false;
    }
    const double goal_distance = std::hypot(pose.x - goal.x, pose.y - goal.y);
    if (!stop && goal_distance <= scenario.goal.radius &&
        (!scenario.goal.stop || std::abs(u) < scenario.goal.stop_speed)) {
      termination = Termination::kGoalReached;
      summary.reached_goal = true;
      stop = true;
    }
    if (!stop && k >= max_samples) {
      termination = Termination::kTimeOut;
      std::ostringstream m;
      m << "time limit " << duration << " s reached " << goal_distance << " m from the goal";
      message = m.str();
      stop = true;
    }

    // The person's decisions at the sample, then the sensors.
    person.Sample(t, dt, pose, u);
    scanner.Scan(scenario.map, pose, ranges);
    if (laser_std > 0.0) {
      for (double& r : ranges) {
        if (!std::isfinite(r)) continue;
        r = std::clamp(r + laser_std * laser_noise.Gaussian(), config.laser.min_range,
                       config.laser.max_range);
      }
    }
    const double f_measured =
        y[kForce] + (force_std > 0.0 ? force_std * force_noise.Gaussian() : 0.0);
    const double bar_measured = y[kBar] + (bar_std > 0.0 ? bar_std * bar_noise.Gaussian() : 0.0);
    SensorFrame frame;
    frame.stamp = t;
    frame.f_push = std::clamp(f_measured, 0.0, sensors.force_range);
    frame.f_pull = std::clamp(-f_measured, 0.0, sensors.force_range);
    frame.bar_angle = std::clamp(bar_measured, -sensors.bar_angle_range, sensors.bar_angle_range);
    frame.u = u;
    frame.omega = y[kOmega];
    frame.heading = y[kPsi];
    frame.ranges = ranges;

    const ControlOutput out = controller->Update(frame, t);
    if (out.status != ControllerStatus::kOk) ++summary.controller_faults;
    command = Vector2(out.u_d, out.omega_d);
    if (options.command_delay_samples > 0) {
      std::swap(command, pending[next]);  // apply the command of sample k − d, queue this one
      next = (next + 1) % static_cast<std::size_t>(options.command_delay_samples);
    }
    ObstacleForces alternative{kNaN, kNaN, kNaN, kNaN};
    if (alternative_field) alternative = alternative_field->Compute(ranges);

    if (log) {
      log->t.push_back(t);
      log->x.push_back(pose.x);
      log->y.push_back(pose.y);
      log->psi.push_back(pose.psi);
      log->u.push_back(u);
      log->omega.push_back(y[kOmega]);
      log->u_d.push_back(out.u_d);
      log->omega_d.push_back(out.omega_d);
      log->u_vifh.push_back(out.u_vifh);
      log->omega_b.push_back(out.omega_b);
      log->u_obj.push_back(out.obstacle.u_obj);
      log->omega_obj.push_back(out.obstacle.omega_obj);
      log->f_n.push_back(out.obstacle.f_n);
      log->f_t.push_back(out.obstacle.f_t);
      log->f_h.push_back(out.f_h);
      log->theta_err.push_back(out.theta_err);
      log->u_err.push_back(out.u_err);
      log->rho_err.push_back(out.rho_err);
      log->u_rc.push_back(out.u_rc);
      log->omega_rc.push_back(out.omega_rc);
      log->clearance.push_back(clearance);
      log->f_human.push_back(y[kForce]);
      log->bar_angle.push_back(y[kBar]);
      log->u_wanted.push_back(person.WantedSpeed(t, pose));
      log->waypoint.push_back(person.waypoint());
      log->f_n_alt.push_back(alternative.f_n);
      log->f_t_alt.push_back(alternative.f_t);
      log->status.push_back(static_cast<double>(out.status));
      log->monitor_scale.push_back(out.monitor.scale);  // of u; ω keeps omega_scale ≥ it
    }

    // Metrics over samples (the terminal sample's command is never applied).
    max_speed = std::max(max_speed, std::abs(u));
    if (k >= 2) {
      const double j = (u - 2.0 * u_prev1 + u_prev2) / (dt * dt);
      jerk += 0.5 * j * j * dt;
    }
    u_prev2 = u_prev1;
    u_prev1 = u;
    if (stop) break;
    if (out.monitor.limited || out.monitor.reverse_limited) monitor_limited += dt;
    if (out.monitor.slowed) monitor_slowed += dt;
    ise_u += out.u_err * out.u_err * dt;
    iae_u += std::abs(out.u_err) * dt;
    ise_theta += out.theta_err * out.theta_err * dt;
    iae_theta += std::abs(out.theta_err) * dt;

    // Integrate the plant over [t, t + T] with the command held.
    const double t_next = static_cast<double>(k + 1) * dt;
    bool ok = false;
    if (runge_kutta_on) {
      if (k > 0) runge_kutta.RhsChanged();  // the command switched at t
      ok = runge_kutta.Advance(t_next, t_next);
      steps = runge_kutta.num_steps();
      if (ok) std::copy(runge_kutta.Output(), runge_kutta.Output() + kNumStates + 1,
                        runge_kutta_state);
    } else {
      ok = (k == 0 || session.Restart(t)) && session.Advance(t_next);
      steps += session.NumSteps();
    }
    if (!ok) {
      termination = Termination::kIntegratorFailure;
      message = runge_kutta_on ? runge_kutta.last_error() : session.last_error();
      ++k;
      break;
    }
  }

  const double end_time = static_cast<double>(k) * dt;
  summary.termination = termination;
  summary.message = message;
  summary.duration_s = end_time;
  summary.samples = static_cast<int>(log ? log->size() : static_cast<std::size_t>(k + 1));
  summary.min_clearance_m = min_clearance;
  summary.rms_force_n = end_time > 0.0 ? std::sqrt(y[kForceSq] / end_time) : 0.0;
  summary.force_impulse_ns = y[kForceAbs];
  summary.human_energy_j = y[kEnergy];
  summary.path_length_m = y[kPath];
  summary.jerk_cost = jerk;
  summary.ise_u = ise_u;
  summary.iae_u = iae_u;
  summary.ise_theta = ise_theta;
  summary.iae_theta = iae_theta;
  summary.max_speed = max_speed;
  summary.give_ups = person.num_give_ups();
  summary.step_backs = person.num_step_backs();
  summary.monitor_limited_s = monitor_limited;
  summary.monitor_slowed_s = monitor_slowed;
  summary.integrator_steps = steps;
  return summary;
}

Simulator::Simulator(Scenario scenario) {
  std::string error;
  if (!scenario.IsValid(&error)) throw std::invalid_argument(error);
  impl_ = std::make_unique<Impl>(std::move(scenario));
}

Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

const Scenario& Simulator::scenario() const { return impl_->scenario; }

SimulationSummary Simulator::Run(const ControllerConfig& config, const OperatorProfile& person,
                                 const SimulationOptions& options, SimulationLog* log) {
  return impl_->Run(config, person, options, log);
}

SimulationSummary Simulate(const ControllerConfig& config, const Scenario& scenario,
                           const OperatorProfile& person, const SimulationOptions& options,
                           SimulationLog* log) {
  try {
    Simulator simulator(scenario);
    return simulator.Run(config, person, options, log);
  } catch (const std::invalid_argument& e) {
    SimulationSummary summary;
    summary.termination = Termination::kInvalidInput;
    summary.message = e.what();
    return summary;
  }
}

}  // namespace phri
