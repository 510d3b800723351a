#include "phri/sim/scenario.h"

#include <cmath>
#include <stdexcept>

#include "phri/sim/yaml_reader.h"

namespace phri::sim {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::string OptionalName(const YamlField& item) {
  const auto name = item.Optional("name");
  return name ? name->String() : std::string();
}

// Adds one primitive, turning WorldMap's std::invalid_argument into a LoadError at the item.
template <class Add>
void AddPrimitive(const YamlField& item, Add&& add) {
  try {
    add();
  } catch (const std::invalid_argument& e) {
    item.Fail(std::string("a valid primitive (") + e.what() + ")");
  }
}

void ReadMap(const YamlField& map, world::WorldMap* out) {
  map.CheckKeys({"walls", "segments", "boxes", "polygons", "circles"});
  if (auto walls = map.Optional("walls")) {
    // Each wall is a polyline [[x, y], [x, y], ...]: consecutive points joined by segments.
    for (const YamlField& wall : walls->Sequence()) {
      const std::vector<YamlField> points = wall.Sequence();
      if (points.size() < 2) wall.Fail("a polyline of at least 2 points");
      for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        const world::Point a = points[i].Point(), b = points[i + 1].Point();
        AddPrimitive(points[i + 1], [&] { out->AddSegment(a, b); });
      }
    }
  }
  if (auto segments = map.Optional("segments")) {
    for (const YamlField& item : segments->Sequence()) {
      item.CheckKeys({"name", "from", "to"});
      const world::Point a = item.Child("from").Point(), b = item.Child("to").Point();
      AddPrimitive(item, [&] { out->AddSegment(a, b, OptionalName(item)); });
    }
  }
  if (auto boxes = map.Optional("boxes")) {
    for (const YamlField& item : boxes->Sequence()) {
      item.CheckKeys({"name", "center", "size", "angle_deg"});
      const world::Point c = item.Child("center").Point();
      const std::vector<double> size = item.Child("size").Numbers(2);
      const auto angle = item.Optional("angle_deg");
      const double a = angle ? angle->Number() * kDegToRad : 0.0;
      if (!(size[0] > 0.0) || !(size[1] > 0.0)) item.Child("size").Fail("two sizes > 0 [m]");
      AddPrimitive(item, [&] { out->AddBox(c, size[0], size[1], a, OptionalName(item)); });
    }
  }
  if (auto polygons = map.Optional("polygons")) {
    for (const YamlField& item : polygons->Sequence()) {
      item.CheckKeys({"name", "points"});
      std::vector<world::Point> points;
      for (const YamlField& p : item.Child("points").Sequence()) points.push_back(p.Point());
      if (points.size() < 3) item.Child("points").Fail("at least 3 points");
      AddPrimitive(item, [&] { out->AddPolygon(points, OptionalName(item)); });
    }
  }
  if (auto circles = map.Optional("circles")) {
    for (const YamlField& item : circles->Sequence()) {
      item.CheckKeys({"name", "center", "radius"});
      const world::Point c = item.Child("center").Point();
      const double r = item.Child("radius").NumberIn(0.0, 1e3, true);
      AddPrimitive(item, [&] { out->AddCircle(c, r, OptionalName(item)); });
    }
  }
}

}  // namespace

bool Scenario::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "scenario '" + name + "': " + m;
    return false;
  };
  if (route.empty()) return fail("the route needs at least one waypoint");
  if (!(duration > 0.0) || !std::isfinite(duration)) return fail("duration must be > 0");
  if (!(person_start_time >= 0.0) || !std::isfinite(person_start_time)) {
    return fail("person_start_time must be >= 0");
  }
  if (!(goal.radius > 0.0) || !std::isfinite(goal.radius)) return fail("goal radius must be > 0");
  if (!(goal.stop_speed > 0.0) || !std::isfinite(goal.stop_speed)) {
    return fail("goal stop_speed must be > 0");
  }
  if (!std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(start.psi)) {
    return fail("start pose must be finite");
  }
  std::string sub;
  if (!footprint.IsValid(&sub)) return fail(sub);
  if (plant_params && !plant_params->IsValid(&sub)) return fail("robot.phi: " + sub);
  if (!(laser_noise_std >= 0.0) || !std::isfinite(laser_noise_std)) {
    return fail("laser_noise_std must be >= 0");
  }
  return true;
}

static Scenario FromYaml(const YamlField& root) {
  const std::string& source = root.source();
  root.CheckKeys({"name", "description", "duration", "start", "goal", "person_start_time", "map",
                  "route", "robot", "sensors"});
  Scenario s;
  s.source = source;
  s.name = root.Child("name").String();
  if (auto d = root.Optional("description")) s.description = d->String();
  s.duration = root.Child("duration").NumberIn(0.0, 1e6, true);
  if (auto t = root.Optional("person_start_time")) s.person_start_time = t->NumberIn(0.0, 1e6);

  const YamlField start = root.Child("start");
  start.CheckKeys({"x", "y", "heading_deg"});
  s.start.x = start.Child("x").Number();
  s.start.y = start.Child("y").Number();
  if (auto h = start.Optional("heading_deg")) s.start.psi = h->Number() * kDegToRad;

  const YamlField route = root.Child("route");
  for (const YamlField& item : route.Sequence()) {
    Waypoint w;
    if (item.IsMap()) {
      item.CheckKeys({"point", "steer_into", "radius"});
      w.point = item.Child("point").Point();
      if (auto steer = item.Optional("steer_into")) w.steer_into = steer->Bool();
      if (auto r = item.Optional("radius")) w.radius = r->NumberIn(0.0, 100.0, true);
    } else {
      w.point = item.Point();
    }
    s.route.push_back(w);
  }
  if (s.route.empty()) route.Fail("at least one waypoint");

  if (auto goal = root.Optional("goal")) {
    goal->CheckKeys({"x", "y", "radius", "stop", "stop_speed"});
    s.goal.centre = {goal->Child("x").Number(), goal->Child("y").Number()};
    if (auto r = goal->Optional("radius")) s.goal.radius = r->NumberIn(0.0, 1e3, true);
    if (auto v = goal->Optional("stop")) s.goal.stop = v->Bool();
    if (auto v = goal->Optional("stop_speed")) s.goal.stop_speed = v->NumberIn(0.0, 10.0, true);
  } else {
    s.goal.centre = s.route.back().point;  // default: around the last waypoint
  }

  if (auto map = root.Optional("map")) ReadMap(*map, &s.map);

  if (auto robot = root.Optional("robot")) {
    robot->CheckKeys({"phi", "footprint"});
    if (auto phi = robot->Optional("phi")) {
      const std::vector<double> values = phi->Numbers(RobotParams::kSize);
      RobotParams p;
      for (int i = 0; i < RobotParams::kSize; ++i) p.phi[i] = values[i];
      std::string error;
      if (!p.IsValid(&error)) phi->Fail("valid robot parameters φ1..φ6 (" + error + ")");
      s.plant_params = p;
    }
    if (auto fp = robot->Optional("footprint")) {
      fp->CheckKeys({"length", "width", "offset"});
      if (auto v = fp->Optional("length")) s.footprint.length = v->NumberIn(0.0, 100.0, true);
      if (auto v = fp->Optional("width")) s.footprint.width = v->NumberIn(0.0, 100.0, true);
      if (auto v = fp->Optional("offset")) s.footprint.offset = v->Number();
    }
  }
  if (auto sensors = root.Optional("sensors")) {
    sensors->CheckKeys({"laser_noise_std"});
    if (auto v = sensors->Optional("laser_noise_std")) s.laser_noise_std = v->NumberIn(0.0, 10.0);
  }

  std::string error;
  if (!s.IsValid(&error)) throw LoadError(source + ": " + error);
  return s;
}

Scenario ParseScenarioYaml(const std::string& text, const std::string& source) {
  return FromYaml(YamlField::Parse(text, source));
}

Scenario LoadScenario(const std::string& path) { return FromYaml(YamlField::Load(path)); }

}  // namespace phri::sim
