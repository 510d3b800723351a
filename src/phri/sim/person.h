// The simulated person who walks behind the robot holding the bar (docs/simulation.md, "Person").
//
// Wanted speed (minimum-jerk start and stop). With v = preferred_speed and T_a =
// acceleration_time, both ramps are halves of one minimum-jerk point-to-point move with peak
// speed v, whose speed at normalised time τ is 16 v τ²(1 − τ)²:
//   start (in time, t' = t − person_start_time):  s_start = 16 τ²(1 − τ)², τ = min(t'/(2 T_a), ½)
//   stop (in remaining route distance d):         s_stop = 16 σ²(1 − σ)², σ ∈ [0, ½] solving
//       10σ³ − 15σ⁴ + 6σ⁵ = d / (2 D_stop),  D_stop = v T_a / 1.875  (σ = ½ when d ≥ D_stop)
//   u_wanted = v · min(s_start, s_stop).
// Following u_wanted exactly, the person comes to rest at the last waypoint with the minimum-jerk
// profile; driving the stop by distance rather than by time keeps that true when the robot is
// delayed (blocked by an obstacle, slowed in a door).
//
// Force (velocity tracking, saturated by strength, lagged by the reaction time τ_r):
//   f_target = clamp(feedforward · u_wanted + speed_gain · (u_wanted − u_R), −pull, +push)
//   τ_r ḟ_H = f_target − f_H
// Bar (held straight before person_start_time; then pointing at the current waypoint W, from the
// robot's reference point p, heading ψ):
//   β_target = clamp(heading_gain · wrap(atan2(W − p) − ψ), ±max_bar_angle)   (faded to 0 within
//   waypoint_radius of the last waypoint, where the bearing is ill-defined)
//   τ_r β̇ = β_target − β
// f_H and β are continuous states of the plant (integrated with the robot by CVODES).
//
// Discrete part, updated only at controller samples (so the integrator never sees it switch
// inside a step): the current waypoint advances when the robot comes within waypoint_radius of it
// or passes it (crosses the line through it perpendicular to the leg that leads to it; after a
// give-up that leg starts where the robot stood). At a
// `steer_into` waypoint the person keeps pushing while the robot is blocked (|u_R| below 30 % of
// the preferred speed although the person wants to walk at more than that); after `patience`
// seconds blocked they give that waypoint up and walk on to the next one — the detour around the
// obstacle. At any other waypoint a robot held still (|u_R| < kHeldSpeed while the person wants
// to walk) for `step_back_after` seconds is pulled back: the person wants −step_back_speed,
// steering as before, until the robot is `step_back_distance` from where it was held (or twice
// the time that takes has passed), then walks on. This is what a person does whose robot the
// collision monitor holds at a door frame it reached slightly off the door's axis.
#pragma once

#include <vector>

#include "phri/model/robot_dynamics.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"

namespace phri {

class SimulatedPerson {
 public:
  /// The robot counts as blocked below this fraction of the preferred speed.
  static constexpr double kBlockedSpeedFraction = 0.3;
  /// [m/s] below this the robot counts as held still (for stepping back).
  static constexpr double kHeldSpeed = 0.02;

  SimulatedPerson() = default;
  SimulatedPerson(const OperatorProfile& profile, const Scenario& scenario);

  /// Back to the start of the route (waypoint 0, not blocked).
  void Reset();

  /// Wanted speed u_wanted [m/s] at time t for the robot at `pose`.
  double WantedSpeed(double t, const Pose2& pose) const;
  /// f_target [N] and β_target [rad] for the robot at `pose` moving at u [m/s].
  void Targets(double t, const Pose2& pose, double u, double* force_target,
               double* bar_target) const;
  /// ḟ_H and β̇ of the lagged force and bar angle.
  void Rates(double t, const Pose2& pose, double u, double f_h, double bar, double* f_h_rate,
             double* bar_rate) const;

  /// Discrete update at a controller sample of period dt: waypoint switching and giving up a
  /// blocked `steer_into` waypoint. Returns true if the waypoint changed.
  bool Sample(double t, double dt, const Pose2& pose, double u);

  int waypoint() const { return target_; }
  int num_give_ups() const { return give_ups_; }
  int num_step_backs() const { return step_backs_; }
  bool stepping_back() const { return stepping_back_; }
  /// Remaining route length from `pose` [m] (to the current waypoint, then along the route).
  double RemainingDistance(const Pose2& pose) const;

 private:
  OperatorProfile profile_;
  double start_time_ = 0.0;
  double stop_distance_ = 0.0;  // D_stop [m]
  std::vector<Waypoint> route_;
  std::vector<Point> leg_direction_;         // unit direction of the route leg into waypoint k
  std::vector<double> rest_after_;           // route length from waypoint k to the end
  int target_ = 0;
  Point leg_;  // direction the person is walking the current leg in (after a give-up:
               // from where they gave up to the next waypoint)
  double blocked_time_ = 0.0;
  int give_ups_ = 0;
  double held_time_ = 0.0;       // [s] held still at a normal waypoint
  bool stepping_back_ = false;   // pulling the robot back to try again
  Point held_at_;                // where the robot was held
  double step_back_time_ = 0.0;  // [s] since the step back began
  int step_backs_ = 0;
  // Advances the step-back state by one sample (normal waypoints only).
  void SampleStepBack(double t, double dt, const Pose2& pose, double u);
};

/// The stop profile s_stop(d / D_stop) above, for tests and docs: 1 for ratio ≥ 1.
double MinimumJerkStopFactor(double distance_ratio);
/// The start profile s_start(t' / T_a): 0 for t' ≤ 0, 1 for t' ≥ T_a.
double MinimumJerkStartFactor(double time_ratio);

}  // namespace phri
