#include "phri/config/controller_config.h"

#include <array>
#include <cmath>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "phri/util/number_format.h"

namespace phri {
namespace {

std::string UnitSuffix(const char* unit) {
  const std::string u(unit);
  return u.empty() || u == "-" ? std::string() : " (" + u + ")";
}

template <class T>
std::string BoundsText(T min, T max, const char* unit) {
  // Built by appending: GCC 12 gives a false -Wrestrict on "literal" + std::string&&.
  std::string text = "[";
  text += FormatShortest(static_cast<double>(min));
  text += ", ";
  text += FormatShortest(static_cast<double>(max));
  text += "]";
  text += UnitSuffix(unit);
  return text;
}

void CheckScalar(const std::string& key, double value, double min, double max, const char* unit,
                 std::vector<ConfigProblem>* problems) {
  if (!std::isfinite(value)) {
    problems->push_back({key, key + " = " + FormatShortest(value) +
                                  " is not a finite number; bounds " + BoundsText(min, max, unit)});
  } else if (value < min || value > max) {
    problems->push_back({key, key + " = " + FormatShortest(value) + " is out of bounds " +
                                  BoundsText(min, max, unit)});
  }
}

// Jury test on the error dynamics of the α-β-γ filter (see FindConfigProblems): returns "" when
// stable, else the first condition that fails.
std::string AbgStabilityViolation(const AbgGains& g) {
  if (!(g.alpha > 0.0 && g.alpha < 2.0)) return "0 < alpha < 2";
  if (!(g.beta > 0.0 && g.beta < 4.0 - 2.0 * g.alpha)) {
    return "0 < beta < 4 - 2 alpha = " + FormatShortest(4.0 - 2.0 * g.alpha);
  }
  const double gamma_max = g.alpha * g.beta / (2.0 - g.alpha);
  if (!(g.gamma > 0.0 && g.gamma < gamma_max)) {
    return "0 < gamma < alpha beta / (2 - alpha) = " + FormatShortest(gamma_max);
  }
  return "";
}

}  // namespace

std::vector<ConfigProblem> FindConfigProblems(const ControllerConfig& config) {
  std::vector<ConfigProblem> problems;
  std::set<std::string> out_of_bounds;
  VisitConfigFields(config, [&](const char* key, const auto& field, const auto& /*default*/,
                                auto min, auto max, const char* unit, const char* /*desc*/) {
    using Field = std::decay_t<decltype(field)>;
    const std::size_t before = problems.size();
    if constexpr (std::is_same_v<Field, std::array<double, 2>>) {
      for (std::size_t i = 0; i < field.size(); ++i) {
        CheckScalar(std::string(key) + "[" + std::to_string(i) + "]", field[i], min, max, unit,
                    &problems);
      }
      for (std::size_t i = before; i < problems.size(); ++i) problems[i].key = key;
    } else if constexpr (std::is_same_v<Field, bool>) {
      // Both values are valid.
    } else {
      static_assert(std::is_same_v<Field, double> || std::is_same_v<Field, int>,
                    "unsupported config field type");
      CheckScalar(key, static_cast<double>(field), static_cast<double>(min),
                  static_cast<double>(max), unit, &problems);
    }
    if (problems.size() != before) out_of_bounds.insert(key);
  });

  // Cross-field rules, skipped when a field they read is already reported.
  auto rule = [&](bool holds, std::initializer_list<const char*> keys, const std::string& text) {
    for (const char* key : keys) {
      if (out_of_bounds.count(key)) return;
    }
    if (!holds) problems.push_back({*keys.begin(), text});
  };
  rule(config.laser.min_range < config.laser.max_range, {"laser.min_range", "laser.max_range"},
       "laser.min_range = " + FormatShortest(config.laser.min_range) +
           " must be below laser.max_range = " + FormatShortest(config.laser.max_range) + " (m)");
  rule(config.obstacle.d_l < config.laser.max_range, {"obstacle.d_l", "laser.max_range"},
       "obstacle.d_l = " + FormatShortest(config.obstacle.d_l) +
           " must be below laser.max_range = " + FormatShortest(config.laser.max_range) +
           " (m): the repulsion zone must be within the laser's range");
  rule(config.robot.phi[0] > 0.0, {"robot.phi1"},
       "robot.phi1 = " + FormatShortest(config.robot.phi[0]) + " must be > 0 (it divides, eq. 33)");
  rule(config.robot.phi[1] > 0.0, {"robot.phi2"},
       "robot.phi2 = " + FormatShortest(config.robot.phi[1]) + " must be > 0 (it divides, eq. 33)");
  rule(config.sample_time < config.sensors.stale_timeout, {"sample_time", "sensors.stale_timeout"},
       "sample_time = " + FormatShortest(config.sample_time) +
           " must be below sensors.stale_timeout = " +
           FormatShortest(config.sensors.stale_timeout) + " (s): otherwise every frame is stale");
  rule(config.limits.max_linear_speed < config.sensors.max_speed_reading,
       {"limits.max_linear_speed", "sensors.max_speed_reading"},
       "limits.max_linear_speed = " + FormatShortest(config.limits.max_linear_speed) +
           " must be below sensors.max_speed_reading = " +
           FormatShortest(config.sensors.max_speed_reading) +
           " (m/s): a speed the robot may reach must not read as a sensor fault");
  rule(config.limits.max_angular_speed < config.sensors.max_rate_reading,
       {"limits.max_angular_speed", "sensors.max_rate_reading"},
       "limits.max_angular_speed = " + FormatShortest(config.limits.max_angular_speed) +
           " must be below sensors.max_rate_reading = " +
           FormatShortest(config.sensors.max_rate_reading) +
           " (rad/s): a rate the robot may reach must not read as a sensor fault");
  rule(config.laser.angle_min_deg < config.laser.angle_max_deg &&
           config.laser.angle_max_deg - config.laser.angle_min_deg <= 360.0,
       {"laser.angle_min_deg", "laser.angle_max_deg"},
       "laser.angle_min_deg = " + FormatShortest(config.laser.angle_min_deg) +
           " must be below laser.angle_max_deg = " + FormatShortest(config.laser.angle_max_deg) +
           " and the scan at most 360 deg wide");
  const std::array<std::pair<const char*, const AbgGains*>, 2> filters = {
      {{"filters.force", &config.filters.force}, {"filters.bar_angle", &config.filters.bar_angle}}};
  for (const auto& [group, gains] : filters) {
    const std::string g(group);
    const std::string alpha = g + ".alpha", beta = g + ".beta", gamma = g + ".gamma";
    const std::string violation = AbgStabilityViolation(*gains);
    rule(violation.empty(), {alpha.c_str(), beta.c_str(), gamma.c_str()},
         g + " (alpha = " + FormatShortest(gains->alpha) + ", beta = " +
             FormatShortest(gains->beta) + ", gamma = " + FormatShortest(gains->gamma) +
             ") is outside the alpha-beta-gamma stability region: needs " + violation);
  }
  return problems;
}

std::vector<std::string> CrossFieldRuleDescriptions() {
  // Keep in step with the rules in FindConfigProblems above.
  return {
      "`laser.min_range` < `laser.max_range`.",
      "`obstacle.d_l` < `laser.max_range`: the repulsion zone must be within the laser's range.",
      "`robot.phi1`, `robot.phi2` > 0: they divide in eq. 33.",
      "`sample_time` < `sensors.stale_timeout`: otherwise every frame is stale.",
      "`limits.max_linear_speed` < `sensors.max_speed_reading` and `limits.max_angular_speed` < "
      "`sensors.max_rate_reading`: a speed the robot may reach must not read as a sensor fault.",
      "`laser.angle_min_deg` < `laser.angle_max_deg`, at most 360° apart.",
      "Each α-β-γ filter (`filters.force`, `filters.bar_angle`) inside its stability region. With "
      "the residual r = z − x⁻ the update is x += α r, v += (β/T) r, a += (2γ/T²) r "
      "(`src/phri/model/abg_filter.h`); its error dynamics are stable (Jury test) iff "
      "0 < α < 2, 0 < β < 4 − 2α and 0 < γ < αβ/(2 − α) (the textbook region "
      "0 < γ′ < 4αβ/(2 − α) for the form a += (γ′/(2T²)) r, γ′ = 4γ).",
  };
}

bool ValidateConfig(const ControllerConfig& config, std::string* errors) {
  const std::vector<ConfigProblem> problems = FindConfigProblems(config);
  if (errors) {
    errors->clear();
    for (const ConfigProblem& p : problems) {
      if (!errors->empty()) *errors += '\n';
      *errors += p.message;
    }
  }
  return problems.empty();
}

ControllerConfig PaperPreset() {
  ControllerConfig c;  // quantities the paper does not give keep the declared defaults
  // Not in the paper: ARIA's default cycle on a Pioneer (model-notes.md).
  c.sample_time = 0.1;
  // Section 4.2: the identified Pioneer 3AT.
  c.robot.phi = {0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865};
  // Section 5: human admittance, and the force sensor range that normalises it.
  c.human.mass = 0.1;
  c.human.damping = 1.0;
  c.human.force_scale = 100.0;
  c.sensors.force_range = 100.0;
  // Section 5: kinematic controller (eq. 13–14).
  c.kinematic.k_rho = 0.5;
  c.kinematic.q_rho = 0.4;
  c.kinematic.k_omega = 0.6;
  c.kinematic.q_omega = 1.5;
  // Section 5: dynamic compensation (eq. 38), both stages and the obstacle field in use.
  c.dynamic.enabled = true;
  c.dynamic.q_d = {0.8, 0.8};
  c.dynamic.k_d = {2.8, 1.8};
  // Section 5: environment impedance (eq. 8), with the Gaussian zone (Fig. 16–17 solid lines).
  c.obstacle.enabled = true;
  c.obstacle.gaussian_zone = true;
  c.obstacle.m_m = 0.01;
  c.obstacle.d_m = 0.1;
  c.obstacle.k_m = 1.0;
  // Pioneer 3AT datasheet limits: 0.7 m/s, 140°/s.
  c.limits.max_linear_speed = 0.7;
  c.limits.max_angular_speed = 2.4435;
  return c;
}

ControllerConfig PaperLiteralPreset() {
  ControllerConfig c = PaperPreset();
  c.kinematic.anti_windup = false;
  c.obstacle.full_authority = false;
  c.obstacle.f_t_max = 50.0;
  c.monitor.enabled = false;
  return c;
}

}  // namespace phri
