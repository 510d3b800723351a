#include "phri/tuning/tuning_spec.h"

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

namespace phri::tuning {
namespace {

using internal::RawNode;

// The value of `key` in a map, or nullptr when the map has none (the first of duplicate keys).
const RawNode* Get(const RawNode& map, const char* key) {
  if (map.kind != RawNode::Kind::kMap) return nullptr;
  for (const auto& [k, value] : map.map) {
    if (k == key) return &value;
  }
  return nullptr;
}

// A value, not YAML's null (an empty value, `~`, `null`).
bool IsScalar(const RawNode& node) {
  return node.kind != RawNode::Kind::kNull && node.kind != RawNode::Kind::kMap &&
         node.kind != RawNode::Kind::kSeq && !node.null_word;
}

// Strict reading of one spec file's tree (the one tree of every phri file,
// phri/config/document_tree.h): every problem names the file, the line and the key.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const RawNode& node, const std::string& key,
                         const std::string& expected) const {
    Fail(node.start_line, key, expected, Describe(node));
  }

  // A map's key that is not allowed, on the line of the key.
  [[noreturn]] void FailKey(const RawNode& value, const std::string& key_text,
                            const std::string& key, const std::string& expected) const {
    Fail(value.line, key, expected, "'" + key_text + "'");
  }

  [[noreturn]] void Fail(int line, const std::string& key, const std::string& expected,
                         const std::string& got) const {
    const std::string where = source_ + (line > 0 ? ":" + std::to_string(line) : std::string());
    throw SpecError(where + ": " + key + ": expected " + expected + ", got " + got);
  }

  static std::string Describe(const RawNode& node) {
    if (node.kind == RawNode::Kind::kNull || node.null_word) return "nothing";
    if (node.kind == RawNode::Kind::kSeq) return "a list";
    if (node.kind == RawNode::Kind::kMap) return "a map";
    return "'" + node.text + "'";
  }

  void CheckKeys(const RawNode& node, const std::string& key,
                 std::initializer_list<const char*> allowed) const {
    CheckKeys(node, key, std::vector<std::string>(allowed.begin(), allowed.end()));
  }

  void CheckKeys(const RawNode& node, const std::string& key,
                 const std::vector<std::string>& allowed) const {
    if (node.kind != RawNode::Kind::kMap) Fail(node, key, "a map");
    for (const auto& [k, value] : node.map) {
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        FailKey(value, k, Join(key, k),
                "one of the keys " + list + internal::DidYouMean(k, allowed));
      }
    }
  }

  // A declared field's value, by the field's type.
  void Read(const RawNode& node, const std::string& key, double* out) const {
    *out = Number(node, key);
  }
  void Read(const RawNode& node, const std::string& key, std::optional<double>* out) const {
    *out = Number(node, key);
  }
  void Read(const RawNode& node, const std::string& key, int* out) const { *out = Int(node, key); }
  void Read(const RawNode& node, const std::string& key, std::uint64_t* out) const {
    *out = Seed(node, key);
  }
  void Read(const RawNode& node, const std::string& key, bool* out) const {
    *out = Bool(node, key);
  }
  void Read(const RawNode& node, const std::string& key, std::string* out) const {
    *out = String(node, key);
  }
  void Read(const RawNode& node, const std::string& key, std::vector<std::string>* out) const {
    *out = Strings(node, key);
  }
  void Read(const RawNode& node, const std::string& key, std::vector<double>* out) const {
    *out = Numbers(node, key);
  }

  void Read(const RawNode& node, const std::string& key, TermArray* out) const {
    if (node.kind != RawNode::Kind::kMap) Fail(node, key, "a map from term names to weights");
    for (const auto& [name, value] : node.map) {
      const std::optional<Term> term = TermFromName(name);
      if (!term) {
        std::string names;
        for (int i = 0; i < kNumTerms; ++i) names += (i ? ", " : "") + std::string(TermName(i));
        FailKey(value, name, key, "a term name (" + names + ")");
      }
      (*out)[static_cast<std::size_t>(*term)] = Number(value, key + "." + name);
    }
  }
  void Read(const RawNode& node, const std::string& key, Aggregation* out) const {
    const std::optional<Aggregation> mode = AggregationFromName(String(node, key));
    if (!mode) Fail(node, key, "mean, mean_plus_kappa_std or worst_case");
    *out = *mode;
  }

  static std::string Join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }

  // Numbers and bools follow the one number grammar (phri/config/number_grammar.h), as the tree
  // typed them; a quoted or tagged scalar (a caveat) is neither.
  double Number(const RawNode& node, const std::string& key) const {
    if (!IsScalar(node)) Fail(node, key, "a number");
    const bool number = node.caveat == ScalarCaveat::kNone &&
                        (node.kind == RawNode::Kind::kInt || node.kind == RawNode::Kind::kDouble);
    if (!number || !std::isfinite(node.number)) Fail(node, key, "a finite number");
    return node.number;
  }

  int Int(const RawNode& node, const std::string& key) const {
    Number(node, key);
    if (node.kind != RawNode::Kind::kInt || node.integer < -1000000000 ||
        node.integer > 1000000000) {
      Fail(node, key, "an integer");
    }
    return static_cast<int>(node.integer);
  }

  std::uint64_t Seed(const RawNode& node, const std::string& key) const {
    if (node.kind != RawNode::Kind::kInt || node.caveat != ScalarCaveat::kNone ||
        node.integer < 0) {
      Fail(node, key, "a non-negative integer");
    }
    return static_cast<std::uint64_t>(node.integer);
  }

  bool Bool(const RawNode& node, const std::string& key) const {
    if (node.kind == RawNode::Kind::kBool && node.caveat == ScalarCaveat::kNone) {
      return node.boolean;
    }
    Fail(node, key, "true or false");
  }

  std::string String(const RawNode& node, const std::string& key) const {
    if (!IsScalar(node)) Fail(node, key, "a string");
    return node.text;
  }

  std::vector<std::string> Strings(const RawNode& node, const std::string& key) const {
    if (node.kind != RawNode::Kind::kSeq) Fail(node, key, "a list of names");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < node.seq.size(); ++i) {
      out.push_back(String(node.seq[i], key + "[" + std::to_string(i) + "]"));
    }
    return out;
  }

  std::vector<double> Numbers(const RawNode& node, const std::string& key) const {
    if (node.kind != RawNode::Kind::kSeq) Fail(node, key, "a list of numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < node.seq.size(); ++i) {
      out.push_back(Number(node.seq[i], key + "[" + std::to_string(i) + "]"));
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

void ApplyVariables(const Reader& r, const RawNode& node, bool only_listed,
                    std::vector<DecisionVariable>* variables) {
  if (node.kind != RawNode::Kind::kMap) {
    r.Fail(node, "variables", "a map from configuration keys to settings");
  }
  if (only_listed) variables->clear();
  for (const auto& [key, value] : node.map) {
    const std::string where = "variables." + key;
    if (!FindField(key)) {
      r.FailKey(value, key, "variables",
                "a double field of the configuration (e.g. human.mass, dynamic.k_d[0]; see "
                "docs/config.md)");
    }
    auto it = std::find_if(variables->begin(), variables->end(),
                           [&name = key](const DecisionVariable& v) { return v.key == name; });
    if (it == variables->end()) {
      variables->push_back(NewVariable(key));
      it = variables->end() - 1;
    }
    if (IsScalar(value)) {
      if (value.text == "fixed") {
        it->fixed = true;
      } else if (value.text == "free") {
        it->fixed = false;
      } else {
        r.Fail(value, where, "fixed, free or a map {lower, upper, fixed, value, start}");
      }
      continue;
    }
    r.CheckKeys(value, where, {"lower", "upper", "fixed", "value", "start"});
    if (const RawNode* v = Get(value, "lower")) it->lower = r.Number(*v, where + ".lower");
    if (const RawNode* v = Get(value, "upper")) it->upper = r.Number(*v, where + ".upper");
    if (const RawNode* v = Get(value, "fixed")) it->fixed = r.Bool(*v, where + ".fixed");
    const RawNode* fixed_value = Get(value, "value");
    const RawNode* start = Get(value, "start");
    if (fixed_value && start) {
      r.Fail(*start, where + ".start", "either value (fixed) or start (free), not both");
    }
    if (fixed_value) it->value = r.Number(*fixed_value, where + ".value");
    if (start) it->value = r.Number(*start, where + ".start");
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
  visit("evaluations", p.evaluations, SpecBounds{1}, "per share");
  visit("algorithm", p.algorithm, SpecBounds{}, "NLopt name");
}

// The optimizer section's scalar keys (its stages are a list of VisitStageFields maps).
template <class Spec, class Visitor>
void VisitOptimizerFields(Spec& s, Visitor&& visit) {
  visit("seed", s.seed, SpecBounds{}, "of the search");
  visit("threads", s.threads, SpecBounds{0}, "0: one per core");
  visit("checkpoint_every", s.checkpoint_every, SpecBounds{1}, "evaluations between checkpoints");
}

// The top level's scalar keys (its sections are the declarations above, read by
// ApplyTuningSpecYaml; `variables` and `only_listed_variables` are read by hand).
template <class Spec, class Visitor>
void VisitTopLevelFields(Spec& s, Visitor&& visit) {
  visit("name", s.name, SpecBounds{}, "the spec's name, in reports and the manifest");
  visit("description", s.description, SpecBounds{}, "free text");
}

// The cost section (CostWeights and AggregationOptions check the values).
template <class Cost, class Visitor>
void VisitCostFields(Cost& c, Visitor&& visit) {
  visit("comfort_share", c.weights.comfort_share, SpecBounds{}, "s of J = s C + (1 − s) E, in [0, 1]");
  visit("weights", c.weights.term, SpecBounds{}, "weight of each term inside its group (comfort or error), ≥ 0; a missing term keeps its weight");
  visit("aggregation", c.aggregation.mode, SpecBounds{}, "how a candidate's runs combine: mean, mean_plus_kappa_std (mean + κ std) or worst_case");
  visit("kappa", c.aggregation.kappa, SpecBounds{}, "κ of mean_plus_kappa_std, ≥ 0");
}
// clang-format on

// The top-level keys after the declared ones, in the order messages list them.
const std::initializer_list<const char*> kSectionKeys = {"variables",  "only_listed_variables",
                                                         "cost",       "constraints",
                                                         "bank",       "held_out",
                                                         "validation", "robustness",
                                                         "optimizer",  "pareto"};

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
void ReadDeclared(const Reader& r, const RawNode& node, const std::string& section,
                  Declaration&& declaration) {
  declaration([&](const char* key, auto& field, const SpecBounds&, const char*) {
    if (const RawNode* value = Get(node, key)) r.Read(*value, Reader::Join(section, key), &field);
  });
}

// A section that holds declared keys only.
template <class Declaration>
void ReadSection(const Reader& r, const RawNode& node, const std::string& section,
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
        problem = std::string(key) + " = " + FormatShortest(v) +
                  (std::isfinite(b.hi) ? " must be in [" + FormatShortest(b.lo) + ", " +
                                             FormatShortest(b.hi) + (b.hi_open ? ")" : "]")
                                       : " must be ≥ " + FormatShortest(b.lo));
      }
    }
  });
  return problem;
}

void ApplyBank(const Reader& r, const RawNode& node, const std::string& key, BankSpec* bank) {
  ReadSection(r, node, key, [&](auto&& visit) { VisitBankFields(*bank, visit); });
  const RawNode* generated = Get(node, "generated_runs");
  if (key != "bank" && generated) {  // generated runs are the tuning bank's own
    r.Fail(*generated, key + ".generated_runs",
           "no generated_runs (only the tuning bank takes generated runs)");
  }
}

StageOptions ReadStage(const Reader& r, const RawNode& node, const std::string& key) {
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
  // The declared bounds of the optimizer and pareto keys (the stages are checked below).
  if (const std::string p = BoundsProblem([&](auto&& v) { VisitOptimizerFields(*this, v); });
      !p.empty()) {
    return fail("optimizer." + p);
  }
  for (double s : pareto.comfort_shares) {
    if (!(s >= 0.0 && s <= 1.0)) return fail("pareto.comfort_shares must lie in [0, 1]");
  }
  if (const std::string p = BoundsProblem([&](auto&& v) { VisitParetoFields(pareto, v); });
      !p.empty()) {
    return fail("pareto." + p);
  }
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
    s.label = "pareto s=" + FormatShortest(share);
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
  internal::Problems problems(source);
  internal::TreeOptions options;
  options.allow_empty = true;
  const RawNode root = internal::ParseYamlTree(text, options, &problems);
  if (!problems.empty()) {
    std::string message;
    for (const std::string& line : problems.lines())
      message += (message.empty() ? "" : "\n") + line;
    throw SpecError(message);
  }
  if (root.kind == RawNode::Kind::kNull || root.null_word) return;  // an empty file changes nothing
  TuningSpec s = *spec;
  const auto top = [&](auto&& visit) { VisitTopLevelFields(s, visit); };
  r.CheckKeys(root, "", DeclaredKeys(top, kSectionKeys));
  ReadDeclared(r, root, "", top);
  const RawNode* only_node = Get(root, "only_listed_variables");
  const bool only = only_node ? r.Bool(*only_node, "only_listed_variables") : false;
  if (const RawNode* v = Get(root, "variables")) {
    ApplyVariables(r, *v, only, &s.variables);
  } else if (only) {
    r.Fail(*only_node, "only_listed_variables", "a variables section");
  }
  if (const RawNode* c = Get(root, "cost")) {
    ReadSection(r, *c, "cost", [&](auto&& visit) { VisitCostFields(s.cost, visit); });
  }
  if (const RawNode* c = Get(root, "constraints")) {
    ReadSection(r, *c, "constraints",
                [&](auto&& visit) { VisitConstraintFields(s.cost.constraints, visit); });
  }
  if (const RawNode* b = Get(root, "bank")) ApplyBank(r, *b, "bank", &s.bank);
  if (const RawNode* b = Get(root, "held_out")) ApplyBank(r, *b, "held_out", &s.held_out);
  if (const RawNode* v = Get(root, "validation")) {
    ReadSection(r, *v, "validation",
                [&](auto&& visit) { VisitValidationFields(s.validation, visit); });
  }
  if (const RawNode* b = Get(root, "robustness")) {
    ReadSection(r, *b, "robustness",
                [&](auto&& visit) { VisitRobustnessFields(s.robustness, visit); });
  }
  if (const RawNode* o = Get(root, "optimizer")) {
    const auto optimizer = [&](auto&& visit) { VisitOptimizerFields(s, visit); };
    r.CheckKeys(*o, "optimizer", DeclaredKeys(optimizer, {"stages"}));
    ReadDeclared(r, *o, "optimizer", optimizer);
    if (const RawNode* st = Get(*o, "stages")) {
      if (st->kind != RawNode::Kind::kSeq || st->seq.empty()) {
        r.Fail(*st, "optimizer.stages", "a non-empty list");
      }
      s.stages.clear();
      for (std::size_t i = 0; i < st->seq.size(); ++i) {
        s.stages.push_back(ReadStage(r, st->seq[i], "optimizer.stages[" + std::to_string(i) + "]"));
      }
    }
  }
  if (const RawNode* p = Get(root, "pareto")) {
    ReadSection(r, *p, "pareto", [&](auto&& visit) { VisitParetoFields(s.pareto, visit); });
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

namespace {

// A field's type and value as docs/tuning-spec.md shows them.
std::string DocType(double) { return "number"; }
std::string DocType(const std::optional<double>&) { return "number"; }
std::string DocType(int) { return "integer"; }
std::string DocType(std::uint64_t) { return "integer ≥ 0"; }
std::string DocType(bool) { return "true / false"; }
std::string DocType(const std::string&) { return "text"; }
std::string DocType(const std::vector<std::string>&) { return "list of names"; }
std::string DocType(const std::vector<double>&) { return "list of numbers"; }
std::string DocType(const TermArray&) { return "map: term → number"; }
std::string DocType(Aggregation) { return "name"; }

std::string DocValue(double v) { return "`" + FormatShortest(v) + "`"; }
std::string DocValue(const std::optional<double>& v) { return v ? DocValue(*v) : "(none)"; }
std::string DocValue(int v) { return "`" + std::to_string(v) + "`"; }
std::string DocValue(std::uint64_t v) { return "`" + std::to_string(v) + "`"; }
std::string DocValue(bool v) { return v ? "`true`" : "`false`"; }
std::string DocValue(const std::string& v) { return "`\"" + v + "\"`"; }
std::string DocValue(Aggregation v) { return std::string("`") + ToString(v) + "`"; }
template <class T>
std::string DocList(const std::vector<T>& values) {
  std::string text;
  for (const T& v : values) {
    if constexpr (std::is_same_v<T, double>) {
      text += (text.empty() ? "" : ", ") + FormatShortest(v);
    } else {
      text += (text.empty() ? "" : ", ") + v;
    }
  }
  return "`[" + text + "]`";
}
std::string DocValue(const std::vector<std::string>& v) { return DocList(v); }
std::string DocValue(const std::vector<double>& v) { return DocList(v); }
std::string DocValue(const TermArray& v) {
  std::string text;
  for (int i = 0; i < kNumTerms; ++i) {
    text += (i ? ", " : "") + std::string(TermName(i)) + ": " +
            FormatShortest(v[static_cast<std::size_t>(i)]);
  }
  return "`{" + text + "}`";
}

std::string DocBounds(const SpecBounds& b) {
  if (!std::isfinite(b.lo) && !std::isfinite(b.hi)) return "";
  if (!std::isfinite(b.hi)) return "≥ " + FormatShortest(b.lo);
  return "[" + FormatShortest(b.lo) + ", " + FormatShortest(b.hi) + (b.hi_open ? ")" : "]");
}

// One section's table: a row per declared key, with a default column per entry of `columns`
// (the tuning and held-out banks share their keys); declaration(column, visit) visits the
// column's values.
template <class Declaration>
std::string DocTable(const std::vector<std::string>& columns, Declaration&& declaration,
                     const std::string& extra_rows = "") {
  struct Row {
    std::string key, type, bounds, description;
    std::vector<std::string> values;
  };
  std::vector<Row> rows;
  for (std::size_t column = 0; column < columns.size(); ++column) {
    std::size_t row = 0;
    declaration(column, [&](const char* key, const auto& field, const SpecBounds& b,
                            const char* description) {
      if (column == 0) rows.push_back({key, DocType(field), DocBounds(b), description, {}});
      rows[row++].values.push_back(DocValue(field));
    });
  }
  std::string md = "| key | type |";
  for (const std::string& c : columns) md += " " + c + " |";
  md += " bounds | description |\n|---|---|";
  for (std::size_t i = 0; i < columns.size(); ++i) md += "---|";
  md += "---|---|\n";
  for (const Row& r : rows) {
    md += "| `" + r.key + "` | " + r.type + " |";
    for (const std::string& v : r.values) md += " " + v + " |";
    md += (r.bounds.empty() ? "" : " " + r.bounds) + " | " + r.description + " |\n";
  }
  return md + extra_rows + "\n";
}

}  // namespace

std::string TuningSpecDocsMarkdown() {
  const TuningSpec d = DefaultTuningSpec();
  const StageOptions stage;
  const std::vector<std::string> one = {"default"};
  std::string md =
      "<!-- Generated by `phri config docs --tuning-spec` from the declarations in "
      "tuning/phri/tuning/tuning_spec.{h,cc} (VisitBankFields and the like). Do not edit: a test "
      "compares this file with the generated text. -->\n"
      "# Tuning spec files\n\n"
      "A tuning spec says what `phri tune` searches, how it scores a candidate, on which runs and "
      "with which optimiser (the method: docs/tuning-method.md). `phri tune --profile NAME` "
      "reads `share/tuning/profiles/NAME.yaml` over the built-in defaults below, `--spec FILE` a "
      "file of yours over that; `share/tuning/default.yaml` writes every default out. Each "
      "section's keys are declared once in `tuning/phri/tuning/tuning_spec.{h,cc}` "
      "(`VisitBankFields`, `VisitStageFields`, …) with a description; that declaration drives "
      "reading, the bounds checks, the spec's JSON in the manifest and this page.\n\n"
      "A spec is a YAML map; every section and key is optional and a missing key keeps the value "
      "it had (the default, or the file read before). Reading is strict, through the same tree "
      "and number grammar as every phri file: an unknown key, a value of the wrong type or one "
      "out of range is refused with the file, the line and the key. A bounds column left empty "
      "means the section's own check applies (e.g. a stage's algorithm must be a supported "
      "one).\n\n"
      "```yaml\n"
      "name: elderly\n"
      "variables:\n"
      "  human.mass: {lower: 0.02, upper: 0.5}\n"
      "  obstacle.d_l: fixed\n"
      "cost: {comfort_share: 0.7}\n"
      "bank: {scenarios: [paper_corridor, door], operators: [elderly], operator_samples: 3}\n"
      "optimizer:\n"
      "  stages:\n"
      "    - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 120}\n"
      "    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 80}\n"
      "```\n\n";
  TuningSpec top = d;
  md += "## Top level\n\n" +
        DocTable(
            one, [&](std::size_t, auto&& visit) { VisitTopLevelFields(top, visit); },
            "| `variables` | map: configuration key → setting | the paper's ten gains free, "
            "the obstacle parameters fixed (share/tuning/default.yaml) | | the decision "
            "variables, merged by key into the list: each a double field of the "
            "configuration (docs/config.md) with `fixed`, `free` or a map {lower, upper, "
            "fixed, value, start}; a variable not in the list is bounded by its paper value "
            "÷/× 5 inside the field's bounds |\n"
            "| `only_listed_variables` | true / false | `false` | | true: the listed "
            "variables replace the list instead of being merged into it |\n");
  TuningSpec cost = d;
  md += "## `cost`\n\n" +
        DocTable(one, [&](std::size_t, auto&& visit) { VisitCostFields(cost.cost, visit); });
  TuningSpec constraints = d;
  md += "## `constraints`\n\n" + DocTable(one, [&](std::size_t, auto&& visit) {
          VisitConstraintFields(constraints.cost.constraints, visit);
        });
  md +=
      "## `bank` and `held_out`\n\n"
      "The tuning bank (every candidate is scored on it) and the held-out bank (for the report "
      "only, never seen by the optimiser) take the same keys.\n\n" +
      DocTable({"bank", "held_out"}, [&](std::size_t column, auto&& visit) {
        VisitBankFields(column == 0 ? d.bank : d.held_out, visit);
      });
  md += "## `validation`\n\n" + DocTable(one, [&](std::size_t, auto&& visit) {
          VisitValidationFields(d.validation, visit);
        });
  md += "## `robustness`\n\n" + DocTable(one, [&](std::size_t, auto&& visit) {
          VisitRobustnessFields(d.robustness, visit);
        });
  md += "## `optimizer`\n\n" +
        DocTable(
            one, [&](std::size_t, auto&& visit) { VisitOptimizerFields(d, visit); },
            "| `stages` | list of stage maps | GN_DIRECT_L (120), then LN_BOBYQA (80) | | "
            "the search's stages, in order (keys below); replaces the whole list |\n");
  md +=
      "### A stage of `optimizer.stages`\n\n"
      "The default column is a stage's when a key is left out.\n\n" +
      DocTable(one, [&](std::size_t, auto&& visit) { VisitStageFields(stage, visit); });
  md += "## `pareto`\n\n" +
        DocTable(one, [&](std::size_t, auto&& visit) { VisitParetoFields(d.pareto, visit); });
  md.pop_back();  // one newline at the end
  return md;
}

}  // namespace phri::tuning
