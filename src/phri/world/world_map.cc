#include "phri/world/world_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace phri {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

bool Finite(Point p) { return std::isfinite(p.x) && std::isfinite(p.y); }

std::string Describe(const std::string& what, const std::string& name) {
  return name.empty() ? what : what + " '" + name + "'";
}

}  // namespace

const char* ToString(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::kSegment:
      return "segment";
    case PrimitiveKind::kPolygon:
      return "polygon";
    case PrimitiveKind::kCircle:
      return "circle";
  }
  return "unknown";
}

bool Footprint::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(length > 0.0) || !std::isfinite(length)) return fail("footprint length must be > 0");
  if (!(width > 0.0) || !std::isfinite(width)) return fail("footprint width must be > 0");
  if (!std::isfinite(offset)) return fail("footprint offset must be finite");
  return true;
}

OrientedRect Footprint::At(const Pose2& pose) const {
  OrientedRect rect;
  rect.centre = {pose.x + offset * std::cos(pose.psi), pose.y + offset * std::sin(pose.psi)};
  rect.heading = pose.psi;
  rect.half_length = 0.5 * length;
  rect.half_width = 0.5 * width;
  return rect;
}

void WorldMap::Register(PrimitiveInfo info) {
  bounds_.Extend(info.bounds.lo);
  bounds_.Extend(info.bounds.hi);
  primitives_.push_back(std::move(info));
  edge_index_.emplace_back();
}

int WorldMap::AddSegment(Point a, Point b, std::string name) {
  if (!Finite(a) || !Finite(b)) {
    throw std::invalid_argument(Describe("segment", name) + ": coordinates must be finite");
  }
  if (Norm(b - a) <= 0.0) {
    throw std::invalid_argument(Describe("segment", name) + ": zero length");
  }
  const int id = num_primitives();
  PrimitiveInfo info;
  info.kind = PrimitiveKind::kSegment;
  info.name = std::move(name);
  info.bounds.Extend(a);
  info.bounds.Extend(b);
  Edge edge{a, b, id, info.bounds};
  Register(std::move(info));
  edge_index_[id].push_back(static_cast<int>(edges_.size()));
  edges_.push_back(edge);
  return id;
}

int WorldMap::AddPolygon(std::span<const Point> vertices, std::string name) {
  const int n = static_cast<int>(vertices.size());
  if (n < 3) {
    throw std::invalid_argument(Describe("polygon", name) + ": needs at least 3 vertices, got " +
                                std::to_string(n));
  }
  for (const Point& p : vertices) {
    if (!Finite(p)) {
      throw std::invalid_argument(Describe("polygon", name) + ": coordinates must be finite");
    }
  }
  const int id = num_primitives();
  PrimitiveInfo info;
  info.kind = PrimitiveKind::kPolygon;
  info.name = std::move(name);
  info.first_vertex = static_cast<int>(vertices_.size());
  info.num_vertices = n;
  for (const Point& p : vertices) info.bounds.Extend(p);
  Register(std::move(info));
  vertices_.insert(vertices_.end(), vertices.begin(), vertices.end());
  polygons_.push_back(id);
  for (int i = 0; i < n; ++i) {
    const Point a = vertices[i], b = vertices[(i + 1) % n];
    if (Norm(b - a) <= 0.0) continue;  // repeated vertex: no edge
    Box box;
    box.Extend(a);
    box.Extend(b);
    edge_index_[id].push_back(static_cast<int>(edges_.size()));
    edges_.push_back(Edge{a, b, id, box});
  }
  return id;
}

int WorldMap::AddCircle(Point centre, double radius, std::string name) {
  if (!Finite(centre) || !std::isfinite(radius)) {
    throw std::invalid_argument(Describe("circle", name) + ": values must be finite");
  }
  if (!(radius > 0.0)) {
    throw std::invalid_argument(Describe("circle", name) + ": radius must be > 0");
  }
  const int id = num_primitives();
  PrimitiveInfo info;
  info.kind = PrimitiveKind::kCircle;
  info.name = std::move(name);
  info.bounds.Extend(centre);
  info.bounds.Inflate(radius);
  info.disc = static_cast<int>(discs_.size());
  Disc disc{centre, radius, id, info.bounds};
  Register(std::move(info));
  discs_.push_back(disc);
  return id;
}

int WorldMap::AddBox(Point centre, double length, double width, double angle, std::string name) {
  if (!(length > 0.0) || !(width > 0.0) || !std::isfinite(length) || !std::isfinite(width) ||
      !std::isfinite(angle)) {
    throw std::invalid_argument(Describe("box", name) +
                                ": length and width must be finite and > 0, angle finite");
  }
  OrientedRect rect{centre, angle, 0.5 * length, 0.5 * width};
  Point corners[4];
  rect.Corners(corners);
  return AddPolygon(std::span<const Point>(corners, 4), std::move(name));
}

int WorldMap::FindPrimitive(const std::string& name) const {
  for (int i = 0; i < num_primitives(); ++i) {
    if (primitives_[i].name == name) return i;
  }
  return -1;
}

double WorldMap::PrimitiveDistance(int id, const OrientedRect& rect, const Box& rect_box,
                                   double bound) const {
  const PrimitiveInfo& info = primitives_[id];
  if (BoxDistance(info.bounds, rect_box) >= bound) return kInf;
  double best = kInf;
  switch (info.kind) {
    case PrimitiveKind::kCircle: {
      const Disc& d = discs_[info.disc];
      best = std::max(0.0, RectPointDistance(rect, d.centre) - d.radius);
      break;
    }
    case PrimitiveKind::kPolygon:
      if (PointInPolygon(rect.centre, vertices_.data() + info.first_vertex, info.num_vertices)) {
        return 0.0;  // the footprint lies (at least partly) inside the solid polygon
      }
      [[fallthrough]];
    case PrimitiveKind::kSegment:
      for (int e : edge_index_[id]) {
        const Edge& edge = edges_[e];
        if (BoxDistance(edge.bounds, rect_box) >= std::min(best, bound)) continue;
        best = std::min(best, RectSegmentDistance(rect, edge.a, edge.b));
      }
      break;
  }
  return best;
}

double WorldMap::Distance(const OrientedRect& rect, int* nearest) const {
  const Box rect_box = rect.Bounds();
  double best = kInf;
  int best_id = -1;
  for (int id = 0; id < num_primitives(); ++id) {
    const double d = PrimitiveDistance(id, rect, rect_box, best);
    if (d < best) {
      best = d;
      best_id = id;
    }
  }
  if (nearest) *nearest = best_id;
  return best;
}

double WorldMap::DistanceTo(int id, const OrientedRect& rect) const {
  if (id < 0 || id >= num_primitives()) return kInf;
  return PrimitiveDistance(id, rect, rect.Bounds(), kInf);
}

}  // namespace phri
