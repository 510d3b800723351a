#include "phri/sim/person.h"

#include <algorithm>
#include <cmath>

namespace phri {

namespace {

// Normalised minimum-jerk position 10σ³ − 15σ⁴ + 6σ⁵ and its derivative 30σ²(1 − σ)².
double MinJerkPosition(double s) { return s * s * s * (10.0 + s * (-15.0 + 6.0 * s)); }
double MinJerkSpeed(double s) { return 30.0 * s * s * (1.0 - s) * (1.0 - s); }

Point ToPoint(const Pose2& pose) { return {pose.x, pose.y}; }

}  // namespace

double MinimumJerkStartFactor(double time_ratio) {
  if (time_ratio <= 0.0) return 0.0;
  if (time_ratio >= 1.0) return 1.0;
  const double tau = 0.5 * time_ratio;
  return 16.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
}

double MinimumJerkStopFactor(double distance_ratio) {
  if (distance_ratio <= 0.0) return 0.0;
  if (distance_ratio >= 1.0) return 1.0;
  const double target = 0.5 * distance_ratio;
  // On [0, ½] the position is convex and ≥ 4σ³, so Newton from σ₀ = ∛(target / 4) ≥ σ*
  // decreases monotonically to the root.
  double s = std::min(0.5, std::cbrt(0.25 * target));
  for (int i = 0; i < 60; ++i) {
    const double step = (MinJerkPosition(s) - target) / MinJerkSpeed(s);
    s -= step;
    if (!(std::abs(step) > 1e-15 * s)) break;
  }
  s = std::clamp(s, 0.0, 0.5);
  return 16.0 * s * s * (1.0 - s) * (1.0 - s);
}

SimulatedPerson::SimulatedPerson(const OperatorProfile& profile, const Scenario& scenario)
    : profile_(profile),
      start_time_(scenario.person_start_time),
      stop_distance_(profile.preferred_speed * profile.acceleration_time / 1.875),
      route_(scenario.route) {
  const int n = static_cast<int>(route_.size());
  leg_direction_.resize(n);
  rest_after_.assign(n, 0.0);
  Point previous{scenario.start.x, scenario.start.y};
  for (int k = 0; k < n; ++k) {
    const Point leg = route_[k].point - previous;
    const double length = Norm(leg);
    leg_direction_[k] = length > 0.0
                            ? (1.0 / length) * leg
                            : Point{std::cos(scenario.start.psi), std::sin(scenario.start.psi)};
    previous = route_[k].point;
  }
  for (int k = n - 2; k >= 0; --k) {
    rest_after_[k] = rest_after_[k + 1] + Norm(route_[k + 1].point - route_[k].point);
  }
  Reset();
}

void SimulatedPerson::Reset() {
  target_ = 0;
  leg_ = leg_direction_.empty() ? Point{1.0, 0.0} : leg_direction_[0];
  blocked_time_ = 0.0;
  give_ups_ = 0;
  held_time_ = 0.0;
  stepping_back_ = false;
  step_back_time_ = 0.0;
  step_backs_ = 0;
}

double SimulatedPerson::RemainingDistance(const Pose2& pose) const {
  const int last = static_cast<int>(route_.size()) - 1;
  const Point to_target = route_[target_].point - ToPoint(pose);
  if (target_ == last) {
    // Along the last leg, so that passing beside the end point does not read as "still to go".
    return std::max(0.0, Dot(to_target, leg_));
  }
  return Norm(to_target) + rest_after_[target_];
}

double SimulatedPerson::WantedSpeed(double t, const Pose2& pose) const {
  const double start = MinimumJerkStartFactor((t - start_time_) / profile_.acceleration_time);
  if (start <= 0.0) return 0.0;
  const double stop = MinimumJerkStopFactor(RemainingDistance(pose) / stop_distance_);
  return profile_.preferred_speed * std::min(start, stop);
}

void SimulatedPerson::Targets(double t, const Pose2& pose, double u, double* force_target,
                              double* bar_target) const {
  const double wanted = stepping_back_ ? -profile_.step_back_speed : WantedSpeed(t, pose);
  const double force = profile_.feedforward * wanted + profile_.speed_gain * (wanted - u);
  *force_target = std::clamp(force, -profile_.pull_strength, profile_.push_strength);

  if (t < start_time_) {
    *bar_target = 0.0;  // hands on the bar, not yet guiding
    return;
  }
  const Point to_target = route_[target_].point - ToPoint(pose);
  double bearing_error = WrapAngle(std::atan2(to_target.y, to_target.x) - pose.psi);
  if (target_ == static_cast<int>(route_.size()) - 1) {
    bearing_error *= std::min(1.0, Norm(to_target) / profile_.waypoint_radius);
  }
  *bar_target = std::clamp(profile_.heading_gain * bearing_error, -profile_.max_bar_angle,
                           profile_.max_bar_angle);
}

void SimulatedPerson::Rates(double t, const Pose2& pose, double u, double f_h, double bar,
                            double* f_h_rate, double* bar_rate) const {
  double force_target = 0.0, bar_target = 0.0;
  Targets(t, pose, u, &force_target, &bar_target);
  *f_h_rate = (force_target - f_h) / profile_.reaction_time;
  *bar_rate = (bar_target - bar) / profile_.reaction_time;
}

bool SimulatedPerson::Sample(double t, double dt, const Pose2& pose, double u) {
  const int last = static_cast<int>(route_.size()) - 1;
  const int before = target_;
  const Point p = ToPoint(pose);
  while (target_ < last) {
    const Point from_target = p - route_[target_].point;
    const double radius =
        route_[target_].radius > 0.0 ? route_[target_].radius : profile_.waypoint_radius;
    const bool reached = Norm(from_target) < radius;
    const bool passed = Dot(from_target, leg_) > 0.0;
    if (!reached && !passed) break;
    ++target_;
    leg_ = leg_direction_[target_];
    blocked_time_ = 0.0;
  }
  if (route_[target_].steer_into && target_ < last) {
    const bool wants_to_walk =
        WantedSpeed(t, pose) > kBlockedSpeedFraction * profile_.preferred_speed;
    if (wants_to_walk && std::abs(u) < kBlockedSpeedFraction * profile_.preferred_speed) {
      blocked_time_ += dt;
    } else {
      blocked_time_ = 0.0;
    }
    if (blocked_time_ >= profile_.patience - 1e-9) {
      ++target_;  // give up: walk on to the detour, starting from here
      ++give_ups_;
      blocked_time_ = 0.0;
      const Point leg = route_[target_].point - p;
      const double length = Norm(leg);
      if (length > 0.0) leg_ = (1.0 / length) * leg;
    }
  } else {
    blocked_time_ = 0.0;
    SampleStepBack(t, dt, pose, u);
  }
  if (target_ != before) {
    held_time_ = 0.0;
    stepping_back_ = false;
  }
  return target_ != before;
}

void SimulatedPerson::SampleStepBack(double t, double dt, const Pose2& pose, double u) {
  if (!(profile_.step_back_after > 0.0)) return;
  const Point p = ToPoint(pose);
  if (stepping_back_) {
    step_back_time_ += dt;
    const double limit = profile_.step_back_speed > 0.0
                             ? 2.0 * profile_.step_back_distance / profile_.step_back_speed
                             : 0.0;
    if (Norm(p - held_at_) >= profile_.step_back_distance || step_back_time_ >= limit) {
      stepping_back_ = false;
      held_time_ = 0.0;
    }
    return;
  }
  const bool wants_to_walk =
      WantedSpeed(t, pose) > kBlockedSpeedFraction * profile_.preferred_speed;
  if (wants_to_walk && std::abs(u) < kHeldSpeed) {
    held_time_ += dt;
  } else {
    held_time_ = 0.0;
  }
  if (held_time_ >= profile_.step_back_after - 1e-9) {
    stepping_back_ = true;
    held_at_ = p;
    step_back_time_ = 0.0;
    held_time_ = 0.0;
    ++step_backs_;
  }
}

}  // namespace phri
