// Tests of the simulator-independent tuning core with the synthetic evaluator: decision space,
// cost, parallel bank evaluation, the NLopt driver (optimum, bounds, failures, determinism across
// thread counts, seeds), checkpoint and resume.
#include "phri/tuning/tuner.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <string>

#include "common/same_bits.h"
#include "phri/tuning/bank_evaluator.h"
#include "phri/tuning/checkpoint.h"
#include "phri/tuning/cost.h"
#include "phri/tuning/decision_space.h"
#include "phri/tuning/distributed.h"
#include "phri/tuning/hash.h"
#include "phri/tuning/robustness.h"
#include "phri/tuning/tuning_problem.h"
#include "tuning/synthetic_evaluator.h"

namespace phri::tuning {
namespace {

using test::SyntheticFactory;
using test::SyntheticOptions;
using test::SyntheticProblem;
using test::SyntheticRuns;
using test::SyntheticVariables;

std::string TempPath(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("phri_tuning_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TunerOptions SmallBudget() {
  TunerOptions o;
  o.stages[0].max_evaluations = 60;
  o.stages[1].max_evaluations = 60;
  return o;
}

using test::SameBits;

StageOptions Stage(const std::string& label, const std::string& algorithm, int evaluations) {
  StageOptions s;
  s.label = label;
  s.algorithm = algorithm;
  s.max_evaluations = evaluations;
  return s;
}

void ExpectSameHistory(const TuningSummary& a, const TuningSummary& b) {
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    ASSERT_EQ(a.history[i].x.size(), b.history[i].x.size());
    for (std::size_t k = 0; k < a.history[i].x.size(); ++k) {
      EXPECT_TRUE(SameBits(a.history[i].x[k], b.history[i].x[k])) << "evaluation " << i;
    }
    EXPECT_TRUE(SameBits(a.history[i].objective, b.history[i].objective)) << "evaluation " << i;
  }
  EXPECT_EQ(a.best_id, b.best_id);
  EXPECT_TRUE(SameBits(a.best.total, b.best.total));
  EXPECT_TRUE(test::SameConfig(a.best_config, b.best_config));
}

// --- decision space -----------------------------------------------------------------------------

TEST(DecisionSpace, DefaultVariablesLieInsideTheDeclaredBoundsAndAroundThePaper) {
  const ControllerConfig paper = PaperPreset();
  const auto variables = DefaultDecisionVariables();
  ASSERT_EQ(variables.size(), 17u);
  for (const DecisionVariable& v : variables) {
    const auto info = FindField(v.key);
    ASSERT_TRUE(info) << v.key;
    EXPECT_GE(v.lower, info->min) << v.key;
    EXPECT_LE(v.upper, info->max) << v.key;
    EXPECT_GT(v.lower, 0.0) << v.key;
    const double p = GetField(paper, v.key);
    EXPECT_LT(v.lower, p) << v.key;
    EXPECT_GT(v.upper, p) << v.key;
  }
  const DecisionSpace space(variables, paper);
  EXPECT_EQ(space.num_free(), 10);
  // The paper's gains are the start, and mapping back gives them again (to rounding).
  const ControllerConfig at_start = space.ToConfig(space.start(), paper);
  for (const DecisionVariable& v : variables) {
    EXPECT_NEAR(GetField(at_start, v.key), GetField(paper, v.key), 1e-12 * GetField(paper, v.key))
        << v.key;
  }
}

TEST(DecisionSpace, ArrayElementsAndFixedValues) {
  const ControllerConfig paper = PaperPreset();
  const DecisionSpace space(
      {{"dynamic.k_d[1]", 0.5, 5.0, false, 2.0}, {"dynamic.q_d[0]", 0.1, 4.0, true, 3.0}}, paper);
  ASSERT_EQ(space.num_free(), 1);
  const std::vector<double> x = {std::log(4.0)};
  const ControllerConfig c = space.ToConfig(x, paper);
  EXPECT_NEAR(c.dynamic.k_d[1], 4.0, 1e-12);
  EXPECT_EQ(c.dynamic.k_d[0], paper.dynamic.k_d[0]);
  EXPECT_EQ(c.dynamic.q_d[0], 3.0);
  EXPECT_NEAR(std::exp(space.start()[0]), 2.0, 1e-12);
  EXPECT_NEAR(space.FromConfig(c)[0], std::log(4.0), 1e-12);
}

TEST(DecisionSpace, RejectsBadVariablesWithTheKey) {
  const ControllerConfig paper = PaperPreset();
  auto message = [&](std::vector<DecisionVariable> v) {
    try {
      DecisionSpace space(std::move(v), paper);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({{"human.mas", 0.1, 1.0, false, {}}}).find("human.mas"), std::string::npos);
  EXPECT_NE(message({{"laser.num_beams", 1, 10, false, {}}}).find("not a double"),
            std::string::npos);
  EXPECT_NE(message({{"human.mass", 0.0, 1.0, false, {}}}).find("0 < lower"), std::string::npos);
  EXPECT_NE(message({{"human.mass", 0.5, 0.1, false, {}}}).find("0 < lower < upper"),
            std::string::npos);
  EXPECT_NE(message({{"human.mass", 0.01, 50.0, false, {}}}).find("declared bounds"),
            std::string::npos);
  EXPECT_NE(message({{"human.mass", 0.01, 1.0, false, 2.0}}).find("outside its bounds"),
            std::string::npos);
  EXPECT_NE(message({{"human.mass", 0.01, 1.0, false, {}}, {"human.mass", 0.01, 1.0, false, {}}})
                .find("twice"),
            std::string::npos);
  EXPECT_NE(message({{"dynamic.k_d[2]", 0.1, 1.0, false, {}}}).find("dynamic.k_d[2]"),
            std::string::npos);
}

TEST(DecisionSpace, ClampKeepsEveryCandidateInsideTheBounds) {
  const ControllerConfig paper = PaperPreset();
  const DecisionSpace space(SyntheticVariables(), paper);
  const std::vector<double> outside = {space.upper()[0] + 1e-15, space.lower()[1] - 1.0, 0.0};
  const std::vector<double> clamped = space.Clamp(outside);
  const ControllerConfig c = space.ToConfig(clamped, paper);
  EXPECT_LE(c.human.damping, 5.0);
  EXPECT_GE(c.human.mass, 0.02);
}

// --- cost ---------------------------------------------------------------------------------------

TEST(Cost, BaselineScoresOneAndConstraintsArePenalisedFinitely) {
  RunMetrics run;
  for (int i = 0; i < kNumTerms; ++i) run.terms[static_cast<std::size_t>(i)] = 2.0 + i;
  run.min_clearance_m = 0.3;
  run.max_speed = 0.5;
  run.tracking_error_u = 0.1;
  const std::vector<RunMetrics> runs = {run, run};
  ConstraintOptions constraints;
  constraints.min_clearance_m = 0.1;
  constraints.max_speed = 0.7;
  const CostModel model(CostWeights{}, constraints, AggregationOptions{},
                        AggregateTerms(runs, AggregationOptions{}));
  const ControllerConfig paper = PaperPreset();
  const CostBreakdown b = model.Evaluate(runs, paper);
  EXPECT_TRUE(b.ok);
  EXPECT_TRUE(b.feasible) << b.message;
  EXPECT_DOUBLE_EQ(b.comfort, 1.0);
  EXPECT_DOUBLE_EQ(b.error, 1.0);
  EXPECT_DOUBLE_EQ(b.total, 1.0);

  std::vector<RunMetrics> bad = runs;
  bad[1].collisions = 1;
  bad[0].max_speed = 0.9;
  const CostBreakdown c = model.Evaluate(bad, paper);
  EXPECT_TRUE(c.ok);
  EXPECT_FALSE(c.feasible);
  EXPECT_GT(c.total, constraints.penalty);
  EXPECT_LT(c.total, constraints.failure_penalty);
  EXPECT_NE(c.message.find("collided"), std::string::npos);
  EXPECT_NE(c.message.find("speed"), std::string::npos);

  // Eq. 26: q_ρ tanh(1) = 0.4 · 0.76 = 0.305 m/s must exceed |δ_ρ|.
  bad = runs;
  bad[0].tracking_error_u = 0.35;
  const CostBreakdown d = model.Evaluate(bad, paper);
  EXPECT_FALSE(d.feasible);
  EXPECT_NE(d.message.find("eq. 26"), std::string::npos);
  EXPECT_NEAR(d.design_margin, 0.4 * std::tanh(1.0) - 0.35, 1e-12);

  bad = runs;
  bad[0].terms[3] = std::numeric_limits<double>::quiet_NaN();
  const CostBreakdown e = model.Evaluate(bad, paper);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.total, constraints.failure_penalty);
  bad = runs;
  bad[1].ok = false;
  bad[1].failure = "diverged";
  EXPECT_EQ(model.Evaluate(bad, paper).total, constraints.failure_penalty);
  EXPECT_NE(model.Evaluate(bad, paper).message.find("diverged"), std::string::npos);
}

TEST(Cost, AggregationModes) {
  std::vector<RunMetrics> runs(3);
  for (int r = 0; r < 3; ++r) runs[static_cast<std::size_t>(r)].terms.fill(1.0 + r);
  EXPECT_DOUBLE_EQ(AggregateTerms(runs, {Aggregation::kMean, 0})[0], 2.0);
  EXPECT_DOUBLE_EQ(AggregateTerms(runs, {Aggregation::kWorstCase, 0})[0], 3.0);
  EXPECT_NEAR(AggregateTerms(runs, {Aggregation::kMeanPlusKappaStd, 2.0})[0],
              2.0 + 2.0 * std::sqrt(2.0 / 3.0), 1e-12);
}

// --- bank evaluation ----------------------------------------------------------------------------

TEST(BankEvaluator, ResultsAreBitIdenticalForAnyThreadCount) {
  const ControllerConfig paper = PaperPreset();
  BankEvaluator one(SyntheticRuns(13), SyntheticFactory(), 1);
  BankEvaluator four(SyntheticRuns(13), SyntheticFactory(), 4);
  EXPECT_EQ(four.num_threads(), 4);
  for (double d : {0.3, 1.0, 2.0}) {
    ControllerConfig c = paper;
    c.human.damping = d;
    const auto a = one.EvaluateAll(c);
    const auto b = four.EvaluateAll(c);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      for (int k = 0; k < kNumTerms; ++k) {
        EXPECT_TRUE(SameBits(a[i].terms[static_cast<std::size_t>(k)],
                             b[i].terms[static_cast<std::size_t>(k)]));
      }
    }
  }
}

TEST(BankEvaluator, ExceptionsBecomeFailedRuns) {
  SyntheticOptions s;
  s.throw_above_damping = 2.0;
  BankEvaluator bank(SyntheticRuns(3), SyntheticFactory(s), 2);
  ControllerConfig c = PaperPreset();
  c.human.damping = 3.0;
  const auto runs = bank.EvaluateAll(c);
  for (const RunMetrics& r : runs) {
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.failure.find("synthetic divergence"), std::string::npos);
  }
}

// --- the NLopt driver ---------------------------------------------------------------------------

TEST(Tuner, FindsTheKnownOptimumWithinTheBounds) {
  const TuningProblem problem = SyntheticProblem(2);
  EXPECT_DOUBLE_EQ(problem.baseline().total, 1.0);
  const TuningSummary s = Tune(problem, SmallBudget());
  EXPECT_EQ(s.termination, TuningTermination::kCompleted) << s.FullReport();
  ASSERT_TRUE(s.usable());
  EXPECT_NEAR(s.best_config.human.damping, 0.6, 0.6 * 0.02);
  EXPECT_NEAR(s.best_config.human.mass, 0.05, 0.05 * 0.02);
  EXPECT_NEAR(s.best_config.kinematic.k_rho, 1.2, 1.2 * 0.02);
  EXPECT_LT(s.best.total, 0.9);
  EXPECT_LE(s.evaluations, 120);
  for (const EvaluationRecord& r : s.history) {
    for (std::size_t k = 0; k < r.x.size(); ++k) {
      EXPECT_GE(r.x[k], problem.space().lower()[k]);
      EXPECT_LE(r.x[k], problem.space().upper()[k]);
    }
    const ControllerConfig c = problem.ConfigAt(r.x);
    EXPECT_GE(c.human.damping, 0.2);
    EXPECT_LE(c.human.damping, 5.0);
    EXPECT_GE(c.human.mass, 0.02);
    EXPECT_LE(c.kinematic.k_rho, 2.5);
  }
  EXPECT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(s.stages[0].result, "MAXEVAL_REACHED");
}

TEST(Tuner, SameResultWhateverTheThreadCount) {
  const TuningSummary a = Tune(SyntheticProblem(1), SmallBudget());
  const TuningSummary b = Tune(SyntheticProblem(3), SmallBudget());
  ExpectSameHistory(a, b);
}

TEST(Tuner, StochasticAlgorithmsAreReproducibleFromTheSeed) {
  TunerOptions o;
  o.stages = {Stage("crs", "GN_CRS2_LM", 50), Stage("sbplx", "LN_SBPLX", 20)};
  o.seed = 42;
  const TuningSummary a = Tune(SyntheticProblem(1), o);
  const TuningSummary b = Tune(SyntheticProblem(2), o);
  ExpectSameHistory(a, b);
  o.seed = 43;
  const TuningSummary c = Tune(SyntheticProblem(1), o);
  bool differs = false;
  for (std::size_t i = 0; i < std::min(a.history.size(), c.history.size()); ++i) {
    differs = differs || !SameBits(a.history[i].objective, c.history[i].objective);
  }
  EXPECT_TRUE(differs) << "another seed should give another CRS2 population";
}

TEST(Tuner, FailuresAreLargeFinitePenaltiesAndTheSearchGoesOn) {
  SyntheticOptions s;
  s.throw_above_damping = 2.0;  // a third of the damping range throws
  s.nan_below_mass = 0.03;      // and a corner returns NaN
  s.collide_above_k_rho = 2.0;  // and one is infeasible
  const TuningProblem problem = SyntheticProblem(2, s);
  const TuningSummary r = Tune(problem, SmallBudget());
  EXPECT_EQ(r.termination, TuningTermination::kCompleted) << r.FullReport();
  EXPECT_GT(r.failed_evaluations, 0);
  EXPECT_GT(r.infeasible_evaluations, 0);
  for (const EvaluationRecord& e : r.history) {
    EXPECT_TRUE(std::isfinite(e.objective));
    if (!e.cost.ok) {
      EXPECT_EQ(e.objective, problem.cost_options().constraints.failure_penalty);
      EXPECT_FALSE(e.cost.message.empty());
    }
  }
  ASSERT_TRUE(r.usable());
  EXPECT_NEAR(r.best_config.human.damping, 0.6, 0.6 * 0.05);
}

// An NLopt failure inside a run: CRS2 with a population of 1 (it needs more
// than n + 1 points) is refused by NLopt when the stage starts; the stage reports it, the next
// stage still runs, and the run ends with kStageFailed and a usable best point.
TEST(Tuner, NloptFailureInAStageIsReportedAndLaterStagesRun) {
  TunerOptions o;
  StageOptions bad = Stage("crs", "GN_CRS2_LM", 20);
  bad.population = 1;
  o.stages = {bad, Stage("local", "LN_BOBYQA", 20)};
  const TuningSummary s = Tune(SyntheticProblem(2), o);
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(s.termination, TuningTermination::kStageFailed) << s.FullReport();
  EXPECT_NE(s.stages[0].result, "SUCCESS") << s.stages[0].message;
  EXPECT_FALSE(s.stages[0].message.empty());
  EXPECT_GT(s.stages[1].evaluations, 0);
  EXPECT_TRUE(s.usable()) << s.FullReport();
  std::cout << "[ nlopt ] stage 1: " << s.stages[0].result << ": " << s.stages[0].message << "\n";
}

TEST(Tuner, InvalidStagesAreReportedNotThrown) {
  TunerOptions o;
  o.stages = {Stage("bad", "LD_LBFGS", 10)};
  const TuningSummary s = Tune(SyntheticProblem(1), o);
  EXPECT_EQ(s.termination, TuningTermination::kInvalidInput);
  EXPECT_NE(s.message.find("LD_LBFGS"), std::string::npos);
}

TEST(Tuner, AllFixedEvaluatesOnePoint) {
  std::vector<DecisionVariable> v = SyntheticVariables();
  for (auto& var : v) var.fixed = true;
  const TuningSummary s = Tune(SyntheticProblem(1, {}, 3, v), SmallBudget());
  EXPECT_EQ(s.termination, TuningTermination::kCompleted);
  EXPECT_EQ(s.evaluations, 1);
  EXPECT_TRUE(s.usable());
}

// --- checkpoint and resume ----------------------------------------------------------------------

TEST(Checkpoint, JsonRoundTripKeepsEveryBit) {
  const TuningProblem problem = SyntheticProblem(1);
  TunerOptions o = SmallBudget();
  o.checkpoint_path = TempPath("roundtrip.json");
  o.checkpoint_every = 25;
  const TuningSummary s = Tune(problem, o);
  const Checkpoint c = LoadCheckpoint(o.checkpoint_path);
  EXPECT_EQ(c.fingerprint, problem.fingerprint());
  EXPECT_TRUE(c.finished);
  EXPECT_EQ(c.best_id, s.best_id);
  ASSERT_EQ(c.evaluations.size(), s.history.size());
  for (std::size_t i = 0; i < s.history.size(); ++i) {
    for (std::size_t k = 0; k < s.history[i].x.size(); ++k) {
      EXPECT_TRUE(SameBits(c.evaluations[i].x[k], s.history[i].x[k]));
    }
    EXPECT_TRUE(SameBits(c.evaluations[i].objective, s.history[i].objective));
    EXPECT_TRUE(SameBits(c.evaluations[i].cost.comfort, s.history[i].cost.comfort));
    EXPECT_EQ(c.evaluations[i].cost.feasible, s.history[i].cost.feasible);
  }
  EXPECT_THROW(ParseCheckpointJson("{\"schema\": \"other\"}", "x.json"), std::runtime_error);
  EXPECT_THROW(ParseCheckpointJson("not json", "x.json"), std::runtime_error);
}

// Interrupt after `stop_after` evaluations, then resume from the checkpoint: the result must be
// the uninterrupted one.
void CheckResume(const TunerOptions& base, int stop_after) {
  const TuningSummary full = Tune(SyntheticProblem(2), base);

  std::atomic<bool> stop{false};
  TunerOptions interrupted = base;
  interrupted.checkpoint_path = TempPath("resume.json");
  std::remove(interrupted.checkpoint_path.c_str());
  interrupted.checkpoint_every = 7;
  interrupted.stop_requested = &stop;
  interrupted.progress = [&](const TuningProgress& p) {
    if (p.evaluations >= stop_after) stop = true;
  };
  const TuningSummary first = Tune(SyntheticProblem(1), interrupted);
  ASSERT_EQ(first.termination, TuningTermination::kInterrupted);
  EXPECT_EQ(first.evaluations, stop_after);

  const Checkpoint c = LoadCheckpoint(interrupted.checkpoint_path);
  EXPECT_FALSE(c.finished);
  EXPECT_EQ(c.termination, "interrupted");
  ASSERT_EQ(static_cast<int>(c.evaluations.size()), stop_after);

  TunerOptions resumed = base;
  resumed.resume_history = c.evaluations;
  resumed.resume_fingerprint = c.fingerprint;
  const TuningSummary second = Tune(SyntheticProblem(3), resumed);
  EXPECT_EQ(second.termination, TuningTermination::kCompleted) << second.message;
  EXPECT_EQ(second.replayed_evaluations, stop_after);
  ExpectSameHistory(full, second);
}

TEST(Checkpoint, ResumeGivesTheUninterruptedResult) {
  CheckResume(SmallBudget(), 37);  // inside the global stage
  CheckResume(SmallBudget(), 75);  // inside the local stage
}

TEST(Checkpoint, ResumeOfAStochasticRunGivesTheUninterruptedResult) {
  TunerOptions o;
  o.stages = {Stage("crs", "GN_CRS2_LM", 50), Stage("cobyla", "LN_COBYLA", 20)};
  o.seed = 5;
  CheckResume(o, 44);
}

TEST(Checkpoint, ResumeRefusesAnotherProblemOrADivergingLog) {
  TunerOptions o = SmallBudget();
  o.checkpoint_path = TempPath("mismatch.json");
  o.checkpoint_every = 1000;
  Tune(SyntheticProblem(1), o);
  Checkpoint c = LoadCheckpoint(o.checkpoint_path);

  TunerOptions resumed = SmallBudget();
  resumed.resume_history = c.evaluations;
  resumed.resume_fingerprint = "0000";
  EXPECT_EQ(Tune(SyntheticProblem(1), resumed).termination, TuningTermination::kResumeMismatch);

  c.evaluations[5].x[0] += 1e-9;  // a log that this optimiser would not have produced
  resumed.resume_history = c.evaluations;
  resumed.resume_fingerprint = c.fingerprint;
  const TuningSummary s = Tune(SyntheticProblem(1), resumed);
  EXPECT_EQ(s.termination, TuningTermination::kResumeMismatch);
  EXPECT_NE(s.message.find("evaluation 5"), std::string::npos);
  EXPECT_EQ(s.evaluations, 5);
}

// --- several starts per round -------------------------------------------------------------------

TunerOptions ThreeStarts() {
  TunerOptions o;
  o.stages = {Stage("global", "GN_DIRECT_L", 30), Stage("local", "LN_BOBYQA", 25)};
  o.stages[1].starts = 3;
  return o;
}

TEST(MultiStart, SameResultWhateverTheThreadCountAndTiming) {
  const TuningSummary a = Tune(SyntheticProblem(1), ThreeStarts());
  const TuningSummary b = Tune(SyntheticProblem(2), ThreeStarts());
  const TuningSummary c = Tune(SyntheticProblem(3), ThreeStarts());
  ASSERT_EQ(a.termination, TuningTermination::kCompleted) << a.FullReport();
  ExpectSameHistory(a, b);
  ExpectSameHistory(a, c);
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].start, b.history[i].start) << i;
  }
  std::set<int> starts;
  for (const EvaluationRecord& r : a.history) {
    if (r.stage == 1) starts.insert(r.start);
  }
  EXPECT_EQ(starts, (std::set<int>{0, 1, 2}));
  EXPECT_NE(a.stages[1].message.find("3 starts in lock-step"), std::string::npos);
}

TEST(MultiStart, SeveralStartsEndAtLeastAsLowAsOne) {
  TunerOptions one = ThreeStarts();
  one.stages[1].starts = 1;
  const TuningSummary single = Tune(SyntheticProblem(2), one);
  const TuningSummary multi = Tune(SyntheticProblem(2), ThreeStarts());
  EXPECT_LE(multi.best.total, single.best.total);
  // Start 0 asks for the points of the one-start stage, in the same order.
  std::vector<const EvaluationRecord*> a, b;
  for (const EvaluationRecord& r : single.history) {
    if (r.stage == 1) a.push_back(&r);
  }
  for (const EvaluationRecord& r : multi.history) {
    if (r.stage == 1 && r.start == 0) b.push_back(&r);
  }
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(SameBits(a[i]->objective, b[i]->objective)) << i;
  }
}

TEST(MultiStart, ResumeMidWayGivesTheUninterruptedResult) {
  const TuningSummary full = Tune(SyntheticProblem(2), ThreeStarts());
  std::atomic<bool> stop{false};
  TunerOptions interrupted = ThreeStarts();
  interrupted.checkpoint_path = TempPath("multistart.json");
  std::remove(interrupted.checkpoint_path.c_str());
  interrupted.checkpoint_every = 4;
  interrupted.stop_requested = &stop;
  interrupted.progress = [&](const TuningProgress& p) {
    if (p.evaluations >= 50) stop = true;  // inside the lock-step stage
  };
  const TuningSummary first = Tune(SyntheticProblem(1), interrupted);
  ASSERT_EQ(first.termination, TuningTermination::kInterrupted);
  const Checkpoint c = LoadCheckpoint(interrupted.checkpoint_path);
  ASSERT_EQ(c.stages.size(), 2u);
  EXPECT_EQ(c.stages[1].starts, 3);
  ASSERT_LT(c.evaluations.size(), full.history.size());
  ASSERT_GT(c.evaluations.size(), 30u);

  TunerOptions resumed = ThreeStarts();
  resumed.resume_history = c.evaluations;
  resumed.resume_fingerprint = c.fingerprint;
  const TuningSummary second = Tune(SyntheticProblem(3), resumed);
  EXPECT_EQ(second.termination, TuningTermination::kCompleted) << second.message;
  EXPECT_EQ(second.replayed_evaluations, static_cast<int>(c.evaluations.size()));
  ExpectSameHistory(full, second);
}

TEST(MultiStart, OnlyForDeterministicLocalAlgorithms) {
  StageOptions s = Stage("g", "GN_DIRECT_L", 10);
  s.starts = 2;
  EXPECT_FALSE(s.IsValid());
  s.algorithm = "LN_PRAXIS";
  EXPECT_FALSE(s.IsValid());
  s.algorithm = "LN_BOBYQA";
  EXPECT_TRUE(s.IsValid());
  s.max_time_s = 5;
  EXPECT_FALSE(s.IsValid());
  s.max_time_s = 0;
  s.starts = 0;
  EXPECT_FALSE(s.IsValid());
}

TEST(Tuner, AFaultEndsTheSearchWithTheCheckpointOfTheEvaluationsBefore) {
  SyntheticOptions synthetic;
  synthetic.bad_alloc_above_damping = 2.5;  // the baseline (the paper's damping) still runs
  TunerOptions o = SmallBudget();
  o.checkpoint_path = TempPath("fault.json");
  std::remove(o.checkpoint_path.c_str());
  const TuningSummary s = Tune(SyntheticProblem(2, synthetic), o);
  ASSERT_EQ(s.termination, TuningTermination::kFault) << s.FullReport();
  EXPECT_NE(s.message.find("out of memory"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("evaluation " + std::to_string(s.evaluations)), std::string::npos)
      << s.message;
  const Checkpoint c = LoadCheckpoint(o.checkpoint_path);
  EXPECT_EQ(c.termination, "fault");
  EXPECT_FALSE(c.finished);
  EXPECT_EQ(c.evaluations.size(), s.history.size());
}

// --- the population stage (DE) and the progress estimate ---------------------------------------

TunerOptions Population(int evaluations, int population) {
  TunerOptions o;
  o.stages = {Stage("population", "DE", evaluations)};
  o.stages[0].population = population;
  o.seed = 3;
  return o;
}

// Counts the runs of each batch the executor is given, and runs them on this process's threads.
class CountingExecutor final : public RunExecutor {
 public:
  std::vector<RunMetrics> Execute(std::size_t n, int workers,
                                  const std::function<RunMetrics(std::size_t, int)>& run) override {
    batches.push_back(n);
    return local.Execute(n, workers, run);
  }
  LocalExecutor local;
  std::vector<std::size_t> batches;
};

struct ExecutorGuard {
  ~ExecutorGuard() { SetRunExecutor(nullptr); }
};

TEST(Population, FindsTheKnownOptimumWithinTheBounds) {
  const TuningProblem problem = SyntheticProblem(2);
  const TuningSummary s = Tune(problem, Population(400, 12));
  ASSERT_EQ(s.termination, TuningTermination::kCompleted) << s.FullReport();
  ASSERT_TRUE(s.usable());
  EXPECT_NEAR(s.best_config.human.damping, 0.6, 0.6 * 0.03);
  EXPECT_NEAR(s.best_config.human.mass, 0.05, 0.05 * 0.03);
  EXPECT_NEAR(s.best_config.kinematic.k_rho, 1.2, 1.2 * 0.03);
  EXPECT_LE(s.evaluations, 400);
  for (const EvaluationRecord& r : s.history) {
    for (std::size_t k = 0; k < r.x.size(); ++k) {
      EXPECT_GE(r.x[k], problem.space().lower()[k]);
      EXPECT_LE(r.x[k], problem.space().upper()[k]);
    }
  }
  // Generation 0 starts from the start point (the paper's gains).
  for (std::size_t k = 0; k < problem.space().start().size(); ++k) {
    EXPECT_TRUE(SameBits(s.history[0].x[k], problem.space().start()[k]));
  }
}

TEST(Population, EvaluatesEachGenerationAsOneBatchWithinTheBudget) {
  ExecutorGuard guard;
  auto counting = std::make_shared<CountingExecutor>();
  SetRunExecutor(counting);
  const TuningProblem problem = SyntheticProblem(2, {}, /*runs=*/5);
  const std::size_t baseline_batches = counting->batches.size();  // the paper's gains
  const TuningSummary s = Tune(problem, Population(50, 12));
  ASSERT_EQ(s.termination, TuningTermination::kCompleted) << s.FullReport();
  EXPECT_EQ(s.evaluations, 50);  // 4 generations of 12, the last cut to 2
  EXPECT_EQ(s.stages[0].result, "MAXEVAL_REACHED");
  const std::vector<std::size_t> batches(counting->batches.begin() + baseline_batches,
                                         counting->batches.end());
  EXPECT_EQ(batches, (std::vector<std::size_t>{60, 60, 60, 60, 10}));  // candidates × 5 runs
}

TEST(Population, SameResultWhateverTheThreadCount) {
  const TuningSummary a = Tune(SyntheticProblem(1), Population(60, 10));
  const TuningSummary b = Tune(SyntheticProblem(2), Population(60, 10));
  const TuningSummary c = Tune(SyntheticProblem(3), Population(60, 10));
  ExpectSameHistory(a, b);
  ExpectSameHistory(a, c);
  TunerOptions other_seed = Population(60, 10);
  other_seed.seed = 4;
  const TuningSummary d = Tune(SyntheticProblem(1), other_seed);
  EXPECT_FALSE(SameBits(a.history[1].x[0], d.history[1].x[0]));  // the seed draws generation 0
}

TEST(Population, InfeasibleCandidatesLoseToFeasibleOnes) {
  SyntheticOptions synthetic;
  synthetic.collide_above_k_rho = 1.0;  // the unconstrained optimum, 1.2, collides
  const TuningSummary s = Tune(SyntheticProblem(2, synthetic), Population(300, 12));
  ASSERT_TRUE(s.usable()) << s.FullReport();
  EXPECT_LE(s.best_config.kinematic.k_rho, 1.0);
  EXPECT_GT(s.best_config.kinematic.k_rho, 0.9);
  EXPECT_GT(s.infeasible_evaluations, 0);
}

TEST(Population, ResumeMidWayGivesTheUninterruptedResult) {
  TunerOptions o = Population(60, 8);
  o.stages.push_back(Stage("local", "LN_BOBYQA", 20));
  o.stages[0].differential_weight = 0.7;
  o.stages[0].crossover = 0.8;
  CheckResume(o, 32);  // a stop request ends a generation: after the fourth
  CheckResume(o, 70);  // in the stage after it
  // The checkpoint keeps the stage's own options.
  o.checkpoint_path = TempPath("population.json");
  const TuningSummary full = Tune(SyntheticProblem(1), o);
  const Checkpoint c = LoadCheckpoint(o.checkpoint_path);
  // A process killed while it logged a generation leaves part of it: the resumed run replays
  // that part and evaluates the rest of the generation.
  TunerOptions resumed = o;
  resumed.checkpoint_path.clear();
  resumed.resume_history.assign(c.evaluations.begin(), c.evaluations.begin() + 29);
  resumed.resume_fingerprint = c.fingerprint;
  const TuningSummary second = Tune(SyntheticProblem(3), resumed);
  EXPECT_EQ(second.termination, TuningTermination::kCompleted) << second.message;
  EXPECT_EQ(second.replayed_evaluations, 29);
  ExpectSameHistory(full, second);
  ASSERT_EQ(c.stages.size(), 2u);
  EXPECT_EQ(c.stages[0].algorithm, "DE");
  EXPECT_EQ(c.stages[0].population, 8);
  EXPECT_EQ(c.stages[0].differential_weight, 0.7);
  EXPECT_EQ(c.stages[0].crossover, 0.8);
}

TEST(Population, InvalidOptionsAreRefused) {
  StageOptions s = Stage("p", "DE", 40);
  EXPECT_TRUE(s.IsValid());
  s.population = 3;
  EXPECT_FALSE(s.IsValid());
  s.population = 4;
  EXPECT_TRUE(s.IsValid());
  s.differential_weight = 0;
  EXPECT_FALSE(s.IsValid());
  s.differential_weight = 0.5;
  s.crossover = 1.5;
  EXPECT_FALSE(s.IsValid());
  s.crossover = 0.5;
  s.max_time_s = 10;
  EXPECT_FALSE(s.IsValid());
  s.max_time_s = 0;
  s.starts = 2;
  EXPECT_FALSE(s.IsValid());
  EXPECT_EQ(BatchSize(Stage("p", "DE", 40), 3), 15);
  EXPECT_EQ(BatchSize(Stage("p", "DE", 40), 1), 8);
}

TEST(Progress, TheBudgetAndTheEstimateCountStartsAndPopulationBatches) {
  TunerOptions o;
  o.stages = {Stage("global", "GN_DIRECT_L", 10), Stage("local", "LN_BOBYQA", 8),
              Stage("population", "DE", 20)};
  o.stages[1].starts = 3;
  o.stages[2].population = 5;
  std::vector<TuningProgress> reports;
  o.progress = [&](const TuningProgress& p) { reports.push_back(p); };
  const TuningSummary s = Tune(SyntheticProblem(2), o);
  ASSERT_EQ(s.termination, TuningTermination::kCompleted) << s.FullReport();
  ASSERT_EQ(reports.size(), s.history.size());
  for (const TuningProgress& p : reports) {
    EXPECT_EQ(p.max_evaluations, 10 + 3 * 8 + 20);
    EXPECT_LE(p.evaluations, p.max_evaluations);
    EXPECT_GE(p.remaining_s, 0.0);
  }
  EXPECT_EQ(StageBudget(o.stages[1]), 24);
  // The first report counts every later stage's budget, starts included: 43 evaluations left at
  // the only rate known then, that of the first one.
  EXPECT_GT(reports.front().remaining_s, 0.0);
  EXPECT_EQ(reports.back().remaining_s, 0.0);  // the DE stage ends at its budget
  EXPECT_EQ(reports.back().stage, 2);
}

// --- robustness and hashes ----------------------------------------------------------------------

TEST(Robustness, PlantVariantsFollowTheCovarianceAndTheSeed) {
  const RobotParams nominal = RobotParams::Pioneer3AT();
  Matrix6 cov = Matrix6::Zero();
  const std::array<double, 6> sd = {0.02, 0.015, 0.003, 0.02, 0.001, 0.02};
  for (int i = 0; i < 6; ++i)
    cov(i, i) = sd[static_cast<std::size_t>(i)] * sd[static_cast<std::size_t>(i)];
  cov(0, 3) = cov(3, 0) = 0.8 * sd[0] * sd[3];  // φ1, φ4 correlated
  RobustnessOptions o;
  o.enabled = true;
  o.phi_samples = 4000;
  o.payload_factors = {1.0, 1.5};
  const auto variants = MakePlantVariants(nominal, cov, o);
  ASSERT_EQ(variants.size(), 1u + 1u + 4000u);
  EXPECT_EQ(variants[0].phi, nominal);
  EXPECT_NEAR(variants[1].phi.phi[0], 1.5 * nominal.phi[0], 1e-15);
  // Sample moments (plain loops: GCC 12 warns falsely on Eigen 6-vector temporaries here).
  std::array<double, 6> mean{};
  for (std::size_t k = 2; k < variants.size(); ++k) {
    for (std::size_t i = 0; i < 6; ++i) mean[i] += variants[k].phi.phi[i] / 4000.0;
  }
  Matrix6 sample = Matrix6::Zero();
  for (std::size_t k = 2; k < variants.size(); ++k) {
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        sample(i, j) +=
            (variants[k].phi.phi[static_cast<std::size_t>(i)] - mean[static_cast<std::size_t>(i)]) *
            (variants[k].phi.phi[static_cast<std::size_t>(j)] - mean[static_cast<std::size_t>(j)]) /
            3999.0;
      }
    }
  }
  EXPECT_NEAR(mean[0], nominal.phi[0], 4 * sd[0] / std::sqrt(4000.0));
  EXPECT_NEAR(std::sqrt(sample(0, 0)), sd[0], 0.05 * sd[0]);
  EXPECT_NEAR(sample(0, 3) / std::sqrt(sample(0, 0) * sample(3, 3)), 0.8, 0.03);
  // Same seed, same draws.
  o.phi_samples = 3;
  EXPECT_EQ(MakePlantVariants(nominal, cov, o)[3].phi, MakePlantVariants(nominal, cov, o)[3].phi);
  // A rank-deficient covariance with NaN rows (a fixed parameter) still works.
  cov.row(4).setConstant(std::numeric_limits<double>::quiet_NaN());
  cov.col(4).setConstant(std::numeric_limits<double>::quiet_NaN());
  const auto v = MakePlantVariants(nominal, cov, o);
  for (const auto& p : v) EXPECT_EQ(p.phi.phi[4], nominal.phi[4]);
  // Without a covariance, φ samples are an error.
  EXPECT_THROW(MakePlantVariants(nominal, std::nullopt, o), std::invalid_argument);
}

TEST(Hash, Sha256KnownAnswers) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
}  // namespace phri::tuning
