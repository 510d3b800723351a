#include "phri/sim/scenario_family.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <queue>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "phri/config/controller_config.h"
#include "phri/sim/random.h"
#include "phri/util/number_format.h"

namespace phri {

namespace {

// The one declaration of every family's ranges. Lengths are drawn to the centimetre so the files
// read well; placements (where each object goes) are drawn inside the scene, not listed here.
const std::vector<ScenarioFamily>& Families() {
  static const std::vector<ScenarioFamily> families = {
      {"corridor",
       "A straight corridor, closed at both ends, with boxes and pillars parked along its walls; "
       "walk from one end to the other.",
       0.1,
       {
           {"width", 1.4, 3.0, "m", false, "corridor width, wall to wall"},
           {"length", 8.0, 16.0, "m", false, "corridor length from the start"},
           {"objects", 2, 6, "", true, "parked objects (each a box or a pillar, either wall)"},
           {"box_depth", 0.2, 0.6, "m", false, "how far a box sticks out from its wall"},
           {"box_length", 0.3, 1.5, "m", false, "a box's length along the wall"},
           {"pillar_radius", 0.1, 0.25, "m", false, "radius of a pillar against the wall"},
       }},
      {"door",
       "A hallway, then one or two doorways in 0.1-0.2 m walls, each into a room; stop in the "
       "last room. A doorway is the robot's footprint width plus door_clearance wide.",
       0.05,
       {
           {"hallway_width", 1.5, 2.5, "m", false, "hallway width"},
           {"hallway_length", 3.0, 6.0, "m", false, "hallway length from the start"},
           {"doors", 1, 2, "", true, "doorways passed in a row"},
           {"door_clearance", 0.2, 0.6, "m", false,
            "doorway width minus the robot's footprint width"},
           {"door_offset", -0.4, 0.4, "m", false,
            "door centre from the centre line (clipped to keep 0.1 m of wall)"},
           {"wall_thickness", 0.1, 0.2, "m", false, "thickness of a wall with a door"},
           {"room_length", 3.0, 5.0, "m", false, "length of a room after a door"},
           {"room_width", 2.5, 5.0, "m", false, "width of a room after a door"},
       }},
      {"turn",
       "An L turn or a T junction, to the left or to the right (even odds each); the goal is at "
       "the end of the branch turned into.",
       0.1,
       {
           {"width", 1.2, 2.5, "m", false, "corridor width"},
           {"first_leg", 4.0, 8.0, "m", false, "from the start to the centre of the turn"},
           {"second_leg", 3.0, 6.0, "m", false, "from the centre of the turn to the far end"},
           {"t_junction", 0, 1, "", true, "0: L turn, 1: T junction"},
           {"other_branch", 1.5, 4.0, "m", false, "T junction: the branch not taken"},
       }},
      {"room",
       "A room crossed from one corner to the opposite one, between furniture (boxes) and "
       "pillars placed anywhere but within 1.2 m of the start and the goal.",
       0.1,
       {
           {"room_length", 5.0, 10.0, "m", false, "room length (along x)"},
           {"room_width", 4.0, 8.0, "m", false, "room width (along y)"},
           {"furniture", 2, 6, "", true, "pieces of furniture (boxes)"},
           {"furniture_size", 0.4, 1.5, "m", false, "each side of a piece of furniture"},
           {"pillars", 0, 3, "", true, "pillars"},
           {"pillar_radius", 0.15, 0.3, "m", false, "pillar radius"},
       }},
      {"open_floor",
       "A large open floor with people standing about (discs, or boxes for a person with a "
       "bag), crossed from one side to the other.",
       0.1,
       {
           {"floor_length", 8.0, 14.0, "m", false, "floor length (along the walk)"},
           {"floor_width", 5.0, 9.0, "m", false, "floor width"},
           {"people", 3, 10, "", true, "people standing (none within 1.2 m of start or goal)"},
           {"person_radius", 0.2, 0.3, "m", false, "a standing person's radius"},
           {"person_box", 0.3, 0.5, "m", false, "each side of a person with a bag (one in three)"},
       }},
      {"clutter_ramp",
       "A wide hall whose clutter density grows linearly along the walk, from sparse at the "
       "start to dense near the goal (items dropped per 1 m of hall).",
       0.1,
       {
           {"hall_length", 10.0, 16.0, "m", false, "hall length"},
           {"hall_width", 3.0, 5.0, "m", false, "hall width"},
           {"density_start", 0.0, 0.1, "1/m²", false, "items per m² at the start of the clutter"},
           {"density_end", 0.2, 0.4, "1/m²", false, "items per m² at its end"},
           {"item_size", 0.2, 0.5, "m", false, "a box's sides or a disc's diameter"},
       }},
  };
  return families;
}

// Millimetres, with -0 written as 0: every coordinate a file holds.
double Mm(double v) { return std::round(v * 1000.0) / 1000.0 + 0.0; }

// What one draw of a family builds, before it is written.
struct Draft {
  struct BoxItem {
    std::string name;
    Point centre;
    double size_x = 0.0, size_y = 0.0;
  };
  struct CircleItem {
    std::string name;
    Point centre;
    double radius = 0.0;
  };
  std::vector<std::vector<Point>> walls;
  std::vector<BoxItem> boxes;
  std::vector<CircleItem> circles;
  struct PolygonItem {
    std::string name;
    std::vector<Point> points;
  };
  std::vector<PolygonItem> polygons;
  Point start, goal;
  /// Points the route passes through in order (a person lines up with a door before it).
  std::vector<Point> via;
  bool stop = false;
  std::vector<std::string> notes;  // the parameters drawn, for the file's header
  std::vector<double> door_widths;
};

// Draws a family's declared parameters (and the placements) from one stream.
class Drawer {
 public:
  Drawer(const ScenarioFamily& family, Random* rng, Draft* draft)
      : family_(family), rng_(rng), draft_(draft) {}

  // A declared parameter; `note` records it in the file's header.
  double Param(const char* key, bool note = true) {
    const FamilyParam& p = Find(key);
    const double u = rng_->Uniform();
    double v;
    if (p.integer) {
      v = std::min(p.hi, p.lo + std::floor(u * (p.hi - p.lo + 1.0)));
    } else {
      v = std::round((p.lo + u * (p.hi - p.lo)) * 100.0) / 100.0 + 0.0;
    }
    if (note) {
      draft_->notes.push_back(std::string(key) + " " + FormatShortest(v) +
                              (*p.unit ? std::string(" ") + p.unit : std::string()));
    }
    return v;
  }
  int Count(const char* key) { return static_cast<int>(Param(key)); }
  // A placement in [lo, hi], to the millimetre.
  double Place(double lo, double hi) { return Mm(lo + rng_->Uniform() * (hi - lo)); }
  bool Coin(double p = 0.5) { return rng_->Uniform() < p; }
  double Uniform() { return rng_->Uniform(); }

 private:
  const FamilyParam& Find(const char* key) const {
    for (const FamilyParam& p : family_.params) {
      if (std::string(p.key) == key) return p;
    }
    throw std::logic_error(std::string("family ") + family_.name + " declares no " + key);
  }
  const ScenarioFamily& family_;
  Random* rng_;
  Draft* draft_;
};

double Dist2(Point a, Point b) { return Dot(a - b, a - b); }

// A closed rectangle of walls [x0, x1] × [y0, y1].
std::vector<Point> Rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}};
}

void DrawCorridor(Drawer& d, Draft* s) {
  const double w = d.Param("width"), length = d.Param("length");
  s->walls.push_back(Rectangle(-1.0, Mm(-0.5 * w), length, Mm(0.5 * w)));
  const int n = d.Count("objects");
  for (int i = 0; i < n; ++i) {
    const double side = d.Coin() ? 1.0 : -1.0;
    const double x = d.Place(2.0, length - 2.0);
    const std::string id = std::to_string(i + 1);
    if (d.Coin()) {
      const double depth = d.Param("box_depth", false), along = d.Param("box_length", false);
      s->boxes.push_back({"box" + id, {x, Mm(side * 0.5 * (w - depth))}, along, depth});
    } else {
      const double r = d.Param("pillar_radius", false);
      s->circles.push_back({"pillar" + id, {x, Mm(side * (0.5 * w - r))}, r});
    }
  }
  s->start = {0.0, 0.0};
  s->goal = {Mm(length - 1.0), 0.0};
}

void DrawDoor(Drawer& d, Draft* s, const Footprint& footprint) {
  struct Section {
    double x0, x1, width;
  };
  std::vector<Section> sections;
  const double hallway_w = d.Param("hallway_width"), hallway_l = d.Param("hallway_length");
  sections.push_back({-1.0, hallway_l, hallway_w});
  const int doors = d.Count("doors");
  for (int k = 1; k <= doors; ++k) {
    const double clearance = d.Param("door_clearance");
    const double offset = d.Param("door_offset");
    const double t = d.Param("wall_thickness");
    const double room_l = d.Param("room_length"), room_w = d.Param("room_width");
    const Section& before = sections.back();
    // Rounded up to the millimetre, so the opening is never below footprint width + clearance.
    const double door_w = std::ceil((footprint.width + clearance) * 1000.0 - 1e-6) / 1000.0;
    // The door keeps 0.1 m of wall each side in the narrower of the two spaces it joins.
    const double narrow = std::min(before.width, room_w);
    const double room_for_offset = std::max(0.0, 0.5 * narrow - 0.5 * door_w - 0.1);
    const double y = Mm(std::clamp(offset, -room_for_offset, room_for_offset));
    const double wide = std::max(before.width, room_w);
    const double wall_x = before.x1, lo = Mm(y - 0.5 * door_w), hi = Mm(lo + door_w);
    const double bottom = Mm(-0.5 * wide), top = Mm(0.5 * wide);
    const std::string id = "door" + std::to_string(k);
    // Polygons by their corners, so the opening is exactly [lo, hi] in the file.
    const double x1 = Mm(wall_x + t);
    s->polygons.push_back(
        {id + "_right", {{wall_x, bottom}, {x1, bottom}, {x1, lo}, {wall_x, lo}}});
    s->polygons.push_back({id + "_left", {{wall_x, hi}, {x1, hi}, {x1, top}, {wall_x, top}}});
    s->door_widths.push_back(Mm(hi - lo));
    // Lined up 0.8 m before the door, straight through it, 0.6 m into the room.
    s->via.push_back({Mm(wall_x - 0.8), y});
    s->via.push_back({Mm(x1 + 0.6), y});
    sections.push_back({Mm(wall_x + t), Mm(wall_x + t + room_l), room_w});
  }
  for (const Section& sec : sections) {
    const double h = Mm(0.5 * sec.width);
    s->walls.push_back({{sec.x0, h}, {sec.x1, h}});
    s->walls.push_back({{sec.x0, -h}, {sec.x1, -h}});
  }
  const double h0 = Mm(0.5 * sections.front().width), h1 = Mm(0.5 * sections.back().width);
  s->walls.push_back({{-1.0, -h0}, {-1.0, h0}});
  s->walls.push_back({{sections.back().x1, -h1}, {sections.back().x1, h1}});
  s->start = {0.0, 0.0};
  s->goal = {Mm(0.5 * (sections.back().x0 + sections.back().x1)), 0.0};
  s->stop = true;
}

void DrawTurn(Drawer& d, Draft* s) {
  const double w = d.Param("width"), xc = d.Param("first_leg"), leg2 = d.Param("second_leg");
  const bool t = d.Count("t_junction") == 1;
  const double other = d.Param("other_branch", t);
  const double sg = d.Coin() ? 1.0 : -1.0;  // +1: turn left (towards +y)
  const double h = Mm(0.5 * w), in = Mm(xc - 0.5 * w), out = Mm(xc + 0.5 * w);
  const double end = Mm(sg * leg2);
  s->notes.push_back(std::string(t ? "T junction" : "L turn") + (sg > 0 ? ", left" : ", right"));
  if (!t) {
    s->walls.push_back({{-1.0, -sg * h}, {out, -sg * h}, {out, end}});
    s->walls.push_back({{-1.0, -sg * h}, {-1.0, sg * h}, {in, sg * h}, {in, end}});
    s->walls.push_back({{in, end}, {out, end}});
  } else {
    const double far = Mm(-sg * other);
    s->walls.push_back({{-1.0, sg * h}, {in, sg * h}, {in, end}});
    s->walls.push_back({{-1.0, -sg * h}, {in, -sg * h}, {in, far}});
    s->walls.push_back({{-1.0, -h}, {-1.0, h}});
    s->walls.push_back({{in, end}, {out, end}, {out, far}, {in, far}});
  }
  s->start = {0.0, 0.0};
  s->goal = {xc, Mm(sg * (leg2 - 0.8))};
}

// Places `count` obstacles with `place` (which draws one and says whether it kept it), redrawing
// one that was refused (too near the start or the goal) a bounded number of times, then dropping
// it.
void PlaceEach(int count, const std::function<bool(int)>& place) {
  for (int i = 0; i < count; ++i) {
    for (int tries = 0; tries < 20 && !place(i); ++tries) {
    }
  }
}

bool FarFrom(const Draft& s, Point c, double extent, double keep_out) {
  const double r = keep_out + extent;
  return Dist2(c, s.start) > r * r && Dist2(c, s.goal) > r * r;
}

void DrawRoom(Drawer& d, Draft* s) {
  const double lx = d.Param("room_length"), ly = d.Param("room_width");
  s->walls.push_back(Rectangle(-0.8, -0.8, Mm(lx - 0.8), Mm(ly - 0.8)));
  s->start = {0.0, 0.0};
  s->goal = {Mm(lx - 1.6), Mm(ly - 1.6)};
  s->stop = true;
  constexpr double kKeepOut = 1.2;
  const int furniture = d.Count("furniture");
  PlaceEach(furniture, [&](int i) {
    const double a = d.Param("furniture_size", false), b = d.Param("furniture_size", false);
    const Point c = {d.Place(-0.8, lx - 0.8), d.Place(-0.8, ly - 0.8)};
    if (!FarFrom(*s, c, 0.5 * std::max(a, b) * 1.4142135623730951, kKeepOut)) return false;
    s->boxes.push_back({"furniture" + std::to_string(i + 1), c, a, b});
    return true;
  });
  const int pillars = d.Count("pillars");
  PlaceEach(pillars, [&](int i) {
    const double r = d.Param("pillar_radius", false);
    const Point c = {d.Place(-0.8 + r, lx - 0.8 - r), d.Place(-0.8 + r, ly - 0.8 - r)};
    if (!FarFrom(*s, c, r, kKeepOut)) return false;
    s->circles.push_back({"pillar" + std::to_string(i + 1), c, r});
    return true;
  });
}

void DrawOpenFloor(Drawer& d, Draft* s) {
  const double length = d.Param("floor_length"), w = d.Param("floor_width");
  s->walls.push_back(Rectangle(-1.0, Mm(-0.5 * w), Mm(length - 1.0), Mm(0.5 * w)));
  s->start = {0.0, 0.0};
  s->goal = {Mm(length - 2.0), 0.0};
  constexpr double kKeepOut = 1.2;
  PlaceEach(d.Count("people"), [&](int i) {
    const Point c = {d.Place(0.0, length - 2.0), d.Place(-0.5 * w + 0.5, 0.5 * w - 0.5)};
    const std::string name = "person" + std::to_string(i + 1);
    if (d.Coin(1.0 / 3.0)) {
      const double a = d.Param("person_box", false), b = d.Param("person_box", false);
      if (!FarFrom(*s, c, 0.5 * std::max(a, b) * 1.4142135623730951, kKeepOut)) return false;
      s->boxes.push_back({name, c, a, b});
    } else {
      const double r = d.Param("person_radius", false);
      if (!FarFrom(*s, c, r, kKeepOut)) return false;
      s->circles.push_back({name, c, r});
    }
    return true;
  });
}

void DrawClutterRamp(Drawer& d, Draft* s) {
  const double length = d.Param("hall_length"), w = d.Param("hall_width");
  const double d0 = d.Param("density_start"), d1 = d.Param("density_end");
  s->walls.push_back(Rectangle(-1.0, Mm(-0.5 * w), length, Mm(0.5 * w)));
  s->start = {0.0, 0.0};
  s->goal = {Mm(length - 1.5), 0.0};
  // One-metre bins from 1.5 m after the start to 2.5 m before the end of the hall.
  const double first = 1.5, last = length - 2.5;
  const int bins = static_cast<int>(std::floor(last - first));
  int item = 0;
  for (int b = 0; b < bins; ++b) {
    const double density = d0 + (d1 - d0) * (b + 0.5) / bins;
    // Stochastic rounding keeps the expected count exact.
    const int n = static_cast<int>(std::floor(density * w + d.Uniform()));
    for (int i = 0; i < n; ++i) {
      const double size = d.Param("item_size", false);
      const Point c = {d.Place(first + b, first + b + 1.0),
                       d.Place(-0.5 * w + 0.5 * size, 0.5 * w - 0.5 * size)};
      const std::string name = "item" + std::to_string(++item);
      if (d.Coin()) {
        s->boxes.push_back({name, c, size, size});
      } else {
        s->circles.push_back({name, c, Mm(0.5 * size)});
      }
    }
  }
}

WorldMap BuildMap(const Draft& s) {
  WorldMap map;
  for (const auto& wall : s.walls) {
    for (std::size_t i = 0; i + 1 < wall.size(); ++i) map.AddSegment(wall[i], wall[i + 1]);
  }
  for (const auto& b : s.boxes) map.AddBox(b.centre, b.size_x, b.size_y, 0.0, b.name);
  for (const auto& p : s.polygons) map.AddPolygon(p.points, p.name);
  for (const auto& c : s.circles) map.AddCircle(c.centre, c.radius, c.name);
  return map;
}

std::string P(Point p) {
  return "[" + FormatDoubleWithPoint(p.x) + ", " + FormatDoubleWithPoint(p.y) + "]";
}

// The header comment's list of drawn parameters, wrapped at 100 columns.
void WriteNotes(std::ostringstream& out, const std::vector<std::string>& notes) {
  std::string line = "# Drawn:";
  for (std::size_t i = 0; i < notes.size(); ++i) {
    const std::string item = " " + notes[i] + (i + 1 < notes.size() ? "," : ".");
    if (line.size() + item.size() > 100) {
      out << line << "\n";
      line = "#";
    }
    line += item;
  }
  out << line << "\n";
}

std::string Render(const ScenarioFamily& family, const std::string& name, std::uint64_t seed,
                   int index, int attempt, const Draft& s, const std::vector<Point>& route,
                   const std::vector<double>& radii, double margin, const FamilyOptions& o) {
  double route_length = 0.0;
  Point at = s.start;
  for (const Point& p : route) {
    route_length += Norm(p - at);
    at = p;
  }
  // Time for a slow walk (0.2 m/s) plus the start and the stop, to the next 10 s.
  const double duration = 10.0 * std::ceil((30.0 + route_length / 0.2) / 10.0);

  std::ostringstream out;
  out << "# " << name << ": scene " << index << " of the " << family.name << " family, seed "
      << seed << " (phri scenarios generate; draw " << attempt << ").\n#\n";
  out << "# Passable (docs/scenarios.md): the route, corners cut as a person walks it, keeps a "
      << FormatDoubleWithPoint(o.footprint.length) << " m x\n# "
      << FormatDoubleWithPoint(o.footprint.width) << " m footprint "
      << FormatDoubleWithPoint(margin)
      << " m clear of every obstacle. Units: metres, degrees, seconds.\n";
  WriteNotes(out, s.notes);
  out << "name: " << name << "\n";
  out << "description: generated " << family.name << " scene (seed " << seed << ", scene " << index
      << ")\n";
  out << "duration: " << FormatDoubleWithPoint(duration) << "\n";
  out << "person_start_time: 1.0\n";
  out << "start: {x: " << FormatDoubleWithPoint(s.start.x)
      << ", y: " << FormatDoubleWithPoint(s.start.y) << ", heading_deg: 0.0}\n";
  out << "goal: {x: " << FormatDoubleWithPoint(s.goal.x)
      << ", y: " << FormatDoubleWithPoint(s.goal.y) << ", radius: 0.4"
      << (s.stop ? ", stop: true" : "") << "}\n\n";
  out << "map:\n  walls:\n";
  for (const auto& wall : s.walls) {
    out << "    - [";
    for (std::size_t i = 0; i < wall.size(); ++i) out << (i ? ", " : "") << P(wall[i]);
    out << "]\n";
  }
  if (!s.boxes.empty()) {
    out << "  boxes:\n";
    for (const auto& b : s.boxes) {
      out << "    - {name: " << b.name << ", center: " << P(b.centre) << ", size: ["
          << FormatDoubleWithPoint(b.size_x) << ", " << FormatDoubleWithPoint(b.size_y) << "]}\n";
    }
  }
  if (!s.polygons.empty()) {
    out << "  polygons:\n";
    for (const auto& p : s.polygons) {
      out << "    - {name: " << p.name << ", points: [";
      for (std::size_t i = 0; i < p.points.size(); ++i) out << (i ? ", " : "") << P(p.points[i]);
      out << "]}\n";
    }
  }
  if (!s.circles.empty()) {
    out << "  circles:\n";
    for (const auto& c : s.circles) {
      out << "    - {name: " << c.name << ", center: " << P(c.centre)
          << ", radius: " << FormatDoubleWithPoint(c.radius) << "}\n";
    }
  }
  const Footprint standard;
  if (o.footprint.length != standard.length || o.footprint.width != standard.width ||
      o.footprint.offset != standard.offset) {
    out << "\nrobot:\n  footprint: {length: " << FormatDoubleWithPoint(o.footprint.length)
        << ", width: " << FormatDoubleWithPoint(o.footprint.width)
        << ", offset: " << FormatDoubleWithPoint(o.footprint.offset) << "}\n";
  }
  out << "\nroute:\n";
  for (std::size_t k = 0; k < route.size(); ++k) {
    if (radii[k] > 0.0) {
      out << "  - {point: " << P(route[k]) << ", radius: " << FormatDoubleWithPoint(radii[k])
          << "}\n";
    } else {
      out << "  - " << P(route[k]) << "\n";
    }
  }
  out << "\nsensors:\n  laser_noise_std: 0.01\n";
  return out.str();
}

}  // namespace

const std::vector<ScenarioFamily>& ScenarioFamilies() { return Families(); }

std::vector<std::string> ScenarioFamilyNames() {
  std::vector<std::string> names;
  for (const ScenarioFamily& f : Families()) names.emplace_back(f.name);
  return names;
}

const ScenarioFamily* FindScenarioFamily(const std::string& name) {
  for (const ScenarioFamily& f : Families()) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

Footprint FamilyOptions::DefaultFamilyFootprint() {
  const ControllerConfig config = PaperPreset();
  Footprint fp;
  fp.length = config.monitor.footprint_length;
  fp.width = config.monitor.footprint_width;
  fp.offset = config.monitor.footprint_offset;
  return fp;
}

bool FamilyOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  std::string sub;
  if (!footprint.IsValid(&sub)) return fail(sub);
  if (margin && !(*margin >= 0.0 && *margin < 1.0)) return fail("margin must be in [0, 1) m");
  if (!(comfort >= 0.0 && comfort < 2.0)) return fail("comfort must be in [0, 2) m");
  if (!(cell >= 0.005 && cell <= 0.2)) return fail("cell must be in [0.005, 0.2] m");
  if (max_attempts < 1) return fail("max_attempts must be >= 1");
  return true;
}

std::vector<Point> PlanGridPath(const WorldMap& map, Point start, Point goal, double inflation,
                                double cell, double prefer) {
  const Box& b = map.bounds();
  if (!(b.lo.x <= b.hi.x)) return {};
  const int nx = static_cast<int>(std::floor((b.hi.x - b.lo.x) / cell)) + 1;
  const int ny = static_cast<int>(std::floor((b.hi.y - b.lo.y) / cell)) + 1;
  auto centre = [&](int i, int j) { return Point{Mm(b.lo.x + i * cell), Mm(b.lo.y + j * cell)}; };
  std::vector<char> passable(static_cast<std::size_t>(nx) * ny);
  // Step cost factor: 1 with `prefer` to spare beyond the inflation, up to 2 at the limit.
  std::vector<double> weight(passable.size(), 1.0);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      OrientedRect point;
      point.centre = centre(i, j);
      point.half_length = point.half_width = 0.0;
      const double clearance = map.Distance(point);
      passable[j * nx + i] = clearance >= inflation;
      if (prefer > 0.0 && clearance < inflation + prefer) {
        weight[j * nx + i] = 1.0 + (inflation + prefer - clearance) / prefer;
      }
    }
  }
  auto cell_of = [&](Point p, int* index) {
    const long i = std::lround((p.x - b.lo.x) / cell), j = std::lround((p.y - b.lo.y) / cell);
    if (i < 0 || j < 0 || i >= nx || j >= ny) return false;
    *index = static_cast<int>(j * nx + i);
    return static_cast<bool>(passable[*index]);
  };
  int from, to;
  if (!cell_of(start, &from) || !cell_of(goal, &to)) return {};

  // A* with the octile heuristic; ties broken by cell index, so the path is the same everywhere.
  constexpr double kDiagonal = 1.4142135623730951;
  const int gx = to % nx, gy = to / nx;
  auto heuristic = [&](int k) {
    const int dx = std::abs(k % nx - gx), dy = std::abs(k / nx - gy);
    return (std::max(dx, dy) - std::min(dx, dy)) + kDiagonal * std::min(dx, dy);
  };
  std::vector<double> cost(passable.size(), std::numeric_limits<double>::infinity());
  std::vector<int> parent(passable.size(), -1);
  std::vector<char> done(passable.size(), 0);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  cost[from] = 0.0;
  open.push({heuristic(from), from});
  while (!open.empty()) {
    const int k = open.top().second;
    open.pop();
    if (done[k]) continue;
    done[k] = 1;
    if (k == to) break;
    const int i = k % nx, j = k / nx;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (!di && !dj) continue;
        const int ni = i + di, nj = j + dj;
        if (ni < 0 || nj < 0 || ni >= nx || nj >= ny || !passable[nj * nx + ni]) continue;
        // No squeezing diagonally between two occupied cells.
        if (di && dj && (!passable[j * nx + ni] || !passable[nj * nx + i])) continue;
        const int n = nj * nx + ni;
        const double c = cost[k] + (di && dj ? kDiagonal : 1.0) * weight[n];
        if (c < cost[n]) {
          cost[n] = c;
          parent[n] = k;
          open.push({c + heuristic(n), n});
        }
      }
    }
  }
  if (!done[to]) return {};
  std::vector<Point> path = {goal};
  for (int k = parent[to]; k != -1 && k != from; k = parent[k]) {
    path.push_back(centre(k % nx, k / nx));
  }
  path.push_back(start);
  std::reverse(path.begin(), path.end());
  return path;
}

double SweptFootprintClearance(const WorldMap& map, const Footprint& footprint, Point a, Point b) {
  const Point d = b - a;
  const double len = Norm(d);
  const Point dir = len > 0.0 ? (1.0 / len) * d : Point{1.0, 0.0};
  OrientedRect swept;
  swept.centre = 0.5 * (a + b) + footprint.offset * dir;
  swept.heading = std::atan2(dir.y, dir.x);
  swept.half_length = 0.5 * len + 0.5 * footprint.length;
  swept.half_width = 0.5 * footprint.width;
  return map.Distance(swept);
}

std::vector<Point> ShortcutPath(const WorldMap& map, const Footprint& footprint, double margin,
                                const std::vector<Point>& path, double comfort) {
  // The farthest point after i that the footprint reaches straight with `clearance` to spare.
  auto farthest = [&](std::size_t i, std::size_t n, double clearance) {
    std::size_t j = n;
    while (j > i && !(SweptFootprintClearance(map, footprint, path[i], path[j]) >= clearance)) {
      --j;
    }
    return j;
  };
  std::vector<Point> route;
  std::size_t i = 0;
  const std::size_t n = path.empty() ? 0 : path.size() - 1;
  while (i < n) {
    std::size_t j = comfort > 0.0 ? farthest(i, n, margin + comfort) : i;
    if (j == i) j = farthest(i, n, margin);  // a tight spot: down to the margin
    if (j == i) return {};
    route.push_back(path[j]);
    i = j;
  }
  return route;
}

std::vector<double> WaypointRadii(const WorldMap& map, const Footprint& footprint, double margin,
                                  Point start, const std::vector<Point>& route,
                                  double person_radius) {
  std::vector<double> radii(route.size(), 0.0);
  for (std::size_t k = 0; k + 1 < route.size(); ++k) {
    const Point from = k == 0 ? start : route[k - 1];
    const Point in = route[k] - from;
    const double len = Norm(in);
    // Where the person turns when the waypoint counts as reached within `radius`.
    auto cut_keeps_margin = [&](double radius) {
      const Point turn = radius >= len ? from : route[k] - (radius / len) * in;
      return SweptFootprintClearance(map, footprint, turn, route[k + 1]) >= margin;
    };
    if (cut_keeps_margin(person_radius)) continue;
    for (double radius : {0.45, 0.3, 0.2}) {
      if (radius < person_radius && cut_keeps_margin(radius)) {
        radii[k] = radius;
        break;
      }
    }
    // A smaller radius is not walked: the simulated person slows down so near a waypoint that it
    // may stop short of it.
    if (radii[k] == 0.0) return {};
  }
  return radii;
}

GeneratedScenario GenerateFamilyScenario(const std::string& family_name, std::uint64_t seed,
                                         int index, const FamilyOptions& options) {
  const ScenarioFamily* family = FindScenarioFamily(family_name);
  if (!family) {
    std::string known;
    for (const std::string& n : ScenarioFamilyNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scenario family '" + family_name + "' (known: " + known +
                                ")");
  }
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("scenario family options: " + error);
  if (index < 0) throw std::invalid_argument("scene index must be >= 0");

  const std::string file_name = FamilySceneFileName(family_name, index);
  const std::string name = file_name.substr(0, file_name.size() - 5);
  Random rng(seed, static_cast<std::uint64_t>(index));
  // The slack of one cell keeps grid paths off the exact inflation limit, where the swept
  // footprint check would be decided by rounding.
  const double margin = options.margin ? *options.margin : family->margin;
  const double inflation = 0.5 * options.footprint.width + margin + options.cell;
  for (int attempt = 1; attempt <= options.max_attempts; ++attempt) {
    Draft draft;
    Drawer draw(*family, &rng, &draft);
    const std::string f = family->name;
    if (f == "corridor") DrawCorridor(draw, &draft);
    if (f == "door") DrawDoor(draw, &draft, options.footprint);
    if (f == "turn") DrawTurn(draw, &draft);
    if (f == "room") DrawRoom(draw, &draft);
    if (f == "open_floor") DrawOpenFloor(draw, &draft);
    if (f == "clutter_ramp") DrawClutterRamp(draw, &draft);

    const WorldMap map = BuildMap(draft);
    // Leg by leg through the via points, each leg planned and shortened on its own.
    std::vector<Point> stops = draft.via;
    stops.push_back(draft.goal);
    std::vector<Point> route;
    Point from = draft.start;
    bool passable = true;
    for (const Point& to : stops) {
      const std::vector<Point> path =
          PlanGridPath(map, from, to, inflation, options.cell, options.comfort);
      const std::vector<Point> leg =
          path.empty() ? path : ShortcutPath(map, options.footprint, margin, path, options.comfort);
      if (leg.empty()) {
        passable = false;
        break;
      }
      route.insert(route.end(), leg.begin(), leg.end());
      from = to;
    }
    if (!passable) continue;

    GeneratedScenario out;
    out.file_name = file_name;
    const std::vector<double> radii =
        WaypointRadii(map, options.footprint, margin, draft.start, route);
    if (radii.empty()) continue;
    out.yaml = Render(*family, name, seed, index, attempt, draft, route, radii, margin, options);
    out.scenario = ParseScenarioYaml(out.yaml, out.file_name);
    out.attempts = attempt;
    out.door_widths = draft.door_widths;
    out.margin = margin;
    return out;
  }
  throw std::runtime_error("scenario family " + family_name + ": no passable scene for seed " +
                           std::to_string(seed) + ", scene " + std::to_string(index) + " in " +
                           std::to_string(options.max_attempts) + " draws (footprint width " +
                           FormatShortest(options.footprint.width) + " m, margin " +
                           FormatShortest(margin) + " m)");
}

std::string FamilySceneFileName(const std::string& family, int index) {
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "%03d", index);
  return family + "_" + suffix + ".yaml";
}

std::string ScenarioFamiliesMarkdown() {
  std::ostringstream out;
  for (const ScenarioFamily& f : Families()) {
    out << "### `" << f.name << "`\n\n"
        << f.description << " Route margin " << FormatShortest(f.margin) << " m.\n\n";
    out << "| parameter | range | unit | what |\n|---|---|---|---|\n";
    for (const FamilyParam& p : f.params) {
      out << "| `" << p.key << "` | " << FormatShortest(p.lo) << " – " << FormatShortest(p.hi)
          << (p.integer ? " (integer)" : "") << " | " << (*p.unit ? p.unit : "–") << " | "
          << p.description << " |\n";
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace phri
