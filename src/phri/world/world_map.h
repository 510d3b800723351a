// The simulated world: a static 2D map of walls (segments), solid polygons and solid circles,
// with the queries the simulator needs: the distance from the robot's footprint to the map
// (clearance; 0 means contact or overlap, i.e. a collision) and the primitives for the laser.
//
// Each primitive added gets an id (0, 1, … in insertion order) and an optional name, so a test can
// ask for the clearance to one obstacle ("the one the person steers into"). Polygons are stored as
// their edges plus their vertex list (for the inside test).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "phri/model/robot_dynamics.h"
#include "phri/world/geometry.h"

namespace phri {

enum class PrimitiveKind { kSegment, kPolygon, kCircle };

const char* ToString(PrimitiveKind kind);

struct PrimitiveInfo {
  PrimitiveKind kind = PrimitiveKind::kSegment;
  std::string name;  // may be empty
  Box bounds;
  int first_vertex = 0;  // polygons: range in the vertex list
  int num_vertices = 0;
  int disc = -1;  // circles: index into discs()
};

/// A straight piece of boundary (a wall or a polygon edge), tagged with its primitive.
struct Edge {
  Point a, b;
  int primitive = 0;
  Box bounds;
};

/// A solid disc.
struct Disc {
  Point centre;
  double radius = 0.0;
  int primitive = 0;
  Box bounds;
};

/// The robot's footprint: a rectangle `length` × `width` [m] whose centre sits `offset` [m] ahead
/// of the robot's reference point (the point whose pose the kinematics integrate). Pioneer 3AT:
/// about 0.5 m × 0.5 m, centred.
struct Footprint {
  double length = 0.5;
  double width = 0.5;
  double offset = 0.0;

  bool IsValid(std::string* error = nullptr) const;
  OrientedRect At(const Pose2& pose) const;
};

class WorldMap {
 public:
  /// Each returns the new primitive's id. Throw std::invalid_argument on degenerate input
  /// (zero-length segment, fewer than 3 polygon vertices, radius ≤ 0, non-finite coordinates).
  int AddSegment(Point a, Point b, std::string name = "");
  int AddPolygon(std::span<const Point> vertices, std::string name = "");
  int AddCircle(Point centre, double radius, std::string name = "");
  /// A rectangle `length` × `width` centred at `centre`, rotated by `angle` [rad]: a polygon.
  int AddBox(Point centre, double length, double width, double angle, std::string name = "");

  int num_primitives() const { return static_cast<int>(primitives_.size()); }
  const PrimitiveInfo& primitive(int id) const { return primitives_[id]; }
  /// Id of the first primitive with this name, or −1.
  int FindPrimitive(const std::string& name) const;

  std::span<const Edge> edges() const { return edges_; }
  std::span<const Disc> discs() const { return discs_; }
  /// Bounds of everything in the map (empty box for an empty map).
  const Box& bounds() const { return bounds_; }

  /// Distance from the rectangle to the nearest primitive (+inf for an empty map; 0 when they
  /// touch or overlap). `nearest` (optional) receives that primitive's id, −1 if none. Culls with
  /// bounding boxes; never allocates.
  double Distance(const OrientedRect& rect, int* nearest = nullptr) const;
  /// Distance from the rectangle to one primitive.
  double DistanceTo(int id, const OrientedRect& rect) const;

 private:
  double PrimitiveDistance(int id, const OrientedRect& rect, const Box& rect_box,
                           double bound) const;
  void Register(PrimitiveInfo info);

  std::vector<PrimitiveInfo> primitives_;
  std::vector<Edge> edges_;
  std::vector<Disc> discs_;
  std::vector<Point> vertices_;
  std::vector<int> polygons_;                 // ids of the polygon primitives
  std::vector<std::vector<int>> edge_index_;  // primitive id → indices into edges_
  Box bounds_;
};

}  // namespace phri
