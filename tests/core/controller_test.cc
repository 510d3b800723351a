// Runtime controller: no allocation in Update, safe stop on invalid data,
// saturation, and the obstacle behaviour seen through the whole pipeline.
#include "phri/control/controller.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include "core/test_scans.h"

// RobotSimulator / Controller::Update must not allocate on repeated calls.
#include "common/counting_allocator.h"  // the one file of this binary that includes it

namespace phri {
namespace {

using test::AddDisc;
using test::EmptyScan;

ControllerConfig TestConfig() { return ControllerConfig{}; }

struct Bench {
  Controller controller{TestConfig()};
  std::vector<double> scan = EmptyScan(181);
  double t = 0.0;

  SensorFrame Frame(double f_push, double bar = 0.0) const {
    SensorFrame f;
    f.stamp = t;
    f.f_push = f_push;
    f.bar_angle = bar;
    f.ranges = scan;
    return f;
  }
  ControlOutput Step(const SensorFrame& f) {
    ControlOutput out = controller.Update(f, t);
    t += controller.config().sample_time;
    return out;
  }
};

TEST(Controller, UpdateDoesNotAllocate) {
  Bench b;
  AddDisc(b.scan, 0.6, 0.2, 0.2);
  b.Step(b.Frame(30.0));  // warm-up outside the count
  const long before = phri::test::AllocationCount();
  for (int k = 0; k < 200; ++k) {
    SensorFrame f = b.Frame(30.0 + (k % 7), 0.1 * std::sin(0.1 * k));
    if (k % 50 == 17) f.f_push = std::nan("");  // the safe-stop path too
    if (k % 50 == 31) f.ranges = std::span<const double>(b.scan.data(), 10);
    b.Step(f);
  }
  b.controller.UpdateWithoutFrame(b.t);
  EXPECT_EQ(phri::test::AllocationCount() - before, 0);
}

TEST(Controller, PushMovesForwardAndBarAngleTurns) {
  Bench b;
  ControlOutput out;
  for (int k = 0; k < 30; ++k) out = b.Step(b.Frame(40.0));
  EXPECT_EQ(out.status, ControllerStatus::kOk);
  EXPECT_GT(out.u_vifh, 0.35);
  EXPECT_GT(out.u_d, 0.2);
  EXPECT_NEAR(out.omega_d, 0.0, 1e-9);
  Bench left;
  for (int k = 0; k < 10; ++k) out = left.Step(left.Frame(40.0, 0.5));
  EXPECT_GT(out.omega_d, 0.1) << "bar to the left turns left";
}

TEST(Controller, ObstacleAheadSlowsThePushedRobot) {
  Bench free_run, blocked;
  AddDisc(blocked.scan, 0.7, 0.0, 0.25);
  ControlOutput a, c;
  for (int k = 0; k < 30; ++k) {
    a = free_run.Step(free_run.Frame(40.0));
    c = blocked.Step(blocked.Frame(40.0));
  }
  EXPECT_GT(c.obstacle.f_n, 0.0);
  EXPECT_LT(c.u_d, 0.5 * a.u_d);
}

TEST(Controller, InvalidDataCommandsASafeStopWithAReason) {
  struct Case {
    const char* name;
    ControllerStatus expected;
    void (*mutate)(SensorFrame&, std::vector<double>&);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  (void)nan;
  const Case cases[] = {
      {"nan push", ControllerStatus::kInvalidForce, [](SensorFrame& f, auto&) { f.f_push = NAN; }},
      {"negative pull", ControllerStatus::kInvalidForce,
       [](SensorFrame& f, auto&) { f.f_pull = -1; }},
      {"force over range", ControllerStatus::kInvalidForce,
       [](SensorFrame& f, auto&) { f.f_push = 150; }},
      {"inf bar", ControllerStatus::kInvalidBarAngle,
       [](SensorFrame& f, auto&) { f.bar_angle = INFINITY; }},
      {"bar over range", ControllerStatus::kInvalidBarAngle,
       [](SensorFrame& f, auto&) { f.bar_angle = 2.0; }},
      {"nan odometry", ControllerStatus::kInvalidOdometry,
       [](SensorFrame& f, auto&) { f.u = NAN; }},
      {"crazy rate", ControllerStatus::kInvalidOdometry,
       [](SensorFrame& f, auto&) { f.omega = 50; }},
      {"stale", ControllerStatus::kStaleFrame, [](SensorFrame& f, auto&) { f.stamp -= 1.0; }},
      {"future", ControllerStatus::kStaleFrame, [](SensorFrame& f, auto&) { f.stamp += 5.0; }},
      {"nan beam", ControllerStatus::kInvalidScan, [](SensorFrame&, auto& s) { s[90] = NAN; }},
      {"zero beams", ControllerStatus::kInvalidScan,
       [](SensorFrame&, auto& s) { std::fill(s.begin(), s.end(), 0.0); }},
      {"negative beam", ControllerStatus::kInvalidScan, [](SensorFrame&, auto& s) { s[3] = -0.5; }},
      {"short scan", ControllerStatus::kScanSizeMismatch,
       [](SensorFrame& f, auto& s) { f.ranges = std::span<const double>(s.data(), 180); }},
  };
  for (const Case& c : cases) {
    Bench b;
    for (int k = 0; k < 20; ++k) b.Step(b.Frame(50.0));
    SensorFrame f = b.Frame(50.0);
    c.mutate(f, b.scan);
    const ControlOutput out = b.Step(f);
    EXPECT_EQ(out.status, c.expected) << c.name << ": got " << ToString(out.status);
    EXPECT_EQ(out.u_d, 0.0) << c.name;
    EXPECT_EQ(out.omega_d, 0.0) << c.name;
  }
  Bench missing;
  for (int k = 0; k < 20; ++k) missing.Step(missing.Frame(50.0));
  const ControlOutput out = missing.controller.UpdateWithoutFrame(missing.t);
  EXPECT_EQ(out.status, ControllerStatus::kMissingFrame);
  EXPECT_EQ(out.u_d, 0.0);
}

TEST(Controller, RecoversSmoothlyAfterAFault) {
  Bench b;
  for (int k = 0; k < 30; ++k) b.Step(b.Frame(50.0));
  SensorFrame bad = b.Frame(50.0);
  bad.f_push = NAN;
  b.Step(bad);
  const ControlOutput first = b.Step(b.Frame(50.0));
  EXPECT_EQ(first.status, ControllerStatus::kOk);
  // The filters, the admittance and ρ̃ restart from rest: exactly what a fresh controller does.
  Bench fresh;
  const ControlOutput reference = fresh.Step(fresh.Frame(50.0));
  EXPECT_EQ(first.u_vifh, reference.u_vifh);
  EXPECT_EQ(first.u_d, reference.u_d);
  EXPECT_EQ(first.omega_d, reference.omega_d);
}

TEST(Controller, OutputsAreSaturatedToTheRobotLimits) {
  ControllerConfig config;
  config.human.damping = 0.1;  // a full push would ask for 10 m/s
  config.limits.max_angular_speed = 0.1;
  Controller controller(config);
  std::vector<double> scan = EmptyScan(181);
  ControlOutput out;
  for (int k = 0; k < 50; ++k) {
    SensorFrame f;
    f.stamp = 0.1 * k;
    f.f_push = 100.0;
    f.bar_angle = k < 25 ? 0.0 : 1.5;  // first a full push straight, then a hard turn
    f.ranges = scan;
    out = controller.Update(f, f.stamp);
    ASSERT_LE(std::abs(out.u_d), config.limits.max_linear_speed + 1e-15);
    ASSERT_LE(std::abs(out.omega_d), config.limits.max_angular_speed + 1e-15);
    if (k == 24) {
      EXPECT_TRUE(out.saturated);
      EXPECT_DOUBLE_EQ(out.u_rc, config.limits.max_linear_speed);
    }
  }
  EXPECT_TRUE(out.saturated);
  EXPECT_DOUBLE_EQ(out.omega_rc, config.limits.max_angular_speed);
}

TEST(Controller, InvalidConfigurationCannotBuildAController) {
  ControllerConfig config;
  config.human.damping = -1.0;
  EXPECT_THROW({ Controller c(config); }, std::invalid_argument);
  config = ControllerConfig{};
  config.robot.phi[0] = 0.0;
  EXPECT_THROW({ Controller c(config); }, std::invalid_argument);
}

TEST(Controller, SameInputsGiveBitIdenticalOutputs) {
  Bench a, b;
  AddDisc(a.scan, 0.8, 0.3, 0.2);
  AddDisc(b.scan, 0.8, 0.3, 0.2);
  for (int k = 0; k < 100; ++k) {
    const ControlOutput x = a.Step(a.Frame(20.0 + k % 13, 0.3 * std::sin(0.2 * k)));
    const ControlOutput y = b.Step(b.Frame(20.0 + k % 13, 0.3 * std::sin(0.2 * k)));
    ASSERT_EQ(x.u_d, y.u_d);
    ASSERT_EQ(x.omega_d, y.omega_d);
  }
}

}  // namespace
}  // namespace phri
