// Open-loop simulation (robot_simulation.h): golden values of anchors.md, ZOH on non-uniform
// time, delays, and the forward sensitivities against central differences; each for CVODES and
// for the Dormand–Prince integrator.
#include "phri/model/robot_simulation.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

// RobotSimulator must not allocate on repeated calls (the allocator: controller_test.cc).
#include "common/allocation_count.h"

namespace phri {
namespace {

struct Log {
  std::vector<double> t, u_ref, omega_ref;
  RobotSimulationInput Input(Vector2 v0 = Vector2::Zero()) const {
    RobotSimulationInput in;
    in.t = t;
    in.u_ref = u_ref;
    in.omega_ref = omega_ref;
    in.initial_velocity = v0;
    return in;
  }
};

Log ConstantLog(double u, double w, double dt, double duration) {
  Log log;
  const int n = static_cast<int>(std::lround(duration / dt)) + 1;
  for (int k = 0; k < n; ++k) {
    log.t.push_back(k * dt);
    log.u_ref.push_back(u);
    log.omega_ref.push_back(w);
  }
  return log;
}

// Steps in u and ω with changing levels, on a slightly jittered (non-uniform) time grid.
Log ExcitingLog(int n, double dt) {
  Log log;
  double time = 0.0;
  for (int k = 0; k < n; ++k) {
    log.t.push_back(time);
    time += dt * (1.0 + 0.2 * std::sin(1.7 * k));
    log.u_ref.push_back(0.3 + 0.2 * std::sin(0.13 * k) + ((k / 7) % 2 ? 0.1 : -0.1));
    log.omega_ref.push_back(0.8 * std::sin(0.07 * k + 0.3) + ((k / 11) % 2 ? 0.4 : -0.4));
  }
  return log;
}

using Integrator = RobotSimulationOptions::Integrator;
constexpr Integrator kIntegrators[] = {Integrator::kCvodes, Integrator::kDormandPrince};

RobotSimulationOptions With(Integrator integrator, RobotSimulationOptions options = {}) {
  options.integrator = integrator;
  return options;
}

const char* Name(Integrator integrator) {
  return integrator == Integrator::kCvodes ? "CVODES" : "Dormand-Prince";
}

TEST(RobotSimulationTest, GoldenValuesFromAnchors) {
  const Log log = ConstantLog(0.3, 0.5, 0.1, 5.0);
  for (Integrator integrator : kIntegrators) {
    SCOPED_TRACE(Name(integrator));
    const RobotSimulationResult r =
        SimulateRobot(RobotParams::Pioneer3AT(), log.Input(), With(integrator));
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_NEAR(r.velocity(10, 0), 0.269645, 1e-5);
    EXPECT_NEAR(r.velocity(10, 1), 0.489260, 1e-5);
    EXPECT_NEAR(r.velocity(50, 0), 0.293240, 1e-5);
    EXPECT_NEAR(r.velocity(50, 1), 0.506903, 1e-5);
  }
}

TEST(RobotSimulationTest, PureLinearStepMatchesClosedForm) {
  const RobotParams p = RobotParams::Pioneer3AT();
  for (CvodesMethod method : {CvodesMethod::kBdf, CvodesMethod::kAdams}) {
    const Log log = ConstantLog(0.5, 0.0, 0.1, 1.0);
    RobotSimulationOptions options;
    options.method = method;
    const RobotSimulationResult r = SimulateRobot(p, log.Input(), options);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_NEAR(r.velocity(10, 0), 0.45784222, 1e-6);
    EXPECT_EQ(r.velocity(10, 1), 0.0);
  }
  const RobotSimulationResult r =
      SimulateRobot(p, ConstantLog(0.5, 0.0, 0.1, 1.0).Input(), With(Integrator::kDormandPrince));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.velocity(10, 0), 0.45784222, 1e-6);
  EXPECT_EQ(r.velocity(10, 1), 0.0);
}

TEST(RobotSimulationTest, DelayShiftsTheResponseAndSplitsIntervals) {
  const RobotParams p = RobotParams::Pioneer3AT();
  Log log = ConstantLog(0.0, 0.0, 0.1, 2.0);
  for (size_t k = 3; k < log.u_ref.size(); ++k) log.u_ref[k] = 0.5;  // step issued at 0.3 s
  auto exact = [&](double time) {
    return time <= 0.55 ? 0.0
                        : 0.5 / p.phi[3] * (1.0 - std::exp(-p.phi[3] * (time - 0.55) / p.phi[0]));
  };
  for (Integrator integrator : kIntegrators) {
    SCOPED_TRACE(Name(integrator));
    RobotSimulationOptions options = With(integrator);
    options.delay = 0.25;  // applied from 0.55 s: between samples
    const RobotSimulationResult r = SimulateRobot(p, log.Input(), options);
    ASSERT_TRUE(r.ok()) << r.message;
    for (int k = 0; k <= 5; ++k) EXPECT_EQ(r.velocity(k, 0), 0.0) << k;
    for (int k = 6; k < 21; ++k) EXPECT_NEAR(r.velocity(k, 0), exact(0.1 * k), 1e-7) << k;
  }
}

TEST(RobotSimulationTest, IntegerDelayEqualsShiftedCommands) {
  const RobotParams p = RobotParams::Pioneer3AT();
  const Log log = ExcitingLog(60, 0.1);
  Log uniform = log;
  for (size_t k = 0; k < uniform.t.size(); ++k) uniform.t[k] = 0.1 * k;
  Log shifted = uniform;
  for (size_t k = 0; k < shifted.t.size(); ++k) {
    shifted.u_ref[k] = k >= 2 ? uniform.u_ref[k - 2] : 0.0;
    shifted.omega_ref[k] = k >= 2 ? uniform.omega_ref[k - 2] : 0.0;
  }
  for (Integrator integrator : kIntegrators) {
    SCOPED_TRACE(Name(integrator));
    RobotSimulationOptions delayed = With(integrator);
    delayed.delay = 0.2;
    const RobotSimulationResult a = SimulateRobot(p, uniform.Input(), delayed);
    const RobotSimulationResult b = SimulateRobot(p, shifted.Input(), With(integrator));
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_LT((a.velocity - b.velocity).cwiseAbs().maxCoeff(), 1e-7);
  }
}

// Every way of integrating the sensitivities (robot_simulation.h) against central differences.
using Integration = RobotSimulationOptions::SensitivityIntegration;

struct SensitivitySetup {
  Integration integration;
  CvodesSensitivityCorrector corrector;  // of the CVODES module
  CvodesMethod method;
  CvodesIteration iteration;
  Integrator integrator = Integrator::kCvodes;
};

// "AugmentedAdamsFixedPoint", "ModuleStaggeredBdfNewton", ...
std::string SetupName(const SensitivitySetup& s) {
  if (s.integrator == Integrator::kDormandPrince) return "DormandPrince";
  const bool staggered = s.corrector == CvodesSensitivityCorrector::kStaggered;
  return std::string(s.integration == Integration::kAugmentedSystem ? "Augmented"
                     : staggered                                    ? "ModuleStaggered"
                                                                    : "ModuleSimultaneous") +
         (s.method == CvodesMethod::kAdams ? "Adams" : "Bdf") +
         (s.iteration == CvodesIteration::kNewton ? "Newton" : "FixedPoint");
}

class SensitivityTest : public ::testing::TestWithParam<SensitivitySetup> {};

TEST_P(SensitivityTest, MatchesCentralDifferences) {
  const RobotParams p{{0.35, 0.25, -0.03, 0.95, 0.05, 1.05}};
  const Log log = ExcitingLog(80, 0.1);
  const Vector2 v0(0.1, -0.2);
  RobotSimulationOptions options;
  options.method = GetParam().method;
  options.iteration = GetParam().iteration;
  options.sensitivity_integration = GetParam().integration;
  options.sensitivity_corrector = GetParam().corrector;
  options.integrator = GetParam().integrator;
  options.param_sensitivities = true;
  options.initial_state_sensitivities = true;
  options.delay = 0.13;
  options.relative_tolerance = 1e-10;
  options.absolute_tolerance = 1e-12;
  RobotSimulator simulator;
  RobotSimulationResult r;
  ASSERT_TRUE(simulator.Simulate(p, log.Input(v0), options, &r)) << r.message;

  RobotSimulationOptions plain = options;
  plain.param_sensitivities = plain.initial_state_sensitivities = false;
  auto flat = [](const RobotSimulationResult& res) {
    Eigen::VectorXd y(2 * res.velocity.rows());
    for (int k = 0; k < res.velocity.rows(); ++k) y.segment<2>(2 * k) = res.velocity.row(k);
    return y;
  };
  RobotSimulationResult plus, minus;
  for (int i = 0; i < 8; ++i) {
    RobotParams pp = p, pm = p;
    Vector2 vp = v0, vm = v0;
    const double h = 1e-5 * (i < 6 ? std::max(std::abs(p.phi[i]), 0.1) : 1.0);
    if (i < 6) {
      pp.phi[i] += h;
      pm.phi[i] -= h;
    } else {
      vp[i - 6] += h;
      vm[i - 6] -= h;
    }
    ASSERT_TRUE(simulator.Simulate(pp, log.Input(vp), plain, &plus));
    ASSERT_TRUE(simulator.Simulate(pm, log.Input(vm), plain, &minus));
    const Eigen::VectorXd fd = (flat(plus) - flat(minus)) / (2 * h);
    const Eigen::VectorXd an = i < 6 ? Eigen::VectorXd(r.dvelocity_dphi.col(i))
                                     : Eigen::VectorXd(r.dvelocity_dv0.col(i - 6));
    EXPECT_LT((an - fd).norm() / fd.norm(), 1e-4) << "column " << i;
  }
}

constexpr auto kStaggered = CvodesSensitivityCorrector::kStaggered;
INSTANTIATE_TEST_SUITE_P(
    RobotSimulationTest, SensitivityTest,
    ::testing::Values(SensitivitySetup{Integration::kAugmentedSystem, kStaggered,
                                       CvodesMethod::kAdams, CvodesIteration::kFixedPoint},
                      SensitivitySetup{Integration::kAugmentedSystem, kStaggered,
                                       CvodesMethod::kBdf, CvodesIteration::kNewton},
                      SensitivitySetup{Integration::kCvodesModule, kStaggered, CvodesMethod::kBdf,
                                       CvodesIteration::kNewton},
                      SensitivitySetup{Integration::kCvodesModule,
                                       CvodesSensitivityCorrector::kSimultaneous,
                                       CvodesMethod::kAdams, CvodesIteration::kFixedPoint},
                      SensitivitySetup{Integration::kCvodesModule, kStaggered, CvodesMethod::kAdams,
                                       CvodesIteration::kFixedPoint},
                      SensitivitySetup{Integration::kAugmentedSystem, kStaggered,
                                       CvodesMethod::kAdams, CvodesIteration::kFixedPoint,
                                       Integrator::kDormandPrince}),
    [](const ::testing::TestParamInfo<SensitivitySetup>& setup) { return SetupName(setup.param); });

// The two sensitivity integrations and both solvers, reading the samples between input switches
// off CVODES's interpolant, agree with a tight run that ends a step at every sample (its commands
// change, by 1e-13, at every sample).
TEST(RobotSimulationTest, SolversAndInterpolationAgree) {
  const RobotParams p = RobotParams::Pioneer3AT();
  Log steps = ExcitingLog(300, 0.01);
  for (size_t k = 0; k < steps.u_ref.size(); ++k) {  // holds of 50 samples
    steps.u_ref[k] = steps.u_ref[k - k % 50];
    steps.omega_ref[k] = steps.omega_ref[k - k % 50];
  }
  Log every = steps;
  for (size_t k = 0; k < every.u_ref.size(); ++k) every.u_ref[k] += 1e-13 * (k % 2);
  RobotSimulationOptions options;
  options.param_sensitivities = true;
  options.relative_tolerance = 1e-8;
  options.absolute_tolerance = 1e-10;
  RobotSimulator simulator;
  RobotSimulationResult reference, r;
  RobotSimulationOptions exact = options;  // every sample ends a step, tolerances 1e-12
  exact.relative_tolerance = 1e-12;
  exact.absolute_tolerance = 1e-14;
  ASSERT_TRUE(simulator.Simulate(p, every.Input(), exact, &reference)) << reference.message;
  for (CvodesMethod method : {CvodesMethod::kBdf, CvodesMethod::kAdams}) {
    for (Integration integration : {Integration::kAugmentedSystem, Integration::kCvodesModule}) {
      RobotSimulationOptions o = options;
      o.method = method;
      o.iteration =
          method == CvodesMethod::kAdams ? CvodesIteration::kFixedPoint : CvodesIteration::kNewton;
      o.sensitivity_integration = integration;
      ASSERT_TRUE(simulator.Simulate(p, steps.Input(), o, &r)) << r.message;
      // Global error of a 1e-8 tolerance over 3 s, velocities ~0.5: a few 1e-8.
      EXPECT_LT((r.velocity - reference.velocity).cwiseAbs().maxCoeff(), 3e-7);
      EXPECT_LT((r.dvelocity_dphi - reference.dvelocity_dphi).cwiseAbs().maxCoeff(),
                1e-5 * reference.dvelocity_dphi.cwiseAbs().maxCoeff());
    }
  }
  // The same bounds for Dormand–Prince, which reads the samples off its dense output.
  ASSERT_TRUE(simulator.Simulate(p, steps.Input(), With(Integrator::kDormandPrince, options), &r))
      << r.message;
  EXPECT_LT((r.velocity - reference.velocity).cwiseAbs().maxCoeff(), 3e-7);
  EXPECT_LT((r.dvelocity_dphi - reference.dvelocity_dphi).cwiseAbs().maxCoeff(),
            1e-5 * reference.dvelocity_dphi.cwiseAbs().maxCoeff());
  // Interpolating takes fewer steps than ending one at every sample (here about half).
  RobotSimulationResult plain_steps, plain_every;
  options.param_sensitivities = false;
  ASSERT_TRUE(simulator.Simulate(p, steps.Input(), options, &plain_steps));
  ASSERT_TRUE(simulator.Simulate(p, every.Input(), options, &plain_every));
  EXPECT_LT(plain_steps.num_steps, 0.75 * plain_every.num_steps)
      << plain_steps.num_steps << " vs " << plain_every.num_steps;
}

TEST(RobotSimulationTest, RepeatedCallsDoNotAllocate) {
  const Log log = ExcitingLog(100, 0.1);
  for (Integrator integrator : kIntegrators) {
    SCOPED_TRACE(Name(integrator));
    RobotSimulationOptions options = With(integrator);
    options.param_sensitivities = true;
    options.delay = 0.05;
    RobotSimulator simulator;
    RobotSimulationResult r;
    RobotParams p = RobotParams::Pioneer3AT();
    ASSERT_TRUE(simulator.Simulate(p, log.Input(), options, &r)) << r.message;
    const long before = phri::test::AllocationCount();
    for (int i = 0; i < 5; ++i) {
      p.phi[0] *= 1.01;  // other parameters, same sizes
      ASSERT_TRUE(simulator.Simulate(p, log.Input(), options, &r)) << r.message;
    }
    EXPECT_EQ(phri::test::AllocationCount(), before);
  }
}

TEST(RobotSimulationTest, PoseIntegratesTheUnicycle) {
  const Log log = ConstantLog(0.3, 0.0, 0.1, 3.0);
  for (Integrator integrator : kIntegrators) {
    SCOPED_TRACE(Name(integrator));
    RobotSimulationOptions options = With(integrator);
    options.integrate_pose = true;
    // Start in steady state, u = u_D / φ4, so the robot drives straight at constant speed.
    RobotSimulationInput in = log.Input(Vector2(0.3 / 0.9979, 0.0));
    in.initial_pose = Pose2{1.0, 2.0, 0.5};
    const RobotSimulationResult r = SimulateRobot(RobotParams::Pioneer3AT(), in, options);
    ASSERT_TRUE(r.ok()) << r.message;
    const double dist = 0.3 / 0.9979 * 3.0;
    EXPECT_NEAR(r.pose(30, 0), 1.0 + dist * std::cos(0.5), 1e-6);
    EXPECT_NEAR(r.pose(30, 1), 2.0 + dist * std::sin(0.5), 1e-6);
    EXPECT_NEAR(r.pose(30, 2), 0.5, 1e-9);
  }
}

TEST(RobotSimulationTest, BadInputIsReportedNotThrown) {
  Log log = ConstantLog(0.3, 0.5, 0.1, 1.0);
  log.t[3] = log.t[2];
  RobotSimulationResult r = SimulateRobot(RobotParams::Pioneer3AT(), log.Input());
  EXPECT_EQ(r.status, SimulationStatus::kInvalidInput);
  EXPECT_NE(r.message.find("strictly increasing"), std::string::npos) << r.message;
  RobotParams bad = RobotParams::Pioneer3AT();
  bad.phi[0] = -1.0;
  r = SimulateRobot(bad, ConstantLog(0.3, 0.5, 0.1, 1.0).Input());
  EXPECT_EQ(r.status, SimulationStatus::kInvalidInput);
}

TEST(RobotSimulationTest, SolverFailureIsReported) {
  // φ5 huge and negative: ω̇ = (−φ5 u ω …) explodes; CVODES must fail with a message.
  RobotParams p{{0.4, 0.001, 0.0, 1.0, -1e6, 1.0}};
  const Log log = ConstantLog(1.0, 1.0, 0.1, 50.0);
  for (Integrator integrator : kIntegrators) {
    SCOPED_TRACE(Name(integrator));
    RobotSimulationOptions options = With(integrator);
    options.max_num_steps = 200;
    const RobotSimulationResult r = SimulateRobot(p, log.Input(Vector2(1.0, 1.0)), options);
    EXPECT_EQ(r.status, SimulationStatus::kSolverFailure);
    EXPECT_FALSE(r.message.empty());
  }
}

// A right-hand side that overflows to inf/NaN is a solver failure with a message, never a throw
// or a non-finite result marked ok.
TEST(RobotSimulationTest, NonFiniteRightHandSideIsASolverFailure) {
  RobotParams p{{0.4, 0.001, 0.0, 1.0, -1e300, 1.0}};
  const Log log = ConstantLog(1.0, 1.0, 0.1, 5.0);
  for (Integrator integrator : kIntegrators) {
    SCOPED_TRACE(Name(integrator));
    const RobotSimulationResult r =
        SimulateRobot(p, log.Input(Vector2(1.0, 1.0)), With(integrator));
    EXPECT_EQ(r.status, SimulationStatus::kSolverFailure);
    EXPECT_FALSE(r.message.empty());
  }
}

// Dormand–Prince against a tight CVODES run, on held steps and on a multisine whose command
// changes at every 100 Hz sample (the case it exists for): at the identification's tolerance the
// global error is a few 1e-8, and at a tight one the two integrators agree to ~1e-10.
TEST(RobotSimulationTest, DormandPrinceMatchesTightCvodes) {
  const RobotParams p = RobotParams::Pioneer3AT();
  Log steps = ExcitingLog(400, 0.01);
  for (size_t k = 0; k < steps.u_ref.size(); ++k) {
    steps.u_ref[k] = steps.u_ref[k - k % 50];
    steps.omega_ref[k] = steps.omega_ref[k - k % 50];
  }
  Log multisine;
  for (int k = 0; k < 400; ++k) {
    const double time = 0.01 * k;
    multisine.t.push_back(time);
    multisine.u_ref.push_back(0.3 + 0.15 * std::sin(2.1 * time) + 0.1 * std::sin(7.3 * time + 1));
    multisine.omega_ref.push_back(0.5 * std::sin(1.3 * time) + 0.3 * std::sin(11.0 * time));
  }
  RobotSimulationOptions reference_options;
  reference_options.param_sensitivities = reference_options.initial_state_sensitivities = true;
  reference_options.relative_tolerance = 1e-12;
  reference_options.absolute_tolerance = 1e-14;
  RobotSimulator simulator;
  for (const Log* log : {&steps, &multisine}) {
    const Vector2 v0(0.1, -0.1);
    RobotSimulationResult reference, r;
    ASSERT_TRUE(simulator.Simulate(p, log->Input(v0), reference_options, &reference))
        << reference.message;
    const double sens_scale = reference.dvelocity_dphi.cwiseAbs().maxCoeff();
    for (double rtol : {1e-8, 1e-12}) {
      RobotSimulationOptions o = With(Integrator::kDormandPrince, reference_options);
      o.relative_tolerance = rtol;
      o.absolute_tolerance = 1e-2 * rtol;
      ASSERT_TRUE(simulator.Simulate(p, log->Input(v0), o, &r)) << r.message;
      const double velocity_bound = rtol == 1e-8 ? 3e-7 : 1e-10;
      const double sens_bound = rtol == 1e-8 ? 1e-5 : 1e-9;
      EXPECT_LT((r.velocity - reference.velocity).cwiseAbs().maxCoeff(), velocity_bound) << rtol;
      EXPECT_LT((r.dvelocity_dphi - reference.dvelocity_dphi).cwiseAbs().maxCoeff(),
                sens_bound * sens_scale)
          << rtol;
      EXPECT_LT((r.dvelocity_dv0 - reference.dvelocity_dv0).cwiseAbs().maxCoeff(), sens_bound)
          << rtol;
    }
  }
}

// The method names of the command line and the Python module map one to one.
TEST(OdeMethodTest, NamesRoundTripAndOthersAreRefused) {
  for (const char* name : kOdeMethodNames) {
    OdeMethod method;
    ASSERT_TRUE(OdeMethodByName(name, &method)) << name;
    EXPECT_EQ(OdeMethodName(method.integrator, method.method), name);
  }
  OdeMethod method{RobotSimulationOptions::Integrator::kDormandPrince, CvodesMethod::kAdams};
  EXPECT_FALSE(OdeMethodByName("rk4", &method));
  EXPECT_FALSE(OdeMethodByName("Adams", &method));
  EXPECT_EQ(method.integrator, RobotSimulationOptions::Integrator::kDormandPrince);  // unchanged
  EXPECT_EQ(method.method, CvodesMethod::kAdams);
  // SetOdeMethod: CVODES's method only with CVODES.
  RobotSimulationOptions options;
  options.method = CvodesMethod::kAdams;
  ASSERT_TRUE(SetOdeMethod("dormand-prince", &options));
  EXPECT_EQ(options.integrator, RobotSimulationOptions::Integrator::kDormandPrince);
  EXPECT_EQ(options.method, CvodesMethod::kAdams);
  ASSERT_TRUE(SetOdeMethod("bdf", &options));
  EXPECT_EQ(options.integrator, RobotSimulationOptions::Integrator::kCvodes);
  EXPECT_EQ(options.method, CvodesMethod::kBdf);
  EXPECT_FALSE(SetOdeMethod("", &options));
}

}  // namespace
}  // namespace phri
