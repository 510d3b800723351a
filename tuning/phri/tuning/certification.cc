#include "phri/tuning/certification.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "phri/sim/random.h"
#include "phri/sim/scenario_family.h"
#include "phri/util/number_format.h"
#include "phri/util/share_path.h"
#include "phri/version.h"

namespace phri::tuning {
namespace {

using nlohmann::ordered_json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Tags of the seeds one bank seed gives (ASCII of the word), so each draw has its own stream.
constexpr std::uint64_t kSceneTag = 0x7363656e65ull;   // "scene"
constexpr std::uint64_t kPersonTag = 0x706572736full;  // "perso"
constexpr std::uint64_t kPlantTag = 0x706c616e74ull;   // "plant"
constexpr std::uint64_t kNoiseTag = 0x6e6f697365ull;   // "noise"

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

ordered_json Finite(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

// An index uniform in [0, n) from 64 random bits (the modulo bias, < n / 2^64, is far below
// anything a bootstrap of a few thousand resamples can show).
std::size_t UniformIndex(Random& rng, std::size_t n) {
  return static_cast<std::size_t>(rng.NextU64() % static_cast<std::uint64_t>(n));
}

// Quantile q of sorted values, linear interpolation between order statistics (type 7).
double Quantile(const std::vector<double>& sorted, double q) {
  const double h = (static_cast<double>(sorted.size()) - 1.0) * q;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// The statistics of one (re)sample: per-term ratio candidate / paper, then C, E, J.
struct Statistic {
  TermArray ratio{};  // a_c / a_p; a_c when a_p ≤ 0 (unnormalised, as CostModel)
  double comfort = 0.0, error = 0.0, total = 0.0;
};

class RatioComputer {
 public:
  RatioComputer(std::span<const TermArray> paper, std::span<const TermArray> candidate,
                const CostWeights& weights, const AggregationOptions& aggregation)
      : paper_(paper), candidate_(candidate), weights_(weights), aggregation_(aggregation) {
    p_.reserve(paper.size());
    c_.reserve(paper.size());
  }

  // `index` lists the pairs of the sample (with repeats); empty = all pairs, in order.
  Statistic Compute(const std::vector<std::size_t>& index) {
    Statistic s;
    double comfort_w = 0.0, error_w = 0.0;
    for (int i = 0; i < kNumTerms; ++i) {
      const auto k = static_cast<std::size_t>(i);
      p_.clear();
      c_.clear();
      const std::size_t n = index.empty() ? paper_.size() : index.size();
      for (std::size_t r = 0; r < n; ++r) {
        const std::size_t at = index.empty() ? r : index[r];
        p_.push_back(paper_[at][k]);
        c_.push_back(candidate_[at][k]);
      }
      const double a_p = AggregateValues(p_, aggregation_);
      const double a_c = AggregateValues(c_, aggregation_);
      // As CostModel: a term that is 0 at the paper's gains is used unnormalised.
      s.ratio[k] = a_c / (a_p > 0.0 && std::isfinite(a_p) ? a_p : 1.0);
      const double w = weights_.term[k];
      if (IsComfortTerm(i)) {
        s.comfort += w * s.ratio[k];
        comfort_w += w;
      } else {
        s.error += w * s.ratio[k];
        error_w += w;
      }
    }
    s.comfort /= comfort_w;
    s.error /= error_w;
    s.total = weights_.comfort_share * s.comfort + (1.0 - weights_.comfort_share) * s.error;
    return s;
  }

  // Whether the paper's aggregate of term k over all pairs is > 0 (the ratio is defined).
  bool Defined(int k) {
    p_.clear();
    for (const TermArray& t : paper_) p_.push_back(t[static_cast<std::size_t>(k)]);
    const double a_p = AggregateValues(p_, aggregation_);
    return a_p > 0.0 && std::isfinite(a_p);
  }

 private:
  std::span<const TermArray> paper_, candidate_;
  CostWeights weights_;
  AggregationOptions aggregation_;
  std::vector<double> p_, c_;
};

RatioInterval Interval(double ratio, std::vector<double>* values, double confidence) {
  RatioInterval out{ratio, kNaN, kNaN};
  if (!std::isfinite(ratio)) return out;
  if (std::any_of(values->begin(), values->end(), [](double v) { return std::isnan(v); })) {
    return out;
  }
  std::sort(values->begin(), values->end());
  const double alpha = 1.0 - confidence;
  out.low = Quantile(*values, 0.5 * alpha);
  out.high = Quantile(*values, 1.0 - 0.5 * alpha);
  return out;
}

void Summarise(CertifiedController* c) {
  c->failed_runs = c->collision_runs = c->goals_reached = 0;
  c->min_clearance_m = std::numeric_limits<double>::infinity();
  c->monitor_limited_s = c->monitor_limited_fraction = 0.0;
  for (const RunMetrics& m : c->runs) {
    if (!IsUsableRun(m)) {
      ++c->failed_runs;
      continue;
    }
    if (m.collisions > 0) ++c->collision_runs;
    if (m.reached_goal) ++c->goals_reached;
    c->min_clearance_m = std::min(c->min_clearance_m, m.min_clearance_m);
    c->monitor_limited_s += m.monitor_limited_s;
    c->monitor_limited_fraction = std::max(c->monitor_limited_fraction, m.monitor_limited_fraction);
  }
}

// Scene `index` of `family` for each task, on `threads` threads (≤ 0: one per core). Each scene
// draws from its own stream, so the result does not depend on the thread count.
std::vector<GeneratedScenario> GenerateScenes(const std::vector<std::pair<std::string, int>>& tasks,
                                              std::uint64_t seed, const FamilyOptions& options,
                                              int threads) {
  std::vector<GeneratedScenario> out(tasks.size());
  std::vector<std::exception_ptr> errors(tasks.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t t = next++; t < tasks.size(); t = next++) {
      try {
        out[t] = GenerateFamilyScenario(tasks[t].first, seed, tasks[t].second, options);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    }
  };
  const int n = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (int k = 1; k < std::min<int>(n, static_cast<int>(tasks.size())); ++k)
    pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return out;
}

}  // namespace

std::string FormatInterval(const RatioInterval& r, int digits) {
  if (!std::isfinite(r.ratio)) return "–";
  if (!std::isfinite(r.low) || !std::isfinite(r.high)) return FormatSignificant(r.ratio, digits);
  return FormatSignificant(r.ratio, digits) + " [" + FormatSignificant(r.low, digits) + ", " +
         FormatSignificant(r.high, digits) + "]";
}

bool BootstrapOptions::IsValid(std::string* error) const {
  if (resamples < 1 || resamples > 1000000) {
    if (error) *error = "bootstrap resamples must be in [1, 1000000]";
    return false;
  }
  if (!(confidence > 0.0 && confidence < 1.0)) {
    if (error) *error = "bootstrap confidence must be in (0, 1)";
    return false;
  }
  return true;
}

bool CertificationOptions::IsValid(std::string* error) const {
  if (runs < 1 || runs > 100000) {
    if (error) *error = "runs = " + std::to_string(runs) + " must be in [1, 100000]";
    return false;
  }
  return bootstrap.IsValid(error);
}

std::vector<std::string> BankScenarioTexts(const TuningSpec& spec) {
  std::vector<std::string> texts;
  const std::string exe = CurrentExecutablePath();
  for (const BankSpec* bank : {&spec.bank, &spec.held_out}) {
    for (const std::string& name : bank->scenarios) {
      texts.push_back(ReadText(ResolveShareFile(name, "scenarios", ".yaml", exe)));
    }
  }
  return texts;
}

CertificationBank MakeCertificationBank(const TuningSpec& spec, const RobotParams& nominal,
                                        const std::optional<Matrix6>& covariance,
                                        const Footprint& footprint,
                                        const CertificationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("certification: " + error);
  if (spec.bank.operators.empty()) {
    throw std::invalid_argument("certification: the profile's bank names no operator");
  }
  CertificationBank out;
  out.seed = options.seed;
  out.scene_seed = CombineSeed(options.seed, {kSceneTag});
  out.plant_seed = CombineSeed(options.seed, {kPlantTag});
  out.noise_seed = CombineSeed(options.seed, {kNoiseTag});
  // Other people than the tuning and held-out banks': SampleOperator draws from the seed.
  out.person_seed = CombineSeed(options.seed, {kPersonTag});
  while (out.person_seed == spec.bank.seed || out.person_seed == spec.held_out.seed) {
    out.person_seed = CombineSeed(out.person_seed, {1});
  }
  out.operator_spread = spec.bank.operator_spread;

  const std::string exe = CurrentExecutablePath();
  auto bank = std::make_shared<SimulationBank>();
  for (const std::string& name : spec.bank.operators) {
    bank->operators.push_back(
        LoadOperatorProfile(ResolveShareFile(name, "operators", ".yaml", exe)));
  }
  bank->plants = {{"nominal", nominal}};

  out.payload_factors = {1.0};
  if (spec.robustness.enabled) {
    for (double f : spec.robustness.payload_factors) {
      if (std::find(out.payload_factors.begin(), out.payload_factors.end(), f) ==
          out.payload_factors.end()) {
        out.payload_factors.push_back(f);
      }
    }
  }
  // One φ draw per run, from the covariance the controller file's identification gives.
  std::vector<PlantVariant> draws;
  if (covariance) {
    RobustnessOptions r;
    r.enabled = true;
    r.phi_samples = options.runs;
    r.seed = out.plant_seed;
    r.covariance_scale = spec.robustness.covariance_scale;
    draws = MakePlantVariants(nominal, covariance, r);  // [0] nominal, then the draws
    out.phi_from_covariance = true;
  } else {
    out.notes.push_back(
        "no identification covariance for the controller file: every run on its phi");
  }

  const std::vector<std::string> tuning_texts = BankScenarioTexts(spec);
  const std::vector<std::string> families = ScenarioFamilyNames();
  std::vector<int> next_scene(families.size(), 0);
  FamilyOptions family_options;
  family_options.footprint = footprint;
  // The scenes the runs take unless some are skipped, drawn in parallel (the slow part of the
  // bank); a skipped scene's replacement is drawn below, in order.
  std::vector<std::pair<std::string, int>> tasks;
  for (int i = 0; i < options.runs; ++i) {
    const std::size_t f = static_cast<std::size_t>(i) % families.size();
    tasks.emplace_back(families[f], i / static_cast<int>(families.size()));
  }
  std::vector<GeneratedScenario> drawn =
      GenerateScenes(tasks, out.scene_seed, family_options, options.threads);
  const std::size_t num_payloads = out.payload_factors.size();

  for (int i = 0; i < options.runs; ++i) {
    const std::size_t f = static_cast<std::size_t>(i) % families.size();
    const std::size_t j = static_cast<std::size_t>(i) / families.size();  // the family's j-th run
    CertificationRun run;
    run.family = families[f];
    GeneratedScenario scene;
    for (;;) {
      const int index = next_scene[f]++;
      const std::size_t task = static_cast<std::size_t>(index) * families.size() + f;
      scene = task < drawn.size()
                  ? std::move(drawn[task])
                  : GenerateFamilyScenario(run.family, out.scene_seed, index, family_options);
      if (std::find(tuning_texts.begin(), tuning_texts.end(), scene.yaml) == tuning_texts.end()) {
        break;
      }
      out.skipped_scenes.push_back(scene.scenario.name);
    }
    run.scene_index = next_scene[f] - 1;
    run.scene = scene.scenario.name;
    run.latency_samples = static_cast<int>(j % 2);
    run.payload_factor = out.payload_factors[(j / 2) % num_payloads];
    run.operator_index = static_cast<int>((j / (2 * num_payloads)) % bank->operators.size());
    run.person_sample = i + 1;
    run.phi_draw = covariance ? i + 1 : 0;

    const RobotParams phi =
        run.phi_draw > 0 ? draws[static_cast<std::size_t>(run.phi_draw)].phi : nominal;
    Scenario scenario = std::move(scene.scenario);
    scenario.plant_params = WithPayload(phi, run.payload_factor);
    const OperatorProfile person =
        SampleOperator(bank->operators[static_cast<std::size_t>(run.operator_index)],
                       out.operator_spread, out.person_seed, run.operator_index, run.person_sample);

    RunSpec spec_run;
    spec_run.index = i;
    spec_run.scenario = i;
    spec_run.operator_profile = run.operator_index;
    spec_run.operator_sample = run.person_sample;
    spec_run.plant_variant = 0;  // the plant is the scenario's own
    spec_run.seed = CombineSeed(out.noise_seed, {static_cast<std::uint64_t>(i)});
    spec_run.command_delay_samples = run.latency_samples;
    spec_run.label = run.scene + "/" + person.name +
                     (run.payload_factor != 1.0 ? "/payload×" + FormatShortest(run.payload_factor)
                                                : std::string()) +
                     (run.phi_draw > 0 ? "/phi#" + std::to_string(run.phi_draw) : std::string()) +
                     "/latency" + std::to_string(run.latency_samples);
    bank->scenarios.push_back(std::move(scenario));
    bank->run_operators.push_back(person);
    bank->runs.push_back(std::move(spec_run));
    out.runs.push_back(std::move(run));
  }
  out.simulation = std::move(bank);
  return out;
}

PairedRatios PairedBootstrap(std::span<const TermArray> paper, std::span<const TermArray> candidate,
                             const CostWeights& weights, const AggregationOptions& aggregation,
                             const BootstrapOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!weights.IsValid(&error)) throw std::invalid_argument(error);
  if (paper.size() != candidate.size() || paper.empty()) {
    throw std::invalid_argument(
        "the paired bootstrap needs as many candidate runs as paper runs "
        "(and at least one)");
  }
  RatioComputer computer(paper, candidate, weights, aggregation);
  const Statistic point = computer.Compute({});

  const std::size_t n = paper.size();
  const auto b = static_cast<std::size_t>(options.resamples);
  std::vector<std::vector<double>> values(kNumTerms + 3, std::vector<double>(b));
  Random rng(options.seed, /*stream=*/31);
  std::vector<std::size_t> index(n);
  for (std::size_t s = 0; s < b; ++s) {
    for (std::size_t& at : index) at = UniformIndex(rng, n);
    const Statistic st = computer.Compute(index);
    for (std::size_t k = 0; k < st.ratio.size(); ++k) values[k][s] = st.ratio[k];
    values[kNumTerms][s] = st.comfort;
    values[kNumTerms + 1][s] = st.error;
    values[kNumTerms + 2][s] = st.total;
  }
  PairedRatios out;
  out.pairs = static_cast<int>(n);
  out.resamples = options.resamples;
  for (int i = 0; i < kNumTerms; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.terms[k] = computer.Defined(i) ? Interval(point.ratio[k], &values[k], options.confidence)
                                       : RatioInterval{kNaN, kNaN, kNaN};
  }
  out.comfort = Interval(point.comfort, &values[kNumTerms], options.confidence);
  out.error = Interval(point.error, &values[kNumTerms + 1], options.confidence);
  out.total = Interval(point.total, &values[kNumTerms + 2], options.confidence);
  return out;
}

CertificationResult Certify(BankEvaluator& evaluator, const ControllerConfig& paper,
                            const ControllerConfig& candidate, const CostOptions& cost,
                            const BootstrapOptions& bootstrap) {
  std::string error;
  if (!cost.IsValid(&error)) throw std::invalid_argument("cost options: " + error);
  CertificationResult result;
  result.paper.runs = evaluator.EvaluateAll(paper);
  result.candidate.runs = evaluator.EvaluateAll(candidate);
  Summarise(&result.paper);
  Summarise(&result.candidate);

  // The statistics compare the same runs: a run either controller failed is left out (and a
  // failed run of the candidate is itself a failure below).
  std::vector<RunMetrics> paper_pairs, candidate_pairs;
  std::vector<TermArray> paper_terms, candidate_terms;
  for (std::size_t r = 0; r < result.paper.runs.size(); ++r) {
    const RunMetrics& p = result.paper.runs[r];
    const RunMetrics& c = result.candidate.runs[r];
    if (!IsUsableRun(p) || !IsUsableRun(c)) {
      result.unpaired_runs.push_back(static_cast<int>(r));
      continue;
    }
    paper_pairs.push_back(p);
    candidate_pairs.push_back(c);
    paper_terms.push_back(p.terms);
    candidate_terms.push_back(c.terms);
  }
  const std::vector<RunSpec>& runs = evaluator.runs();
  if (result.candidate.failed_runs > 0) {
    std::string first;
    for (std::size_t r = 0; r < result.candidate.runs.size() && first.empty(); ++r) {
      const RunMetrics& m = result.candidate.runs[r];
      if (!IsUsableRun(m)) {
        first = runs[r].label + ": " + (m.ok ? std::string("non-finite metrics") : m.failure);
      }
    }
    result.failures.push_back("runs_failed: " + std::to_string(result.candidate.failed_runs) +
                              " of " + std::to_string(runs.size()) + " runs failed (first " +
                              first + ")");
  }
  if (paper_pairs.empty()) {
    result.failures.push_back("no_runs: no run completed with both controllers");
    return result;
  }
  const CostModel model(cost.weights, cost.constraints, cost.aggregation,
                        AggregateTerms(paper_pairs, cost.aggregation),
                        MonitorFractions(paper_pairs));
  result.paper.cost = model.Evaluate(paper_pairs, paper);
  result.candidate.cost = model.Evaluate(candidate_pairs, candidate);
  if (!result.candidate.cost.ok) {
    result.failures.push_back("cost: " + result.candidate.cost.message);
    return result;
  }
  if (result.paper.cost.ok) {
    result.paper.constraints = CheckConstraints(result.paper.cost, paper, cost.constraints);
  }
  result.candidate.constraints =
      CheckConstraints(result.candidate.cost, candidate, cost.constraints);
  for (const ConstraintCheck& c : result.candidate.constraints) {
    if (!c.holds()) result.failures.push_back(c.name + ": " + c.text);
  }
  result.ratios =
      PairedBootstrap(paper_terms, candidate_terms, cost.weights, cost.aggregation, bootstrap);
  return result;
}

std::optional<PairedRatios> PairedRatiosOf(
    const CertificationOutcome& outcome, const CostOptions& cost,
    const std::function<bool(const CertificationRun&)>& keep) {
  const CertificationResult& r = outcome.result;
  std::vector<TermArray> paper, candidate;
  for (std::size_t i = 0;
       i < outcome.bank.runs.size() && i < r.paper.runs.size() && i < r.candidate.runs.size();
       ++i) {
    if (!keep(outcome.bank.runs[i])) continue;
    if (!IsUsableRun(r.paper.runs[i]) || !IsUsableRun(r.candidate.runs[i])) continue;
    paper.push_back(r.paper.runs[i].terms);
    candidate.push_back(r.candidate.runs[i].terms);
  }
  if (paper.empty()) return std::nullopt;
  return PairedBootstrap(paper, candidate, cost.weights, cost.aggregation,
                         outcome.options.bootstrap);
}

namespace {

std::string ReportJson(const CertificationReportInput& in, bool with_runs) {
  if (!in.bank || !in.result || !in.cost) {
    throw std::invalid_argument("a certification report needs the bank, result and cost");
  }
  const CertificationBank& bank = *in.bank;
  const CertificationResult& result = *in.result;
  const SimulationBank& simulation = *bank.simulation;
  auto interval = [](const RatioInterval& r) {
    return ordered_json{
        {"ratio", Finite(r.ratio)}, {"low", Finite(r.low)}, {"high", Finite(r.high)}};
  };

  ordered_json j;
  j["schema"] = kCertificationSchema;
  j["phri_version"] = kVersion;
  j["git_commit"] = kGitCommit;
  j["profile"] = in.profile;
  j["spec_sources"] = in.spec_sources;
  j["config_file"] = in.config_file;
  j["config_sha256"] = in.config_sha256;
  j["identification_report"] = in.identification_report;
  j["certified"] = result.certified();
  j["failures"] = result.failures;

  std::map<std::string, int> per_family;
  std::map<std::string, int> per_latency;
  ordered_json run_list = ordered_json::array();
  for (std::size_t r = 0; r < bank.runs.size(); ++r) {
    const CertificationRun& c = bank.runs[r];
    const RunSpec& s = simulation.runs[r];
    ++per_family[c.family];
    ++per_latency[std::to_string(c.latency_samples)];
    auto outcome = [&](const RunMetrics& m) {
      if (!IsUsableRun(m)) return ordered_json{{"ok", false}, {"failure", m.failure}};
      return ordered_json{{"ok", true},
                          {"reached_goal", m.reached_goal},
                          {"collisions", m.collisions},
                          {"min_clearance_m", Finite(m.min_clearance_m)},
                          {"monitor_limited_s", Finite(m.monitor_limited_s)}};
    };
    run_list.push_back({{"index", s.index},
                        {"label", s.label},
                        {"family", c.family},
                        {"scene", c.scene},
                        {"scene_index", c.scene_index},
                        {"person", simulation.run_operators[r].name},
                        {"person_sample", c.person_sample},
                        {"payload_factor", c.payload_factor},
                        {"phi_draw", c.phi_draw},
                        {"latency_samples", c.latency_samples},
                        {"noise_seed", s.seed},
                        {"paper", outcome(result.paper.runs[r])},
                        {"controller", outcome(result.candidate.runs[r])}});
  }
  ordered_json operators = ordered_json::array();
  for (const OperatorProfile& o : simulation.operators) operators.push_back(o.name);
  j["bank"] = {{"runs", bank.runs.size()},
               {"seed", bank.seed},
               {"scene_seed", bank.scene_seed},
               {"person_seed", bank.person_seed},
               {"plant_seed", bank.plant_seed},
               {"noise_seed", bank.noise_seed},
               {"families", per_family},
               {"latency_samples", per_latency},
               {"operators", operators},
               {"operator_spread", bank.operator_spread},
               {"payload_factors", bank.payload_factors},
               {"phi_from_covariance", bank.phi_from_covariance},
               {"skipped_scenes", bank.skipped_scenes}};
  if (with_runs) j["bank"]["list"] = run_list;

  const CostOptions& cost = *in.cost;
  ordered_json terms = ordered_json::array();
  for (int i = 0; i < kNumTerms; ++i) {
    const auto k = static_cast<std::size_t>(i);
    ordered_json t = {{"name", TermName(i)},
                      {"unit", TermUnit(i)},
                      {"group", IsComfortTerm(i) ? "comfort" : "error"},
                      {"weight", cost.weights.term[k]},
                      {"paper", Finite(result.paper.cost.raw[k])},
                      {"controller", Finite(result.candidate.cost.raw[k])}};
    t.update(interval(result.ratios.terms[k]));
    terms.push_back(t);
  }
  j["statistics"] = {{"aggregation", ToString(cost.aggregation.mode)},
                     {"kappa", cost.aggregation.kappa},
                     {"comfort_share", cost.weights.comfort_share},
                     {"bootstrap",
                      {{"method", "paired percentile"},
                       {"resamples", in.bootstrap.resamples},
                       {"seed", in.bootstrap.seed},
                       {"confidence", in.bootstrap.confidence}}},
                     {"pairs", result.ratios.pairs},
                     {"unpaired_runs", result.unpaired_runs}};
  j["terms"] = terms;
  j["comfort"] = interval(result.ratios.comfort);
  j["error"] = interval(result.ratios.error);
  j["total"] = interval(result.ratios.total);

  auto safety = [&](const CertifiedController& c) {
    return ordered_json{{"runs", c.runs.size()},
                        {"failed_runs", c.failed_runs},
                        {"collision_runs", c.collision_runs},
                        {"goals_reached", c.goals_reached},
                        {"min_clearance_m", Finite(c.min_clearance_m)},
                        {"max_speed", Finite(c.cost.max_speed)},
                        {"monitor_limited_s", Finite(c.monitor_limited_s)},
                        {"monitor_limited_fraction", Finite(c.monitor_limited_fraction)},
                        {"tracking_error_u", Finite(c.cost.tracking_error_u)}};
  };
  j["safety"] = {{"paper", safety(result.paper)}, {"controller", safety(result.candidate)}};

  ordered_json constraints = ordered_json::array();
  for (std::size_t c = 0; c < result.candidate.constraints.size(); ++c) {
    const ConstraintCheck& k = result.candidate.constraints[c];
    ordered_json item = {{"name", k.name},
                         {"limit", Finite(k.limit)},
                         {"value", Finite(k.value)},
                         {"holds", k.holds()},
                         {"text", k.text}};
    for (const ConstraintCheck& p : result.paper.constraints) {
      if (p.name != k.name) continue;
      item["paper_value"] = Finite(p.value);
      item["paper_holds"] = p.holds();
    }
    constraints.push_back(item);
  }
  j["constraints"] = constraints;
  std::vector<std::string> notes = bank.notes;
  notes.insert(notes.end(), in.notes.begin(), in.notes.end());
  j["notes"] = notes;
  return j.dump(2) + "\n";
}

}  // namespace

std::string CertificationReportJson(const CertificationReportInput& in) {
  return ReportJson(in, /*with_runs=*/true);
}

std::string CertificationSummaryJson(const CertificationReportInput& in) {
  return ReportJson(in, /*with_runs=*/false);
}

std::string CertificationReportMarkdown(const CertificationReportInput& in) {
  if (!in.bank || !in.result || !in.cost) {
    throw std::invalid_argument("CertificationReportMarkdown needs the bank, result and cost");
  }
  const CertificationBank& bank = *in.bank;
  const CertificationResult& r = *in.result;
  std::ostringstream out;
  const std::string file = in.config_file.empty() ? "(preset)" : in.config_file;
  out << "# Certification of `" << file << "` for profile " << in.profile << "\n\n";
  out << "**" << (r.certified() ? "Certified" : "Not certified") << "**: "
      << (r.certified() ? "every constraint of the profile holds"
                        : std::to_string(r.failures.size()) + " failure(s)")
      << " on " << bank.runs.size() << " runs (seed " << bank.seed << ").\n\n";
  for (const std::string& f : r.failures) out << "- " << f << "\n";
  if (!r.failures.empty()) out << "\n";

  out << "## Cost against the paper's gains\n\n"
      << "Ratio controller / paper of each term (" << ToString(in.cost->aggregation.mode)
      << " over the runs) with its " << FormatShortest(100.0 * in.bootstrap.confidence)
      << " % paired bootstrap interval (" << in.bootstrap.resamples << " resamples, seed "
      << in.bootstrap.seed << "); < 1 is better than the paper.\n\n";
  out << "| term | group | paper | controller | ratio | interval |\n|---|---|---|---|---|---|\n";
  for (int i = 0; i < kNumTerms; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const RatioInterval& t = r.ratios.terms[k];
    out << "| `" << TermName(i) << "` | " << (IsComfortTerm(i) ? "comfort" : "error") << " | "
        << FormatReported(r.paper.cost.raw[k], "–") << " " << TermUnit(i) << " | "
        << FormatReported(r.candidate.cost.raw[k], "–") << " " << TermUnit(i) << " | "
        << FormatReported(t.ratio, "–") << " | " << FormatReported(t.low, "–") << " – "
        << FormatReported(t.high, "–") << " |\n";
  }
  for (const auto& [name, t] :
       {std::pair{"comfort C", r.ratios.comfort}, std::pair{"error E", r.ratios.error},
        std::pair{"total J", r.ratios.total}}) {
    out << "| **" << name << "** | | 1 | " << FormatReported(t.ratio, "–") << " | "
        << FormatReported(t.ratio, "–") << " | " << FormatReported(t.low, "–") << " – "
        << FormatReported(t.high, "–") << " |\n";
  }

  out << "\n## Safety\n\n| | paper | controller |\n|---|---|---|\n";
  auto row = [&](const char* name, const std::string& p, const std::string& c) {
    out << "| " << name << " | " << p << " | " << c << " |\n";
  };
  const std::string runs = " of " + std::to_string(bank.runs.size());
  row("runs with a collision", std::to_string(r.paper.collision_runs) + runs,
      std::to_string(r.candidate.collision_runs) + runs);
  row("goals reached", std::to_string(r.paper.goals_reached) + runs,
      std::to_string(r.candidate.goals_reached) + runs);
  row("failed runs", std::to_string(r.paper.failed_runs), std::to_string(r.candidate.failed_runs));
  row("minimum clearance [m]", FormatReported(r.paper.min_clearance_m, "–"),
      FormatReported(r.candidate.min_clearance_m, "–"));
  row("collision monitor limited [s, all runs]", FormatReported(r.paper.monitor_limited_s, "–"),
      FormatReported(r.candidate.monitor_limited_s, "–"));
  row("… worst run's share [%]", FormatReported(100.0 * r.paper.monitor_limited_fraction, "–"),
      FormatReported(100.0 * r.candidate.monitor_limited_fraction, "–"));

  out << "\n## Constraints of the profile\n\n| constraint | limit | paper | controller | holds |\n"
         "|---|---|---|---|---|\n";
  for (const ConstraintCheck& c : r.candidate.constraints) {
    std::string paper = "–";
    for (const ConstraintCheck& p : r.paper.constraints) {
      if (p.name == c.name) paper = FormatReported(p.value, "–") + (p.holds() ? "" : " (fails)");
    }
    out << "| `" << c.name << "` | " << FormatReported(c.limit, "–") << " | " << paper << " | "
        << FormatReported(c.value, "–") << " | " << (c.holds() ? "yes" : "**no**") << " |\n";
  }

  std::map<std::string, int> per_family;
  int latency = 0;
  for (const CertificationRun& c : bank.runs) {
    ++per_family[c.family];
    latency += c.latency_samples;
  }
  out << "\n## Bank\n\n"
      << bank.runs.size() << " runs, none of them in the tuning or held-out "
      << "banks: generated scenes (";
  bool first = true;
  for (const auto& [family, count] : per_family) {
    out << (first ? "" : ", ") << family << " " << count;
    first = false;
  }
  out << "), people sampled around the profile (spread " << FormatShortest(bank.operator_spread)
      << "), payload factors";
  for (double f : bank.payload_factors) out << " " << FormatShortest(f);
  out << (bank.phi_from_covariance ? ", phi drawn from the identification covariance"
                                   : ", the file's phi")
      << ", controller latency of one sample in " << latency << " runs.\n";
  std::vector<std::string> notes = bank.notes;
  notes.insert(notes.end(), in.notes.begin(), in.notes.end());
  if (!notes.empty()) out << "\n";
  for (const std::string& n : notes) out << "- " << n << "\n";
  return out.str();
}

}  // namespace phri::tuning
