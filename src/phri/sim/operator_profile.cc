#include "phri/sim/operator_profile.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "phri/sim/yaml_reader.h"
#include "phri/util/number_format.h"

namespace phri::sim {

namespace {

std::string Bounds(double lo, double hi, bool lo_open) {
  return (lo_open ? "(" : "[") + FormatShortest(lo) + ", " + FormatShortest(hi) + "]";
}

OperatorProfile FromYaml(const YamlField& root) {
  std::vector<std::string> keys = {"name", "description"};
  OperatorProfile p;
  VisitOperatorFields(p, [&](const char* key, auto&&...) { keys.push_back(key); });
  root.CheckKeys(keys);
  p.source = root.source();
  p.name = root.Child("name").String();
  if (auto v = root.Optional("description")) p.description = v->String();
  VisitOperatorFields(p, [&](const char* key, double& field, double, double lo, double hi,
                             bool lo_open, double scale, const char*, const char*) {
    if (auto v = root.Optional(key)) field = v->NumberIn(lo, hi, lo_open) * scale;
  });
  std::string error;
  if (!p.IsValid(&error)) throw LoadError(p.source + ": " + error);
  return p;
}

}  // namespace

bool OperatorProfile::IsValid(std::string* error) const {
  std::string problem;
  VisitOperatorFields(*this, [&](const char* key, const double& field, double, double lo, double hi,
                                 bool lo_open, double scale, const char* unit, const char*) {
    const bool inside = std::isfinite(field) &&
                        (lo_open ? field > lo * scale : field >= lo * scale) && field <= hi * scale;
    if (problem.empty() && !inside) {
      problem = std::string(key) + " = " + FormatShortest(field / scale) + " is out of bounds " +
                Bounds(lo, hi, lo_open) + " " + unit;
    }
  });
  if (problem.empty() && !(speed_gain + feedforward > 0.0)) {
    problem = "speed_gain + feedforward must be > 0";
  }
  if (problem.empty()) return true;
  if (error) *error = "operator profile '" + name + "': " + problem;
  return false;
}

std::string OperatorProfileToYaml(const OperatorProfile& p, const std::string& header) {
  std::string out;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) out += "# " + line + "\n";
  out += "name: " + p.name + "\n";
  out += "description: \"" + p.description + "\"\n";
  VisitOperatorFields(p, [&](const char* key, const double& field, double, double, double, bool,
                             double scale, const char* unit, const char*) {
    out += std::string(key) + ": " + FormatShortest(field / scale);
    if (std::string(unit) != "1") out += "  # [" + std::string(unit) + "]";
    out += "\n";
  });
  return out;
}

OperatorFieldBounds DeclaredOperatorBounds(std::string_view key) {
  OperatorProfile p;
  std::optional<OperatorFieldBounds> found;
  VisitOperatorFields(p, [&](const char* name, double&, double, double lo, double hi, bool lo_open,
                             double scale, const char*, const char*) {
    if (key == name) found = OperatorFieldBounds{lo * scale, hi * scale, lo_open};
  });
  if (!found) {
    throw std::invalid_argument("operator profile: no declared field '" + std::string(key) + "'");
  }
  return *found;
}

OperatorProfile HealthyOperator() {
  OperatorProfile p;
  p.name = "healthy";
  p.description = "built-in healthy adult (share/operators/healthy.yaml)";
  return p;
}

OperatorProfile ParseOperatorProfileYaml(const std::string& text, const std::string& source) {
  return FromYaml(YamlField::Parse(text, source));
}

OperatorProfile LoadOperatorProfile(const std::string& path) {
  return FromYaml(YamlField::Load(path));
}

}  // namespace phri::sim
