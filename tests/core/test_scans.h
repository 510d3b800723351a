// Synthetic laser scans for model and controller tests, in the robot frame of
// obstacle_field.h: beam a ∈ [0, π] points along (sin a, −cos a) (x ahead, y to the left).
#pragma once

#include <cmath>
#include <limits>
#include <vector>

namespace phri::test {

inline constexpr double kPi = 3.14159265358979323846;

inline double BeamAngle(int i, int n) { return kPi * i / (n - 1); }

/// No return on any beam.
inline std::vector<double> EmptyScan(int n) {
  return std::vector<double>(n, std::numeric_limits<double>::infinity());
}

/// Takes the nearer of the current range and the hit of a ray on the line {p : p·normal = c}.
inline void AddLine(std::vector<double>& scan, double nx, double ny, double c) {
  const int n = static_cast<int>(scan.size());
  for (int i = 0; i < n; ++i) {
    const double a = BeamAngle(i, n);
    const double dx = std::sin(a), dy = -std::cos(a);
    const double denom = dx * nx + dy * ny;
    if (denom <= 1e-12) continue;
    scan[i] = std::min(scan[i], c / denom);
  }
}

/// A wall across the path at distance d ahead.
inline void AddWallAhead(std::vector<double>& scan, double d) { AddLine(scan, 1.0, 0.0, d); }
/// Walls parallel to the heading at lateral offsets +left and −right (both > 0).
inline void AddSideWalls(std::vector<double>& scan, double left, double right) {
  if (left > 0) AddLine(scan, 0.0, 1.0, left);
  if (right > 0) AddLine(scan, 0.0, -1.0, right);
}
/// A disc of radius r centred at (cx, cy) in the laser frame.
inline void AddDisc(std::vector<double>& scan, double cx, double cy, double r) {
  const int n = static_cast<int>(scan.size());
  for (int i = 0; i < n; ++i) {
    const double a = BeamAngle(i, n);
    const double dx = std::sin(a), dy = -std::cos(a);
    const double b = dx * cx + dy * cy;
    const double disc = b * b - (cx * cx + cy * cy - r * r);
    if (disc < 0) continue;
    const double t = b - std::sqrt(disc);
    if (t > 0) scan[i] = std::min(scan[i], t);
  }
}

}  // namespace phri::test
