// Parameters of the simulated person (the "operator") who pushes the robot's bar: how fast they
// like to walk, how hard they push for a speed error, how strong and how quick they are, how they
// point the bar, and how noisy their force and bar-angle signals are. Shipped profiles:
// share/operators/healthy.yaml and elderly.yaml (sources of the numbers in the files and in
// docs/simulation.md). The model that uses them is phri/sim/person.h.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace phri {

struct OperatorProfile {
  std::string name;
  std::string description;
  std::string source;

  double preferred_speed = 0.5;    // [m/s] walking speed the person wants
  double acceleration_time = 2.0;  // [s] minimum-jerk ramp from rest to preferred_speed (and back)
  double speed_gain = 150.0;       // [N·s/m] extra push per m/s the robot is slower than wanted
  double feedforward = 80.0;       // [N·s/m] steady push per m/s of wanted speed
  double push_strength = 60.0;     // [N] largest push
  double pull_strength = 40.0;     // [N] largest pull
  double reaction_time = 0.1;      // [s] first-order lag of the force and the bar angle
  double heading_gain = 1.0;       // [1] bar angle per radian of bearing error to the waypoint
  double max_bar_angle = 1.0472;   // [rad] the bar's travel (60°)
  double waypoint_radius = 0.6;    // [m] a waypoint this close counts as reached
  double patience = 4.0;           // [s] pushing a blocked robot before taking the detour
  // Held on the way (the robot stands although the person wants to walk, e.g. at a door frame it
  // reached a few centimetres off the door's axis), a person steps back and tries again.
  double step_back_after = 0.0;         // [s] held this long before stepping back (0: never)
  double step_back_distance = 0.3;      // [m] how far back the person pulls the robot
  double step_back_speed = 0.1;         // [m/s] speed the person wants while pulling back
  double force_noise_std = 0.5;         // [N] Gaussian noise on the measured force
  double bar_angle_noise_std = 0.0087;  // [rad] Gaussian noise on the measured bar angle (0.5°)

  /// Every field within its declared bounds (VisitOperatorFields) and finite, and
  /// speed_gain + feedforward > 0 (the person must push for a wanted speed).
  bool IsValid(std::string* error = nullptr) const;
};

// clang-format off
/// The single declaration of every numeric field of a profile, in file order:
/// `visit(key, field, default, lo, hi, lo_open, scale, unit, description)`. The file holds
/// field / scale in `unit` (degrees for the bar's angles); bounds are in that unit, inclusive, the
/// lower one exclusive with `lo_open`. It drives loading, IsValid and OperatorProfileToYaml.
template <class Profile, class Visitor>
void VisitOperatorFields(Profile& p, Visitor&& visit) {
  const OperatorProfile d;  // defaults
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  visit("preferred_speed", p.preferred_speed, d.preferred_speed, 0.0, 5.0, true, 1.0, "m/s", "walking speed wanted");
  visit("acceleration_time", p.acceleration_time, d.acceleration_time, 0.0, 60.0, true, 1.0, "s", "minimum-jerk ramp from rest (and stop)");
  visit("speed_gain", p.speed_gain, d.speed_gain, 0.0, 1e5, false, 1.0, "N·s/m", "push per m/s the robot is too slow");
  visit("feedforward", p.feedforward, d.feedforward, 0.0, 1e5, false, 1.0, "N·s/m", "steady push per m/s wanted");
  visit("push_strength", p.push_strength, d.push_strength, 0.0, 1e4, true, 1.0, "N", "largest push");
  visit("pull_strength", p.pull_strength, d.pull_strength, 0.0, 1e4, false, 1.0, "N", "largest pull");
  visit("reaction_time", p.reaction_time, d.reaction_time, 0.0, 10.0, true, 1.0, "s", "lag of force and bar");
  visit("heading_gain", p.heading_gain, d.heading_gain, 0.0, 100.0, false, 1.0, "1", "bar angle per radian of bearing error");
  visit("max_bar_angle_deg", p.max_bar_angle, d.max_bar_angle, 0.0, 90.0, true, kDeg, "deg", "bar travel");
  visit("waypoint_radius", p.waypoint_radius, d.waypoint_radius, 0.0, 100.0, true, 1.0, "m", "a waypoint this close is reached");
  visit("patience", p.patience, d.patience, 0.0, 1e6, false, 1.0, "s", "pushing a blocked robot before the detour");
  visit("step_back_after", p.step_back_after, d.step_back_after, 0.0, 1e6, false, 1.0, "s", "held still this long on the way, the person steps back (0: never)");
  visit("step_back_distance", p.step_back_distance, d.step_back_distance, 0.0, 10.0, false, 1.0, "m", "how far back they pull the robot");
  visit("step_back_speed", p.step_back_speed, d.step_back_speed, 0.0, 2.0, false, 1.0, "m/s", "speed they want while pulling back");
  visit("force_noise_std", p.force_noise_std, d.force_noise_std, 0.0, 100.0, false, 1.0, "N", "force sensor noise");
  visit("bar_angle_noise_std_deg", p.bar_angle_noise_std, d.bar_angle_noise_std, 0.0, 90.0, false, kDeg, "deg", "bar-angle noise (tremor)");
}
// clang-format on

/// A field's declared bounds (VisitOperatorFields) in the profile's own unit (SI: lo, hi × scale).
struct OperatorFieldBounds {
  double lower = 0.0;
  double upper = 0.0;
  bool lower_open = false;
};

/// The bounds VisitOperatorFields declares for `key` (e.g. "preferred_speed"), for code that
/// needs a profile's range (the person fit's box); throws std::invalid_argument for a key it
/// does not declare.
OperatorFieldBounds DeclaredOperatorBounds(std::string_view key);

/// The markdown of docs/operators.md: every key of a profile file from VisitOperatorFields, with
/// a column of values for each of `shipped` (`phri config docs --operators`: healthy, elderly).
std::string OperatorProfileDocsMarkdown(const std::vector<OperatorProfile>& shipped);

/// The built-in `healthy` profile (same numbers as share/operators/healthy.yaml).
OperatorProfile HealthyOperator();

/// Reads a profile; throws ScenarioLoadError ("<file>:<line>: key '<key>': expected …"). Every key
/// is optional except `name`; missing keys keep the defaults above.
OperatorProfile LoadOperatorProfile(const std::string& path);
OperatorProfile ParseOperatorProfileYaml(const std::string& text, const std::string& source);

/// The profile as a file LoadOperatorProfile reads back: `header` first (each line as a comment),
/// then name, description and every declared field with its unit.
std::string OperatorProfileToYaml(const OperatorProfile& profile, const std::string& header = "");

}  // namespace phri
