// The simulated person: minimum-jerk start and stop, the force law, the bar, the waypoints.
#include <gtest/gtest.h>

#include <cmath>

#include "phri/sim/person.h"

namespace phri {
namespace {

Scenario StraightRoute(double length) {
  Scenario s;
  s.name = "straight";
  s.person_start_time = 1.0;
  s.route = {Waypoint{{length, 0.0}}};
  s.goal.centre = {length, 0.0};
  return s;
}

TEST(MinimumJerkTest, StartProfile) {
  EXPECT_EQ(MinimumJerkStartFactor(-1.0), 0.0);
  EXPECT_EQ(MinimumJerkStartFactor(0.0), 0.0);
  EXPECT_DOUBLE_EQ(MinimumJerkStartFactor(1.0), 1.0);
  EXPECT_EQ(MinimumJerkStartFactor(2.0), 1.0);
  EXPECT_DOUBLE_EQ(MinimumJerkStartFactor(0.5), 16.0 * 0.0625 * 0.5625);  // τ = 1/4
  // Smooth at both ends: zero slope at the start, zero slope where it meets the cruise.
  const double h = 1e-4;
  EXPECT_NEAR(MinimumJerkStartFactor(h) / h, 0.0, 1e-3);
  EXPECT_NEAR((1.0 - MinimumJerkStartFactor(1.0 - h)) / h, 0.0, 1e-3);
}

// Walking the stop profile, d' = −v s_stop(d / D): the person arrives (d = 0) in finite time,
// about T_a, as the second half of a minimum-jerk move, and the speed follows 16 v σ²(1 − σ)².
TEST(MinimumJerkTest, StopProfileArrivesLikeAMinimumJerkMove) {
  const double v = 0.5, t_a = 2.0, d_stop = v * t_a / 1.875;
  EXPECT_EQ(MinimumJerkStopFactor(1.5), 1.0);
  EXPECT_EQ(MinimumJerkStopFactor(0.0), 0.0);
  double d = d_stop, t = 0.0;
  const double dt = 1e-5;
  double max_error = 0.0;
  while (d > 1e-9 && t < 10.0) {
    // Exact minimum-jerk speed at this time: τ = ½ + t / (2 T_a).
    const double tau = 0.5 + t / (2.0 * t_a);
    const double exact = tau < 1.0 ? 16.0 * v * tau * tau * (1 - tau) * (1 - tau) : 0.0;
    const double speed = v * MinimumJerkStopFactor(d / d_stop);
    max_error = std::max(max_error, std::abs(speed - exact));
    // RK2 on d' = −v s(d / D).
    const double mid = d - 0.5 * dt * speed;
    d -= dt * v * MinimumJerkStopFactor(mid / d_stop);
    t += dt;
  }
  EXPECT_NEAR(t, t_a, 0.05);  // arrives after about the ramp time
  EXPECT_LT(max_error, 1e-3);
}

TEST(SimulatedPersonTest, ForceLawSaturatesAtStrength) {
  OperatorProfile p = HealthyOperator();
  const Scenario s = StraightRoute(20.0);
  SimulatedPerson person(p, s);
  const Pose2 pose{0.0, 0.0, 0.0};
  double force = 0, bar = 0;
  person.Targets(0.5, pose, 0.0, &force, &bar);  // before the start: hands on the bar only
  EXPECT_EQ(force, 0.0);
  EXPECT_EQ(bar, 0.0);
  person.Targets(10.0, pose, 0.5, &force, &bar);  // cruising at the wanted speed
  EXPECT_DOUBLE_EQ(force, p.feedforward * p.preferred_speed);
  person.Targets(10.0, pose, 0.0, &force, &bar);  // robot blocked: pushes at full strength
  EXPECT_DOUBLE_EQ(force, p.push_strength);
  person.Targets(10.0, pose, 2.0, &force, &bar);  // robot far too fast: pulls, limited
  EXPECT_DOUBLE_EQ(force, -p.pull_strength);
  // The lag: ḟ = (f_target − f) / τ_r.
  double f_rate = 0, bar_rate = 0;
  person.Rates(10.0, pose, 0.5, 10.0, 0.0, &f_rate, &bar_rate);
  EXPECT_DOUBLE_EQ(f_rate, (p.feedforward * p.preferred_speed - 10.0) / p.reaction_time);
}

TEST(SimulatedPersonTest, BarPointsAtTheWaypointWithinItsTravel) {
  OperatorProfile p = HealthyOperator();
  Scenario s = StraightRoute(20.0);
  s.route = {Waypoint{{5.0, 5.0}}, Waypoint{{20.0, 5.0}}};
  SimulatedPerson person(p, s);
  double force = 0, bar = 0;
  person.Targets(10.0, {0, 0, 0}, 0.0, &force, &bar);
  EXPECT_NEAR(bar, 0.785398163397448, 1e-12);  // 45° to the left
  person.Targets(10.0, {0, 0, -1.0}, 0.0, &force, &bar);
  EXPECT_DOUBLE_EQ(bar, p.max_bar_angle);  // 102° wanted, the bar stops at its travel
}

TEST(SimulatedPersonTest, WaypointsAdvanceWhenReachedOrPassed) {
  OperatorProfile p = HealthyOperator();
  Scenario s = StraightRoute(20.0);
  s.route = {Waypoint{{4.0, 0.0}}, Waypoint{{4.0, 4.0}}, Waypoint{{8.0, 4.0}}};
  SimulatedPerson person(p, s);
  EXPECT_FALSE(person.Sample(5.0, 0.1, {3.0, 0.0, 0.0}, 0.5));
  EXPECT_EQ(person.waypoint(), 0);
  EXPECT_TRUE(person.Sample(5.1, 0.1, {3.5, 0.0, 0.0}, 0.5));  // within 0.6 m
  EXPECT_EQ(person.waypoint(), 1);
  EXPECT_TRUE(person.Sample(5.2, 0.1, {3.0, 4.5, 0.0}, 0.5));  // passed beside it (y > 4)
  EXPECT_EQ(person.waypoint(), 2);
  EXPECT_FALSE(person.Sample(5.3, 0.1, {9.0, 4.0, 0.0}, 0.5));  // the last one never advances
  EXPECT_EQ(person.waypoint(), 2);
  // Remaining distance along the route; at the last waypoint along its leg only.
  EXPECT_DOUBLE_EQ(person.RemainingDistance({7.0, 3.0, 0.0}), 1.0);
}

TEST(SimulatedPersonTest, GivesUpASteerIntoWaypointAfterPatience) {
  OperatorProfile p = HealthyOperator();
  p.patience = 2.0;
  Scenario s = StraightRoute(20.0);
  s.route = {Waypoint{{6.0, 0.0}, true}, Waypoint{{5.0, 1.5}}, Waypoint{{10.0, 1.5}}};
  SimulatedPerson person(p, s);
  const Pose2 blocked{4.0, 0.0, 0.0};
  int samples = 0;
  while (person.waypoint() == 0 && samples < 100) {
    person.Sample(10.0 + 0.1 * samples, 0.1, blocked, 0.0);  // wants to walk, robot stopped
    ++samples;
  }
  EXPECT_EQ(person.waypoint(), 1);
  EXPECT_EQ(person.num_give_ups(), 1);
  EXPECT_NEAR(samples * 0.1, p.patience, 0.11);
  // The detour leg starts where the person gave up: (5, 1.5) is ahead, not "passed".
  EXPECT_FALSE(person.Sample(20.0, 0.1, blocked, 0.3));
  EXPECT_EQ(person.waypoint(), 1);
  // A moving robot never counts as blocked.
  SimulatedPerson moving(p, s);
  for (int i = 0; i < 100; ++i) moving.Sample(10.0 + 0.1 * i, 0.1, blocked, 0.3);
  EXPECT_EQ(moving.waypoint(), 0);
}

}  // namespace
}  // namespace phri
