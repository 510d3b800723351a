#include "phri/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "phri/sim/yaml_reader.h"
#include "phri/util/number_format.h"

namespace phri {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::string Range(const NumberBounds& b) {
  return (b.lo_open ? "(" : "[") + FormatShortest(b.lo) + ", " + FormatShortest(b.hi) + "]";
}

std::string OptionalName(const YamlField& item) {
  const auto name = item.Optional("name");
  return name ? name->String() : std::string();
}

// Adds one primitive, turning WorldMap's std::invalid_argument into a ScenarioLoadError at the
// item.
template <class Add>
void AddPrimitive(const YamlField& item, Add&& add) {
  try {
    add();
  } catch (const std::invalid_argument& e) {
    item.Fail(std::string("a valid primitive (") + e.what() + ")");
  }
}

void ReadMap(const YamlField& map, WorldMap* out) {
  map.CheckKeys({"walls", "segments", "boxes", "polygons", "circles"});
  if (auto walls = map.Optional("walls")) {
    // Each wall is a polyline [[x, y], [x, y], ...]: consecutive points joined by segments.
    for (const YamlField& wall : walls->Sequence()) {
      const std::vector<YamlField> points = wall.Sequence();
      if (points.size() < 2) wall.Fail("a polyline of at least 2 points");
      for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        const Point a = points[i].Point(), b = points[i + 1].Point();
        AddPrimitive(points[i + 1], [&] { out->AddSegment(a, b); });
      }
    }
  }
  if (auto segments = map.Optional("segments")) {
    for (const YamlField& item : segments->Sequence()) {
      item.CheckKeys({"name", "from", "to"});
      const Point a = item.Child("from").Point(), b = item.Child("to").Point();
      AddPrimitive(item, [&] { out->AddSegment(a, b, OptionalName(item)); });
    }
  }
  if (auto boxes = map.Optional("boxes")) {
    for (const YamlField& item : boxes->Sequence()) {
      item.CheckKeys({"name", "center", "size", "angle_deg"});
      const Point c = item.Child("center").Point();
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
      std::vector<Point> points;
      for (const YamlField& p : item.Child("points").Sequence()) points.push_back(p.Point());
      if (points.size() < 3) item.Child("points").Fail("at least 3 points");
      AddPrimitive(item, [&] { out->AddPolygon(points, OptionalName(item)); });
    }
  }
  if (auto circles = map.Optional("circles")) {
    for (const YamlField& item : circles->Sequence()) {
      item.CheckKeys({"name", "center", "radius"});
      const Point c = item.Child("center").Point();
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
  std::string problem;
  VisitScenarioFields(*this, [&](const char* key, const auto& field, const NumberBounds& b,
                                 double scale, bool, const char* unit, const char*) {
    if constexpr (!std::is_same_v<std::decay_t<decltype(field)>, bool>) {
      const double v = field / scale;
      const bool inside = std::isfinite(v) && (b.lo_open ? v > b.lo : v >= b.lo) && v <= b.hi;
      if (problem.empty() && !inside) {
        problem = std::string(key) + " = " + FormatShortest(v) +
                  (b.bounded() ? " is out of bounds " + Range(b) + " " + unit : " is not finite");
      }
    }
  });
  if (!problem.empty()) return fail(problem);
  std::string sub;
  if (!footprint.IsValid(&sub)) return fail(sub);
  if (plant_params && !plant_params->IsValid(&sub)) return fail("robot.phi: " + sub);
  return true;
}

namespace {

// The section of `root` a dotted key lies in (nullopt when the file has no such section) and
// the key's last part.
std::optional<YamlField> SectionOf(const YamlField& root, const std::string& key,
                                   std::string* leaf) {
  std::optional<YamlField> section = root;
  std::size_t start = 0;
  for (auto dot = key.find('.'); dot != std::string::npos; dot = key.find('.', start)) {
    section = section->Optional(key.substr(start, dot - start));
    if (!section) return std::nullopt;
    start = dot + 1;
  }
  *leaf = key.substr(start);
  return section;
}

// The declared keys directly inside the section `prefix` ("" for the top), in declaration
// order, then `extra`; a key of a subsection gives the subsection's name once.
template <class Declaration>
std::vector<std::string> KeysIn(Declaration&& declaration, const std::string& prefix,
                                std::initializer_list<const char*> extra) {
  std::vector<std::string> keys;
  declaration([&](const char* key, auto&&...) {
    const std::string k(key);
    if (!prefix.empty() && k.rfind(prefix + ".", 0) != 0) return;
    const std::string rest = prefix.empty() ? k : k.substr(prefix.size() + 1);
    const std::string name = rest.substr(0, rest.find('.'));
    if (std::find(keys.begin(), keys.end(), name) == keys.end()) keys.push_back(name);
  });
  keys.insert(keys.end(), extra.begin(), extra.end());
  return keys;
}

// Reads the declared keys found in the file (a required one must be there when its section is).
template <class Declaration>
void ReadDeclared(const YamlField& root, Declaration&& declaration) {
  declaration([&](const char* key, auto& field, const NumberBounds& b, double scale, bool required,
                  const char*, const char*) {
    std::string leaf;
    const std::optional<YamlField> section = SectionOf(root, key, &leaf);
    if (!section) return;
    const std::optional<YamlField> value =
        required ? std::optional<YamlField>(section->Child(leaf)) : section->Optional(leaf);
    if (!value) return;
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, bool>) {
      field = value->Bool();
    } else {
      field = (b.bounded() ? value->NumberIn(b.lo, b.hi, b.lo_open) : value->Number()) * scale;
    }
  });
}

}  // namespace

static Scenario FromYaml(const YamlField& root) {
  const std::string& source = root.source();
  Scenario s;
  const auto fields = [&](auto&& visit) { VisitScenarioFields(s, visit); };
  root.CheckKeys(KeysIn(fields, "", {"name", "description", "map", "route"}));
  s.source = source;
  s.name = root.Child("name").String();
  if (auto d = root.Optional("description")) s.description = d->String();
  root.Child("start").CheckKeys(KeysIn(fields, "start", {}));
  if (auto goal = root.Optional("goal")) goal->CheckKeys(KeysIn(fields, "goal", {}));
  if (auto robot = root.Optional("robot")) {
    robot->CheckKeys(KeysIn(fields, "robot", {"phi"}));
    if (auto fp = robot->Optional("footprint"))
      fp->CheckKeys(KeysIn(fields, "robot.footprint", {}));
  }
  if (auto sensors = root.Optional("sensors")) sensors->CheckKeys(KeysIn(fields, "sensors", {}));
  ReadDeclared(root, fields);

  const YamlField route = root.Child("route");
  for (const YamlField& item : route.Sequence()) {
    Waypoint w;
    if (item.IsMap()) {
      const auto waypoint = [&](auto&& visit) { VisitWaypointFields(w, visit); };
      item.CheckKeys(KeysIn(waypoint, "", {"point"}));
      w.point = item.Child("point").Point();
      ReadDeclared(item, waypoint);
    } else {
      w.point = item.Point();
    }
    s.route.push_back(w);
  }
  if (s.route.empty()) route.Fail("at least one waypoint");
  if (!root.Has("goal")) s.goal.centre = s.route.back().point;  // default: the last waypoint

  if (auto map = root.Optional("map")) ReadMap(*map, &s.map);

  if (auto robot = root.Optional("robot")) {
    if (auto phi = robot->Optional("phi")) {
      const std::vector<double> values = phi->Numbers(RobotParams::kSize);
      RobotParams p;
      for (int i = 0; i < RobotParams::kSize; ++i) p.phi[i] = values[i];
      std::string error;
      if (!p.IsValid(&error)) phi->Fail("valid robot parameters φ1..φ6 (" + error + ")");
      s.plant_params = p;
    }
  }

  std::string error;
  if (!s.IsValid(&error)) throw ScenarioLoadError(source + ": " + error);
  return s;
}

Scenario ParseScenarioYaml(const std::string& text, const std::string& source) {
  return FromYaml(YamlField::Parse(text, source));
}

Scenario LoadScenario(const std::string& path) { return FromYaml(YamlField::Load(path)); }

}  // namespace phri
