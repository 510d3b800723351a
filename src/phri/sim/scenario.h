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

namespace phri::sim {

struct Waypoint {
  world::Point point;
  /// The person deliberately steers the robot into this point (it lies in or behind an
  /// obstacle): while the robot is blocked the person keeps pushing, and after `patience`
  /// seconds (operator profile) gives up this waypoint and walks on to the next one (the detour).
  bool steer_into = false;
  /// [m] how close counts as reached at this waypoint; 0: the operator's waypoint_radius. A small
  /// radius makes the person walk a detour precisely instead of cutting it.
  double radius = 0.0;
};

struct GoalRegion {
  world::Point centre;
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

  world::WorldMap map;
  Pose2 start;                  // robot pose at t = 0 (at rest)
  std::vector<Waypoint> route;  // at least one; the last is where the person stops
  GoalRegion goal;
  double duration = 120.0;         // [s] time limit
  double person_start_time = 1.0;  // [s] the person starts pushing at this time
  /// φ of the simulated robot, when it differs from the controller's model (e.g. a heavy load).
  std::optional<RobotParams> plant_params;
  world::Footprint footprint;    // Pioneer 3AT: 0.5 m × 0.5 m
  double laser_noise_std = 0.0;  // [m] Gaussian noise on every range reading

  bool IsValid(std::string* error = nullptr) const;
};

/// Reads a scenario file; throws LoadError ("<file>:<line>: key '<key>': expected …").
Scenario LoadScenario(const std::string& path);
/// Parses scenario text; `source` names it in messages.
Scenario ParseScenarioYaml(const std::string& text, const std::string& source);

}  // namespace phri::sim
