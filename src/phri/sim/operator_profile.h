// Parameters of the simulated person (the "operator") who pushes the robot's bar: how fast they
// like to walk, how hard they push for a speed error, how strong and how quick they are, how they
// point the bar, and how noisy their force and bar-angle signals are. Shipped profiles:
// share/operators/healthy.yaml and elderly.yaml (sources of the numbers in the files and in
// docs/simulation.md). The model that uses them is phri/sim/person.h.
#pragma once

#include <string>

namespace phri::sim {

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

  bool IsValid(std::string* error = nullptr) const;
};

/// The built-in `healthy` profile (same numbers as share/operators/healthy.yaml).
OperatorProfile HealthyOperator();

/// Reads a profile; throws LoadError ("<file>:<line>: key '<key>': expected …"). Every key is
/// optional except `name`; missing keys keep the defaults above.
OperatorProfile LoadOperatorProfile(const std::string& path);
OperatorProfile ParseOperatorProfileYaml(const std::string& text, const std::string& source);

}  // namespace phri::sim
