// The decision vector of the tuner and its mapping to a ControllerConfig.
//
// Each decision variable is one double field of the configuration, named by its key in
// VisitConfigFields ("human.mass", "kinematic.k_rho") or, for the two-element arrays, by the key
// and an index ("dynamic.q_d[0]" is Q_D's u entry, "[1]" its ω entry). The field's declared bounds
// (the single declaration in controller_config.h) are the outer limit: a variable's search bounds
// must lie inside them and be > 0, because every variable is searched in log space,
// x_i = ln(value_i) — gains and masses are positive and span decades, and a step in x is a
// relative change.
//
// The decision vector x holds only the free variables, in the order the variables were given.
// Fixed variables are set to their value in every candidate; fields that are not variables keep
// the value of the base configuration.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"

namespace phri::tuning {

struct DecisionVariable {
  std::string key;     // "human.mass", "dynamic.k_d[1]", …
  double lower = 0.0;  // search bounds in the field's unit, 0 < lower < upper
  double upper = 0.0;
  bool fixed = false;
  /// Fixed: the value used. Free: the start of the search. Unset: the baseline's value (the
  /// paper's gain), clamped into [lower, upper].
  std::optional<double> value;
};

/// Declared bounds and unit of a configuration field (from VisitConfigFields).
struct FieldInfo {
  double min = 0.0;
  double max = 0.0;
  std::string unit;
  std::string description;
};

/// The declared bounds of a double field or an element "key[i]" of an array field; nullopt for
/// unknown keys and for int or bool fields (which cannot be decision variables).
std::optional<FieldInfo> FindField(const std::string& key);

/// Reads / writes a decision-variable field. Throw std::invalid_argument for an unknown key.
double GetField(const ControllerConfig& config, const std::string& key);
void SetField(ControllerConfig* config, const std::string& key, double value);

/// The paper's decision variables, controller first: M_h, D_h, k_ρ, q_ρ, k_ω, q_ω,
/// Q_D and K_D diagonals, all free; then the obstacle parameters d_L, σ, M_m, D_m, K_m, D_N, k_ψ
/// fixed at the baseline. Search bounds: the paper's value ÷/× `factor`, inside the declared
/// bounds (a region the paper's value sits in the middle of, in log space).
std::vector<DecisionVariable> DefaultDecisionVariables(double factor = 5.0);

class DecisionSpace {
 public:
  /// Throws std::invalid_argument naming the key on: an unknown or non-double key, a duplicate,
  /// bounds not finite or not 0 < lower < upper, bounds outside the declared ones, a fixed or
  /// start value outside [lower, upper]. `baseline` gives the start of variables without a value.
  DecisionSpace(std::vector<DecisionVariable> variables, const ControllerConfig& baseline);

  const std::vector<DecisionVariable>& variables() const { return variables_; }
  int num_free() const { return static_cast<int>(free_.size()); }
  /// Keys of the free variables, in x order.
  std::vector<std::string> FreeKeys() const;

  /// Bounds of x (natural logarithms of the search bounds).
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }
  /// Start point: ln(value or clamped baseline value) of each free variable.
  const std::vector<double>& start() const { return start_; }

  /// x clamped into [lower, upper] element-wise (NLopt's BOBYQA may return a point one ulp out).
  std::vector<double> Clamp(std::span<const double> x) const;

  /// `base` with the fixed variables at their value and the free ones at exp(x_i), clamped into
  /// the search bounds in linear space too (so an ulp of exp() never leaves them); a value within
  /// 1e-12 (relative) of the variable's start is snapped to the start value, so that ln/exp
  /// round-off does not export 0.5000000000000001 for the paper's 0.5. Throws
  /// std::invalid_argument if x has the wrong size or a non-finite element.
  ControllerConfig ToConfig(std::span<const double> x, const ControllerConfig& base) const;
  /// The free variables of `config` as x (ln of the values, clamped into the bounds).
  std::vector<double> FromConfig(const ControllerConfig& config) const;
  /// Values (not logs) of the free variables at x.
  std::vector<double> Values(std::span<const double> x) const;

 private:
  std::vector<DecisionVariable> variables_;
  std::vector<int> free_;  // indices into variables_
  std::vector<double> lower_, upper_, start_;
  std::vector<double> start_value_;  // linear start of each free variable
};

}  // namespace phri::tuning
