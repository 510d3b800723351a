#include "phri/world/geometry.h"

#include <algorithm>

namespace phri {

namespace {

// Distance from a local-frame point to the axis-aligned box [−hl, hl] × [−hw, hw].
double LocalBoxDistance(Point q, double hl, double hw) {
  const double dx = std::max(std::abs(q.x) - hl, 0.0);
  const double dy = std::max(std::abs(q.y) - hw, 0.0);
  return std::sqrt(dx * dx + dy * dy);
}

// Liang–Barsky: whether the local-frame segment [a, b] meets the box [−hl, hl] × [−hw, hw].
bool LocalSegmentHitsBox(Point a, Point b, double hl, double hw) {
  const Point d = b - a;
  double t0 = 0.0, t1 = 1.0;
  const double p[4] = {-d.x, d.x, -d.y, d.y};
  const double q[4] = {a.x + hl, hl - a.x, a.y + hw, hw - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;  // parallel and outside this slab
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0.0) {
      t0 = std::max(t0, r);
    } else {
      t1 = std::min(t1, r);
    }
    if (t0 > t1) return false;
  }
  return true;
}

int Orientation(Point a, Point b, Point c) {
  const double v = Cross(b - a, c - a);
  return (v > 0.0) - (v < 0.0);
}

bool OnSegment(Point a, Point b, Point p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

}  // namespace

void Box::Extend(Point p) {
  lo.x = std::min(lo.x, p.x);
  lo.y = std::min(lo.y, p.y);
  hi.x = std::max(hi.x, p.x);
  hi.y = std::max(hi.y, p.y);
}

void Box::Inflate(double margin) {
  lo.x -= margin;
  lo.y -= margin;
  hi.x += margin;
  hi.y += margin;
}

double BoxDistance(const Box& a, const Box& b) {
  const double dx = std::max({a.lo.x - b.hi.x, b.lo.x - a.hi.x, 0.0});
  const double dy = std::max({a.lo.y - b.hi.y, b.lo.y - a.hi.y, 0.0});
  return std::sqrt(dx * dx + dy * dy);
}

double BoxDistance(const Box& box, Point p) {
  const double dx = std::max({box.lo.x - p.x, p.x - box.hi.x, 0.0});
  const double dy = std::max({box.lo.y - p.y, p.y - box.hi.y, 0.0});
  return std::sqrt(dx * dx + dy * dy);
}

double PointSegmentDistance(Point p, Point a, Point b) {
  const Point ab = b - a;
  const double len2 = Dot(ab, ab);
  double s = len2 > 0.0 ? Dot(p - a, ab) / len2 : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  return Norm(p - (a + s * ab));
}

bool SegmentsIntersect(Point a, Point b, Point c, Point d) {
  const int o1 = Orientation(a, b, c), o2 = Orientation(a, b, d);
  const int o3 = Orientation(c, d, a), o4 = Orientation(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && OnSegment(a, b, c)) return true;
  if (o2 == 0 && OnSegment(a, b, d)) return true;
  if (o3 == 0 && OnSegment(c, d, a)) return true;
  if (o4 == 0 && OnSegment(c, d, b)) return true;
  return false;
}

double SegmentSegmentDistance(Point a, Point b, Point c, Point d) {
  if (SegmentsIntersect(a, b, c, d)) return 0.0;
  return std::min({PointSegmentDistance(a, c, d), PointSegmentDistance(b, c, d),
                   PointSegmentDistance(c, a, b), PointSegmentDistance(d, a, b)});
}

double ApproxAtan2(double y, double x) {
  constexpr double kPi = 3.14159265358979323846;
  const double ax = std::abs(x), ay = std::abs(y);
  if (ax == 0.0 && ay == 0.0) return 0.0;
  const bool swap = ay > ax;
  const double z = swap ? ax / ay : ay / ax;  // in [0, 1]
  const double z2 = z * z;
  // A&S 4.4.47: |error| ≤ 1e-5 on [0, 1].
  double a =
      z * (0.9998660 + z2 * (-0.3302995 + z2 * (0.1801410 + z2 * (-0.0851330 + z2 * 0.0208351))));
  if (swap) a = 0.5 * kPi - a;
  if (x < 0.0) a = kPi - a;
  return y < 0.0 ? -a : a;
}

Point OrientedRect::ToLocal(Point p) const {
  const double c = std::cos(heading), s = std::sin(heading);
  const Point d = p - centre;
  return {c * d.x + s * d.y, -s * d.x + c * d.y};
}

void OrientedRect::Corners(Point corners[4]) const {
  const double c = std::cos(heading), s = std::sin(heading);
  const double lx[4] = {half_length, half_length, -half_length, -half_length};
  const double ly[4] = {-half_width, half_width, half_width, -half_width};
  for (int i = 0; i < 4; ++i) {
    corners[i] = {centre.x + c * lx[i] - s * ly[i], centre.y + s * lx[i] + c * ly[i]};
  }
}

Box OrientedRect::Bounds() const {
  Point corners[4];
  Corners(corners);
  Box box;
  for (const Point& p : corners) box.Extend(p);
  return box;
}

double RectPointDistance(const OrientedRect& rect, Point p) {
  return LocalBoxDistance(rect.ToLocal(p), rect.half_length, rect.half_width);
}

double RectSegmentDistance(const OrientedRect& rect, Point a, Point b) {
  const double hl = rect.half_length, hw = rect.half_width;
  const Point la = rect.ToLocal(a), lb = rect.ToLocal(b);
  if (LocalSegmentHitsBox(la, lb, hl, hw)) return 0.0;
  // Disjoint convex sets: the closest pair has a vertex of one of them.
  double best = std::min(LocalBoxDistance(la, hl, hw), LocalBoxDistance(lb, hl, hw));
  const Point corners[4] = {{hl, -hw}, {hl, hw}, {-hl, hw}, {-hl, -hw}};
  for (const Point& c : corners) best = std::min(best, PointSegmentDistance(c, la, lb));
  return best;
}

bool PointInPolygon(Point p, const Point* v, int n) {
  bool inside = false;
  for (int i = 0, j = n - 1; i < n; j = i++) {
    if ((v[i].y > p.y) != (v[j].y > p.y)) {
      const double x = v[j].x + (p.y - v[j].y) * (v[i].x - v[j].x) / (v[i].y - v[j].y);
      if (p.x < x) inside = !inside;
    }
  }
  return inside;
}

}  // namespace phri
