// The closed-loop simulator: the paper's claims on paper_corridor (section 5, Fig. 13-17),
// determinism, and an independent check of the integration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"
#include "phri/model/robot_dynamics.h"
#include "phri/sim/simulator.h"

namespace phri {
namespace {

const std::string kShare = std::string(PHRI_SOURCE_DIR) + "/share";

Scenario LoadShipped(const std::string& name) {
  return LoadScenario(kShare + "/scenarios/" + name + ".yaml");
}
OperatorProfile LoadOperator(const std::string& name) {
  return LoadOperatorProfile(kShare + "/operators/" + name + ".yaml");
}

// Mean of `column` over the samples where `select(i)` holds; NaN when none.
double MeanWhere(const SimulationLog& log, const std::vector<double>& column,
                 const std::function<bool(std::size_t)>& select, int* count = nullptr) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (select(i)) {
      sum += column[i];
      ++n;
    }
  }
  if (count) *count = n;
  return n > 0 ? sum / n : std::nan("");
}

// One paper_corridor run with the paper's literal settings (PaperLiteralPreset: no anti-windup,
// brake-only u_obj ≤ u_VIFH, no collision monitor) and the healthy person, shared by the claims.
class PaperCorridorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(LoadShipped("paper_corridor"));
    SimulationOptions options;
    options.compare_gaussian_zone = true;  // f_N, f_T without the zone from the same scans
    log_ = new SimulationLog;
    summary_ = new SimulationSummary(
        Simulate(PaperLiteralPreset(), *scenario_, LoadOperator("healthy"), options, log_));
  }
  static void TearDownTestSuite() {
    delete scenario_;
    delete log_;
    delete summary_;
  }
  static Scenario* scenario_;
  static SimulationLog* log_;
  static SimulationSummary* summary_;
};
Scenario* PaperCorridorTest::scenario_ = nullptr;
SimulationLog* PaperCorridorTest::log_ = nullptr;
SimulationSummary* PaperCorridorTest::summary_ = nullptr;

TEST_F(PaperCorridorTest, ReachesTheGoalWithoutCollision) {
  const SimulationSummary& s = *summary_;
  EXPECT_EQ(s.termination, Termination::kGoalReached) << s.BriefReport();
  EXPECT_TRUE(s.reached_goal);
  EXPECT_EQ(s.collisions, 0);
  EXPECT_GT(s.min_clearance_m, 0.05);
  EXPECT_EQ(s.controller_faults, 0);
  // About a minute at a walking pace, as in the paper's experiment.
  EXPECT_GT(s.duration_s, 40.0);
  EXPECT_LT(s.duration_s, 75.0);
  EXPECT_EQ(s.give_ups, 1);  // the person gave up pushing into the second obstacle
  EXPECT_EQ(s.samples, static_cast<int>(log_->size()));
  // Effort in the range reported for walkers and carts (anchors.md: about 10-50 N).
  EXPECT_GT(s.rms_force_n, 10.0);
  EXPECT_LT(s.rms_force_n, 60.0);
  EXPECT_GT(s.path_length_m, 18.0);
}

// Fig. 9d, 13, 16: the person deliberately steers into the second obstacle; the fictitious force
// f_N opposes the motion and the robot stops short of it while the person pushes.
TEST_F(PaperCorridorTest, TheObstacleSteeredIntoIsNotHit) {
  const SimulationLog& log = *log_;
  const int obstacle = scenario_->map.FindPrimitive("obstacle2");
  ASSERT_GE(obstacle, 0);
  int steer_into = -1;
  for (std::size_t k = 0; k < scenario_->route.size(); ++k) {
    if (scenario_->route[k].steer_into) steer_into = static_cast<int>(k);
  }
  ASSERT_GE(steer_into, 0);
  const double strength = LoadOperator("healthy").push_strength;
  double min_distance = 1e9;
  int pushing = 0;
  double f_n_pushing = 0.0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    const Pose2 pose{log.x[i], log.y[i], log.psi[i]};
    const double d = scenario_->map.DistanceTo(obstacle, scenario_->footprint.At(pose));
    min_distance = std::min(min_distance, d);
    if (static_cast<int>(log.waypoint[i]) == steer_into && log.f_human[i] > 0.9 * strength) {
      ++pushing;
      EXPECT_GT(d, 0.2) << "t = " << log.t[i];
      EXPECT_GT(log.f_n[i], 0.03) << "t = " << log.t[i];  // f_N opposes the push
      f_n_pushing += log.f_n[i];
    }
  }
  EXPECT_GT(pushing, 20);  // the person pushed at (nearly) full strength for over 2 s
  EXPECT_GT(min_distance, 0.05);
  // The push is held off: the robot crawls although the person pushes with all their strength.
  const double mean_u = MeanWhere(log, log.u, [&](std::size_t i) {
    return static_cast<int>(log.waypoint[i]) == steer_into && log.f_human[i] > 0.9 * strength;
  });
  EXPECT_LT(mean_u, 0.15);
  EXPECT_GT(f_n_pushing / pushing, 0.1);
}

// Fig. 13, 16: f_N appears near obstacles and is negligible in free corridor.
TEST_F(PaperCorridorTest, NormalForceRisesNearObstacles) {
  const SimulationLog& log = *log_;
  const double blocked = MeanWhere(log, log.f_n, [&](std::size_t i) {
    return log.f_human[i] > 55.0;  // pushing against the second obstacle
  });
  const double free_corridor = MeanWhere(log, log.f_n, [&](std::size_t i) {
    return log.t[i] > 5.0 && log.x[i] > 1.0 && log.x[i] < 3.5;  // before the first obstacle
  });
  EXPECT_GT(blocked, 0.1);
  EXPECT_LT(free_corridor, 0.01);
  EXPECT_GT(blocked, 20.0 * free_corridor);
}

// Fig. 16-17: beside walls and obstacles and in the door, f_N and f_T are much smaller with the
// Gaussian zone than without it (same scans, both weightings).
TEST_F(PaperCorridorTest, GaussianZoneShrinksSideForces) {
  const SimulationLog& log = *log_;
  struct Region {
    const char* name;
    std::function<bool(std::size_t)> select;
  };
  const Region regions[] = {
      {"alongside obstacle 1",
       [&](std::size_t i) { return log.x[i] > 4.0 && log.x[i] < 5.5 && log.y[i] < 0.5; }},
      {"in the door", [&](std::size_t i) { return std::abs(log.y[i] - 9.05) < 0.7; }},
      {"corridor walls",
       [&](std::size_t i) { return log.t[i] > 5.0 && log.x[i] > 1.0 && log.x[i] < 3.5; }},
  };
  for (const Region& r : regions) {
    SCOPED_TRACE(r.name);
    int n = 0;
    const double with_zone = MeanWhere(log, log.f_n, r.select, &n);
    const double without_zone = MeanWhere(log, log.f_n_alt, r.select);
    ASSERT_GT(n, 10);
    EXPECT_GT(without_zone, 0.02);  // the side obstacles are inside the repulsion zone
    EXPECT_LT(with_zone, 0.2 * without_zone);
    auto abs_mean = [&](const std::vector<double>& column) {
      std::vector<double> a(column.size());
      std::transform(column.begin(), column.end(), a.begin(), [](double x) { return std::abs(x); });
      return MeanWhere(log, a, r.select);
    };
    EXPECT_LT(abs_mean(log.f_t), 0.5 * abs_mean(log.f_t_alt));
  }
}

// Fig. 13: when the person starts pushing (t = 3 s) u_R follows u_VIFH with a lag (the robot's
// inertia), then converges to it.
TEST_F(PaperCorridorTest, RobotSpeedFollowsTheIntentionWithALag) {
  const SimulationLog& log = *log_;
  auto first_time_above = [&](const std::vector<double>& x, double level) {
    for (std::size_t i = 0; i < log.size(); ++i) {
      if (x[i] > level) return log.t[i];
    }
    return 1e9;
  };
  const double t_push = first_time_above(log.f_human, 1.0);  // the push starts at t = 3 s
  EXPECT_GT(t_push, 3.0);
  EXPECT_LT(t_push, 3.35);
  const double t_vifh = first_time_above(log.u_vifh, 0.2);
  const double t_robot = first_time_above(log.u, 0.2);
  EXPECT_GT(t_robot, t_vifh);
  EXPECT_LT(t_robot, t_vifh + 1.0);
  // In the free first corridor u_R has converged to u_VIFH.
  const double gap =
      MeanWhere(log, log.u_err, [&](std::size_t i) { return log.t[i] > 7.0 && log.t[i] < 10.0; });
  EXPECT_LT(std::abs(gap), 0.02);
}

// Fig. 14-15: the control errors stay bounded.
TEST_F(PaperCorridorTest, ControlErrorsStayBounded) {
  const SimulationLog& log = *log_;
  double max_u = 0.0, max_theta = 0.0, sum_u = 0.0, sum_theta = 0.0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    max_u = std::max(max_u, std::abs(log.u_err[i]));
    max_theta = std::max(max_theta, std::abs(log.theta_err[i]));
    sum_u += log.u_err[i] * log.u_err[i];
    sum_theta += log.theta_err[i] * log.theta_err[i];
  }
  const double n = static_cast<double>(log.size());
  EXPECT_LT(max_u, 0.35);      // [m/s]
  EXPECT_LT(max_theta, 1.25);  // [rad], the corner: the bar travel is 60°
  EXPECT_LT(std::sqrt(sum_u / n), 0.06);
  EXPECT_LT(std::sqrt(sum_theta / n), 0.35);
  // Summary integrals agree with the log (rectangle rule over the applied samples).
  double ise_u = 0.0;
  for (std::size_t i = 0; i + 1 < log.size(); ++i) ise_u += log.u_err[i] * log.u_err[i] * 0.1;
  EXPECT_NEAR(summary_->ise_u, ise_u, 1e-12);
  EXPECT_LE(summary_->max_speed, 0.7 + 1e-9);  // P3AT limit
}

TEST(SimulatorTest, RunsAreBitIdenticalAndSeedsMatter) {
  const Scenario scenario = LoadShipped("paper_corridor");
  const OperatorProfile person = LoadOperator("healthy");
  SimulationOptions options;  // the default integrator, Dormand–Prince
  options.seed = 7;
  ASSERT_EQ(options.integrator, RobotSimulationOptions::Integrator::kDormandPrince);
  SimulationLog a, b, c;
  Simulator simulator(scenario);
  const SimulationSummary sa = simulator.Run(PaperPreset(), person, options, &a);
  const SimulationSummary sb = Simulate(PaperPreset(), scenario, person, options, &b);
  EXPECT_EQ(LogToCsv(a), LogToCsv(b));
  EXPECT_EQ(SummaryToJson(sa), SummaryToJson(sb));
  // Reusing the simulator (its integrator's memory and step size) changes nothing either.
  const SimulationSummary sa2 = simulator.Run(PaperPreset(), person, options, &c);
  EXPECT_EQ(LogToCsv(a), LogToCsv(c));
  EXPECT_EQ(SummaryToJson(sa), SummaryToJson(sa2));
  // Nor with CVODES: a fresh simulator, a reused one that ran Dormand–Prince before, and again.
  {
    SimulationOptions cvodes = options;
    cvodes.integrator = RobotSimulationOptions::Integrator::kCvodes;
    SimulationLog d1, d2, d3;
    const SimulationSummary s1 = Simulate(PaperPreset(), scenario, person, cvodes, &d1);
    const SimulationSummary s2 = simulator.Run(PaperPreset(), person, cvodes, &d2);
    const SimulationSummary s3 = simulator.Run(PaperPreset(), person, cvodes, &d3);
    EXPECT_EQ(LogToCsv(d1), LogToCsv(d2));
    EXPECT_EQ(LogToCsv(d1), LogToCsv(d3));
    EXPECT_EQ(SummaryToJson(s1), SummaryToJson(s2));
    EXPECT_EQ(SummaryToJson(s1), SummaryToJson(s3));
    EXPECT_NE(LogToCsv(d1), LogToCsv(a));  // another integration
    // And Dormand–Prince again after it.
    const SimulationSummary sa3 = simulator.Run(PaperPreset(), person, options, &c);
    EXPECT_EQ(LogToCsv(a), LogToCsv(c));
    EXPECT_EQ(SummaryToJson(sa), SummaryToJson(sa3));
  }
  // Another seed gives other noise.
  options.seed = 8;
  const SimulationSummary other = simulator.Run(PaperPreset(), person, options, &c);
  EXPECT_NE(LogToCsv(a), LogToCsv(c));
  EXPECT_NE(other.rms_force_n, sa.rms_force_n);
  // Without noise the seed is irrelevant.
  options.sensor_noise = false;
  simulator.Run(PaperPreset(), person, options, &b);
  options.seed = 9;
  simulator.Run(PaperPreset(), person, options, &c);
  EXPECT_EQ(LogToCsv(b), LogToCsv(c));
}

// Fixed-step RK4 of the robot model (eq. 33 + unicycle) through the logged commands, held over
// each sample (the command of sample k − `delay` over [t_k, t_k+1], zero before): an integration
// independent of CVODES.
void IntegrateRk4(const RobotParams& phi, const SimulationLog& log, int substeps,
                  std::vector<std::array<double, 5>>* states, std::size_t delay = 0) {
  std::array<double, 5> s = {log.x[0], log.y[0], log.psi[0], log.u[0], log.omega[0]};
  auto rates = [&](const std::array<double, 5>& y, const Vector2& command) {
    const Vector2 v(y[3], y[4]);
    const Vector2 a = RobotAcceleration(phi, v, command);
    const Eigen::Vector3d p = UnicycleRates(Pose2{y[0], y[1], y[2]}, v);
    return std::array<double, 5>{p[0], p[1], p[2], a[0], a[1]};
  };
  states->assign(1, s);
  for (std::size_t k = 0; k + 1 < log.size(); ++k) {
    const Vector2 command =
        k >= delay ? Vector2(log.u_d[k - delay], log.omega_d[k - delay]) : Vector2(0.0, 0.0);
    const double h = (log.t[k + 1] - log.t[k]) / substeps;
    for (int j = 0; j < substeps; ++j) {
      auto add = [](const std::array<double, 5>& y, const std::array<double, 5>& d, double c) {
        std::array<double, 5> r;
        for (int i = 0; i < 5; ++i) r[i] = y[i] + c * d[i];
        return r;
      };
      const auto k1 = rates(s, command);
      const auto k2 = rates(add(s, k1, h / 2), command);
      const auto k3 = rates(add(s, k2, h / 2), command);
      const auto k4 = rates(add(s, k3, h), command);
      for (int i = 0; i < 5; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    states->push_back(s);
  }
}

void ExpectMatchesRk4(const std::string& scenario_name, const RobotParams& plant,
                      RobotSimulationOptions::Integrator integrator) {
  SCOPED_TRACE(scenario_name);
  const Scenario scenario = LoadShipped(scenario_name);
  SimulationOptions options;
  options.integrator = integrator;
  options.relative_tolerance = 1e-11;
  options.absolute_tolerance = 1e-12;
  SimulationLog log;
  const SimulationSummary s =
      Simulate(PaperPreset(), scenario, LoadOperator("healthy"), options, &log);
  ASSERT_NE(s.termination, Termination::kIntegratorFailure) << s.message;
  ASSERT_GT(log.size(), 100u);
  std::vector<std::array<double, 5>> rk4;
  IntegrateRk4(plant, log, 1000, &rk4);  // h = 0.1 ms
  const std::vector<double>* columns[5] = {&log.x, &log.y, &log.psi, &log.u, &log.omega};
  double worst = 0.0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    for (int i = 0; i < 5; ++i) worst = std::max(worst, std::abs((*columns[i])[k] - rk4[k][i]));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(log.u[log.size() / 2], 0.1);  // the robot actually moved
}

// A controller latency of d samples: the plant follows each logged command d samples late (and
// the run without the shift does not match), d = 0 is the undelayed loop, d beyond the limit is
// refused.
TEST(SimulatorTest, CommandDelayAppliesEachCommandThatManySamplesLater) {
  const Scenario scenario = LoadShipped("paper_corridor");
  SimulationOptions options;
  options.relative_tolerance = 1e-11;
  options.absolute_tolerance = 1e-12;
  options.duration = 12.0;
  const RobotParams phi = PaperPreset().robot;
  auto worst_error = [&](const SimulationLog& log, std::size_t delay) {
    std::vector<std::array<double, 5>> rk4;
    IntegrateRk4(phi, log, 200, &rk4, delay);
    const std::vector<double>* columns[5] = {&log.x, &log.y, &log.psi, &log.u, &log.omega};
    double worst = 0.0;
    for (std::size_t k = 0; k < log.size(); ++k) {
      for (int i = 0; i < 5; ++i) worst = std::max(worst, std::abs((*columns[i])[k] - rk4[k][i]));
    }
    return worst;
  };
  SimulationLog undelayed;
  Simulate(PaperPreset(), scenario, LoadOperator("healthy"), options, &undelayed);
  for (int d : {1, 2}) {
    SCOPED_TRACE(d);
    options.command_delay_samples = d;
    SimulationLog log;
    const SimulationSummary s =
        Simulate(PaperPreset(), scenario, LoadOperator("healthy"), options, &log);
    ASSERT_NE(s.termination, Termination::kInvalidInput) << s.message;
    ASSERT_GT(log.size(), 100u);
    EXPECT_GT(log.u.back(), 0.1);  // moving
    EXPECT_LT(worst_error(log, static_cast<std::size_t>(d)), 1e-6);
    EXPECT_GT(worst_error(log, 0), 1e-3);
    EXPECT_NE(LogToCsv(log), LogToCsv(undelayed));
  }
  options.command_delay_samples = SimulationOptions::kMaxCommandDelaySamples + 1;
  const SimulationSummary refused = Simulate(PaperPreset(), scenario, HealthyOperator(), options);
  EXPECT_EQ(refused.termination, Termination::kInvalidInput);
  EXPECT_NE(refused.message.find("command_delay_samples"), std::string::npos) << refused.message;
}

TEST(SimulatorTest, IntegrationMatchesIndependentRk4) {
  for (const auto integrator : {RobotSimulationOptions::Integrator::kCvodes,
                                RobotSimulationOptions::Integrator::kDormandPrince}) {
    SCOPED_TRACE(integrator == RobotSimulationOptions::Integrator::kCvodes ? "CVODES"
                                                                           : "Dormand-Prince");
    ExpectMatchesRk4("paper_corridor", PaperPreset().robot, integrator);
    // The loaded robot: the plant uses the scenario's φ, not the controller's.
    const Scenario load = LoadShipped("open_floor_load");
    ASSERT_TRUE(load.plant_params.has_value());
    ExpectMatchesRk4("open_floor_load", *load.plant_params, integrator);
  }
}

// The two integrators at the default tolerances against a tight CVODES run of the same closed
// loop (no sensor noise, so the runs differ only by the integration): each stays close to it
// until the loop's discrete decisions (a waypoint switch, the monitor) amplify the difference,
// and ends the run the same way.
TEST(SimulatorTest, DormandPrinceAgreesWithCvodesAtTheDefaultTolerances) {
  SimulationOptions reference_options;
  reference_options.integrator = RobotSimulationOptions::Integrator::kCvodes;
  reference_options.sensor_noise = false;
  reference_options.relative_tolerance = 1e-11;
  reference_options.absolute_tolerance = 1e-12;
  for (const char* name : {"paper_corridor", "door", "l_turn", "open_floor_load", "cluttered"}) {
    SCOPED_TRACE(name);
    const Scenario scenario = LoadShipped(name);
    const OperatorProfile person = LoadOperator("healthy");
    SimulationLog reference;
    const SimulationSummary r =
        Simulate(PaperPreset(), scenario, person, reference_options, &reference);
    ASSERT_EQ(r.termination, Termination::kGoalReached) << r.BriefReport();
    double cvodes_error = 0.0, runge_kutta_error = 0.0;
    long steps[2] = {0, 0};
    for (const auto integrator : {RobotSimulationOptions::Integrator::kCvodes,
                                  RobotSimulationOptions::Integrator::kDormandPrince}) {
      SimulationOptions options;
      options.sensor_noise = false;
      options.integrator = integrator;
      SimulationLog log;
      const SimulationSummary s = Simulate(PaperPreset(), scenario, person, options, &log);
      // Over the first 5 s (no decision has diverged yet): the state at the samples.
      double worst = 0.0;
      for (std::size_t k = 0; k < std::min(log.size(), reference.size()); ++k) {
        if (log.t[k] > 5.0) break;
        worst = std::max({worst, std::abs(log.x[k] - reference.x[k]),
                          std::abs(log.y[k] - reference.y[k]),
                          std::abs(log.u[k] - reference.u[k])});
      }
      EXPECT_LT(worst, 1e-4);
      EXPECT_EQ(s.termination, r.termination) << s.BriefReport();
      EXPECT_EQ(s.collisions, 0);
      EXPECT_NEAR(s.samples, r.samples, 3);
      if (std::isfinite(r.min_clearance_m)) {
        EXPECT_NEAR(s.min_clearance_m, r.min_clearance_m, 5e-4);
      } else {
        EXPECT_EQ(s.min_clearance_m, r.min_clearance_m);  // nothing in the map: +inf
      }
      (integrator == RobotSimulationOptions::Integrator::kCvodes ? cvodes_error : runge_kutta_error) =
          worst;
      steps[integrator == RobotSimulationOptions::Integrator::kCvodes ? 0 : 1] =
          s.integrator_steps;
    }
    // Dormand–Prince is the more accurate at the same tolerances, in fewer steps.
    EXPECT_LT(runge_kutta_error, cvodes_error);
    EXPECT_LT(steps[1], steps[0]);
  }
}

// Whole runs with sensor noise, where the closed loop has time to amplify integration error and
// the person model's clamps put kinks inside sample intervals: the default integrator and
// tolerances stay within 1e-4 (m, m/s) of a 1e-10 CVODES reference on every shipped run, at most
// 1.5 times as far from it as CVODES at the defaults before (1e-5 / 1e-7; Dormand–Prince at those
// tolerances was up to 2.3e-3 away, ten times farther than CVODES on 3 of these 10 runs), and in
// fewer steps (docs/simulation.md, bench/closed_loop_accuracy.py).
TEST(SimulatorTest, DefaultIntegratorIsAsAccurateAsTheFormerDefaultOnWholeNoisyRuns) {
  SimulationOptions reference_options;
  reference_options.integrator = RobotSimulationOptions::Integrator::kCvodes;
  reference_options.relative_tolerance = 1e-10;
  reference_options.absolute_tolerance = 1e-12;
  SimulationOptions former;
  former.integrator = RobotSimulationOptions::Integrator::kCvodes;
  former.method = CvodesMethod::kAdams;
  former.relative_tolerance = 1e-5;
  former.absolute_tolerance = 1e-7;
  const SimulationOptions defaults;
  long steps[2] = {0, 0};
  for (const char* name : {"paper_corridor", "door", "l_turn", "open_floor_load", "cluttered"}) {
    const Scenario scenario = LoadShipped(name);
    Simulator simulator(scenario);
    for (const char* operator_name : {"healthy", "elderly"}) {
      SCOPED_TRACE(std::string(name) + " " + operator_name);
      const OperatorProfile person = LoadOperator(operator_name);
      SimulationLog reference, log;
      const SimulationSummary r =
          simulator.Run(PaperPreset(), person, reference_options, &reference);
      double worst[2] = {0.0, 0.0};
      const SimulationOptions* const runs[2] = {&former, &defaults};
      int i = 0;
      for (const SimulationOptions* options : runs) {
        const SimulationSummary s = simulator.Run(PaperPreset(), person, *options, &log);
        EXPECT_EQ(s.termination, r.termination) << s.BriefReport();
        ASSERT_EQ(log.size(), reference.size());
        for (std::size_t k = 0; k < log.size(); ++k) {
          worst[i] = std::max(
              {worst[i], std::abs(log.x[k] - reference.x[k]), std::abs(log.y[k] - reference.y[k]),
               std::abs(log.u[k] - reference.u[k]), std::abs(log.omega[k] - reference.omega[k])});
        }
        steps[i++] += s.integrator_steps;
      }
      EXPECT_LT(worst[1], 1e-4);
      EXPECT_LE(worst[1], 1.5 * worst[0]);
    }
  }
  EXPECT_LT(4 * steps[1], steps[0]);
}

// Fig. 13 on its own: a near-step push on an open floor. u_VIFH rises with the admittance's time
// constant M_h / D_h; u_R follows later (robot inertia), then both settle together.
TEST(SimulatorTest, StepPushRobotLagsTheIntention) {
  Scenario s;
  s.name = "open";
  s.duration = 12.0;
  s.person_start_time = 1.0;
  s.route = {Waypoint{{50.0, 0.0}}};
  s.goal.centre = {50.0, 0.0};
  OperatorProfile p = HealthyOperator();
  p.acceleration_time = 0.01;  // the wanted speed jumps: the force is a lagged step
  SimulationOptions options;
  options.sensor_noise = false;
  SimulationLog log;
  const SimulationSummary summary = Simulate(PaperPreset(), s, p, options, &log);
  EXPECT_EQ(summary.termination, Termination::kTimeOut);
  const double final_vifh = log.u_vifh.back();
  EXPECT_NEAR(log.u.back(), final_vifh, 0.01);
  auto rise_time = [&](const std::vector<double>& x) {
    for (std::size_t i = 0; i < log.size(); ++i) {
      if (x[i] > 0.63 * final_vifh) return log.t[i];
    }
    return 1e9;
  };
  EXPECT_GT(rise_time(log.u), rise_time(log.u_vifh));
  EXPECT_LT(rise_time(log.u), rise_time(log.u_vifh) + 1.5);
}

TEST(SimulatorTest, InvalidInputsAreReportedNotThrown) {
  const Scenario scenario = LoadShipped("door");
  SimulationOptions options;
  options.relative_tolerance = -1.0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  SimulationSummary s = Simulate(PaperPreset(), scenario, HealthyOperator(), options);
  EXPECT_EQ(s.termination, Termination::kInvalidInput);
  EXPECT_NE(s.message.find("relative_tolerance"), std::string::npos) << s.message;

  ControllerConfig bad = PaperPreset();
  bad.sample_time = -1.0;
  s = Simulate(bad, scenario, HealthyOperator(), SimulationOptions{});
  EXPECT_EQ(s.termination, Termination::kInvalidInput);
  EXPECT_NE(s.message.find("sample_time"), std::string::npos) << s.message;

  OperatorProfile weak = HealthyOperator();
  weak.push_strength = 0.0;
  s = Simulate(PaperPreset(), scenario, weak, SimulationOptions{});
  EXPECT_EQ(s.termination, Termination::kInvalidInput);

  Scenario no_route = scenario;
  no_route.route.clear();
  EXPECT_THROW(Simulator{no_route}, std::invalid_argument);
}

TEST(SimulatorTest, CollisionEndsTheRun) {
  // No obstacle avoidance and a wall across the route: the robot must hit it.
  Scenario s;
  s.name = "wall";
  s.duration = 30.0;
  s.route = {Waypoint{{6.0, 0.0}}};
  s.goal.centre = {6.0, 0.0};
  s.map.AddSegment({3.0, -2.0}, {3.0, 2.0}, "wall");
  ControllerConfig config = PaperLiteralPreset();  // no collision monitor either
  config.obstacle.enabled = false;
  SimulationLog log;
  const SimulationSummary summary = Simulate(config, s, HealthyOperator(), {}, &log);
  EXPECT_EQ(summary.termination, Termination::kCollision);
  EXPECT_EQ(summary.collisions, 1);
  EXPECT_EQ(summary.min_clearance_m, 0.0);
  EXPECT_FALSE(summary.reached_goal);
  EXPECT_NEAR(log.x.back(), 3.0 - 0.25, 0.1);
  // With the obstacle field the same push is stopped short of the wall.
  const SimulationSummary avoided = Simulate(PaperPreset(), s, HealthyOperator(), {}, &log);
  EXPECT_EQ(avoided.termination, Termination::kTimeOut);
  EXPECT_EQ(avoided.collisions, 0);
  EXPECT_GT(avoided.min_clearance_m, 0.05);
}

// A divergent closed loop: a plant with negative damping (φ4, φ6 < 0: each
// velocity grows by itself, e^{t/0.4 s}) that the controller cannot hold with its saturated
// commands. The run must end with a status naming the failure and finite metrics, not an abort.
TEST(SimulatorTest, DivergentClosedLoopEndsWithAStatus) {
  Scenario scenario = LoadShipped("open_floor_load");
  RobotParams unstable = RobotParams::Pioneer3AT();
  unstable.phi[3] = -1.0;
  unstable.phi[5] = -1.0;
  scenario.plant_params = unstable;
  SimulationLog log;
  const SimulationSummary s = Simulate(PaperPreset(), scenario, HealthyOperator(), {}, &log);
  std::cout << "[ divergent ] " << s.BriefReport() << "\n";
  EXPECT_NE(s.termination, Termination::kInvalidInput) << s.message;
  EXPECT_NE(s.termination, Termination::kGoalReached) << s.BriefReport();
  EXPECT_FALSE(s.message.empty());
  EXPECT_TRUE(std::isfinite(s.duration_s));
  ASSERT_FALSE(log.u.empty());
  double worst = 0.0;
  for (double u : log.u) worst = std::max(worst, std::abs(u));
  EXPECT_GT(worst, 2.0) << "the loop did not diverge";
}

TEST(SimulatorTest, ShippedScenariosCompleteWithBothOperators) {
  for (const char* name : {"door", "l_turn", "open_floor_load", "cluttered"}) {
    const Scenario scenario = LoadShipped(name);
    Simulator simulator(scenario);
    for (const char* person : {"healthy", "elderly"}) {
      for (const auto integrator : {RobotSimulationOptions::Integrator::kCvodes,
                                    RobotSimulationOptions::Integrator::kDormandPrince}) {
        SCOPED_TRACE(std::string(name) + " / " + person +
                     (integrator == RobotSimulationOptions::Integrator::kCvodes
                          ? " / CVODES"
                          : " / Dormand-Prince"));
        SimulationOptions options;
        options.integrator = integrator;
        const SimulationSummary s = simulator.Run(PaperPreset(), LoadOperator(person), options);
        EXPECT_EQ(s.termination, Termination::kGoalReached) << s.BriefReport();
        EXPECT_EQ(s.collisions, 0);
      }
    }
  }
}

TEST(SimulationLogTest, CsvHasEveryColumnOnce) {
  SimulationLog log;
  log.Reserve(3);
  EXPECT_EQ(log.size(), 0u);
  for (const auto& c : SimulationLog::Columns()) (log.*c.column).push_back(1.5);
  const std::string csv = LogToCsv(log);
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* name :
       {"t", "x", "y", "psi", "u", "omega", "u_d", "omega_d", "u_vifh", "omega_b", "u_obj",
        "omega_obj", "f_n", "f_t", "f_h", "theta_err", "u_err", "clearance"}) {
    EXPECT_NE(log.Find(name), nullptr) << name;
  }
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 28);
  EXPECT_NE(csv.find("\n1.5,1.5,"), std::string::npos);
}

TEST(SimulationLogTest, CsvRoundTripAndErrors) {
  SimulationLog log;
  const SimulationSummary s =
      Simulate(PaperPreset(), LoadShipped("door"), HealthyOperator(), {}, &log);
  ASSERT_GT(log.size(), 10u) << s.BriefReport();
  const std::string csv = LogToCsv(log);
  const SimulationLog back = ParseLogCsv(csv, "log.csv");
  EXPECT_EQ(LogToCsv(back), csv);  // every number round-trips exactly (NaN columns included)
  auto message = [](const std::string& text) {
    try {
      ParseLogCsv(text, "log.csv");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_NE(message("t,x\n0,1\n").find("missing column"), std::string::npos);
  EXPECT_NE(message(header + ",extra\n").find("unknown column 'extra'"), std::string::npos);
  const std::string bad_row = header + "\n" + std::string("abc") + csv.substr(csv.find('\n') + 2);
  EXPECT_NE(message(bad_row).find("log.csv:2"), std::string::npos) << message(bad_row);
  EXPECT_NE(message("").find("empty file"), std::string::npos);
}

}  // namespace
}  // namespace phri
