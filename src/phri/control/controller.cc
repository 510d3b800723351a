#include "phri/control/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace phri {

namespace {

bool Finite(double x) { return std::isfinite(x); }

ControllerConfig CheckedConfig(const ControllerConfig& config) {
  std::string errors;
  if (!ValidateConfig(config, &errors)) {
    throw std::invalid_argument("invalid controller configuration:\n" + errors);
  }
  return config;
}

}  // namespace

const char* ToString(ControllerStatus status) {
  switch (status) {
    case ControllerStatus::kOk:
      return "ok";
    case ControllerStatus::kMissingFrame:
      return "missing_frame";
    case ControllerStatus::kStaleFrame:
      return "stale_frame";
    case ControllerStatus::kInvalidForce:
      return "invalid_force";
    case ControllerStatus::kInvalidBarAngle:
      return "invalid_bar_angle";
    case ControllerStatus::kInvalidOdometry:
      return "invalid_odometry";
    case ControllerStatus::kInvalidScan:
      return "invalid_scan";
    case ControllerStatus::kScanSizeMismatch:
      return "scan_size_mismatch";
    case ControllerStatus::kNumericalFault:
      return "numerical_fault";
  }
  return "unknown";
}

Controller::Controller(const ControllerConfig& config)
    : config_(CheckedConfig(config)),
      force_filter_(config_.filters.force, config_.sample_time),
      bar_angle_filter_(config_.filters.bar_angle, config_.sample_time),
      heading_filter_(config_.filters.bar_angle, config_.sample_time),
      admittance_(config_.human, config_.sample_time),
      obstacle_field_(config_.obstacle, config_.laser, config_.sample_time),
      kinematic_(config_.kinematic, config_.sample_time),
      dynamic_(config_.robot, config_.dynamic, config_.sample_time),
      monitor_(config_) {}

void Controller::Reset() noexcept {
  force_filter_.Reset();
  bar_angle_filter_.Reset();
  heading_filter_.Reset();
  admittance_.Reset();
  obstacle_field_.Reset();
  kinematic_.Reset();
  dynamic_.Reset();
  hold_ = {};
  odometry_ = {};
  monitor_.Reset();
  has_previous_ = false;
  desired_heading_ = 0.0;
  previous_raw_heading_ = 0.0;
}

ControllerStatus Controller::Validate(const SensorFrame& f, double now) const noexcept {
  const auto& s = config_.sensors;
  if (!Finite(f.stamp) || !Finite(now) || now - f.stamp > s.stale_timeout ||
      f.stamp > now + s.stale_timeout || (has_previous_ && f.stamp < previous_stamp_)) {
    return ControllerStatus::kStaleFrame;
  }
  auto force_ok = [&](double x) { return Finite(x) && x >= 0.0 && x <= s.force_range; };
  if (!force_ok(f.f_push) || !force_ok(f.f_pull)) return ControllerStatus::kInvalidForce;
  if (!Finite(f.bar_angle) || std::abs(f.bar_angle) > s.bar_angle_range) {
    return ControllerStatus::kInvalidBarAngle;
  }
  if (!Finite(f.u) || !Finite(f.omega) || !Finite(f.heading) ||
      std::abs(f.u) > s.max_speed_reading || std::abs(f.omega) > s.max_rate_reading) {
    return ControllerStatus::kInvalidOdometry;
  }
  if (static_cast<int>(f.ranges.size()) != config_.laser.num_beams) {
    return ControllerStatus::kScanSizeMismatch;
  }
  for (double r : f.ranges) {
    const bool no_return = r == std::numeric_limits<double>::infinity();
    if (!no_return && !(r >= config_.laser.min_range && r <= config_.laser.max_range)) {
      return ControllerStatus::kInvalidScan;
    }
  }
  return ControllerStatus::kOk;
}

ControlOutput Controller::SafeStop(ControllerStatus status) noexcept {
  // Reset so that, when valid data returns, the filters and integrators restart from rest
  // instead of replaying what they held before the fault.
  Reset();
  ControlOutput out;
  out.status = status;
  return out;
}

ControlOutput Controller::UpdateWithoutFrame(double /*now*/) noexcept {
  return SafeStop(ControllerStatus::kMissingFrame);
}

ControlOutput Controller::Update(const SensorFrame& frame, double now) noexcept {
  const ControllerStatus status = Validate(frame, now);
  if (status != ControllerStatus::kOk) return SafeStop(status);
  if (has_previous_) {
    // Dead reckoning over the last interval, trapezoidal (the monitor's memory of scan points).
    const double dt = frame.stamp - previous_stamp_;
    odometry_.x +=
        0.5 * dt * (previous_u_ * std::cos(odometry_.psi) + frame.u * std::cos(frame.heading));
    odometry_.y +=
        0.5 * dt * (previous_u_ * std::sin(odometry_.psi) + frame.u * std::sin(frame.heading));
  }
  previous_u_ = frame.u;
  odometry_.psi = frame.heading;
  previous_stamp_ = frame.stamp;

  ControlOutput out;
  // Filtered force and bar angle (α-β-γ, section 5).
  force_filter_.Update(HumanForce(frame.f_push, frame.f_pull));  // f_H of eq. 1
  bar_angle_filter_.Update(frame.bar_angle);
  out.f_h = force_filter_.position();
  out.theta_err = bar_angle_filter_.position();

  // ω_B: rate of the desired heading ψ + θ̃ in the world, unwrapped so a ±π crossing of the
  // odometry heading does not look like a spin.
  const double raw_heading = frame.heading + frame.bar_angle;
  desired_heading_ = has_previous_
                         ? desired_heading_ + WrapAngle(raw_heading - previous_raw_heading_)
                         : raw_heading;
  previous_raw_heading_ = raw_heading;
  heading_filter_.Update(desired_heading_);
  out.omega_b = heading_filter_.rate();
  has_previous_ = true;

  out.u_vifh = admittance_.Step(out.f_h, out.theta_err);  // eq. 1

  IntegrationHold hold = hold_;
  if (config_.obstacle.enabled) {
    out.obstacle = obstacle_field_.Compute(frame.ranges);  // eq. 2–8
    if (config_.obstacle.brake_only) {
      // With full authority the field may cancel the whole forward command of eq. 13, the ρ̃
      // term included; otherwise only u_VIFH.
      const double forward = config_.obstacle.full_authority
                                 ? kinematic_.CommandBeforeObstacle(out.u_vifh)
                                 : out.u_vifh;
      const double cap = std::max(forward, 0.0);
      // The field holding the robot back entirely is a reason not to wind ρ̃ up.
      if (out.obstacle.u_obj >= cap) hold.forward = true;
      out.obstacle.u_obj = std::clamp(out.obstacle.u_obj, 0.0, cap);
    }
  }

  const Vector2 v(frame.u, frame.omega);
  const KinematicReferences refs{out.u_vifh, out.omega_b, out.obstacle.u_obj,
                                 out.obstacle.omega_obj};
  Vector2 v_c = kinematic_.Update(refs, v, out.theta_err, hold, &out.u_err);  // eq. 9–14
  out.rho_err = kinematic_.rho_err();
  const auto& lim = config_.limits;
  const Vector2 v_c_unsaturated = v_c;
  v_c[0] = std::clamp(v_c[0], -lim.max_linear_speed, lim.max_linear_speed);
  v_c[1] = std::clamp(v_c[1], -lim.max_angular_speed, lim.max_angular_speed);
  out.u_rc = v_c[0];
  out.omega_rc = v_c[1];

  const Vector2 v_d = dynamic_.Update(v_c, v);  // eq. 37–38
  out.u_d = std::clamp(v_d[0], -lim.max_linear_speed, lim.max_linear_speed);
  out.omega_d = std::clamp(v_d[1], -lim.max_angular_speed, lim.max_angular_speed);
  out.saturated = out.u_d != v_d[0] || out.omega_d != v_d[1] || v_c != v_c_unsaturated;
  if (!Finite(out.u_d) || !Finite(out.omega_d)) return SafeStop(ControllerStatus::kNumericalFault);
  if (config_.monitor.enabled) {
    out.monitor =
        monitor_.Limit(frame.ranges, odometry_, frame.u, frame.omega, &out.u_d, &out.omega_d);
  }

  // Anti-windup for the next sample: the directions in which the command was held back.
  hold_.forward = v_c_unsaturated[0] > lim.max_linear_speed || v_d[0] > lim.max_linear_speed ||
                  ((out.monitor.limited || out.monitor.slowed) && out.u_d >= 0.0);
  hold_.backward = v_c_unsaturated[0] < -lim.max_linear_speed || v_d[0] < -lim.max_linear_speed ||
                   out.monitor.reverse_limited;
  return out;
}

}  // namespace phri
