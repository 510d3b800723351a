#include "phri/tuning/decision_space.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <type_traits>

#include "phri/util/number_format.h"

namespace phri::tuning {
namespace {

// "dynamic.q_d[1]" → ("dynamic.q_d", 1); "human.mass" → ("human.mass", -1). Returns false on a
// malformed index.
bool SplitKey(const std::string& key, std::string* base, int* index) {
  const auto open = key.find('[');
  if (open == std::string::npos) {
    *base = key;
    *index = -1;
    return true;
  }
  if (key.back() != ']' || open + 2 >= key.size()) return false;
  const std::string digits = key.substr(open + 1, key.size() - open - 2);
  if (digits.size() != 1 || digits[0] < '0' || digits[0] > '9') return false;
  *base = key.substr(0, open);
  *index = digits[0] - '0';
  return true;
}

// Calls `on_double(double& field, min, max, unit, desc)` for the double (or array element) named
// `key`; returns false if there is none.
template <class Config, class F>
bool WithField(Config& config, const std::string& key, F&& on_double) {
  std::string base;
  int index = -1;
  if (!SplitKey(key, &base, &index)) return false;
  bool found = false;
  VisitConfigFields(config, [&](const char* k, auto& field, const auto& /*default*/, auto min,
                                auto max, const char* unit, const char* desc) {
    if (found || base != k) return;
    using Field = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<Field, double>) {
      if (index < 0) {
        on_double(field, static_cast<double>(min), static_cast<double>(max), unit, desc);
        found = true;
      }
    } else if constexpr (std::is_same_v<Field, std::array<double, 2>>) {
      if (index >= 0 && index < static_cast<int>(field.size())) {
        on_double(field[static_cast<std::size_t>(index)], static_cast<double>(min),
                  static_cast<double>(max), unit, desc);
        found = true;
      }
    }
  });
  return found;
}

double RoundTo12Digits(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.12g", v);
  return std::strtod(buffer, nullptr);
}

double Snap(double value, double start) {
  return std::abs(value - start) <= 1e-12 * std::abs(start) ? start : value;
}

}  // namespace

std::optional<FieldInfo> FindField(const std::string& key) {
  const ControllerConfig config;
  std::optional<FieldInfo> info;
  WithField(config, key,
            [&](const double&, double min, double max, const char* unit, const char* desc) {
              info = FieldInfo{min, max, unit, desc};
            });
  return info;
}

double GetField(const ControllerConfig& config, const std::string& key) {
  double value = 0.0;
  if (!WithField(config, key, [&](const double& field, double, double, const char*, const char*) {
        value = field;
      })) {
    throw std::invalid_argument("'" + key + "' is not a double field of the configuration");
  }
  return value;
}

void SetField(ControllerConfig* config, const std::string& key, double value) {
  if (!WithField(*config, key,
                 [&](double& field, double, double, const char*, const char*) { field = value; })) {
    throw std::invalid_argument("'" + key + "' is not a double field of the configuration");
  }
}

std::vector<DecisionVariable> DefaultDecisionVariables(double factor) {
  const ControllerConfig paper = PaperPreset();
  const std::array<const char*, 10> free_keys = {
      "human.mass",        "human.damping",     "kinematic.k_rho", "kinematic.q_rho",
      "kinematic.k_omega", "kinematic.q_omega", "dynamic.q_d[0]",  "dynamic.q_d[1]",
      "dynamic.k_d[0]",    "dynamic.k_d[1]"};
  const std::array<const char*, 7> obstacle_keys = {
      "obstacle.d_l", "obstacle.sigma_deg", "obstacle.m_m",  "obstacle.d_m",
      "obstacle.k_m", "obstacle.d_n",       "obstacle.k_psi"};
  std::vector<DecisionVariable> variables;
  auto add = [&](const char* key, bool fixed) {
    const FieldInfo info = *FindField(key);
    const double v = GetField(paper, key);
    DecisionVariable var;
    var.key = key;
    // 12 significant digits: 2.8 / 5 is 0.56, not 0.5599999999999999.
    var.lower = std::max(RoundTo12Digits(v / factor), info.min);
    var.upper = std::min(RoundTo12Digits(v * factor), info.max);
    var.fixed = fixed;
    variables.push_back(var);
  };
  for (const char* key : free_keys) add(key, false);
  for (const char* key : obstacle_keys) add(key, true);
  return variables;
}

DecisionSpace::DecisionSpace(std::vector<DecisionVariable> variables,
                             const ControllerConfig& baseline)
    : variables_(std::move(variables)) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < variables_.size(); ++i) {
    DecisionVariable& v = variables_[i];
    const std::optional<FieldInfo> info = FindField(v.key);
    if (!info) {
      throw std::invalid_argument(
          "decision variable '" + v.key +
          "' is not a double field of the configuration (see docs/config.md; array elements are "
          "written key[0], key[1])");
    }
    if (!seen.insert(v.key).second) {
      throw std::invalid_argument("decision variable '" + v.key + "' is given twice");
    }
    if (!std::isfinite(v.lower) || !std::isfinite(v.upper) || !(v.lower > 0.0) ||
        !(v.lower < v.upper)) {
      throw std::invalid_argument(
          "decision variable '" + v.key + "': bounds [" + FormatShortest(v.lower) + ", " +
          FormatShortest(v.upper) +
          "] must be finite with 0 < lower < upper (searched in log space)");
    }
    if (v.lower < info->min || v.upper > info->max) {
      throw std::invalid_argument(
          "decision variable '" + v.key + "': bounds [" + FormatShortest(v.lower) + ", " +
          FormatShortest(v.upper) + "] leave the field's declared bounds [" +
          FormatShortest(info->min) + ", " + FormatShortest(info->max) + "] " + info->unit);
    }
    if (v.value) {
      if (!std::isfinite(*v.value) || *v.value < v.lower || *v.value > v.upper) {
        throw std::invalid_argument("decision variable '" + v.key + "': value " +
                                    FormatShortest(*v.value) + " is outside its bounds [" +
                                    FormatShortest(v.lower) + ", " + FormatShortest(v.upper) + "]");
      }
    }
    if (v.fixed && !v.value) {
      // Fixed without a value: the baseline's value (which may lie outside the search bounds,
      // which then do not matter).
      v.value = GetField(baseline, v.key);
    }
    if (!v.fixed) {
      free_.push_back(static_cast<int>(i));
      lower_.push_back(std::log(v.lower));
      upper_.push_back(std::log(v.upper));
      const double start =
          v.value ? *v.value : std::clamp(GetField(baseline, v.key), v.lower, v.upper);
      start_.push_back(std::clamp(std::log(start), lower_.back(), upper_.back()));
      start_value_.push_back(start);
    }
  }
}

std::vector<std::string> DecisionSpace::FreeKeys() const {
  std::vector<std::string> keys;
  for (int i : free_) keys.push_back(variables_[static_cast<std::size_t>(i)].key);
  return keys;
}

std::vector<double> DecisionSpace::Clamp(std::span<const double> x) const {
  std::vector<double> out(x.begin(), x.end());
  for (std::size_t i = 0; i < out.size() && i < lower_.size(); ++i) {
    out[i] = std::clamp(out[i], lower_[i], upper_[i]);
  }
  return out;
}

ControllerConfig DecisionSpace::ToConfig(std::span<const double> x,
                                         const ControllerConfig& base) const {
  if (x.size() != free_.size()) {
    throw std::invalid_argument("decision vector has " + std::to_string(x.size()) +
                                " elements, expected " + std::to_string(free_.size()));
  }
  ControllerConfig config = base;
  for (const DecisionVariable& v : variables_) {
    if (v.fixed) SetField(&config, v.key, *v.value);
  }
  for (std::size_t i = 0; i < free_.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw std::invalid_argument("decision vector element " + std::to_string(i) + " (" +
                                  variables_[static_cast<std::size_t>(free_[i])].key +
                                  ") is not finite");
    }
    const DecisionVariable& v = variables_[static_cast<std::size_t>(free_[i])];
    SetField(&config, v.key, Snap(std::clamp(std::exp(x[i]), v.lower, v.upper), start_value_[i]));
  }
  return config;
}

std::vector<double> DecisionSpace::FromConfig(const ControllerConfig& config) const {
  std::vector<double> x;
  for (std::size_t i = 0; i < free_.size(); ++i) {
    const double value = GetField(config, variables_[static_cast<std::size_t>(free_[i])].key);
    x.push_back(std::clamp(std::log(value), lower_[i], upper_[i]));
  }
  return x;
}

std::vector<double> DecisionSpace::Values(std::span<const double> x) const {
  std::vector<double> values;
  for (std::size_t i = 0; i < free_.size() && i < x.size(); ++i) {
    const DecisionVariable& v = variables_[static_cast<std::size_t>(free_[i])];
    values.push_back(Snap(std::clamp(std::exp(x[i]), v.lower, v.upper), start_value_[i]));
  }
  return values;
}

}  // namespace phri::tuning
