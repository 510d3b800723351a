// Tests of the simulator-backed evaluator: bank construction, sampled operators, metrics, bit-
// identical results across thread counts on real closed-loop simulations, and a small tuning run
// (resume included) on the simulator. Short scenarios and tiny budgets keep this fast.
#include "phri/tuning/sim_evaluator.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "common/same_bits.h"
#include "phri/config/config_io.h"
#include "phri/tuning/checkpoint.h"
#include "phri/tuning/session.h"
#include "phri/tuning/tuner.h"
#include "tuning/synthetic_evaluator.h"

namespace phri::tuning {
namespace {

BankSpec DoorBank(int samples = 2) {
  BankSpec b;
  b.scenarios = {"door"};
  b.operators = {"healthy"};
  b.operator_samples = samples;
  b.seed = 3;
  return b;
}

using test::SameBits;

TEST(SimEvaluator, BankListsScenariosOperatorsSamplesAndPlants) {
  BankSpec spec = DoorBank(3);
  spec.scenarios = {"door", "open_floor_load"};  // the second has its own (loaded) plant
  const RobotParams p3at = RobotParams::Pioneer3AT();
  RobotParams heavy = p3at;
  heavy.phi[0] *= 1.5;
  const SimulationBank bank = MakeSimulationBank(spec, {{"nominal", p3at}, {"payload×1.5", heavy}});
  // door: 3 people × 2 plants; open_floor_load: 3 people × its own plant only.
  ASSERT_EQ(bank.runs.size(), 9u);
  EXPECT_EQ(bank.runs[0].label, "door/healthy");
  EXPECT_EQ(bank.runs[1].label, "door/healthy/payload×1.5");
  EXPECT_EQ(bank.runs[2].label, "door/healthy#1");
  EXPECT_EQ(bank.runs[6].label, "open_floor_load/healthy");
  // Plant variants meet the same noise and the same person; scenarios the same person.
  EXPECT_EQ(bank.runs[0].seed, bank.runs[1].seed);
  EXPECT_NE(bank.runs[0].seed, bank.runs[2].seed);
  EXPECT_EQ(bank.run_operators[0].preferred_speed, bank.operators[0].preferred_speed);
  EXPECT_NE(bank.run_operators[2].preferred_speed, bank.operators[0].preferred_speed);
  EXPECT_EQ(bank.run_operators[2].speed_gain, bank.run_operators[7].speed_gain);
  for (const OperatorProfile& p : bank.run_operators) EXPECT_TRUE(p.IsValid());

  // Held-out style: no nominal person, another seed, other people.
  BankSpec held = DoorBank(2);
  held.include_nominal = false;
  held.seed = 101;
  const SimulationBank other = MakeSimulationBank(held, {{"nominal", p3at}});
  ASSERT_EQ(other.runs.size(), 2u);
  EXPECT_EQ(other.runs[0].label, "door/healthy#1");
  EXPECT_NE(other.run_operators[0].speed_gain, bank.run_operators[2].speed_gain);

  spec.scenarios = {"no_such_scenario"};
  EXPECT_THROW(MakeSimulationBank(spec, {{"nominal", p3at}}), std::runtime_error);
}

TEST(SimEvaluator, MetricsFromASimulation) {
  SimulationSummary s;
  s.termination = Termination::kTimeOut;
  s.reached_goal = false;
  s.duration_s = 60.0;
  s.rms_force_n = 20.0;
  const RunMetrics timeout = MetricsFromSimulation(s, nullptr, 60.0, 1.0);
  EXPECT_TRUE(timeout.ok);
  EXPECT_FALSE(timeout.reached_goal);
  EXPECT_EQ(timeout.terms[static_cast<int>(Term::kTimeToGoal)], 60.0);
  EXPECT_EQ(timeout.terms[static_cast<int>(Term::kRmsForce)], 20.0);
  EXPECT_TRUE(std::isnan(timeout.tracking_error_u));
  s.monitor_limited_s = 15.0;
  EXPECT_EQ(MetricsFromSimulation(s, nullptr, 60.0, 1.0).monitor_limited_fraction, 0.25);
  s.termination = Termination::kCollision;
  s.duration_s = 12.0;
  s.collisions = 1;
  EXPECT_EQ(MetricsFromSimulation(s, nullptr, 60.0, 1.0).terms[static_cast<int>(Term::kTimeToGoal)],
            60.0);  // a crash is not a fast arrival
  s.termination = Termination::kIntegratorFailure;
  s.message = "CVODE too much work";
  const RunMetrics failed = MetricsFromSimulation(s, nullptr, 60.0, 1.0);
  EXPECT_FALSE(failed.ok);
  EXPECT_NE(failed.failure.find("too much work"), std::string::npos);
}

// Eq. 26's tracking error is the 95th percentile of |u_RC − u_R| after the person starts, over
// the samples the collision monitor leaves alone: while it scales the command the robot follows
// the monitor, not the kinematic reference.
TEST(SimEvaluator, TrackingErrorLeavesOutTheSamplesTheMonitorScales) {
  SimulationSummary s;
  s.termination = Termination::kGoalReached;
  s.reached_goal = true;
  s.duration_s = 10.0;
  SimulationLog log;
  for (int k = 0; k < 100; ++k) {
    const bool limited = k >= 60 && k < 80;
    log.t.push_back(0.1 * k);
    log.u_rc.push_back(0.5);
    log.u.push_back(limited ? 0.1 : 0.5 - 0.001 * (k % 10));  // 0.4 m/s below v_C when limited
    log.monitor_scale.push_back(limited ? 0.2 : 1.0);
  }
  const RunMetrics m = MetricsFromSimulation(s, &log, 60.0, 0.0);
  EXPECT_NEAR(m.tracking_error_u, 0.009, 1e-12);
  // Without the monitor's column (an older log) every sample counts.
  log.monitor_scale.clear();
  EXPECT_NEAR(MetricsFromSimulation(s, &log, 60.0, 0.0).tracking_error_u, 0.4, 1e-12);
}

TEST(SimEvaluator, RealRunsAreBitIdenticalForAnyThreadCount) {
  RobotParams heavy = RobotParams::Pioneer3AT();
  heavy.phi[0] *= 2.0;
  heavy.phi[1] *= 2.0;
  const auto bank = std::make_shared<const SimulationBank>(MakeSimulationBank(
      DoorBank(2), {{"nominal", RobotParams::Pioneer3AT()}, {"payload×2", heavy}}));
  BankEvaluator one(bank->runs, SimulationEvaluatorFactory(bank), 1);
  BankEvaluator two(bank->runs, SimulationEvaluatorFactory(bank), 2);
  ControllerConfig c = PaperPreset();
  c.human.damping = 0.8;
  const auto a = one.EvaluateAll(c);
  const auto b = two.EvaluateAll(c);
  const auto again = two.EvaluateAll(c);  // a reused simulator gives the same answer
  ASSERT_EQ(a.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(a[i].ok) << a[i].failure;
    EXPECT_TRUE(a[i].reached_goal);
    EXPECT_GT(a[i].terms[0], 5.0);  // the person pushes
    EXPECT_TRUE(std::isfinite(a[i].tracking_error_u));
    EXPECT_GE(a[i].tracking_error_u, 0.0);
    for (int k = 0; k < kNumTerms; ++k) {
      EXPECT_TRUE(SameBits(a[i].terms[static_cast<std::size_t>(k)],
                           b[i].terms[static_cast<std::size_t>(k)]));
      EXPECT_TRUE(SameBits(a[i].terms[static_cast<std::size_t>(k)],
                           again[i].terms[static_cast<std::size_t>(k)]));
    }
    EXPECT_TRUE(SameBits(a[i].tracking_error_u, b[i].tracking_error_u));
  }
  // The heavier plant takes longer to respond: more velocity tracking error.
  EXPECT_GT(a[1].tracking_error_u, a[0].tracking_error_u);
}

// A tiny tuning problem on the simulator: the door, one person, three variables.
TuningProblem DoorProblem(int threads) {
  const auto bank = std::make_shared<const SimulationBank>(
      MakeSimulationBank(DoorBank(1), {{"nominal", RobotParams::Pioneer3AT()}}));
  auto evaluator =
      std::make_shared<BankEvaluator>(bank->runs, SimulationEvaluatorFactory(bank), threads);
  const ControllerConfig paper = PaperPreset();
  CostOptions cost;
  cost.weights.comfort_share = 0.8;
  cost.constraints.max_speed = 0.7;
  return TuningProblem(DecisionSpace(test::SyntheticVariables(), paper), paper, paper, evaluator,
                       cost);
}

TEST(SimEvaluator, SmallTuningRunImprovesAndResumesExactly) {
  TunerOptions o;
  o.stages[0].max_evaluations = 9;
  o.stages[1].max_evaluations = 6;
  const TuningProblem problem = DoorProblem(2);
  EXPECT_TRUE(problem.baseline().feasible) << problem.baseline().message;
  const TuningSummary full = Tune(problem, o);
  ASSERT_TRUE(full.usable()) << full.FullReport();
  EXPECT_EQ(full.evaluations, 15);
  EXPECT_LE(full.best.total, problem.baseline().total);

  const std::string path = (std::filesystem::temp_directory_path() /
                            ("phri_tuning_sim_resume_" + std::to_string(::getpid()) + ".json"))
                               .string();
  std::remove(path.c_str());
  std::atomic<bool> stop{false};
  TunerOptions interrupted = o;
  interrupted.checkpoint_path = path;
  interrupted.stop_requested = &stop;
  interrupted.progress = [&](const TuningProgress& p) { stop = p.evaluations >= 11; };
  const TuningSummary first = Tune(DoorProblem(1), interrupted);
  ASSERT_EQ(first.termination, TuningTermination::kInterrupted);
  const Checkpoint c = LoadCheckpoint(path);
  TunerOptions resumed = o;
  resumed.resume_history = c.evaluations;
  resumed.resume_fingerprint = c.fingerprint;
  const TuningSummary second = Tune(DoorProblem(2), resumed);
  EXPECT_EQ(second.replayed_evaluations, 11);
  ASSERT_EQ(second.history.size(), full.history.size());
  for (std::size_t i = 0; i < full.history.size(); ++i) {
    EXPECT_TRUE(SameBits(second.history[i].objective, full.history[i].objective)) << i;
  }
  EXPECT_EQ(second.best_id, full.best_id);
  EXPECT_TRUE(test::SameConfig(second.best_config, full.best_config));
}

TEST(SimEvaluator, ShippedProfilesBuildTheirBanks) {
  for (const std::string profile : {"healthy", "elderly", "visually_impaired", "load_carrying"}) {
    const TuningSpec spec = LoadTuningSpec(profile, "");
    std::string error;
    EXPECT_TRUE(spec.IsValid(&error)) << profile << ": " << error;
    const auto plants = MakePlantVariants(RobotParams::Pioneer3AT(), std::nullopt, spec.robustness);
    EXPECT_GT(MakeSimulationBank(spec.bank, plants).runs.size(), 1u) << profile;
    EXPECT_GT(MakeSimulationBank(spec.held_out, plants).runs.size(), 1u) << profile;
  }
}

// Gains that lean on the collision monitor are infeasible: the constraint counts the worst run.
TEST(SimEvaluator, MonitorLimitedTimeIsAConstraint) {
  ConstraintOptions constraints;
  constraints.max_monitor_fraction = 0.25;
  const CostModel model(CostWeights{}, constraints, AggregationOptions{}, TermArray{});
  std::vector<RunMetrics> runs(3);
  for (RunMetrics& m : runs) m.terms.fill(1.0);
  runs[1].monitor_limited_fraction = 0.2;
  const CostBreakdown within = model.Evaluate(runs, PaperPreset());
  EXPECT_TRUE(within.feasible) << within.message;
  EXPECT_EQ(within.monitor_limited_fraction, 0.2);
  runs[2].monitor_limited_fraction = 0.5;
  const CostBreakdown leaning = model.Evaluate(runs, PaperPreset());
  EXPECT_TRUE(leaning.ok);
  EXPECT_FALSE(leaning.feasible);
  EXPECT_EQ(leaning.monitor_limited_fraction, 0.5);
  EXPECT_NE(leaning.message.find("collision monitor"), std::string::npos) << leaning.message;
  EXPECT_GT(leaning.total, within.total);
}

// The paired limit compares each run with the baseline's same run: a scene that keeps the monitor
// busy with the paper's gains does not make every candidate infeasible, a candidate the monitor
// limits longer than the paper's on the same run is.
TEST(SimEvaluator, MonitorExcessIsPairedWithTheBaselineRun) {
  ConstraintOptions constraints;
  constraints.max_monitor_excess = 0.10;
  std::vector<RunMetrics> paper(3), runs(3);
  for (RunMetrics& m : paper) m.terms.fill(1.0);
  paper[1].monitor_limited_fraction = 0.6;  // a narrow door: the monitor works with any gains
  const CostModel model(CostWeights{}, constraints, AggregationOptions{}, TermArray{},
                        MonitorFractions(paper));
  const CostBreakdown baseline = model.Evaluate(paper, PaperPreset());
  EXPECT_TRUE(baseline.feasible) << baseline.message;
  EXPECT_EQ(baseline.monitor_excess, 0.0);

  runs = paper;
  runs[1].monitor_limited_fraction = 0.65;  // 5 % more on the door: within the limit
  const CostBreakdown within = model.Evaluate(runs, PaperPreset());
  EXPECT_TRUE(within.feasible) << within.message;
  EXPECT_NEAR(within.monitor_excess, 0.05, 1e-15);

  runs[1].monitor_limited_fraction = 0.6;
  runs[2].monitor_limited_fraction = 0.15;  // 15 % more on a run the paper's gains ran freely
  const CostBreakdown leaning = model.Evaluate(runs, PaperPreset());
  EXPECT_TRUE(leaning.ok);
  EXPECT_FALSE(leaning.feasible);
  EXPECT_NEAR(leaning.monitor_excess, 0.15, 1e-15);
  EXPECT_NE(leaning.message.find("more of a run than with the paper's gains"), std::string::npos)
      << leaning.message;

  // An unpaired evaluation is refused rather than compared with the wrong runs.
  const CostBreakdown unpaired = model.Evaluate(std::span(runs).first(2), PaperPreset());
  EXPECT_FALSE(unpaired.ok);
  EXPECT_NE(unpaired.message.find("baseline has 3 runs"), std::string::npos) << unpaired.message;
}

// Recovery test of the person population: the log factors of many sampled people have the
// declared correlations and the spread as their standard deviation, and the profile's value as
// their median.
TEST(SimEvaluator, SampledPeopleHaveTheDeclaredCorrelations) {
  const OperatorProfile profile;
  constexpr int kPeople = 6000;
  constexpr double kSpread = 0.15;
  std::vector<std::array<double, kSampledPersonParameters>> logs(kPeople);
  for (int k = 0; k < kPeople; ++k) {
    const OperatorProfile p = SampleOperator(profile, kSpread, 42, 0, k + 1);
    logs[static_cast<std::size_t>(k)] = {std::log(p.preferred_speed / profile.preferred_speed),
                                         std::log(p.speed_gain / profile.speed_gain),
                                         std::log(p.feedforward / profile.feedforward),
                                         std::log(p.push_strength / profile.push_strength),
                                         std::log(p.pull_strength / profile.pull_strength),
                                         std::log(p.reaction_time / profile.reaction_time),
                                         std::log(p.heading_gain / profile.heading_gain)};
  }
  std::array<double, kSampledPersonParameters> mean{}, sd{};
  for (const auto& x : logs) {
    for (std::size_t i = 0; i < kSampledPersonParameters; ++i) mean[i] += x[i] / kPeople;
  }
  for (const auto& x : logs) {
    for (std::size_t i = 0; i < kSampledPersonParameters; ++i) {
      sd[i] += (x[i] - mean[i]) * (x[i] - mean[i]) / kPeople;
    }
  }
  for (double& v : sd) v = std::sqrt(v);
  const PersonCorrelation& declared = SampledPersonCorrelation();
  for (std::size_t i = 0; i < kSampledPersonParameters; ++i) {
    EXPECT_NEAR(mean[i], 0.0, 0.01) << i;
    EXPECT_NEAR(sd[i], kSpread, 0.01) << i;  // clipping at 2.5 sigma shrinks it by ~1 %
    for (std::size_t j = 0; j < i; ++j) {
      double c = 0.0;
      for (const auto& x : logs) c += (x[i] - mean[i]) * (x[j] - mean[j]) / kPeople;
      EXPECT_NEAR(c / (sd[i] * sd[j]), declared[i][j], 0.05) << i << "," << j;
      EXPECT_EQ(declared[i][j], declared[j][i]);
    }
  }
}

TEST(SimEvaluator, DefaultFileRestatesTheBuiltInDefaults) {
  TuningSpec spec = DefaultTuningSpec();
  const std::string built_in = TuningSpecToJson(spec);
  ApplyTuningSpecFile(&spec, std::string(PHRI_SOURCE_DIR) + "/share/tuning/default.yaml");
  spec.sources.clear();
  EXPECT_EQ(TuningSpecToJson(spec), built_in);
}

}  // namespace
}  // namespace phri::tuning

namespace phri::tuning {
namespace {

TEST(TuningSession, RobotFileReportAndRobustnessGiveTheBank) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("phri_tuning_session_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ControllerConfig robot = PaperPreset();
  robot.robot.phi = {0.35, 0.27, -0.02, 0.99, 0.001, 1.0};
  robot.limits.max_linear_speed = 0.6;  // a robot-file value that is not a decision variable
  SaveConfigFile((dir / "robot.yaml").string(), robot);
  std::ofstream((dir / "robot.report.json").string())
      << R"({"phi_std": [0.01, 0.01, 0.002, 0.01, 0.001, 0.01],
             "correlation": [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],
                             [0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]],
             "fit_percent": {"u": 95.0, "omega": 90.0}})";
  std::ofstream((dir / "spec.yaml").string()) << R"(
variables: {human.damping: free, human.mass: free}
only_listed_variables: true
bank: {scenarios: [door], operators: [healthy], operator_samples: 1}
robustness: {enabled: true, phi_samples: 2, payload_factors: [1.5]}
optimizer: {threads: 2}
)";
  TuningSessionOptions o;
  o.robot_file = (dir / "robot.yaml").string();
  o.spec_file = (dir / "spec.yaml").string();
  o.max_evaluations = 10;
  TuningSession session(o);
  EXPECT_EQ(*session.identification().fit_percent_u, 95.0);
  ASSERT_EQ(session.bank().runs.size(), 4u);  // nominal, payload, 2 φ draws
  EXPECT_EQ(session.bank().runs[2].label, "door/healthy/phi#1");
  EXPECT_EQ(session.bank().plants[0].phi, robot.robot);
  EXPECT_NE(session.bank().plants[2].phi, robot.robot);
  // The baseline is the robot file with the paper's gains; non-variables keep the robot's value.
  EXPECT_EQ(session.baseline().robot.phi, robot.robot.phi);
  EXPECT_EQ(session.baseline().limits.max_linear_speed, 0.6);
  EXPECT_EQ(session.baseline().human.damping, PaperPreset().human.damping);
  EXPECT_EQ(session.spec().stages[0].max_evaluations + session.spec().stages[1].max_evaluations,
            10);
  const TuningSummary s = Tune(session.problem(), session.MakeTunerOptions());
  EXPECT_EQ(s.evaluations, 10);
  EXPECT_EQ(s.best_config.limits.max_linear_speed, 0.6);
}

}  // namespace
}  // namespace phri::tuning
