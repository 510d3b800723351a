#include "phri/tuning/tuning_spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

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
    if (!node.IsMap()) Fail(node, key, "a map");
    for (const auto& item : node) {
      const std::string k = item.first.Scalar();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return k == a; })) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        Fail(item.first, Join(key, k), "one of the keys " + list);
      }
    }
  }

  static std::string Join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }

  double Number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) Fail(node, key, "a number");
    const std::string& s = node.Scalar();
    try {
      std::size_t used = 0;
      const double v = std::stod(s, &used);
      if (used == s.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    Fail(node, key, "a finite number");
  }

  int Int(const YAML::Node& node, const std::string& key) const {
    const double v = Number(node, key);
    if (v != std::floor(v) || std::abs(v) > 1e9) Fail(node, key, "an integer");
    return static_cast<int>(v);
  }

  std::uint64_t Seed(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) Fail(node, key, "a non-negative integer");
    const std::string& s = node.Scalar();
    if (s.empty() ||
        !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      Fail(node, key, "a non-negative integer");
    }
    try {
      return std::stoull(s);
    } catch (const std::exception&) {
      Fail(node, key, "an integer below 2^64");
    }
  }

  bool Bool(const YAML::Node& node, const std::string& key) const {
    if (node.IsScalar() && (node.Scalar() == "true" || node.Scalar() == "false")) {
      return node.Scalar() == "true";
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

void ApplyBank(const Reader& r, const YAML::Node& node, const std::string& key, BankSpec* bank) {
  r.CheckKeys(node, key,
              {"scenarios", "operators", "operator_samples", "include_nominal", "operator_spread",
               "seed", "duration_s"});
  if (node["scenarios"]) bank->scenarios = r.Strings(node["scenarios"], key + ".scenarios");
  if (node["operators"]) bank->operators = r.Strings(node["operators"], key + ".operators");
  if (node["operator_samples"]) {
    bank->operator_samples = r.Int(node["operator_samples"], key + ".operator_samples");
  }
  if (node["include_nominal"]) {
    bank->include_nominal = r.Bool(node["include_nominal"], key + ".include_nominal");
  }
  if (node["operator_spread"]) {
    bank->operator_spread = r.Number(node["operator_spread"], key + ".operator_spread");
  }
  if (node["seed"]) bank->seed = r.Seed(node["seed"], key + ".seed");
  if (node["duration_s"]) bank->duration_s = r.Number(node["duration_s"], key + ".duration_s");
}

StageOptions ReadStage(const Reader& r, const YAML::Node& node, const std::string& key) {
  r.CheckKeys(node, key,
              {"label", "algorithm", "max_evaluations", "max_time_s", "xtol_rel", "ftol_rel",
               "initial_step", "population", "comfort_share", "starts"});
  StageOptions s;
  if (node["label"]) s.label = r.String(node["label"], key + ".label");
  if (node["algorithm"]) s.algorithm = r.String(node["algorithm"], key + ".algorithm");
  if (node["max_evaluations"]) {
    s.max_evaluations = r.Int(node["max_evaluations"], key + ".max_evaluations");
  }
  if (node["max_time_s"]) s.max_time_s = r.Number(node["max_time_s"], key + ".max_time_s");
  if (node["xtol_rel"]) s.xtol_rel = r.Number(node["xtol_rel"], key + ".xtol_rel");
  if (node["ftol_rel"]) s.ftol_rel = r.Number(node["ftol_rel"], key + ".ftol_rel");
  if (node["initial_step"]) s.initial_step = r.Number(node["initial_step"], key + ".initial_step");
  if (node["population"]) s.population = r.Int(node["population"], key + ".population");
  if (node["starts"]) s.starts = r.Int(node["starts"], key + ".starts");
  if (node["comfort_share"]) {
    s.comfort_share = r.Number(node["comfort_share"], key + ".comfort_share");
  }
  std::string error;
  if (!s.IsValid(&error)) r.Fail(node, key, "a valid stage (" + error + ")");
  return s;
}

nlohmann::json BankToJson(const BankSpec& b) {
  return {{"scenarios", b.scenarios},
          {"operators", b.operators},
          {"operator_samples", b.operator_samples},
          {"include_nominal", b.include_nominal},
          {"operator_spread", b.operator_spread},
          {"seed", b.seed},
          {"duration_s", b.duration_s}};
}

}  // namespace

bool BankSpec::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (operator_samples < 1 || operator_samples > 1000) {
    return fail("operator_samples must be in [1, 1000]");
  }
  if (!(operator_spread >= 0.0 && operator_spread < 1.0)) {
    return fail("operator_spread must be in [0, 1)");
  }
  if (!(duration_s >= 0.0) || !std::isfinite(duration_s)) return fail("duration_s must be ≥ 0");
  return true;
}

bool ValidationSpec::IsValid(std::string* error) const {
  if (runs < 0 || runs > 100000) {
    if (error) *error = "runs must be in [0, 100000]";
    return false;
  }
  return true;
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
  // The shipped routes' deliberate push into an obstacle keeps the monitor busy for about a tenth
  // of a run; gains that need it for more than a quarter lean on the backstop.
  spec.cost.constraints.max_monitor_fraction = 0.25;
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
    r.CheckKeys(c, "constraints",
                {"no_collision", "goal_in_time", "min_clearance_m", "max_speed",
                 "max_monitor_fraction", "max_comfort_ratio", "max_error_ratio", "design_condition",
                 "k_n_rho", "penalty", "failure_penalty"});
    ConstraintOptions& k = s.cost.constraints;
    if (c["no_collision"]) k.no_collision = r.Bool(c["no_collision"], "constraints.no_collision");
    if (c["goal_in_time"]) k.goal_in_time = r.Bool(c["goal_in_time"], "constraints.goal_in_time");
    if (c["min_clearance_m"]) {
      k.min_clearance_m = r.Number(c["min_clearance_m"], "constraints.min_clearance_m");
    }
    if (c["max_speed"]) k.max_speed = r.Number(c["max_speed"], "constraints.max_speed");
    if (c["max_monitor_fraction"]) {
      k.max_monitor_fraction =
          r.Number(c["max_monitor_fraction"], "constraints.max_monitor_fraction");
    }
    if (c["max_comfort_ratio"]) {
      k.max_comfort_ratio = r.Number(c["max_comfort_ratio"], "constraints.max_comfort_ratio");
    }
    if (c["max_error_ratio"]) {
      k.max_error_ratio = r.Number(c["max_error_ratio"], "constraints.max_error_ratio");
    }
    if (c["design_condition"]) {
      k.design_condition = r.Bool(c["design_condition"], "constraints.design_condition");
    }
    if (c["k_n_rho"]) k.k_n_rho = r.Number(c["k_n_rho"], "constraints.k_n_rho");
    if (c["penalty"]) k.penalty = r.Number(c["penalty"], "constraints.penalty");
    if (c["failure_penalty"]) {
      k.failure_penalty = r.Number(c["failure_penalty"], "constraints.failure_penalty");
    }
  }
  if (root["bank"]) ApplyBank(r, root["bank"], "bank", &s.bank);
  if (root["held_out"]) ApplyBank(r, root["held_out"], "held_out", &s.held_out);
  if (const YAML::Node v = root["validation"]) {
    r.CheckKeys(v, "validation", {"runs", "seed"});
    if (v["runs"]) s.validation.runs = r.Int(v["runs"], "validation.runs");
    if (v["seed"]) s.validation.seed = r.Seed(v["seed"], "validation.seed");
  }
  if (const YAML::Node b = root["robustness"]) {
    r.CheckKeys(b, "robustness",
                {"enabled", "phi_samples", "payload_factors", "seed", "covariance_scale"});
    if (b["enabled"]) s.robustness.enabled = r.Bool(b["enabled"], "robustness.enabled");
    if (b["phi_samples"])
      s.robustness.phi_samples = r.Int(b["phi_samples"], "robustness.phi_samples");
    if (b["payload_factors"]) {
      s.robustness.payload_factors = r.Numbers(b["payload_factors"], "robustness.payload_factors");
    }
    if (b["seed"]) s.robustness.seed = r.Seed(b["seed"], "robustness.seed");
    if (b["covariance_scale"]) {
      s.robustness.covariance_scale =
          r.Number(b["covariance_scale"], "robustness.covariance_scale");
    }
  }
  if (const YAML::Node o = root["optimizer"]) {
    r.CheckKeys(o, "optimizer", {"seed", "threads", "checkpoint_every", "stages"});
    if (o["seed"]) s.seed = r.Seed(o["seed"], "optimizer.seed");
    if (o["threads"]) s.threads = r.Int(o["threads"], "optimizer.threads");
    if (o["checkpoint_every"]) {
      s.checkpoint_every = r.Int(o["checkpoint_every"], "optimizer.checkpoint_every");
    }
    if (const YAML::Node st = o["stages"]) {
      if (!st.IsSequence() || st.size() == 0) r.Fail(st, "optimizer.stages", "a non-empty list");
      s.stages.clear();
      for (std::size_t i = 0; i < st.size(); ++i) {
        s.stages.push_back(ReadStage(r, st[i], "optimizer.stages[" + std::to_string(i) + "]"));
      }
    }
  }
  if (const YAML::Node p = root["pareto"]) {
    r.CheckKeys(p, "pareto", {"comfort_shares", "evaluations", "algorithm"});
    if (p["comfort_shares"]) {
      s.pareto.comfort_shares = r.Numbers(p["comfort_shares"], "pareto.comfort_shares");
    }
    if (p["evaluations"]) s.pareto.evaluations = r.Int(p["evaluations"], "pareto.evaluations");
    if (p["algorithm"]) s.pareto.algorithm = r.String(p["algorithm"], "pareto.algorithm");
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
  const ConstraintOptions& c = spec.cost.constraints;
  json stages = json::array();
  for (const StageOptions& s : spec.AllStages()) {
    json j{{"label", s.label},
           {"algorithm", s.algorithm},
           {"max_evaluations", s.max_evaluations},
           {"max_time_s", s.max_time_s}};
    j["comfort_share"] = s.comfort_share ? json(*s.comfort_share) : json(nullptr);
    if (s.starts != 1) j["starts"] = s.starts;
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
       {{"no_collision", c.no_collision},
        {"goal_in_time", c.goal_in_time},
        {"min_clearance_m", c.min_clearance_m},
        {"max_speed", c.max_speed},
        {"max_monitor_fraction", c.max_monitor_fraction},
        {"max_comfort_ratio", c.max_comfort_ratio},
        {"max_error_ratio", c.max_error_ratio},
        {"design_condition", c.design_condition},
        {"k_n_rho", c.k_n_rho},
        {"penalty", c.penalty},
        {"failure_penalty", c.failure_penalty}}},
      {"bank", BankToJson(spec.bank)},
      {"held_out", BankToJson(spec.held_out)},
      {"validation", {{"runs", spec.validation.runs}, {"seed", spec.validation.seed}}},
      {"robustness",
       {{"enabled", spec.robustness.enabled},
        {"phi_samples", spec.robustness.phi_samples},
        {"payload_factors", spec.robustness.payload_factors},
        {"seed", spec.robustness.seed},
        {"covariance_scale", spec.robustness.covariance_scale}}},
      {"optimizer",
       {{"seed", spec.seed},
        {"threads", spec.threads},
        {"checkpoint_every", spec.checkpoint_every},
        {"stages", stages}}},
  };
  return j.dump(2);
}

}  // namespace phri::tuning
