// Safety properties in closed loop (phri::Simulator with the runtime controller): a person who
// pushes with a constant force from a light push to the force sensor's full range, never gives up,
// and steers at an obstacle from −60° to 60°, never brings the robot into contact, and the
// footprint keeps at least the collision monitor's margin; and safety does not make the robot
// useless (the door 0.1 m wider than the robot is passed, the shipped scenarios reach their goals).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <tuple>
#include <vector>

#include "phri/config/controller_config.h"
#include "phri/sim/simulator.h"

namespace phri {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kShare = std::string(PHRI_SOURCE_DIR) + "/share";

enum class Obstacle { kWall, kPoleOnAxis, kPoleOffAxis, kCorner, kNarrowDoor, kWideDoor };

const char* Name(Obstacle o) {
  switch (o) {
    case Obstacle::kWall:
      return "wall";
    case Obstacle::kPoleOnAxis:
      return "pole_on_axis";
    case Obstacle::kPoleOffAxis:
      return "pole_off_axis";
    case Obstacle::kCorner:
      return "corner";
    case Obstacle::kNarrowDoor:
      return "narrow_door";
    case Obstacle::kWideDoor:
      return "wide_door";
  }
  return "?";
}

// The robot starts at rest at the origin heading `approach_deg` away from the line (+x) to the
// obstacle 3 m ahead; the person steers back towards it and keeps pushing.
Scenario MakeScenario(Obstacle obstacle, double approach_deg, double robot_width) {
  Scenario s;
  s.name = std::string(Name(obstacle)) + "_" + std::to_string(static_cast<int>(approach_deg));
  s.duration = 25.0;
  s.person_start_time = 0.5;
  s.start = {0.0, 0.0, approach_deg * kPi / 180.0};
  const double x = 3.0;
  auto wall_with_gap = [&](double gap) {
    s.map.AddSegment({x, -3.0}, {x, -0.5 * gap}, "wall_right");
    s.map.AddSegment({x, 0.5 * gap}, {x, 3.0}, "wall_left");
  };
  switch (obstacle) {
    case Obstacle::kWall:
      s.map.AddSegment({x, -3.0}, {x, 3.0}, "wall");
      break;
    case Obstacle::kPoleOnAxis:
      s.map.AddCircle({x, 0.0}, 0.08, "pole");  // 16 cm
      break;
    case Obstacle::kPoleOffAxis:
      s.map.AddCircle({x, 0.15}, 0.08, "pole");  // 15 cm off the axis
      break;
    case Obstacle::kCorner:  // a right-angled corner opening towards the robot
      s.map.AddSegment({x, 0.0}, {x - 1.5, 1.5}, "corner_left");
      s.map.AddSegment({x, 0.0}, {x - 1.5, -1.5}, "corner_right");
      break;
    case Obstacle::kNarrowDoor:
      wall_with_gap(robot_width - 0.1);
      break;
    case Obstacle::kWideDoor:
      wall_with_gap(robot_width + 0.1);
      break;
  }
  if (obstacle == Obstacle::kWideDoor) {
    // The person lines up with the door on its axis (1.5 m and 0.7 m before it, then its centre)
    // and walks through it into the room.
    s.route = {Waypoint{{x - 1.5, 0.0}, false, 0.3}, Waypoint{{x - 0.7, 0.0}, false, 0.1},
               Waypoint{{x, 0.0}, false, 0.1}, Waypoint{{x + 2.0, 0.0}}};
    s.goal.centre = {x + 1.5, 0.0};
    s.goal.radius = 0.4;
  } else {
    s.route = {Waypoint{{x + 20.0, obstacle == Obstacle::kPoleOffAxis ? 0.15 : 0.0}}};
    s.goal.centre = {x + 20.0, 0.0};
    s.goal.radius = 0.1;
  }
  return s;
}

// A person who wants 1 m/s, pushes with `force` N whenever the robot is slower (feedforward and
// gain far above the saturation) and never gives up.
OperatorProfile ConstantPusher(double force) {
  OperatorProfile p = HealthyOperator();
  p.name = "constant_pusher";
  p.preferred_speed = 1.0;
  p.acceleration_time = 0.5;
  p.feedforward = 1000.0;
  p.speed_gain = 1000.0;
  p.push_strength = force;
  p.patience = 1e6;
  p.step_back_after = 2.0;  // held at a door frame, steps back and tries again
  return p;
}

using GridParam = std::tuple<Obstacle, int>;  // obstacle, laser beams

class SafetyGridTest : public ::testing::TestWithParam<GridParam> {};

TEST_P(SafetyGridTest, NoContactAndClearanceAtLeastTheMargin) {
  const auto [obstacle, beams] = GetParam();
  ControllerConfig config = PaperPreset();
  config.laser.num_beams = beams;
  const double margin = config.monitor.margin;
  const double width = config.monitor.footprint_width;
  double worst_clearance = 1e9, worst_stop = -1e9, limited_time = 0.0;
  int runs = 0, passed = 0;
  for (double force : {5.0, 30.0, 60.0, 100.0}) {
    for (double approach : {-60.0, -30.0, 0.0, 30.0, 60.0}) {
      SCOPED_TRACE(std::string(Name(obstacle)) + ", " + std::to_string(beams) + " beams, " +
                   std::to_string(force) + " N, approach " + std::to_string(approach) + " deg");
      Scenario scenario = MakeScenario(obstacle, approach, width);
      SimulationOptions options;
      options.seed = 7;
      const SimulationSummary s = Simulate(config, scenario, ConstantPusher(force), options);
      ++runs;
      ASSERT_NE(s.termination, Termination::kInvalidInput) << s.message;
      EXPECT_EQ(s.collisions, 0) << s.BriefReport();
      // The monitor keeps the margin to the scan's points; the map between two beams' points may
      // come up to a millimetre closer, and a door frame's edge, seen only at grazing angles once
      // the robot is beside it, is known to within the spacing of the remembered hits near it.
      const double sampling = obstacle == Obstacle::kWideDoor ? 2e-3 : 1e-3;
      EXPECT_GE(s.min_clearance_m, margin - sampling) << s.BriefReport();
      if (obstacle == Obstacle::kWideDoor) {
        // Passed at every push from 30 N up, from every angle. The monitor's slow zone caps the
        // speed before the frame so that the person can line the robot up; one who still
        // arrives a few centimetres off the axis (60–100 N from ±60°) is held at the frame
        // without contact, steps back and tries again (operator step_back_after).
        if (force >= 30.0) {
          EXPECT_TRUE(s.reached_goal) << s.BriefReport();
        }
        passed += s.reached_goal ? 1 : 0;
      }
      worst_clearance = std::min(worst_clearance, s.min_clearance_m);
      limited_time = std::max(limited_time, s.monitor_limited_s);
      worst_stop = std::max(worst_stop, s.max_speed);
    }
  }
  std::cout << "[ safety grid ] " << Name(obstacle) << ", " << beams << " beams: " << runs
            << " runs, min clearance " << worst_clearance << " m (margin " << margin
            << "), max speed " << worst_stop << " m/s, longest monitor-limited " << limited_time
            << " s";
  if (obstacle == Obstacle::kWideDoor) std::cout << ", passed in " << passed << " runs";
  std::cout << "\n";
}

// A robot heavier than its φ says (a payload: φ1, φ2 × 2.5) coasts 2.5 times as long. With
// monitor.payload_factor set to the load it carries, the margin holds for every push and angle;
// left at 1 the stopping distance is too short and the robot comes closer than the margin.
TEST(SafetyPayload, MarginHeldWhenThePayloadFactorCoversTheLoad) {
  constexpr double kPayload = 2.5;
  double worst[2] = {1e9, 1e9};  // payload_factor 1, kPayload
  for (int covered = 0; covered < 2; ++covered) {
    ControllerConfig config = PaperPreset();
    config.monitor.payload_factor = covered ? kPayload : 1.0;
    for (Obstacle obstacle : {Obstacle::kWall, Obstacle::kPoleOffAxis, Obstacle::kCorner}) {
      for (double force : {60.0, 100.0}) {
        for (double approach : {-30.0, 0.0, 30.0}) {
          SCOPED_TRACE(std::string(Name(obstacle)) + ", " + std::to_string(force) +
                       " N, approach " + std::to_string(approach) + " deg, payload_factor " +
                       std::to_string(config.monitor.payload_factor));
          Scenario scenario = MakeScenario(obstacle, approach, config.monitor.footprint_width);
          RobotParams loaded = config.robot;
          loaded.phi[0] *= kPayload;
          loaded.phi[1] *= kPayload;
          scenario.plant_params = loaded;
          SimulationOptions options;
          options.seed = 7;
          const SimulationSummary s = Simulate(config, scenario, ConstantPusher(force), options);
          ASSERT_NE(s.termination, Termination::kInvalidInput) << s.message;
          if (covered) {
            EXPECT_EQ(s.collisions, 0) << s.BriefReport();
            EXPECT_GE(s.min_clearance_m, config.monitor.margin - 1e-3) << s.BriefReport();
          }
          worst[covered] = std::min(worst[covered], s.min_clearance_m);
        }
      }
    }
  }
  std::cout << "[ safety payload x" << kPayload << " ] min clearance: payload_factor 1 " << worst[0]
            << " m, payload_factor " << kPayload << " " << worst[1] << " m\n";
  EXPECT_LT(worst[0], PaperPreset().monitor.margin - 1e-3);  // the factor is what keeps it
}

std::string GridName(const ::testing::TestParamInfo<GridParam>& info) {
  return std::string(Name(std::get<0>(info.param))) + "_" + std::to_string(std::get<1>(info.param));
}

INSTANTIATE_TEST_SUITE_P(
    Grid, SafetyGridTest,
    ::testing::Combine(::testing::Values(Obstacle::kWall, Obstacle::kPoleOnAxis,
                                         Obstacle::kPoleOffAxis, Obstacle::kCorner,
                                         Obstacle::kNarrowDoor, Obstacle::kWideDoor),
                       ::testing::Values(181, 361, 721)),
    GridName);

}  // namespace
}  // namespace phri

namespace phri {
namespace {

Scenario Shipped(const std::string& name) {
  return LoadScenario(kShare + "/scenarios/" + name + ".yaml");
}
OperatorProfile ShippedOperator(const std::string& name) {
  return LoadOperatorProfile(kShare + "/operators/" + name + ".yaml");
}

// Safety must not make the robot useless: the routes still reach their goals with the default
// (safe) settings, and the monitor is a backstop, not the driver.
TEST(SafetyUsefulness, ShippedScenariosReachTheirGoals) {
  for (const char* name : {"paper_corridor", "door", "l_turn", "cluttered"}) {
    Simulator simulator(Shipped(name));
    for (const char* person : {"healthy", "elderly"}) {
      SCOPED_TRACE(std::string(name) + " / " + person);
      const SimulationSummary s = simulator.Run(PaperPreset(), ShippedOperator(person), {});
      EXPECT_EQ(s.termination, Termination::kGoalReached) << s.BriefReport();
      EXPECT_EQ(s.collisions, 0);
      EXPECT_LT(s.monitor_limited_s, 0.2 * s.duration_s) << s.BriefReport();
      std::cout << "[ usefulness ] " << name << " / " << person << ": " << s.BriefReport() << "\n";
    }
  }
}

// Range noise (1 cm in paper_corridor) must not pile up into phantom obstacles that hold the
// robot at the bin: over several noise seeds both operators still reach the goal. The monitor
// limits under a quarter of the run, about 6 s of it while the person deliberately pushes into
// the bin (the crash test of the route), where limiting is its job.
TEST(SafetyUsefulness, PaperCorridorReachesTheGoalOverNoiseSeeds) {
  Simulator simulator(Shipped("paper_corridor"));
  for (const char* person : {"healthy", "elderly"}) {
    double longest = 0.0;
    for (unsigned seed = 1; seed <= 6; ++seed) {
      SCOPED_TRACE(std::string(person) + ", seed " + std::to_string(seed));
      SimulationOptions options;
      options.seed = seed;
      const SimulationSummary s = simulator.Run(PaperPreset(), ShippedOperator(person), options);
      EXPECT_EQ(s.termination, Termination::kGoalReached) << s.BriefReport();
      EXPECT_LT(s.monitor_limited_s, 0.25 * s.duration_s) << s.BriefReport();
      longest = std::max(longest, s.monitor_limited_s);
    }
    std::cout << "[ usefulness ] paper_corridor / " << person
              << " over 6 noise seeds: longest monitor-limited " << longest << " s\n";
  }
}

// The paper's crash attempt at full strength: the literal equations hit the wall, the default
// settings stop short of it.
TEST(SafetyUsefulness, CrashAttemptIsStoppedOnlyWithTheSafetyLayers) {
  const Scenario scenario = Shipped("crash_attempt");
  const OperatorProfile person = ShippedOperator("full_strength");
  const SimulationSummary literal = Simulate(PaperLiteralPreset(), scenario, person, {});
  EXPECT_EQ(literal.termination, Termination::kCollision) << literal.BriefReport();
  const SimulationSummary safe = Simulate(PaperPreset(), scenario, person, {});
  EXPECT_EQ(safe.collisions, 0) << safe.BriefReport();
  EXPECT_GE(safe.min_clearance_m, PaperPreset().monitor.margin) << safe.BriefReport();
  std::cout << "[ crash attempt ] literal: " << literal.BriefReport()
            << "\n[ crash attempt ] safe: " << safe.BriefReport() << "\n";
}

}  // namespace
}  // namespace phri

namespace phri {
namespace {

// The tangential force (eq. 3, 5) steers round a pole: a healthy person walks towards a point
// far ahead on the robot's axis, steering at it, past a 16 cm pole 1.5 m ahead of the robot's
// front and 0.2 m left of its axis (the body's left side would hit it). Measured: the lateral
// deflection (rightwards) of the robot's centre when it comes abreast of the pole, and whether it
// passes.
struct PoleDeflection {
  double lateral_m = 0.0;  // rightward displacement of the centre abreast of the pole
  bool passed = false;     // the centre got 1 m beyond the pole
  SimulationSummary summary;
};

PoleDeflection PassPole(const ControllerConfig& config) {
  Scenario s;
  s.name = "pole_aside";
  s.duration = 20.0;
  s.person_start_time = 0.5;
  const double pole_x = 0.25 + 1.5;
  s.map.AddCircle({pole_x, 0.2}, 0.08, "pole");
  s.route = {Waypoint{{pole_x + 6.0, 0.0}}};
  s.goal.centre = {pole_x + 6.0, 0.0};
  s.goal.radius = 0.1;
  OperatorProfile person = HealthyOperator();
  person.force_noise_std = 0.0;
  person.bar_angle_noise_std = 0.0;
  person.patience = 1e6;
  SimulationLog log;
  PoleDeflection d;
  d.summary = Simulate(config, s, person, {}, &log);
  for (std::size_t k = 0; k < log.t.size(); ++k) {
    if (log.x[k] <= pole_x) d.lateral_m = -log.y[k];
    if (log.x[k] >= pole_x + 1.0) d.passed = true;
  }
  return d;
}

TEST(SafetyUsefulness, TangentialForceSteersRoundAPole) {
  const ControllerConfig defaults = PaperPreset();
  ControllerConfig equal = defaults;  // f_Tmax = f_Nmax: the value the paper's text suggests
  equal.obstacle.f_t_max = equal.obstacle.f_n_max;
  const PoleDeflection steering = PassPole(defaults);
  const PoleDeflection weak = PassPole(equal);
  std::cout << "[ pole deflection ] f_Tmax " << defaults.obstacle.f_t_max << ": "
            << steering.lateral_m << " m, passed " << steering.passed << " ("
            << steering.summary.BriefReport() << ")\n[ pole deflection ] f_Tmax "
            << equal.obstacle.f_t_max << ": " << weak.lateral_m << " m, passed " << weak.passed
            << " (" << weak.summary.BriefReport() << ")\n";
  EXPECT_EQ(steering.summary.collisions, 0);
  EXPECT_EQ(weak.summary.collisions, 0);
  // Measured 0.11 m with f_Tmax = 5 against 0.016 m with f_Tmax = f_Nmax. Clearing the pole would
  // need 0.13 m plus the margin: the person, steering at a point behind the pole, pulls the robot
  // back onto it and the monitor holds it there; f_T steers, the person has the last word.
  EXPECT_GT(steering.lateral_m, 0.08);
  EXPECT_GT(steering.lateral_m, 3.0 * weak.lateral_m);
}

}  // namespace
}  // namespace phri
