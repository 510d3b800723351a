#include "phri/sim/operator_profile.h"

#include <cmath>

#include "phri/sim/yaml_reader.h"

namespace phri::sim {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

OperatorProfile FromYaml(const YamlField& root) {
  root.CheckKeys({"name", "description", "preferred_speed", "acceleration_time", "speed_gain",
                  "feedforward", "push_strength", "pull_strength", "reaction_time", "heading_gain",
                  "max_bar_angle_deg", "waypoint_radius", "patience", "step_back_after",
                  "step_back_distance", "step_back_speed", "force_noise_std",
                  "bar_angle_noise_std_deg"});
  OperatorProfile p;
  p.source = root.source();
  p.name = root.Child("name").String();
  if (auto v = root.Optional("description")) p.description = v->String();
  auto read = [&](const char* key, double* value, double lo, double hi, bool lo_open,
                  double scale = 1.0) {
    if (auto v = root.Optional(key)) *value = v->NumberIn(lo, hi, lo_open) * scale;
  };
  read("preferred_speed", &p.preferred_speed, 0.0, 5.0, true);
  read("acceleration_time", &p.acceleration_time, 0.0, 60.0, true);
  read("speed_gain", &p.speed_gain, 0.0, 1e5, false);
  read("feedforward", &p.feedforward, 0.0, 1e5, false);
  read("push_strength", &p.push_strength, 0.0, 1e4, true);
  read("pull_strength", &p.pull_strength, 0.0, 1e4, false);
  read("reaction_time", &p.reaction_time, 0.0, 10.0, true);
  read("heading_gain", &p.heading_gain, 0.0, 100.0, false);
  read("max_bar_angle_deg", &p.max_bar_angle, 0.0, 90.0, true, kDegToRad);
  read("waypoint_radius", &p.waypoint_radius, 0.0, 100.0, true);
  read("patience", &p.patience, 0.0, 1e6, false);
  read("step_back_after", &p.step_back_after, 0.0, 1e6, false);
  read("step_back_distance", &p.step_back_distance, 0.0, 10.0, false);
  read("step_back_speed", &p.step_back_speed, 0.0, 2.0, false);
  read("force_noise_std", &p.force_noise_std, 0.0, 100.0, false);
  read("bar_angle_noise_std_deg", &p.bar_angle_noise_std, 0.0, 90.0, false, kDegToRad);
  std::string error;
  if (!p.IsValid(&error)) throw LoadError(p.source + ": " + error);
  return p;
}

}  // namespace

bool OperatorProfile::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "operator profile '" + name + "': " + m;
    return false;
  };
  auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
  auto non_negative = [](double x) { return x >= 0.0 && std::isfinite(x); };
  if (!positive(preferred_speed)) return fail("preferred_speed must be > 0");
  if (!positive(acceleration_time)) return fail("acceleration_time must be > 0");
  if (!non_negative(speed_gain)) return fail("speed_gain must be >= 0");
  if (!non_negative(feedforward)) return fail("feedforward must be >= 0");
  if (!(speed_gain + feedforward > 0.0)) return fail("speed_gain + feedforward must be > 0");
  if (!positive(push_strength)) return fail("push_strength must be > 0");
  if (!non_negative(pull_strength)) return fail("pull_strength must be >= 0");
  if (!positive(reaction_time)) return fail("reaction_time must be > 0 (it is a lag)");
  if (!non_negative(heading_gain)) return fail("heading_gain must be >= 0");
  if (!positive(max_bar_angle) || max_bar_angle > 1.5707963267948966) {
    return fail("max_bar_angle must be in (0, 90°]");
  }
  if (!positive(waypoint_radius)) return fail("waypoint_radius must be > 0");
  if (!non_negative(patience)) return fail("patience must be >= 0");
  if (!non_negative(step_back_after)) return fail("step_back_after must be >= 0");
  if (!non_negative(step_back_distance)) return fail("step_back_distance must be >= 0");
  if (!non_negative(step_back_speed)) return fail("step_back_speed must be >= 0");
  if (!non_negative(force_noise_std)) return fail("force_noise_std must be >= 0");
  if (!non_negative(bar_angle_noise_std)) return fail("bar_angle_noise_std must be >= 0");
  return true;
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
