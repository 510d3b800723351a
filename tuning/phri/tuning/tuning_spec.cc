#include "phri/tuning/tuning_spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <sstream>
#include <type_traits>

#include "phri/config/document_tree.h"
#include "phri/config/number_grammar.h"
#include "phri/util/number_format.h"
#include "phri/util/yaml_scan.h"

namespace phri::tuning {
namespace {

std::string Num(double v) { return FormatShortest(v); }

// Strict reading of one spec file: every problem names the file, the line and the key.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key,
                         const std::string& expected) const {
    std::string where = source_;
    if (node.IsDefined() && node.Mark().line >= 0) {
      where += ":" + std::to_string(node.Mark().line + 1);
    }
    throw SpecError(where + ": " + key + ": expected " + expected + ", got " + Describe(node));
  }

  static std::string Describe(const YAML::Node& node) {
    if (!node.IsDefined() || node.IsNull()) return "nothing";
    if (node.IsScalar()) return "'" + node.Scalar() + "'";
    if (node.IsSequence()) return "a list";
    return "a map";
  }

  void CheckKeys(const YAML::Node& node, const std::string& key,
                 std::initializer_list<const char*> allowed) const {
    CheckKeys(node, key, std::vector<std::string>(allowed.begin(), allowed.end()));
  }

  void CheckKeys(const YAML::Node& node, const std::string& key,
                 const std::vector<std::string>& allowed) const {
    if (!node.IsMap()) Fail(node, key, "a map");
    for (const auto& item : node) {
      const std::string k = item.first.Scalar();
      if (std::none_of(allowed.begin(), allowed.end(),
                       [&](const std::string& a) { return k == a; })) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(item.first, Join(key, k),
             "one of the keys " + list + internal::DidYouMean(k, allowed));
      }
    }
  }

  // A declared field's value, by the field's type.
  void Read(const YAML::Node& node, const std::string& key, double* out) const {
    *out = Number(node, key);
  }
  void Read(const YAML::Node& node, const std::string& key, std::optional<double>* out) const {
    *out = Number(node, key);
  }
  void Read(const YAML::Node& node, const std::string& key, int* out) const {
    *out = Int(node, key);
  }
  void Read(const YAML::Node& node, const std::string& key, std::uint64_t* out) const {
    *out = Seed(node, key);
  }
  void Read(const YAML::Node& node, const std::string& key, bool* out) const {
    *out = Bool(node, key);
  }
  void Read(const YAML::Node& node, const std::string& key, std::string* out) const {
    *out = String(node, key);
  }
  void Read(const YAML::Node& node, const std::string& key, std::vector<std::string>* out) const {
    *out = Strings(node, key);
  }
  void Read(const YAML::Node& node, const std::string& key, std::vector<double>* out) const {
    *out = Numbers(node, key);
  }

  static std::string Join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }

  // Numbers and bools follow the one number grammar (phri/config/number_grammar.h); a quoted
  // or tagged scalar is neither.
  static bool IsPlain(const YAML::Node& node) { return node.IsScalar() && node.Tag() == "?"; }

  double Number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) Fail(node, key, "a number");
    const std::optional<double> v = IsPlain(node) ? ParseNumber(node.Scalar()) : std::nullopt;
    if (!v || !std::isfinite(*v)) Fail(node, key, "a finite number");
    return *v;
  }

  int Int(const YAML::Node& node, const std::string& key) const {
    Number(node, key);
    const std::optional<std::int64_t> v = ParseInteger(node.Scalar());
    if (!v || *v < -1000000000 || *v > 1000000000) Fail(node, key, "an integer");
    return static_cast<int>(*v);
  }

  std::uint64_t Seed(const YAML::Node& node, const std::string& key) const {
    const std::optional<std::int64_t> v =
        IsPlain(node) ? ParseInteger(node.Scalar()) : std::nullopt;
    if (!v || *v < 0) Fail(node, key, "a non-negative integer");
    return static_cast<std::uint64_t>(*v);
  }

  bool Bool(const YAML::Node& node, const std::string& key) const {
    if (IsPlain(node)) {
      if (const std::optional<bool> value = ParseBool(node.Scalar())) return *value;
    }
    Fail(node, key, "true or false");
  }

  std::string String(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) Fail(node, key, "a string");
    return node.Scalar();
  }

  std::vector<std::string> Strings(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence()) Fail(node, key, "a list of names");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < node.size(); ++i) {
      out.push_back(String(node[i], key + "[" + std::to_string(i) + "]"));
    }
    return out;
  }

  std::vector<double> Numbers(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence()) Fail(node, key, "a list of numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < node.size(); ++i) {
      out.push_back(Number(node[i], key + "[" + std::to_string(i) + "]"));
    }
    return out;
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

// A variable not in the default list: bounds the baseline value ÷/× 5 inside the declared ones.
DecisionVariable NewVariable(const std::string& key) {
  for (const DecisionVariable& v : DefaultDecisionVariables()) {
    if (v.key == key) return v;
  }
  DecisionVariable v;
  v.key = key;
  const std::optional<FieldInfo> info = FindField(key);
  if (!info) return v;  // DecisionSpace reports the unknown key
  const double p = GetField(PaperPreset(), key);
  const double base = p > 0.0 ? p : std::max(info->min, 1e-3);
  v.lower = std::max(base / 5.0, std::max(info->min, 1e-12));
  v.upper = std::min(base * 5.0, info->max);
  return v;
}

void ApplyVariables(const Reader& r, const YAML::Node& node, bool only_listed,
                    std::vector<DecisionVariable>* variables) {
  if (!node.IsMap()) r.Fail(node, "variables", "a map from configuration keys to settings");
  if (only_listed) variables->clear();
  for (const auto& item : node) {
    const std::string key = item.first.Scalar();
    const std::string where = "variables." + key;
    if (!FindField(key)) {
      r.Fail(item.first, "variables",
             "a double field of the configuration (e.g. human.mass, dynamic.k_d[0]; see "
             "docs/config.md)");
    }
    auto it = std::find_if(variables->begin(), variables->end(),
                           [&](const DecisionVariable& v) { return v.key == key; });
    if (it == variables->end()) {
      variables->push_back(NewVariable(key));
      it = variables->end() - 1;
    }
    const YAML::Node& value = item.second;
    if (value.IsScalar()) {
      if (value.Scalar() == "fixed") {
        it->fixed = true;
      } else if (value.Scalar() == "free") {
        it->fixed = false;
      } else {
        r.Fail(value, where, "fixed, free or a map {lower, upper, fixed, value, start}");
      }
      continue;
    }
    r.CheckKeys(value, where, {"lower", "upper", "fixed", "value", "start"});
    if (value["lower"]) it->lower = r.Number(value["lower"], where + ".lower");
    if (value["upper"]) it->upper = r.Number(value["upper"], where + ".upper");
    if (value["fixed"]) it->fixed = r.Bool(value["fixed"], where + ".fixed");
    if (value["value"] && value["start"]) {
      r.Fail(value["start"], where + ".start", "either value (fixed) or start (free), not both");
    }
    if (value["value"]) it->value = r.Number(value["value"], where + ".value");
    if (value["start"]) it->value = r.Number(value["start"], where + ".start");
  }
}

// clang-format off
// The single declarations of the other sections' keys, as VisitBankFields (their bounds are the
// IsValid of the options they fill). Each drives reading and the spec's JSON.
template <class Constraints, class Visitor>
void VisitConstraintFields(Constraints& k, Visitor&& visit) {
  visit("no_collision", k.no_collision, SpecBounds{}, "a run with a collision is infeasible");
  visit("goal_in_time", k.goal_in_time, SpecBounds{}, "a run that misses the goal is infeasible");
  visit("min_clearance_m", k.min_clearance_m, SpecBounds{}, "[m] ≤ 0: not checked");
  visit("max_speed", k.max_speed, SpecBounds{}, "[m/s] ≤ 0: not checked");
  visit("max_monitor_fraction", k.max_monitor_fraction, SpecBounds{}, "share of a run the collision monitor may limit");
  visit("max_monitor_excess", k.max_monitor_excess, SpecBounds{}, "share of a run it may limit beyond the paper's gains on the same run");
  visit("max_comfort_ratio", k.max_comfort_ratio, SpecBounds{}, "ε-constraint, 0 = off");
  visit("max_error_ratio", k.max_error_ratio, SpecBounds{}, "ε-constraint, 0 = off");
  visit("design_condition", k.design_condition, SpecBounds{}, "eq. 26");
  visit("k_n_rho", k.k_n_rho, SpecBounds{}, "k_Nρ of eq. 25–26");
  visit("penalty", k.penalty, SpecBounds{}, "added to an infeasible candidate");
  visit("failure_penalty", k.failure_penalty, SpecBounds{}, "cost of a failed evaluation");
}

template <class Robustness, class Visitor>
void VisitRobustnessFields(Robustness& b, Visitor&& visit) {
  visit("enabled", b.enabled, SpecBounds{}, "score every candidate on the plant variants too");
  visit("phi_samples", b.phi_samples, SpecBounds{}, "draws of φ from the covariance");
  visit("payload_factors", b.payload_factors, SpecBounds{}, "φ1, φ2 × each factor");
  visit("seed", b.seed, SpecBounds{}, "of the φ draws");
  visit("covariance_scale", b.covariance_scale, SpecBounds{}, "Σ × this");
}

template <class Stage, class Visitor>
void VisitStageFields(Stage& s, Visitor&& visit) {
  visit("label", s.label, SpecBounds{}, "name in reports");
  visit("algorithm", s.algorithm, SpecBounds{}, "NLopt name, or DE (the batched population stage)");
  visit("max_evaluations", s.max_evaluations, SpecBounds{}, "evaluation budget (per start)");
  visit("max_time_s", s.max_time_s, SpecBounds{}, "[s] 0: none");
  visit("xtol_rel", s.xtol_rel, SpecBounds{}, "local algorithms; DE: stop when the population spans less of every range");
  visit("ftol_rel", s.ftol_rel, SpecBounds{}, "local algorithms only");
  visit("initial_step", s.initial_step, SpecBounds{}, "local algorithms: initial step in log units");
  visit("population", s.population, SpecBounds{}, "CRS2 / ISRES population; DE: candidates per generation (one batch), 0: max(8, 5 × free variables)");
  visit("differential_weight", s.differential_weight, SpecBounds{}, "DE: F of the mutation x_a + F (x_b − x_c)");
  visit("crossover", s.crossover, SpecBounds{}, "DE: probability of each coordinate coming from the mutation");
  visit("comfort_share", s.comfort_share, SpecBounds{}, "s of this stage instead of the problem's");
  visit("starts", s.starts, SpecBounds{}, "local stages: optimisers in lock-step, one batch per round");
}

template <class Pareto, class Visitor>
void VisitParetoFields(Pareto& p, Visitor&& visit) {
  visit("comfort_shares", p.comfort_shares, SpecBounds{}, "one extra local stage per share");
  visit("evaluations", p.evaluations, SpecBounds{}, "per share");
  visit("algorithm", p.algorithm, SpecBounds{}, "NLopt name");
}

// The optimizer section's scalar keys (its stages are a list of VisitStageFields maps).
template <class Spec, class Visitor>
void VisitOptimizerFields(Spec& s, Visitor&& visit) {
  visit("seed", s.seed, SpecBounds{}, "of the search");
  visit("threads", s.threads, SpecBounds{}, "0: one per core");
  visit("checkpoint_every", s.checkpoint_every, SpecBounds{}, "evaluations between checkpoints");
}
// clang-format on

// The keys a declaration names, then `extra` (keys read by hand).
template <class Declaration>
std::vector<std::string> DeclaredKeys(Declaration&& declaration,
                                      std::initializer_list<const char*> extra = {}) {
  std::vector<std::string> keys;
  declaration([&](const char* key, auto&, const SpecBounds&, const char*) { keys.push_back(key); });
  keys.insert(keys.end(), extra.begin(), extra.end());
  return keys;
}

// Reads the declared keys of a section map (its keys already checked).
template <class Declaration>
void ReadDeclared(const Reader& r, const YAML::Node& node, const std::string& section,
                  Declaration&& declaration) {
  declaration([&](const char* key, auto& field, const SpecBounds&, const char*) {
    if (const YAML::Node value = node[key]) r.Read(value, section + "." + key, &field);
  });
}

// A section that holds declared keys only.
template <class Declaration>
void ReadSection(const Reader& r, const YAML::Node& node, const std::string& section,
                 Declaration&& declaration) {
  r.CheckKeys(node, section, DeclaredKeys(declaration));
  ReadDeclared(r, node, section, declaration);
}

// The declared keys as JSON.
template <class Declaration>
nlohmann::json DeclaredToJson(Declaration&& declaration) {
  nlohmann::json j = nlohmann::json::object();
  declaration(
      [&](const char* key, const auto& field, const SpecBounds&, const char*) { j[key] = field; });
  return j;
}

// The first declared numeric field outside its bounds, as a message ("" when none).
template <class Declaration>
std::string BoundsProblem(Declaration&& declaration) {
  std::string problem;
  declaration([&](const char* key, const auto& field, const SpecBounds& b, const char*) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      const double v = static_cast<double>(field);
      if (problem.empty() && !(std::isfinite(v) && b.Contains(v))) {
        problem = std::string(key) + " = " + Num(v) +
                  (std::isfinite(b.hi)
                       ? " must be in [" + Num(b.lo) + ", " + Num(b.hi) + (b.hi_open ? ")" : "]")
                       : " must be ≥ " + Num(b.lo));
      }
    }
  });
  return problem;
}

void ApplyBank(const Reader& r, const YAML::Node& node, const std::string& key, BankSpec* bank) {
  ReadSection(r, node, key, [&](auto&& visit) { VisitBankFields(*bank, visit); });
  if (key != "bank" && node["generated_runs"]) {  // generated runs are the tuning bank's own
    r.Fail(node["generated_runs"], key + ".generated_runs",
           "no generated_runs (only the tuning bank takes generated runs)");
  }
}

StageOptions ReadStage(const Reader& r, const YAML::Node& node, const std::string& key) {
  StageOptions s;
  ReadSection(r, node, key, [&](auto&& visit) { VisitStageFields(s, visit); });
  std::string error;
  if (!s.IsValid(&error)) r.Fail(node, key, "a valid stage (" + error + ")");
  return s;
}

nlohmann::json BankToJson(const BankSpec& b) {
  return DeclaredToJson([&](auto&& visit) { VisitBankFields(b, visit); });
}

}  // namespace

bool BankSpec::IsValid(std::string* error) const {
  const std::string problem = BoundsProblem([&](auto&& visit) { VisitBankFields(*this, visit); });
  if (!problem.empty() && error) *error = problem;
  return problem.empty();
}

bool ValidationSpec::IsValid(std::string* error) const {
  const std::string problem =
      BoundsProblem([&](auto&& visit) { VisitValidationFields(*this, visit); });
  if (!problem.empty() && error) *error = problem;
  return problem.empty();
}

bool TuningSpec::IsValid(std::string* error) const {
  std::string e;
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!cost.IsValid(&e)) return fail("cost: " + e);
  if (bank.empty()) return fail("bank: at least one scenario and one operator are needed");
  if (!bank.IsValid(&e)) return fail("bank: " + e);
  if (!held_out.empty() && !held_out.IsValid(&e)) return fail("held_out: " + e);
  if (!validation.IsValid(&e)) return fail("validation: " + e);
  if (!robustness.IsValid(&e)) return fail("robustness: " + e);
  if (threads < 0) return fail("optimizer.threads must be ≥ 0");
  if (checkpoint_every < 1) return fail("optimizer.checkpoint_every must be ≥ 1");
  for (double s : pareto.comfort_shares) {
    if (!(s >= 0.0 && s <= 1.0)) return fail("pareto.comfort_shares must lie in [0, 1]");
  }
  if (pareto.evaluations < 1) return fail("pareto.evaluations must be ≥ 1");
  const std::vector<StageOptions> all = AllStages();
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!all[i].IsValid(&e)) return fail("stage " + all[i].label + ": " + e);
  }
  if (stages.empty()) return fail("optimizer.stages is empty");
  try {
    DecisionSpace space(variables, PaperPreset());
  } catch (const std::invalid_argument& ex) {
    return fail(ex.what());
  }
  return true;
}

std::vector<StageOptions> TuningSpec::AllStages() const {
  std::vector<StageOptions> all = stages;
  for (double share : pareto.comfort_shares) {
    StageOptions s;
    s.label = "pareto s=" + Num(share);
    s.algorithm = pareto.algorithm;
    s.max_evaluations = pareto.evaluations;
    s.comfort_share = share;
    all.push_back(s);
  }
  return all;
}

void TuningSpec::SetTotalBudget(int total) {
  total = std::max(total, 1);
  int main_total = total;
  if (!pareto.comfort_shares.empty()) {
    // A tenth of the budget per Pareto share, as long as the main stages keep at least half.
    const int shares = static_cast<int>(pareto.comfort_shares.size());
    pareto.evaluations = std::max(1, std::min(total / 10, total / (2 * shares)));
    main_total = std::max(static_cast<int>(stages.size()), total - shares * pareto.evaluations);
  }
  const int old =
      std::accumulate(stages.begin(), stages.end(), 0,
                      [](int a, const StageOptions& s) { return a + s.max_evaluations; });
  int given = 0;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const int left = static_cast<int>(stages.size() - i - 1);  // stages after this one
    const int share = i + 1 == stages.size()
                          ? main_total - given
                          : static_cast<int>(std::llround(static_cast<double>(main_total) *
                                                          stages[i].max_evaluations / old));
    stages[i].max_evaluations = std::max(1, std::min(share, main_total - given - left));
    given += stages[i].max_evaluations;
  }
}

TuningSpec DefaultTuningSpec() {
  TuningSpec spec;
  spec.name = "default";
  spec.description =
      "the paper's ten gains, equal weights, the paper corridor with a healthy operator";
  spec.held_out.seed = 101;
  spec.bank.scenarios = {"paper_corridor"};
  spec.bank.operators = {"healthy"};
  spec.cost.constraints.min_clearance_m = 0.03;
  // A narrow door or a deliberate push into an obstacle keeps the monitor busy with any gains
  // (the paper's, too), so the limit is paired: gains the monitor limits for 10 % more of a run
  // than the paper's on the same run lean on the backstop.
  spec.cost.constraints.max_monitor_excess = 0.10;
  spec.cost.constraints.max_speed = 0.7;
  return spec;
}

void ApplyTuningSpecYaml(TuningSpec* spec, const std::string& text, const std::string& source) {
  const Reader r(source);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw SpecError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" + e.msg +
                    ")");
  }
  if (const int line = ScanYaml(text, /*all_documents=*/false).first_alias_line; line > 0) {
    throw SpecError(source + ":" + std::to_string(line) +
                    ": YAML aliases (*name) are not accepted (each one repeats its anchor)");
  }
  if (root.IsNull()) return;  // an empty file changes nothing
  r.CheckKeys(root, "",
              {"name", "description", "variables", "only_listed_variables", "cost", "constraints",
               "bank", "held_out", "validation", "robustness", "optimizer", "pareto"});
  TuningSpec s = *spec;
  if (root["name"]) s.name = r.String(root["name"], "name");
  if (root["description"]) s.description = r.String(root["description"], "description");
  const bool only = root["only_listed_variables"]
                        ? r.Bool(root["only_listed_variables"], "only_listed_variables")
                        : false;
  if (root["variables"]) {
    ApplyVariables(r, root["variables"], only, &s.variables);
  } else if (only) {
    r.Fail(root["only_listed_variables"], "only_listed_variables", "a variables section");
  }
  if (const YAML::Node c = root["cost"]) {
    r.CheckKeys(c, "cost", {"comfort_share", "weights", "aggregation", "kappa"});
    if (c["comfort_share"]) {
      s.cost.weights.comfort_share = r.Number(c["comfort_share"], "cost.comfort_share");
    }
    if (const YAML::Node w = c["weights"]) {
      if (!w.IsMap()) r.Fail(w, "cost.weights", "a map from term names to weights");
      for (const auto& item : w) {
        const std::string name = item.first.Scalar();
        const std::optional<Term> term = TermFromName(name);
        if (!term) {
          std::string names;
          for (int i = 0; i < kNumTerms; ++i) names += (i ? ", " : "") + std::string(TermName(i));
          r.Fail(item.first, "cost.weights", "a term name (" + names + ")");
        }
        s.cost.weights.term[static_cast<std::size_t>(*term)] =
            r.Number(item.second, "cost.weights." + name);
      }
    }
    if (c["aggregation"]) {
      const std::string a = r.String(c["aggregation"], "cost.aggregation");
      const std::optional<Aggregation> mode = AggregationFromName(a);
      if (!mode)
        r.Fail(c["aggregation"], "cost.aggregation", "mean, mean_plus_kappa_std or worst_case");
      s.cost.aggregation.mode = *mode;
    }
    if (c["kappa"]) s.cost.aggregation.kappa = r.Number(c["kappa"], "cost.kappa");
  }
  if (const YAML::Node c = root["constraints"]) {
    ReadSection(r, c, "constraints",
                [&](auto&& visit) { VisitConstraintFields(s.cost.constraints, visit); });
  }
  if (root["bank"]) ApplyBank(r, root["bank"], "bank", &s.bank);
  if (root["held_out"]) ApplyBank(r, root["held_out"], "held_out", &s.held_out);
  if (const YAML::Node v = root["validation"]) {
    ReadSection(r, v, "validation",
                [&](auto&& visit) { VisitValidationFields(s.validation, visit); });
  }
  if (const YAML::Node b = root["robustness"]) {
    ReadSection(r, b, "robustness",
                [&](auto&& visit) { VisitRobustnessFields(s.robustness, visit); });
  }
  if (const YAML::Node o = root["optimizer"]) {
    const auto optimizer = [&](auto&& visit) { VisitOptimizerFields(s, visit); };
    r.CheckKeys(o, "optimizer", DeclaredKeys(optimizer, {"stages"}));
    ReadDeclared(r, o, "optimizer", optimizer);
    if (const YAML::Node st = o["stages"]) {
      if (!st.IsSequence() || st.size() == 0) r.Fail(st, "optimizer.stages", "a non-empty list");
      s.stages.clear();
      for (std::size_t i = 0; i < st.size(); ++i) {
        s.stages.push_back(ReadStage(r, st[i], "optimizer.stages[" + std::to_string(i) + "]"));
      }
    }
  }
  if (const YAML::Node p = root["pareto"]) {
    ReadSection(r, p, "pareto", [&](auto&& visit) { VisitParetoFields(s.pareto, visit); });
  }
  std::string error;
  if (!s.IsValid(&error)) throw SpecError(source + ": " + error);
  s.sources.push_back(source);
  *spec = std::move(s);
}

void ApplyTuningSpecFile(TuningSpec* spec, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(path + ": cannot read the tuning spec");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  ApplyTuningSpecYaml(spec, buffer.str(), path);
}

std::string TuningSpecToJson(const TuningSpec& spec) {
  using nlohmann::json;
  json variables = json::array();
  for (const DecisionVariable& v : spec.variables) {
    json j{{"key", v.key}, {"lower", v.lower}, {"upper", v.upper}, {"fixed", v.fixed}};
    j["value"] = v.value ? json(*v.value) : json(nullptr);
    variables.push_back(j);
  }
  json weights = json::object();
  for (int i = 0; i < kNumTerms; ++i) {
    weights[TermName(i)] = spec.cost.weights.term[static_cast<std::size_t>(i)];
  }
  json stages = json::array();
  for (const StageOptions& s : spec.AllStages()) {
    json j{{"label", s.label},
           {"algorithm", s.algorithm},
           {"max_evaluations", s.max_evaluations},
           {"max_time_s", s.max_time_s}};
    j["comfort_share"] = s.comfort_share ? json(*s.comfort_share) : json(nullptr);
    if (s.starts != 1) j["starts"] = s.starts;
    if (s.algorithm == "DE") {
      j["population"] = s.population;
      j["differential_weight"] = s.differential_weight;
      j["crossover"] = s.crossover;
    }
    stages.push_back(j);
  }
  const json j{
      {"name", spec.name},
      {"description", spec.description},
      {"sources", spec.sources},
      {"variables", variables},
      {"cost",
       {{"comfort_share", spec.cost.weights.comfort_share},
        {"weights", weights},
        {"aggregation", ToString(spec.cost.aggregation.mode)},
        {"kappa", spec.cost.aggregation.kappa}}},
      {"constraints",
       DeclaredToJson([&](auto&& visit) { VisitConstraintFields(spec.cost.constraints, visit); })},
      {"bank", BankToJson(spec.bank)},
      {"held_out", BankToJson(spec.held_out)},
      {"validation",
       DeclaredToJson([&](auto&& visit) { VisitValidationFields(spec.validation, visit); })},
      {"robustness",
       DeclaredToJson([&](auto&& visit) { VisitRobustnessFields(spec.robustness, visit); })},
      {"optimizer",
       {{"seed", spec.seed},
        {"threads", spec.threads},
        {"checkpoint_every", spec.checkpoint_every},
        {"stages", stages}}},
  };
  return j.dump(2);
}

}  // namespace phri::tuning
