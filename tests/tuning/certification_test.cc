// Tests of the certification bank and its statistics: the bank depends only on its seed (and the
// report not on the thread count), it shares no scene, person or noise seed with the profile's
// tuning and held-out banks, the paired bootstrap gives known answers (identical runs, a scale
// factor, the normal approximation of a mean), the paper's gains certify themselves with ratios
// of 1, and a failing constraint is named. Small banks keep this fast.
#include "phri/tuning/certification.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>
#include <set>

#include "common/temp_files.h"
#include "phri/sim/random.h"
#include "phri/sim/scenario_family.h"
#include "phri/tuning/session.h"
#include "tuning/synthetic_evaluator.h"

namespace phri::tuning {
namespace {

CertificationOptions Small(int runs, std::uint64_t seed = 1) {
  CertificationOptions o;
  o.runs = runs;
  o.seed = seed;
  o.bootstrap.resamples = 200;
  return o;
}

CertificationBank Bank(const TuningSpec& spec, const CertificationOptions& options,
                       const std::optional<Matrix6>& covariance = std::nullopt) {
  return MakeCertificationBank(spec, PaperPreset().robot, covariance,
                               FamilyOptions::DefaultFamilyFootprint(), options);
}

// A fingerprint of a scene: where its route goes and how far the footprint is from the map there.
double Probe(const Scenario& s) {
  const Point p = s.route.front().point;
  return p.x + 10.0 * p.y + s.goal.centre.x + s.map.Distance(s.footprint.At(Pose2{p.x, p.y, 0.0}));
}

TEST(Certification, BankDependsOnlyOnItsSeedAndSpreadsOverTheFamilies) {
  const TuningSpec spec = LoadTuningSpec("elderly", "");  // payload ×2.5 variants
  Matrix6 covariance = Matrix6::Zero();
  for (int i = 0; i < 6; ++i) covariance(i, i) = std::pow(0.05 * PaperPreset().robot.phi[i], 2);
  CertificationOptions one_thread = Small(18);
  one_thread.threads = 1;
  CertificationOptions two_threads = Small(18);
  two_threads.threads = 2;
  const CertificationBank a = Bank(spec, one_thread, covariance);
  const CertificationBank b = Bank(spec, two_threads, covariance);
  const CertificationBank other = Bank(spec, Small(6, 2), covariance);
  ASSERT_EQ(a.runs.size(), 18u);
  ASSERT_EQ(a.simulation->runs.size(), 18u);
  std::map<std::string, int> families;
  std::set<int> latencies;
  std::set<double> payloads;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    SCOPED_TRACE(a.simulation->runs[i].label);
    const SimulationBank& sa = *a.simulation;
    const SimulationBank& sb = *b.simulation;
    EXPECT_EQ(sa.runs[i].label, sb.runs[i].label);
    EXPECT_EQ(sa.runs[i].seed, sb.runs[i].seed);
    EXPECT_EQ(sa.runs[i].command_delay_samples, a.runs[i].latency_samples);
    EXPECT_EQ(sa.run_operators[i].speed_gain, sb.run_operators[i].speed_gain);
    EXPECT_EQ(sa.scenarios[i].plant_params->phi, sb.scenarios[i].plant_params->phi);
    EXPECT_EQ(Probe(sa.scenarios[i]), Probe(sb.scenarios[i]));
    if (i < other.runs.size()) {
      EXPECT_NE(sa.runs[i].seed, other.simulation->runs[i].seed);
    }
    EXPECT_GE(a.runs[i].person_sample, 1);  // never the profile as written
    EXPECT_GT(a.runs[i].phi_draw, 0);       // a covariance draw per run
    ++families[a.runs[i].family];
    latencies.insert(a.runs[i].latency_samples);
    payloads.insert(a.runs[i].payload_factor);
  }
  EXPECT_EQ(families.size(), ScenarioFamilyNames().size());
  for (const auto& [family, count] : families) EXPECT_EQ(count, 3) << family;
  EXPECT_EQ(latencies, (std::set<int>{0, 1}));
  EXPECT_EQ(payloads, (std::set<double>{1.0, 2.5}));
  EXPECT_TRUE(a.phi_from_covariance);
  // A φ draw with the payload differs from the file's φ; the next seed's scenes are others.
  EXPECT_NE(a.simulation->scenarios[0].plant_params->phi, PaperPreset().robot.phi);
  EXPECT_NE(a.scene_seed, other.scene_seed);
  EXPECT_NE(Probe(a.simulation->scenarios[0]), Probe(other.simulation->scenarios[0]));
  // Without a covariance every run is on the file's φ (with the payloads).
  const CertificationBank plain = Bank(spec, Small(6));
  EXPECT_FALSE(plain.phi_from_covariance);
  for (const CertificationRun& r : plain.runs) EXPECT_EQ(r.phi_draw, 0);
  EXPECT_EQ(plain.simulation->scenarios[0].plant_params->phi, PaperPreset().robot.phi);
}

TEST(Certification, BankSharesNoSceneNoPersonAndNoSeedWithTheTuningBanks) {
  TuningSpec spec = LoadTuningSpec("healthy", "");
  const CertificationBank bank = Bank(spec, Small(12));
  const SimulationBank tuning = MakeSimulationBank(spec.bank, {{"nominal", PaperPreset().robot}});
  const SimulationBank held = MakeSimulationBank(spec.held_out, {{"nominal", PaperPreset().robot}});
  std::set<std::string> names;
  std::set<std::uint64_t> seeds;
  std::set<double> speed_gains;
  for (const SimulationBank* b : {&tuning, &held}) {
    for (const Scenario& s : b->scenarios) names.insert(s.name);
    for (const RunSpec& r : b->runs) seeds.insert(r.seed);
    for (const OperatorProfile& p : b->run_operators) speed_gains.insert(p.speed_gain);
  }
  EXPECT_NE(bank.person_seed, spec.bank.seed);
  EXPECT_NE(bank.person_seed, spec.held_out.seed);
  for (std::size_t i = 0; i < bank.runs.size(); ++i) {
    EXPECT_EQ(names.count(bank.simulation->scenarios[i].name), 0u) << bank.runs[i].scene;
    EXPECT_EQ(seeds.count(bank.simulation->runs[i].seed), 0u);
    EXPECT_EQ(speed_gains.count(bank.simulation->run_operators[i].speed_gain), 0u);
  }

  // A tuning bank that holds the certification bank's first scene (the file `phri scenarios
  // generate` writes for that seed): the certification bank skips it.
  const test::ScopedTempDir dir("phri_certification_disjoint");
  const GeneratedScenario first = GenerateFamilyScenario(bank.runs[0].family, bank.scene_seed, 0);
  const auto file = dir.path() / first.file_name;
  test::WriteFileBytes(file, first.yaml);
  spec.bank.scenarios.push_back(file.string());
  const CertificationBank skipping = Bank(spec, Small(12));
  ASSERT_EQ(skipping.skipped_scenes, std::vector<std::string>{first.scenario.name});
  EXPECT_EQ(skipping.runs[0].scene_index, 1);
  EXPECT_NE(skipping.runs[0].scene, bank.runs[0].scene);
  EXPECT_EQ(skipping.runs[6].scene_index, 2);             // the family's later runs move on
  EXPECT_EQ(skipping.runs[1].scene, bank.runs[1].scene);  // other families unchanged
}

std::vector<TermArray> RandomTerms(int n, std::uint64_t seed) {
  Random rng(seed);
  std::vector<TermArray> out(static_cast<std::size_t>(n));
  for (TermArray& t : out) {
    for (double& v : t) v = 1.0 + rng.Uniform();
  }
  return out;
}

TEST(Certification, BootstrapOfIdenticalRunsIsOneWithZeroWidth) {
  const std::vector<TermArray> paper = RandomTerms(30, 5);
  for (Aggregation mode :
       {Aggregation::kMean, Aggregation::kMeanPlusKappaStd, Aggregation::kWorstCase}) {
    SCOPED_TRACE(ToString(mode));
    const PairedRatios r = PairedBootstrap(paper, paper, CostWeights{}, {mode, 1.0}, {});
    EXPECT_EQ(r.pairs, 30);
    EXPECT_EQ(r.resamples, 2000);
    for (const RatioInterval& t : r.terms) {
      EXPECT_EQ(t.ratio, 1.0);
      EXPECT_EQ(t.low, 1.0);
      EXPECT_EQ(t.high, 1.0);
    }
    for (const RatioInterval& t : {r.comfort, r.error, r.total}) {
      EXPECT_EQ(t.ratio, 1.0);
      EXPECT_EQ(t.low, t.high);
    }
  }
}

TEST(Certification, BootstrapRecoversAKnownScaleFactor) {
  const std::vector<TermArray> paper = RandomTerms(40, 6);
  std::vector<TermArray> candidate = paper;
  for (TermArray& t : candidate) {
    for (int i = 0; i < kNumTerms; ++i)
      t[static_cast<std::size_t>(i)] *= IsComfortTerm(i) ? 0.5 : 2;
  }
  CostWeights weights;
  weights.comfort_share = 0.25;
  const PairedRatios r = PairedBootstrap(paper, candidate, weights, {}, {});
  for (int i = 0; i < kNumTerms; ++i) {
    const RatioInterval& t = r.terms[static_cast<std::size_t>(i)];
    const double expected = IsComfortTerm(i) ? 0.5 : 2.0;
    EXPECT_EQ(t.ratio, expected) << TermName(i);
    EXPECT_EQ(t.low, expected) << TermName(i);  // the same factor in every resample
    EXPECT_EQ(t.high, expected) << TermName(i);
  }
  EXPECT_EQ(r.comfort.ratio, 0.5);
  EXPECT_EQ(r.error.ratio, 2.0);
  EXPECT_DOUBLE_EQ(r.total.ratio, 0.25 * 0.5 + 0.75 * 2.0);
  EXPECT_DOUBLE_EQ(r.total.low, r.total.high);
}

TEST(Certification, BootstrapIntervalOfAMeanMatchesTheNormalApproximation) {
  // Paper: every term 1 on every run, so the ratio is the candidate's sample mean, whose 95 %
  // interval is mean ± 1.96 s/√n for large n.
  const int n = 400;
  std::vector<TermArray> paper(n), candidate(n);
  Random rng(11);
  for (int r = 0; r < n; ++r) {
    paper[r].fill(1.0);
    for (double& v : candidate[r]) v = 1.2 + 0.3 * rng.Gaussian();
  }
  const PairedRatios ratios = PairedBootstrap(paper, candidate, CostWeights{}, {}, {});
  for (int i = 0; i < kNumTerms; ++i) {
    SCOPED_TRACE(TermName(i));
    double mean = 0.0, ss = 0.0;
    for (const TermArray& t : candidate) mean += t[static_cast<std::size_t>(i)] / n;
    for (const TermArray& t : candidate) ss += std::pow(t[static_cast<std::size_t>(i)] - mean, 2);
    const double half = 1.96 * std::sqrt(ss / (n - 1)) / std::sqrt(n);
    const RatioInterval& t = ratios.terms[static_cast<std::size_t>(i)];
    EXPECT_NEAR(t.ratio, mean, 1e-12);
    EXPECT_NEAR(t.low, mean - half, 0.15 * half);
    EXPECT_NEAR(t.high, mean + half, 0.15 * half);
  }
  // Fixed seed: the same bits again; another seed moves the bounds a little, not the ratio.
  const PairedRatios again = PairedBootstrap(paper, candidate, CostWeights{}, {}, {});
  EXPECT_EQ(again.terms[0].low, ratios.terms[0].low);
  BootstrapOptions other;
  other.seed = 7;
  const PairedRatios moved = PairedBootstrap(paper, candidate, CostWeights{}, {}, other);
  EXPECT_EQ(moved.terms[0].ratio, ratios.terms[0].ratio);
  EXPECT_NE(moved.terms[0].low, ratios.terms[0].low);
  EXPECT_THROW(PairedBootstrap(paper, std::vector<TermArray>(3), CostWeights{}, {}, {}),
               std::invalid_argument);
}

// A synthetic bank (tests/tuning/synthetic_evaluator.h) for the verdict logic.
std::unique_ptr<BankEvaluator> SyntheticBank(int runs, test::SyntheticOptions options = {}) {
  std::vector<RunSpec> specs(static_cast<std::size_t>(runs));
  for (int i = 0; i < runs; ++i) {
    specs[static_cast<std::size_t>(i)].index = i;
    specs[static_cast<std::size_t>(i)].seed = 100 + static_cast<std::uint64_t>(i);
    specs[static_cast<std::size_t>(i)].label = "run" + std::to_string(i);
  }
  return std::make_unique<BankEvaluator>(
      specs, [options] { return std::make_unique<test::SyntheticEvaluator>(options); }, 1);
}

TEST(Certification, AFailingConstraintIsNamedAndTheOthersHold) {
  auto bank = SyntheticBank(8, {.collide_above_k_rho = 2.0});
  const ControllerConfig paper = PaperPreset();
  CostOptions cost;
  cost.constraints.max_speed = 0.7;  // synthetic runs go 0.5 m/s: holds
  cost.constraints.max_error_ratio = 1.5;
  const CertificationResult self = Certify(*bank, paper, paper, cost, {});
  EXPECT_TRUE(self.certified()) << self.failures.front();
  EXPECT_EQ(self.ratios.comfort.ratio, 1.0);
  for (const ConstraintCheck& c : self.candidate.constraints) EXPECT_TRUE(c.holds()) << c.name;

  ControllerConfig candidate = paper;
  candidate.kinematic.k_rho = 10.0;  // collides, and is far from the synthetic optimum
  const CertificationResult r = Certify(*bank, paper, candidate, cost, {});
  EXPECT_FALSE(r.certified());
  std::set<std::string> failed;
  for (const ConstraintCheck& c : r.candidate.constraints) {
    if (!c.holds()) failed.insert(c.name);
  }
  EXPECT_EQ(failed, (std::set<std::string>{"no_collision", "max_error_ratio"}));
  ASSERT_EQ(r.failures.size(), 2u);
  EXPECT_EQ(r.failures[0].rfind("no_collision: 8 of 8 runs collided", 0), 0u) << r.failures[0];
  EXPECT_EQ(r.failures[1].rfind("max_error_ratio: error cost", 0), 0u) << r.failures[1];
  EXPECT_EQ(r.candidate.collision_runs, 8);
  EXPECT_EQ(r.paper.collision_runs, 0);
  EXPECT_GT(r.ratios.error.ratio, 1.5);

  // A run that throws is a failure of its own, and the pair leaves the statistics.
  auto throwing = SyntheticBank(4, {.throw_above_damping = 1.0});
  ControllerConfig damped = paper;
  damped.human.damping = 2.0;
  const CertificationResult f = Certify(*throwing, paper, damped, cost, {});
  ASSERT_FALSE(f.failures.empty());
  EXPECT_EQ(f.failures[0].rfind("runs_failed: 4 of 4 runs failed (first run0: ", 0), 0u)
      << f.failures[0];
}

TEST(Certification, PaperGainsCertifyThemselvesAndReportsIgnoreTheThreadCount) {
  TuningSpec spec = LoadTuningSpec("healthy", "");
  const ControllerConfig paper = PaperBaseline(PaperPreset(), spec);
  ControllerConfig tuned = paper;
  tuned.human.damping *= 1.3;
  const CertificationBank bank = Bank(spec, Small(6, 3));
  std::string reports[2];
  for (int threads : {1, 2}) {
    BankEvaluator evaluator(bank.simulation->runs, SimulationEvaluatorFactory(bank.simulation),
                            threads);
    const CertificationResult self = Certify(evaluator, paper, paper, spec.cost, {});
    for (const RatioInterval& t : self.ratios.terms) {
      EXPECT_EQ(t.ratio, 1.0);
      EXPECT_EQ(t.low, 1.0);
      EXPECT_EQ(t.high, 1.0);
    }
    EXPECT_EQ(self.ratios.total.ratio, 1.0);
    EXPECT_EQ(self.paper.goals_reached, self.candidate.goals_reached);

    const CertificationResult r = Certify(evaluator, paper, tuned, spec.cost, {});
    EXPECT_NE(r.ratios.comfort.ratio, 1.0);
    EXPECT_LT(r.ratios.comfort.low, r.ratios.comfort.high);
    CertificationReportInput in;
    in.profile = "healthy";
    in.bank = &bank;
    in.result = &r;
    in.cost = &spec.cost;
    reports[threads - 1] = CertificationReportJson(in);
    EXPECT_FALSE(CertificationReportMarkdown(in).empty());
  }
  EXPECT_EQ(reports[0], reports[1]);
  EXPECT_NE(reports[0].find("\"schema\": \"phri.certification/1\""), std::string::npos);
}

}  // namespace
}  // namespace phri::tuning
