// 2D geometry for the simulated world: points, segments, oriented rectangles, ray intersection
// and distances. All lengths in metres, angles in radians, world frame x/y (right-handed, ψ
// measured from +x towards +y).
#pragma once

#include <cmath>
#include <limits>

namespace phri {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

inline Point operator+(Point a, Point b) { return {a.x + b.x, a.y + b.y}; }
inline Point operator-(Point a, Point b) { return {a.x - b.x, a.y - b.y}; }
inline Point operator*(double s, Point a) { return {s * a.x, s * a.y}; }
inline double Dot(Point a, Point b) { return a.x * b.x + a.y * b.y; }
inline double Cross(Point a, Point b) { return a.x * b.y - a.y * b.x; }
inline double Norm(Point a) { return std::sqrt(a.x * a.x + a.y * a.y); }

/// Axis-aligned bounding box; empty when lo > hi.
struct Box {
  Point lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Point hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  void Extend(Point p);
  void Inflate(double margin);
};

/// Distance between two boxes (0 when they overlap).
double BoxDistance(const Box& a, const Box& b);
/// Distance from a point to a box (0 inside).
double BoxDistance(const Box& box, Point p);

/// Distance from p to the segment [a, b].
double PointSegmentDistance(Point p, Point a, Point b);

/// Whether the closed segments [a, b] and [c, d] intersect (touching counts).
bool SegmentsIntersect(Point a, Point b, Point c, Point d);

/// Distance between the segments [a, b] and [c, d] (0 when they intersect).
double SegmentSegmentDistance(Point a, Point b, Point c, Point d);

/// Ray origin + t·dir (|dir| = 1) against the segment [a, b]: the smallest t ≥ 0 of a hit, or
/// +inf. A ray parallel to the segment (to 1e-12 rad) does not hit it: a grazing ray has zero
/// measure, and the intersection of near-parallel lines is only rounding.
inline double RaySegment(Point origin, Point dir, Point a, Point b) {
  const Point e = b - a;
  const double denom = Cross(dir, e);
  if (std::abs(denom) <= 1e-12 * (std::abs(e.x) + std::abs(e.y))) {
    return std::numeric_limits<double>::infinity();
  }
  const Point w = a - origin;
  const double t = Cross(w, e) / denom;
  const double s = Cross(w, dir) / denom;
  if (t < 0.0 || s < 0.0 || s > 1.0) return std::numeric_limits<double>::infinity();
  return t;
}

/// Ray origin + t·dir (|dir| = 1) against the circle (centre, radius): the first t ≥ 0 where the
/// ray meets the circle (the exit point when the origin is inside), or +inf.
inline double RayCircle(Point origin, Point dir, Point centre, double radius) {
  const Point w = centre - origin;
  const double along = Dot(w, dir);
  const double disc = radius * radius - (Dot(w, w) - along * along);
  if (disc < 0.0) return std::numeric_limits<double>::infinity();
  const double root = std::sqrt(disc);
  if (along - root >= 0.0) return along - root;
  return along + root >= 0.0 ? along + root : std::numeric_limits<double>::infinity();
}

/// atan2(y, x) to within 1.1e-5 rad (Abramowitz & Stegun 4.4.47), about five times cheaper than
/// std::atan2; for conservative angular culling only, never for a result.
double ApproxAtan2(double y, double x);
/// The largest error of ApproxAtan2 [rad], with margin.
inline constexpr double kApproxAtan2Error = 2e-5;

/// An oriented rectangle: centre, heading, half length (along the heading) and half width.
struct OrientedRect {
  Point centre;
  double heading = 0.0;
  double half_length = 0.25;
  double half_width = 0.25;

  /// The point in the rectangle's own frame (x along the heading).
  Point ToLocal(Point p) const;
  /// Corners in world coordinates, counter-clockwise from front-right.
  void Corners(Point corners[4]) const;
  Box Bounds() const;
};

/// Distance from p to the rectangle (0 inside or on it).
double RectPointDistance(const OrientedRect& rect, Point p);
/// Distance from the segment [a, b] to the rectangle (0 when they touch or overlap, including a
/// segment wholly inside).
double RectSegmentDistance(const OrientedRect& rect, Point a, Point b);

/// Whether p lies inside the simple polygon (even-odd rule); points on the boundary may go
/// either way (callers also test the edges).
bool PointInPolygon(Point p, const Point* vertices, int count);

}  // namespace phri
