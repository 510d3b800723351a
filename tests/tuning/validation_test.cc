// Tests of the validation bank and what it decides: the bank shares no scene, person or noise
// seed with the tuning, held-out and certification banks; the candidates are distinct feasible
// points including the tuning bank's best; the pick is the lowest J on the validation bank (the
// tuning bank's best when both banks agree); the sensitivity of a variable that does not enter
// the runs is exactly 0 and of one that does is not; everything is the same at any thread count.
#include "phri/tuning/validation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "common/same_bits.h"
#include "common/temp_files.h"
#include "phri/sim/scenario_family.h"
#include "phri/tuning/pareto.h"
#include "phri/tuning/session.h"
#include "tuning/synthetic_evaluator.h"

namespace phri::tuning {
namespace {

using test::SyntheticOptions;
using test::SyntheticProblem;
using test::SyntheticVariables;

using test::SameBits;

TuningSummary SmallSearch(const TuningProblem& problem) {
  TunerOptions o;
  o.stages[0].max_evaluations = 30;
  o.stages[1].max_evaluations = 20;
  return Tune(problem, o);
}

double Probe(const Scenario& s) {
  const Point p = s.route.front().point;
  return p.x + 10.0 * p.y + s.goal.centre.x + s.map.Distance(s.footprint.At(Pose2{p.x, p.y, 0.0}));
}

TEST(Validation, BankSharesNoSceneNoPersonAndNoSeedWithTheOtherBanks) {
  TuningSpec spec = LoadTuningSpec("healthy", "");
  spec.validation.runs = 12;
  const Footprint footprint = FamilyOptions::DefaultFamilyFootprint();
  const CertificationBank validation =
      MakeValidationBank(spec, PaperPreset().robot, std::nullopt, footprint, 1);
  CertificationOptions certification_options;
  certification_options.runs = 12;
  certification_options.seed = spec.validation.seed;  // the same number: still other draws
  const CertificationBank certification = MakeCertificationBank(
      spec, PaperPreset().robot, std::nullopt, footprint, certification_options);
  const SimulationBank tuning = MakeSimulationBank(spec.bank, {{"nominal", PaperPreset().robot}});
  const SimulationBank held = MakeSimulationBank(spec.held_out, {{"nominal", PaperPreset().robot}});

  std::set<std::string> names;
  std::set<std::uint64_t> seeds;
  std::set<double> speed_gains, probes;
  for (const SimulationBank* b : {&tuning, &held, certification.simulation.get()}) {
    for (const RunSpec& r : b->runs) seeds.insert(r.seed);
    for (const OperatorProfile& p : b->run_operators) speed_gains.insert(p.speed_gain);
  }
  for (const SimulationBank* b : {&tuning, &held}) {
    for (const Scenario& s : b->scenarios) names.insert(s.name);
  }
  for (const Scenario& s : certification.simulation->scenarios) probes.insert(Probe(s));
  EXPECT_NE(validation.person_seed, certification.person_seed);
  EXPECT_NE(validation.scene_seed, certification.scene_seed);
  EXPECT_NE(validation.person_seed, spec.bank.seed);
  EXPECT_NE(validation.person_seed, spec.held_out.seed);
  ASSERT_EQ(validation.runs.size(), 12u);
  for (std::size_t i = 0; i < validation.runs.size(); ++i) {
    SCOPED_TRACE(validation.simulation->runs[i].label);
    EXPECT_EQ(names.count(validation.simulation->scenarios[i].name), 0u);
    EXPECT_EQ(probes.count(Probe(validation.simulation->scenarios[i])), 0u);
    EXPECT_EQ(seeds.count(validation.simulation->runs[i].seed), 0u);
    EXPECT_EQ(speed_gains.count(validation.simulation->run_operators[i].speed_gain), 0u);
  }
  // Plants: with an identification covariance both banks draw φ, from streams of their own.
  Matrix6 covariance = Matrix6::Zero();
  for (int i = 0; i < 6; ++i) covariance(i, i) = std::pow(0.05 * PaperPreset().robot.phi[i], 2);
  const CertificationBank drawn_validation =
      MakeValidationBank(spec, PaperPreset().robot, covariance, footprint, 1);
  const CertificationBank drawn_certification = MakeCertificationBank(
      spec, PaperPreset().robot, covariance, footprint, certification_options);
  std::set<double> phi1;
  for (const Scenario& s : drawn_certification.simulation->scenarios) {
    phi1.insert(s.plant_params->phi[0]);
  }
  for (const Scenario& s : drawn_validation.simulation->scenarios) {
    EXPECT_EQ(phi1.count(s.plant_params->phi[0]), 0u) << s.name;
  }
  EXPECT_NE(drawn_validation.plant_seed, drawn_certification.plant_seed);

  TuningSpec off = spec;
  off.validation.runs = 0;
  EXPECT_THROW(MakeValidationBank(off, PaperPreset().robot, std::nullopt, footprint, 1),
               std::invalid_argument);
}

// The tuning bank's generated runs: scenes of the same families as the validation and test
// banks' but other instances, other people and other noise; only the tuning bank takes them.
TEST(Validation, GeneratedTrainingRunsShareNoSceneWithTheValidationAndTestBanks) {
  const phri::test::ScopedTempDir dir("generated_training");
  const std::filesystem::path spec_file = dir.Write(
      "spec.yaml",
      "bank: {scenarios: [door], operators: [healthy], operator_samples: 1, generated_runs: 6}\n"
      "validation: {runs: 6}\n");
  TuningSessionOptions options;
  options.profile = "healthy";
  options.spec_file = spec_file.string();
  options.threads = 1;
  const TuningSession session(options);
  const SimulationBank& tuning = session.bank();
  ASSERT_EQ(tuning.runs.size(), 7u);  // door/healthy, then the six generated runs
  EXPECT_EQ(tuning.runs[0].label, "door/healthy");
  std::set<std::string> families;
  for (std::size_t i = 1; i < tuning.runs.size(); ++i) {
    EXPECT_EQ(tuning.runs[i].index, static_cast<int>(i));
    families.insert(tuning.runs[i].label.substr(0, tuning.runs[i].label.find('_')));
  }
  EXPECT_EQ(families.size(), 6u);  // one scene of every family

  const Footprint footprint = MonitorFootprint(session.base());
  const CertificationBank validation =
      MakeValidationBank(session.spec(), session.base().robot, std::nullopt, footprint, 1);
  CertificationOptions test_options;
  test_options.runs = 6;
  const CertificationBank test = MakeCertificationBank(session.spec(), session.base().robot,
                                                       std::nullopt, footprint, test_options);
  std::set<double> probes;
  std::set<std::uint64_t> seeds;
  std::set<double> speed_gains;
  for (const CertificationBank* b : {&validation, &test}) {
    for (const Scenario& s : b->simulation->scenarios) probes.insert(Probe(s));
    for (const RunSpec& r : b->simulation->runs) seeds.insert(r.seed);
    for (const OperatorProfile& p : b->simulation->run_operators) {
      speed_gains.insert(p.speed_gain);
    }
  }
  for (std::size_t i = 1; i < tuning.runs.size(); ++i) {
    SCOPED_TRACE(tuning.runs[i].label);
    const RunSpec& r = tuning.runs[i];
    EXPECT_EQ(probes.count(Probe(tuning.scenarios[static_cast<std::size_t>(r.scenario)])), 0u);
    EXPECT_EQ(seeds.count(r.seed), 0u);
    EXPECT_EQ(speed_gains.count(tuning.run_operators[i].speed_gain), 0u);
  }

  TuningSpec spec = DefaultTuningSpec();
  EXPECT_THROW(ApplyTuningSpecYaml(&spec, "held_out: {generated_runs: 3}\n", "test.yaml"),
               SpecError);
  EXPECT_THROW(ApplyTuningSpecYaml(&spec, "bank: {generated_runs: -1}\n", "test.yaml"), SpecError);
}

TEST(Validation, SpecKeysAreReadStrictly) {
  TuningSpec spec = DefaultTuningSpec();
  ApplyTuningSpecYaml(&spec, "validation: {runs: 12, seed: 5}\n", "test.yaml");
  EXPECT_EQ(spec.validation.runs, 12);
  EXPECT_EQ(spec.validation.seed, 5u);
  EXPECT_NE(TuningSpecToJson(spec).find("\"validation\""), std::string::npos);
  EXPECT_THROW(ApplyTuningSpecYaml(&spec, "validation: {run: 3}\n", "test.yaml"), SpecError);
  EXPECT_THROW(ApplyTuningSpecYaml(&spec, "validation: {runs: -1}\n", "test.yaml"), SpecError);
  ApplyTuningSpecYaml(&spec, "validation: {runs: 0}\n", "test.yaml");
  EXPECT_EQ(spec.validation.runs, 0);
}

TEST(Validation, CandidatesAreDistinctFeasiblePointsWithTheBestAndTheFront) {
  const TuningProblem problem = SyntheticProblem(1, {}, 4);
  const TuningSummary summary = SmallSearch(problem);
  ASSERT_TRUE(summary.usable());
  const std::vector<int> ids = ValidationCandidates(summary.history);
  ASSERT_FALSE(ids.empty());
  EXPECT_LE(ids.size(), static_cast<std::size_t>(kValidationCandidates));
  EXPECT_EQ(ids.front(), summary.best_id);
  const std::vector<int> front = ParetoFront(summary.history);
  bool has_front = false;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const EvaluationRecord& r = summary.history[static_cast<std::size_t>(ids[i])];
    EXPECT_TRUE(r.cost.ok && r.cost.feasible);
    if (std::find(front.begin(), front.end(), r.id) != front.end()) has_front = true;
    if (i > 0) {
      EXPECT_LE(summary.history[static_cast<std::size_t>(ids[i - 1])].cost.total, r.cost.total);
    }
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_NE(summary.history[static_cast<std::size_t>(ids[j])].x, r.x);
    }
  }
  EXPECT_TRUE(has_front);
  EXPECT_EQ(ValidationCandidates(summary.history, 2).size(), 2u);
}

TEST(Validation, EachStartsBestIsACandidate) {
  // A local stage with 3 starts (stage 1): each start's best is a candidate even where the
  // other starts' points are all better on the tuning bank.
  std::vector<EvaluationRecord> history;
  auto add = [&](int stage, int start, double total, double comfort) {
    EvaluationRecord r;
    r.id = static_cast<int>(history.size());
    r.stage = stage;
    r.start = start;
    r.x = {0.01 * r.id, 0.0, 0.0};
    r.cost.ok = true;
    r.cost.feasible = true;
    r.cost.total = total;
    r.objective = total;
    r.cost.comfort = comfort;
    r.cost.error = total - comfort;
    history.push_back(r);
  };
  for (int i = 0; i < 10; ++i) add(0, 0, 1.0 + 0.01 * i, 0.5);
  for (int i = 0; i < 6; ++i) add(1, 0, 0.50 + 0.001 * i, 0.25);  // start 0: the best points
  for (int i = 0; i < 3; ++i) add(1, 1, 0.90 + 0.01 * i, 0.45);
  for (int i = 0; i < 3; ++i) add(1, 2, 0.95 + 0.01 * i, 0.47);
  const std::vector<int> ids = ValidationCandidates(history, 4);
  ASSERT_EQ(ids.size(), 4u);
  EXPECT_NE(std::find(ids.begin(), ids.end(), 16), ids.end());  // start 1's best
  EXPECT_NE(std::find(ids.begin(), ids.end(), 19), ids.end());  // start 2's best
  EXPECT_EQ(ids.front(), 10);                                   // start 0's best, lowest J
  // Without starts the same costs give the 4 best by J: all from start 0.
  for (EvaluationRecord& r : history) r.start = 0;
  EXPECT_EQ(ValidationCandidates(history, 4), (std::vector<int>{10, 11, 12, 13}));
}

TEST(Validation, PicksTheLowestValidationCostAndAgreesWhenTheBanksDo) {
  const TuningProblem problem = SyntheticProblem(1, {}, 4);
  const TuningSummary summary = SmallSearch(problem);
  ASSERT_TRUE(summary.usable());
  // The same cost on the validation bank: the pick is the tuning bank's best.
  const ValidationResult same = ValidateCandidates(SyntheticProblem(2, {}, 4), summary.history);
  EXPECT_EQ(same.pick, summary.best_id);
  EXPECT_EQ(same.runs, 4);
  EXPECT_EQ(same.baseline.total, 1.0);

  // A validation bank whose optimum lies elsewhere: the pick is its lowest J, at any thread count.
  SyntheticOptions other;
  other.optimum = {{"human.damping", 2.0}, {"human.mass", 0.2}, {"kinematic.k_rho", 0.4}};
  const ValidationResult a = ValidateCandidates(SyntheticProblem(1, other, 6), summary.history);
  const ValidationResult b = ValidateCandidates(SyntheticProblem(3, other, 6), summary.history);
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  int lowest = -1;
  double lowest_total = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_TRUE(SameBits(a.candidates[i].validation.total, b.candidates[i].validation.total));
    if (a.candidates[i].validation.total < lowest_total) {
      lowest_total = a.candidates[i].validation.total;
      lowest = a.candidates[i].id;
    }
  }
  EXPECT_EQ(a.pick, lowest);
  EXPECT_EQ(a.pick, b.pick);
  EXPECT_EQ(ValidationJson(a), ValidationJson(b));
  const nlohmann::json j = nlohmann::json::parse(ValidationJson(a));
  EXPECT_EQ(j.at("pick"), a.pick);
  EXPECT_EQ(j.at("candidates").size(), a.candidates.size());
}

TEST(Validation, SensitivityIsZeroForAVariableOutsideTheRunsAndSignedForOneInside) {
  std::vector<DecisionVariable> variables = SyntheticVariables();
  variables.push_back({"kinematic.q_rho", 0.05, 5.0, false, std::nullopt});  // no synthetic term
  const TuningProblem one = SyntheticProblem(1, {}, 4, variables);
  const TuningProblem three = SyntheticProblem(3, {}, 4, variables);
  std::vector<double> x = one.space().start();  // the paper's point
  const std::vector<SensitivityRow> rows = Sensitivity(one, x);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[3].key, "kinematic.q_rho");
  EXPECT_EQ(rows[3].comfort_slope, 0.0);
  EXPECT_EQ(rows[3].error_slope, 0.0);
  EXPECT_NEAR(rows[3].plus_value / rows[3].value, 1.1, 1e-12);
  EXPECT_NEAR(rows[3].value / rows[3].minus_value, 1.1, 1e-12);
  EXPECT_FALSE(rows[3].clipped);
  // Damping enters every term through a bowl around the synthetic optimum (0.6): the cost rises
  // away from it, so the slope has the sign of ln(value / 0.6).
  EXPECT_EQ(rows[0].key, "human.damping");
  const double side = std::log(rows[0].value / SyntheticOptions{}.optimum.at("human.damping"));
  ASSERT_GT(std::abs(side), 0.2);
  EXPECT_GT(rows[0].comfort_slope * side, 0.0) << rows[0].comfort_slope;
  EXPECT_GT(rows[0].error_slope * side, 0.0) << rows[0].error_slope;
  EXPECT_GT((rows[0].comfort_plus - rows[0].comfort_minus) * side, 0.0);

  // Determinism: the same bits at another thread count.
  const std::vector<SensitivityRow> again = Sensitivity(three, x);
  EXPECT_EQ(SensitivityJson(rows), SensitivityJson(again));

  // At a bound the step is clipped, and the slope uses the clipped interval.
  x[0] = one.space().lower()[0];
  const std::vector<SensitivityRow> at_bound = Sensitivity(one, x);
  EXPECT_TRUE(at_bound[0].clipped);
  EXPECT_DOUBLE_EQ(at_bound[0].minus_value, 0.2);
  EXPECT_TRUE(std::isfinite(at_bound[0].comfort_slope));
  EXPECT_NE(SensitivityMarkdown(rows).find("| `kinematic.q_rho` |"), std::string::npos);
}

}  // namespace
}  // namespace phri::tuning
