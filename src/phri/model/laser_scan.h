// Geometry and validity range of the laser scan the obstacle field (eq. 2–3) sums over.
#pragma once

namespace phri {

/// Laser scanner geometry and validity range.
struct LaserParams {
  int num_beams = 181;           // beams spread evenly over angle_min…angle_max
  double angle_min_deg = 0.0;    // [deg] first beam (0° right, 90° ahead, 180° left)
  double angle_max_deg = 180.0;  // [deg] last beam
  double min_range = 0.02;       // [m] readings below are sensor faults
  double max_range = 8.0;        // [m] readings above (other than +inf, "no return") are faults
  double mount_offset = 0.25;    // [m] laser ahead of the robot's centre (front edge of a P3AT)
  bool operator==(const LaserParams&) const = default;
};

/// Angle [rad] of beam i of the configured scan (0 right, π/2 ahead, π left).
inline double LaserBeamAngle(const LaserParams& laser, int i) {
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  if (laser.num_beams < 2) return 0.5 * (laser.angle_min_deg + laser.angle_max_deg) * kDegToRad;
  const double increment = (laser.angle_max_deg - laser.angle_min_deg) / (laser.num_beams - 1);
  return (laser.angle_min_deg + increment * i) * kDegToRad;
}

}  // namespace phri
