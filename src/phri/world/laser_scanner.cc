#include "phri/world/laser_scanner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace phri {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Angular margin on each interval, larger than the error of ApproxAtan2 plus rounding, so the
// culling never drops a beam that can hit; the exact intersection test decides every beam kept.
constexpr double kAngleMargin = kApproxAtan2Error + 1e-9;
// Closer than this [m] the scanner counts as lying on a segment.
constexpr double kOnSegment = 1e-9;

// Angle of v relative to beam 0's direction `base` (in (−π, π]), wrapped to
// [−(2π − span)/2, span + (2π − span)/2): the scanned arc [0, span] lies in the middle, the cut is
// in the middle of the unscanned arc (straight behind a 180° scanner).
double RelativeAngle(Point v, double base, double span) {
  const double cut = -0.5 * (kTwoPi - span);
  double a = ApproxAtan2(v.y, v.x) - base;  // in (−2π, 2π)
  if (a < cut) a += kTwoPi;
  if (a < cut) a += kTwoPi;
  if (a >= cut + kTwoPi) a -= kTwoPi;
  return a;
}

// Beams whose angle lies in [lo, hi] (shifted by a turn where that overlaps [0, span]), as an
// index range per shift, each tested with `hit(direction)`.
template <class HitFn>
void CastRange(double lo, double hi, double span, double step, int n, const Point* directions,
               double* ranges, HitFn&& hit) {
  for (int k = -1; k <= 1; ++k) {
    const double a = std::max(lo + k * kTwoPi, 0.0) - kAngleMargin;
    const double b = std::min(hi + k * kTwoPi, span) + kAngleMargin;
    if (a > b) continue;
    const int first = std::max(0, static_cast<int>(std::ceil(a / step)));
    const int last = std::min(n - 1, static_cast<int>(std::floor(b / step)));
    for (int i = first; i <= last; ++i) {
      const double t = hit(directions[i]);
      if (t < ranges[i]) ranges[i] = t;
    }
  }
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
  if (!(angle_max > angle_min) || !(angle_max - angle_min <= kTwoPi + 1e-12) ||
      !std::isfinite(angle_min) || !std::isfinite(angle_max)) {
    return fail("laser angles must satisfy angle_min < angle_max <= angle_min + 2 pi");
  }
  return true;
}

LaserScanner::LaserScanner(const LaserGeometry& geometry) : geometry_(geometry) {
  std::string error;
  if (!geometry.IsValid(&error)) throw std::invalid_argument(error);
  const int n = geometry.num_beams;
  step_ = (geometry.angle_max - geometry.angle_min) / (n - 1);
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
  // Beam angle 0 points to the robot's right: beam 0 has world angle ψ − π/2 + angle_min.
  const double base = pose.psi - 0.5 * kPi + geometry_.angle_min;
  const double cb = std::cos(base), sb = std::sin(base);
  for (int i = 0; i < geometry_.num_beams; ++i) {
    directions_[i] = {cb * cos_[i] - sb * sin_[i], sb * cos_[i] + cb * sin_[i]};
  }
}

void LaserScanner::Scan(const WorldMap& map, const Pose2& pose, std::span<double> ranges) {
  const int n = geometry_.num_beams;
  std::fill(ranges.begin(), ranges.begin() + n, kInf);
  PrepareDirections(pose);
  const Point origin = Origin(pose);
  const double base =
      std::remainder(pose.psi - 0.5 * kPi + geometry_.angle_min, kTwoPi);  // in [−π, π]
  const double span = geometry_.angle_max - geometry_.angle_min;
  const double max_range = geometry_.max_range;
  const Point* dirs = directions_.data();
  double* out = ranges.data();

  for (const Edge& edge : map.edges()) {
    if (BoxDistance(edge.bounds, origin) > max_range) continue;
    const Point va = edge.a - origin, vb = edge.b - origin;
    auto hit = [&](Point dir) { return RaySegment(origin, dir, edge.a, edge.b); };
    if (PointSegmentDistance(origin, edge.a, edge.b) <= kOnSegment) {
      // The scanner (numerically) on the segment: beams on either side may hit at t ≈ 0.
      CastRange(0.0, span, span, step_, n, dirs, out, hit);
      continue;
    }
    // The segment subtends the arc from a to b counter-clockwise when a × b > 0 (exact sign), so
    // the approximate angles only place the arc, never choose it.
    const bool ccw = Cross(va, vb) > 0.0;
    const double lo = RelativeAngle(ccw ? va : vb, base, span);
    double hi = RelativeAngle(ccw ? vb : va, base, span);
    if (hi < lo) hi += kTwoPi;
    CastRange(lo, hi, span, step_, n, dirs, out, hit);
  }
  for (const Disc& disc : map.discs()) {
    const Point v = disc.centre - origin;
    const double d = Norm(v);
    if (d - disc.radius > max_range) continue;
    auto hit = [&](Point dir) { return RayCircle(origin, dir, disc.centre, disc.radius); };
    if (d <= disc.radius) {
      CastRange(0.0, span, span, step_, n, dirs, out, hit);  // scanner inside the disc
      continue;
    }
    const double centre = RelativeAngle(v, base, span);
    const double half = std::asin(disc.radius / d);
    CastRange(centre - half, centre + half, span, step_, n, dirs, out, hit);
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

}  // namespace phri
