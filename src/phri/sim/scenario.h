// A simulation scenario: the map, where the robot starts, the route the simulated person walks,
// the goal region, the time limit, sensor noise and (optionally) a different robot, read from a
// small YAML file (share/scenarios/*.yaml; the format is documented in docs/simulation.md and in
// the comments of every shipped file).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "phri/model/robot_dynamics.h"
#include "phri/world/world_map.h"

namespace phri {

struct Waypoint {
  Point point;
  /// The person deliberately steers the robot into this point (it lies in or behind an
  /// obstacle): while the robot is blocked the person keeps pushing, and after `patience`
  /// seconds (operator profile) gives up this waypoint and walks on to the next one (the detour).
  bool steer_into = false;
  /// [m] how close counts as reached at this waypoint; 0: the operator's waypoint_radius. A small
  /// radius makes the person walk a detour precisely instead of cutting it.
  double radius = 0.0;
};

struct GoalRegion {
  Point centre;
  double radius = 0.5;  // [m] the run ends when the robot's reference point is inside
  /// Also require the robot to have come to rest there (|u_R| < stop_speed): the run then
  /// includes the person's stop.
  bool stop = false;
  double stop_speed = 0.05;  // [m/s]
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source;  // file it came from (or the name given to ParseScenarioYaml)

  WorldMap map;
  Pose2 start;                  // robot pose at t = 0 (at rest)
  std::vector<Waypoint> route;  // at least one; the last is where the person stops
  GoalRegion goal;
  double duration = 120.0;         // [s] time limit
  double person_start_time = 1.0;  // [s] the person starts pushing at this time
  /// φ of the simulated robot, when it differs from the controller's model (e.g. a heavy load).
  std::optional<RobotParams> plant_params;
  Footprint footprint;           // Pioneer 3AT: 0.5 m × 0.5 m
  double laser_noise_std = 0.0;  // [m] Gaussian noise on every range reading

  /// The route has a waypoint, every declared number (VisitScenarioFields) is finite and within
  /// its bounds, the footprint and the plant's φ are valid.
  bool IsValid(std::string* error = nullptr) const;
};

/// The range a declared number must lie in: [lo, hi] (lo excluded with lo_open); unbounded by
/// default (then only finite).
struct NumberBounds {
  double lo = -1e300;
  double hi = 1e300;
  bool lo_open = false;
  bool bounded() const { return lo > -1e300 || hi < 1e300; }
};

// clang-format off
/// The single declaration of a scenario's scalar keys (dotted: the file's sections):
/// `visit(key, field, bounds, scale, required, unit, description)`. The file holds field / scale
/// in `unit`; bounds are in that unit. `required`: the key must be present when its section is.
/// It drives loading and Scenario::IsValid; the map, the route and robot.phi are read by hand.
template <class S, class Visitor>
void VisitScenarioFields(S& s, Visitor&& visit) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  visit("duration", s.duration, NumberBounds{0.0, 1e6, true}, 1.0, true, "s", "time limit");
  visit("person_start_time", s.person_start_time, NumberBounds{0.0, 1e6}, 1.0, false, "s", "the person starts pushing");
  visit("start.x", s.start.x, NumberBounds{}, 1.0, true, "m", "robot position at rest");
  visit("start.y", s.start.y, NumberBounds{}, 1.0, true, "m", "robot position at rest");
  visit("start.heading_deg", s.start.psi, NumberBounds{}, kDeg, false, "deg", "robot heading");
  visit("goal.x", s.goal.centre.x, NumberBounds{}, 1.0, true, "m", "goal centre (default: the last waypoint)");
  visit("goal.y", s.goal.centre.y, NumberBounds{}, 1.0, true, "m", "goal centre");
  visit("goal.radius", s.goal.radius, NumberBounds{0.0, 1e3, true}, 1.0, false, "m", "the run ends inside");
  visit("goal.stop", s.goal.stop, NumberBounds{}, 1.0, false, "-", "also require the robot at rest");
  visit("goal.stop_speed", s.goal.stop_speed, NumberBounds{0.0, 10.0, true}, 1.0, false, "m/s", "|u| below this is at rest");
  visit("robot.footprint.length", s.footprint.length, NumberBounds{0.0, 100.0, true}, 1.0, false, "m", "robot rectangle along the heading");
  visit("robot.footprint.width", s.footprint.width, NumberBounds{0.0, 100.0, true}, 1.0, false, "m", "robot rectangle across the heading");
  visit("robot.footprint.offset", s.footprint.offset, NumberBounds{}, 1.0, false, "m", "rectangle centre ahead of the reference point");
  visit("sensors.laser_noise_std", s.laser_noise_std, NumberBounds{0.0, 10.0}, 1.0, false, "m", "noise on every range reading");
}

/// A route point's keys beyond `point`, as VisitScenarioFields.
template <class W, class Visitor>
void VisitWaypointFields(W& w, Visitor&& visit) {
  visit("steer_into", w.steer_into, NumberBounds{}, 1.0, false, "-", "the person steers into it");
  visit("radius", w.radius, NumberBounds{0.0, 100.0, true}, 1.0, false, "m", "reached within (0: the operator's)");
}
// clang-format on

/// Reads a scenario file; throws ScenarioLoadError ("<file>:<line>: key '<key>': expected …").
Scenario LoadScenario(const std::string& path);
/// Parses scenario text; `source` names it in messages.
Scenario ParseScenarioYaml(const std::string& text, const std::string& source);

}  // namespace phri
