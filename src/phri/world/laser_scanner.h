// Simulated 2D laser scanner with the convention of phri/model/obstacle_field.h: num_beams beams
// evenly from angle_min to angle_max (default 0–180°), beam i at
// a_i = angle_min + i (angle_max − angle_min) / (n − 1) measured from the robot's right (0°)
// through straight ahead (90°) to its left (180°). The scanner sits `mount_offset` metres ahead of
// the robot's reference point, on its heading.
//
// Ray casting uses per-primitive angular-interval culling instead of testing every beam against
// every primitive: for each edge (or disc) within max_range, the angular interval it subtends from
// the scanner is computed from its end points (or its tangents), and only the beams inside that
// interval are intersected with it. Cost O(primitives + Σ beams per primitive) per scan; the result
// is identical to the brute-force cast (ScanBruteForce, kept for tests), because the same
// intersection routine decides every hit and the culling only removes beams that cannot hit.
//
// Noise is not applied here (see phri/sim/sensors.h): Scan returns exact ranges, +inf for beams
// with no return within max_range.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "phri/model/robot_dynamics.h"
#include "phri/world/world_map.h"

namespace phri {

struct LaserGeometry {
  int num_beams = 181;
  double max_range = 8.0;                     // [m]
  double mount_offset = 0.25;                 // [m] ahead of the robot's reference point
  double angle_min = 0.0;                     // [rad] first beam (0 = right)
  double angle_max = 3.14159265358979323846;  // [rad] last beam, at most 2π after the first

  bool IsValid(std::string* error = nullptr) const;
};

class LaserScanner {
 public:
  LaserScanner() : LaserScanner(LaserGeometry{}) {}
  /// Throws std::invalid_argument on an invalid geometry.
  explicit LaserScanner(const LaserGeometry& geometry);

  /// Exact ranges [m] into `ranges` (size num_beams): the first hit along each beam, +inf when
  /// nothing lies within max_range. Never allocates.
  void Scan(const WorldMap& map, const Pose2& robot_pose, std::span<double> ranges);
  /// The same by testing every beam against every primitive (reference for tests).
  void ScanBruteForce(const WorldMap& map, const Pose2& robot_pose, std::span<double> ranges);

  /// The scanner's position in the world for a robot pose.
  Point Origin(const Pose2& robot_pose) const;
  const LaserGeometry& geometry() const { return geometry_; }
  /// Beam angle a_i [rad] in the robot frame (0 = right).
  double beam_angle(int i) const { return geometry_.angle_min + step_ * i; }

 private:
  void PrepareDirections(const Pose2& pose);

  LaserGeometry geometry_;
  double step_ = 0.0;              // angle between beams [rad]
  std::vector<double> cos_, sin_;  // beam directions in the robot frame
  std::vector<Point> directions_;  // world directions for the current scan (scratch)
};

}  // namespace phri
