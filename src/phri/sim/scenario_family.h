// Scenario families: random scenes of one kind (corridors, doors, turns, rooms, open floors, a
// clutter ramp) written as scenario files (share/scenarios/*.yaml format), each checked to be
// passable for the robot's footprint, with the route a person would walk through it.
//
// Every family's parameter ranges are declared once (ScenarioFamilies()); the generator draws from
// that table and docs/scenarios.md is printed from it. Draws use phri::Random and only
// correctly rounded arithmetic, and every number is written with FormatDoubleWithPoint, so the
// same seed gives byte-identical files on every platform.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "phri/sim/scenario.h"
#include "phri/world/world_map.h"

namespace phri {

/// One parameter of a family: drawn uniformly in [lo, hi] (integers: lo, lo + 1, …, hi).
struct FamilyParam {
  const char* key;
  double lo;
  double hi;
  const char* unit;  // "" for counts
  bool integer;
  const char* description;
};

struct ScenarioFamily {
  const char* name;
  const char* description;
  /// [m] clearance kept between the footprint and every obstacle along the route, unless
  /// FamilyOptions::margin says otherwise.
  double margin;
  std::vector<FamilyParam> params;
};

/// The families, in the order they are documented.
const std::vector<ScenarioFamily>& ScenarioFamilies();
std::vector<std::string> ScenarioFamilyNames();
/// nullptr when there is no family of that name.
const ScenarioFamily* FindScenarioFamily(const std::string& name);

struct FamilyOptions {
  /// The robot whose passage is guaranteed; by default the footprint of the paper preset's
  /// collision monitor, the same one the controller protects.
  Footprint footprint = DefaultFamilyFootprint();
  /// [m] clearance kept between the footprint and every obstacle along the route; unset: the
  /// family's (ScenarioFamily::margin).
  std::optional<double> margin;
  /// [m] extra clearance the route keeps where there is room for it (ShortcutPath).
  double comfort = 0.25;
  /// [m] occupancy grid resolution of the passability check.
  double cell = 0.025;
  /// Draws tried per scene before giving up.
  int max_attempts = 100;

  static Footprint DefaultFamilyFootprint();
  bool IsValid(std::string* error = nullptr) const;
};

struct GeneratedScenario {
  std::string file_name;  // "<family>_<index>.yaml"
  std::string yaml;       // the file's text
  Scenario scenario;      // that text read back with the strict reader
  int attempts = 0;       // draws it took (1 = the first was passable)
  double margin = 0.0;    // [m] the clearance the route keeps (the family's or the options')
  std::vector<double> door_widths;  // [m] the doorways' clear widths (family door)
};

/// Scene `index` of `family` for `seed`: scene i draws from its own stream (seed, i), so a scene
/// does not depend on how many were asked for. An impassable draw is dropped and the next draw
/// of the same stream tried. Throws std::invalid_argument for an unknown family or bad options,
/// std::runtime_error when no passable draw came within options.max_attempts.
GeneratedScenario GenerateFamilyScenario(const std::string& family, std::uint64_t seed, int index,
                                         const FamilyOptions& options = {});

/// "<family>_<index>.yaml", the index with at least three digits: the file scene `index` goes to.
std::string FamilySceneFileName(const std::string& family, int index);

/// The markdown table of every family's parameters (docs/scenarios.md).
std::string ScenarioFamiliesMarkdown();

// The passability check, public for the tests.

/// Shortest 8-connected path on an occupancy grid of `map` (cell `cell`, free where the point
/// clearance is ≥ `inflation`), from `start` to `goal`, with `start` and `goal` as its ends;
/// empty when there is none (or an end is not free). With `prefer` > 0, a step costs up to twice
/// its length where the clearance is below inflation + prefer, so the path keeps off obstacles
/// (the middle of a corridor) where that costs little.
std::vector<Point> PlanGridPath(const WorldMap& map, Point start, Point goal, double inflation,
                                double cell, double prefer = 0.0);

/// Clearance of the area the footprint sweeps moving straight from `a` to `b` heading along the
/// segment (the footprint at a, at b, and everything between).
double SweptFootprintClearance(const WorldMap& map, const Footprint& footprint, Point a, Point b);

/// The route a person walks along `path`: from its first point, the farthest later point the
/// footprint reaches straight with `margin` + `comfort` to spare (people cut corners, but not
/// to a hair's breadth when there is room), else with `margin` (a tight spot), and on from there.
/// Returns the points after the first; empty when some stretch cannot be walked.
std::vector<Point> ShortcutPath(const WorldMap& map, const Footprint& footprint, double margin,
                                const std::vector<Point>& path, double comfort = 0.0);

/// The radius at which each waypoint of `route` (walked from `start`) may count as reached: the
/// simulated person turns towards the next waypoint once this close, cutting the corner further.
/// 0 (the operator's waypoint_radius, `person_radius`) where the footprint, driven straight from
/// that turning point to the next waypoint, keeps `margin`; else the largest of 0.45, 0.3 and
/// 0.2 m that does. Empty when some waypoint has none (the corner is too tight to walk). The
/// last waypoint gets 0.
std::vector<double> WaypointRadii(const WorldMap& map, const Footprint& footprint, double margin,
                                  Point start, const std::vector<Point>& route,
                                  double person_radius = 0.6);

}  // namespace phri
