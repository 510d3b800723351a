#include "phri/world/laser_scanner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace phri::world {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Angular margin on each interval so rounding in atan2 never drops a beam that grazes an end
// point; the exact intersection test decides such beams.
constexpr double kAngleMargin = 1e-9;

// Angle of v relative to beam 0's direction `base`, wrapped to [−π/2, 3π/2): the forward half
// plane [0, π] lies in the middle, the cut is straight behind the scanner.
double RelativeAngle(Point v, double base) {
  double a = std::atan2(v.y, v.x) - base;
  while (a < -0.5 * kPi) a += kTwoPi;
  while (a >= 1.5 * kPi) a -= kTwoPi;
  return a;
}

double Hit(Point origin, Point dir, const Edge* edge, const Disc* disc) {
  return edge ? RaySegment(origin, dir, edge->a, edge->b)
              : RayCircle(origin, dir, disc->centre, disc->radius);
}

}  // namespace

bool LaserGeometry::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (num_beams < 2) return fail("laser num_beams must be >= 2, got " + std::to_string(num_beams));
  if (!(max_range > 0.0) || !std::isfinite(max_range)) return fail("laser max_range must be > 0");
  if (!std::isfinite(mount_offset)) return fail("laser mount_offset must be finite");
  return true;
}

LaserScanner::LaserScanner(const LaserGeometry& geometry) : geometry_(geometry) {
  std::string error;
  if (!geometry.IsValid(&error)) throw std::invalid_argument(error);
  const int n = geometry.num_beams;
  step_ = kPi / (n - 1);
  cos_.resize(n);
  sin_.resize(n);
  directions_.resize(n);
  for (int i = 0; i < n; ++i) {
    cos_[i] = std::cos(step_ * i);
    sin_[i] = std::sin(step_ * i);
  }
}

Point LaserScanner::Origin(const Pose2& pose) const {
  return {pose.x + geometry_.mount_offset * std::cos(pose.psi),
          pose.y + geometry_.mount_offset * std::sin(pose.psi)};
}

void LaserScanner::PrepareDirections(const Pose2& pose) {
  // Beam 0 points to the robot's right: world angle ψ − π/2.
  const double base = pose.psi - 0.5 * kPi;
  const double cb = std::cos(base), sb = std::sin(base);
  for (int i = 0; i < geometry_.num_beams; ++i) {
    directions_[i] = {cb * cos_[i] - sb * sin_[i], sb * cos_[i] + cb * sin_[i]};
  }
}

void LaserScanner::CastInterval(double lo, double hi, const Edge* edge, const Disc* disc,
                                Point origin, std::span<double> ranges) const {
  const int n = geometry_.num_beams;
  // The interval may sit one turn away from [0, π]: try the three shifts that can overlap it.
  for (int k = -1; k <= 1; ++k) {
    const double a = std::max(lo + k * kTwoPi, 0.0) - kAngleMargin;
    const double b = std::min(hi + k * kTwoPi, kPi) + kAngleMargin;
    if (a > b) continue;
    const int first = std::max(0, static_cast<int>(std::ceil(a / step_)));
    const int last = std::min(n - 1, static_cast<int>(std::floor(b / step_)));
    for (int i = first; i <= last; ++i) {
      const double t = Hit(origin, directions_[i], edge, disc);
      if (t < ranges[i]) ranges[i] = t;
    }
  }
}

void LaserScanner::Scan(const WorldMap& map, const Pose2& pose, std::span<double> ranges) {
  const int n = geometry_.num_beams;
  std::fill(ranges.begin(), ranges.begin() + n, kInf);
  PrepareDirections(pose);
  const Point origin = Origin(pose);
  const double base = pose.psi - 0.5 * kPi;
  const double max_range = geometry_.max_range;

  for (const Edge& edge : map.edges()) {
    if (BoxDistance(edge.bounds, origin) > max_range) continue;
    const Point va = edge.a - origin, vb = edge.b - origin;
    if (Cross(va, vb) == 0.0 && Dot(va, vb) <= 0.0) {
      CastInterval(0.0, kPi, &edge, nullptr, origin, ranges);  // scanner on the segment
      continue;
    }
    double lo = RelativeAngle(va, base), hi = RelativeAngle(vb, base);
    if (lo > hi) std::swap(lo, hi);
    // A segment not through the origin subtends less than π: the longer arc is the complement.
    if (hi - lo > kPi) {
      const double wrapped_lo = hi;
      hi = lo + kTwoPi;
      lo = wrapped_lo;
    }
    CastInterval(lo, hi, &edge, nullptr, origin, ranges);
  }
  for (const Disc& disc : map.discs()) {
    const Point v = disc.centre - origin;
    const double d = Norm(v);
    if (d - disc.radius > max_range) continue;
    if (d <= disc.radius) {
      CastInterval(0.0, kPi, nullptr, &disc, origin, ranges);  // scanner inside the disc
      continue;
    }
    const double centre = RelativeAngle(v, base);
    const double half = std::asin(disc.radius / d);
    CastInterval(centre - half, centre + half, nullptr, &disc, origin, ranges);
  }
  for (int i = 0; i < n; ++i) {
    if (ranges[i] > max_range) ranges[i] = kInf;
  }
}

void LaserScanner::ScanBruteForce(const WorldMap& map, const Pose2& pose,
                                  std::span<double> ranges) {
  PrepareDirections(pose);
  const Point origin = Origin(pose);
  for (int i = 0; i < geometry_.num_beams; ++i) {
    double best = kInf;
    for (const Edge& edge : map.edges()) {
      best = std::min(best, RaySegment(origin, directions_[i], edge.a, edge.b));
    }
    for (const Disc& disc : map.discs()) {
      best = std::min(best, RayCircle(origin, directions_[i], disc.centre, disc.radius));
    }
    ranges[i] = best > geometry_.max_range ? kInf : best;
  }
}

}  // namespace phri::world
