// Scenario families: every generated scene loads with the strict reader, is passable, has a
// route the footprint walks with the margin to spare, is the same for the same seed, and is
// walked to the goal in closed loop by the simulated person.
#include "phri/sim/scenario_family.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"
#include "phri/sim/simulator.h"

namespace phri {
namespace {

const std::string kShare = std::string(PHRI_SOURCE_DIR) + "/share";

constexpr std::uint64_t kSeeds[] = {1, 2, 3};

// The route's stretches, from the start pose through every waypoint.
std::vector<std::pair<Point, Point>> Stretches(const Scenario& s) {
  std::vector<std::pair<Point, Point>> out;
  Point at = {s.start.x, s.start.y};
  for (const Waypoint& w : s.route) {
    out.push_back({at, w.point});
    at = w.point;
  }
  return out;
}

// Clearance of the footprint at poses 1 cm apart along a stretch, heading along it: an
// independent check of SweptFootprintClearance.
double SampledClearance(const Scenario& s, Point a, Point b) {
  const Point d = b - a;
  const double len = Norm(d);
  const double heading = std::atan2(d.y, d.x);
  const int n = std::max(1, static_cast<int>(std::ceil(len / 0.01)));
  double worst = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= n; ++k) {
    const Point p = a + (static_cast<double>(k) / n) * d;
    worst = std::min(worst, s.map.Distance(s.footprint.At(Pose2{p.x, p.y, heading})));
  }
  return worst;
}

TEST(ScenarioFamilyTest, DeclarationListsTheSixFamilies) {
  const std::vector<std::string> names = ScenarioFamilyNames();
  const std::vector<std::string> expected = {"corridor", "door",       "turn",
                                             "room",     "open_floor", "clutter_ramp"};
  EXPECT_EQ(names, expected);
  for (const ScenarioFamily& f : ScenarioFamilies()) {
    EXPECT_FALSE(f.params.empty()) << f.name;
    for (const FamilyParam& p : f.params) EXPECT_LE(p.lo, p.hi) << f.name << "." << p.key;
  }
}

TEST(ScenarioFamilyTest, FootprintComesFromThePreset) {
  const ControllerConfig paper = PaperPreset();
  const FamilyOptions o;
  EXPECT_EQ(o.footprint.width, paper.monitor.footprint_width);
  EXPECT_EQ(o.footprint.length, paper.monitor.footprint_length);
  EXPECT_EQ(o.footprint.offset, paper.monitor.footprint_offset);
}

TEST(ScenarioFamilyTest, EverySceneLoadsStrictlyAndItsRouteKeepsTheMargin) {
  const FamilyOptions o;
  for (const std::string& family : ScenarioFamilyNames()) {
    for (std::uint64_t seed : kSeeds) {
      SCOPED_TRACE(family + " seed " + std::to_string(seed));
      const GeneratedScenario g = GenerateFamilyScenario(family, seed, 0, o);
      EXPECT_EQ(g.file_name, family + "_000.yaml");
      // The strict reader on the text, and on the file as a user would load it.
      const Scenario s = ParseScenarioYaml(g.yaml, g.file_name);
      const std::string path = ::testing::TempDir() + g.file_name;
      std::ofstream(path, std::ios::binary) << g.yaml;
      const Scenario loaded = LoadScenario(path);
      std::remove(path.c_str());
      EXPECT_EQ(loaded.route.size(), s.route.size());
      EXPECT_EQ(loaded.map.num_primitives(), s.map.num_primitives());
      EXPECT_GT(s.map.num_primitives(), 3);
      ASSERT_FALSE(s.route.empty());

      // Passable: a grid path exists for the inflated footprint.
      const double inflation = 0.5 * o.footprint.width + g.margin;
      EXPECT_FALSE(
          PlanGridPath(s.map, {s.start.x, s.start.y}, s.goal.centre, inflation, o.cell).empty());
      // The route ends at the goal; every waypoint keeps the inflated clearance.
      EXPECT_EQ(s.route.back().point.x, s.goal.centre.x);
      EXPECT_EQ(s.route.back().point.y, s.goal.centre.y);
      for (const Waypoint& w : s.route) {
        OrientedRect point;
        point.centre = w.point;
        point.half_length = point.half_width = 0.0;
        EXPECT_GE(s.map.Distance(point), inflation) << w.point.x << ", " << w.point.y;
      }
      // The footprint, driven straight along every stretch, stays the margin clear.
      for (const auto& [a, b] : Stretches(s)) {
        EXPECT_GE(SweptFootprintClearance(s.map, s.footprint, a, b), g.margin);
        EXPECT_GE(SampledClearance(s, a, b), g.margin)
            << "(" << a.x << ", " << a.y << ") -> (" << b.x << ", " << b.y << ")";
      }
      // Where the person turns early (at the waypoint's radius, else the operator's 0.6 m),
      // the footprint still clears by the margin.
      for (std::size_t k = 0; k + 1 < s.route.size(); ++k) {
        const double radius = s.route[k].radius > 0.0 ? s.route[k].radius : 0.6;
        EXPECT_GE(radius, 0.2);
        const Point from = k == 0 ? Point{s.start.x, s.start.y} : s.route[k - 1].point;
        const Point in = s.route[k].point - from;
        const Point turn = radius >= Norm(in) ? from : s.route[k].point - (radius / Norm(in)) * in;
        EXPECT_GE(SweptFootprintClearance(s.map, s.footprint, turn, s.route[k + 1].point), g.margin)
            << "waypoint " << k;
      }
      EXPECT_LE(g.attempts, o.max_attempts);
    }
  }
}

TEST(ScenarioFamilyTest, DoorwaysAreAtLeastTheFootprintWidthPlus20cm) {
  FamilyOptions o;
  int doors = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    // An odd width too, which the millimetre grid of the file must not round below the bound.
    o.footprint.width = seed <= 4 ? FamilyOptions::DefaultFamilyFootprint().width : 0.5437;
    const GeneratedScenario g = GenerateFamilyScenario("door", seed, 0, o);
    ASSERT_FALSE(g.door_widths.empty());
    for (std::size_t k = 0; k < g.door_widths.size(); ++k) {
      // Measured on the map read back: the gap between the two pieces of wall.
      const std::string id = "door" + std::to_string(k + 1);
      const int right = g.scenario.map.FindPrimitive(id + "_right");
      const int left = g.scenario.map.FindPrimitive(id + "_left");
      ASSERT_GE(right, 0);
      ASSERT_GE(left, 0);
      const double gap =
          g.scenario.map.primitive(left).bounds.lo.y - g.scenario.map.primitive(right).bounds.hi.y;
      EXPECT_NEAR(gap, g.door_widths[k], 1e-9);
      EXPECT_GE(gap, o.footprint.width + 0.2 - 1e-9) << "seed " << seed << " " << id;
      ++doors;
    }
  }
  EXPECT_GE(doors, 9);  // some scenes have two doors
}

TEST(ScenarioFamilyTest, SameSeedSameBytesOtherSeedOtherScene) {
  for (const std::string& family : ScenarioFamilyNames()) {
    SCOPED_TRACE(family);
    const std::string a = GenerateFamilyScenario(family, 11, 2).yaml;
    EXPECT_EQ(a, GenerateFamilyScenario(family, 11, 2).yaml);
    EXPECT_NE(a, GenerateFamilyScenario(family, 12, 2).yaml);
    EXPECT_NE(a, GenerateFamilyScenario(family, 11, 3).yaml);
  }
}

TEST(ScenarioFamilyTest, NumbersAreWrittenWithThePointAndToTheMillimetre) {
  const std::string yaml = GenerateFamilyScenario("room", 5, 0).yaml;
  EXPECT_NE(yaml.find("start: {x: 0.0, y: 0.0, heading_deg: 0.0}"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.find("e-"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.find("0000"), std::string::npos) << "rounding noise written:\n" << yaml;
}

TEST(ScenarioFamilyTest, ImpassableDrawsGiveUpWithAClearMessage) {
  FamilyOptions o;
  o.footprint.width = 3.2;  // wider than any corridor of the family
  o.max_attempts = 3;
  try {
    GenerateFamilyScenario("corridor", 1, 0, o);
    FAIL() << "expected no passable scene";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no passable scene"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("in 3 draws"), std::string::npos) << e.what();
  }
}

TEST(ScenarioFamilyTest, UnknownFamilyListsTheKnownOnes) {
  try {
    GenerateFamilyScenario("maze", 1, 0);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("known: corridor, door, turn, room, open_floor, "
                                         "clutter_ramp"),
              std::string::npos)
        << e.what();
  }
}

TEST(ScenarioFamilyTest, GridPathIsEmptyWhenAWallBlocksTheWay) {
  WorldMap map;
  const Point box[] = {{-1, -1}, {5, -1}, {5, 1}, {-1, 1}, {-1, -1}};
  for (int i = 0; i < 4; ++i) map.AddSegment(box[i], box[i + 1]);
  EXPECT_FALSE(PlanGridPath(map, {0, 0}, {4, 0}, 0.3, 0.05).empty());
  map.AddBox({2.0, 0.0}, 0.1, 1.6, 0.0);  // leaves 0.2 m gaps, too narrow for 0.3 m inflation
  EXPECT_TRUE(PlanGridPath(map, {0, 0}, {4, 0}, 0.3, 0.05).empty());
  const std::vector<Point> path = PlanGridPath(map, {0, 0}, {4, 0}, 0.05, 0.05);
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front().x, 0.0);
  EXPECT_EQ(path.back().x, 4.0);
}

TEST(ScenarioFamilyTest, ShortcutCutsAnOpenFloorToOneStretch) {
  WorldMap map;
  const Point box[] = {{-1, -3}, {9, -3}, {9, 3}, {-1, 3}, {-1, -3}};
  for (int i = 0; i < 4; ++i) map.AddSegment(box[i], box[i + 1]);
  const std::vector<Point> path = PlanGridPath(map, {0, 0}, {7, 1.5}, 0.3, 0.05);
  ASSERT_GT(path.size(), 10u);
  const std::vector<Point> route = ShortcutPath(map, Footprint{}, 0.05, path);
  ASSERT_EQ(route.size(), 1u);
  EXPECT_EQ(route[0].x, 7.0);
  EXPECT_EQ(route[0].y, 1.5);
}

TEST(ScenarioFamilyTest, DoorRoutesLineUpWithEveryDoor) {
  for (std::uint64_t seed : kSeeds) {
    const GeneratedScenario g = GenerateFamilyScenario("door", seed, 0);
    const Scenario& s = g.scenario;
    for (std::size_t k = 0; k < g.door_widths.size(); ++k) {
      const Box right =
          s.map.primitive(s.map.FindPrimitive("door" + std::to_string(k + 1) + "_right")).bounds;
      const double axis = right.hi.y + 0.5 * g.door_widths[k];
      // Some waypoint 0.8 m before the wall and one 0.6 m behind it, both on the door's axis.
      int on_axis = 0;
      for (const Waypoint& w : s.route) {
        if (std::abs(w.point.y - axis) < 1e-9 &&
            (std::abs(w.point.x - (right.lo.x - 0.8)) < 1e-9 ||
             std::abs(w.point.x - (right.hi.x + 0.6)) < 1e-9)) {
          ++on_axis;
        }
      }
      EXPECT_EQ(on_axis, 2) << "seed " << seed << " door " << k + 1 << "\n" << g.yaml;
    }
  }
}

TEST(ScenarioFamilyTest, DocsHoldTheDeclaredRanges) {
  std::ifstream in(std::string(PHRI_SOURCE_DIR) + "/docs/scenarios.md");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(ScenarioFamiliesMarkdown()), std::string::npos)
      << "docs/scenarios.md is out of date: phri scenarios docs prints the tables";
}

// The behaviour that matters: the healthy person walks a generated scene's route with the paper
// controller to the goal, without touching anything.
TEST(ScenarioFamilyTest, HealthyPersonWalksGeneratedScenesToTheGoal) {
  const OperatorProfile healthy = LoadOperatorProfile(kShare + "/operators/healthy.yaml");
  const struct {
    const char* family;
    std::uint64_t seed;
  } scenes[] = {{"corridor", 3}, {"door", 1},       {"door", 2},        {"turn", 2},
                {"room", 1},     {"open_floor", 1}, {"clutter_ramp", 1}};
  for (const auto& scene : scenes) {
    SCOPED_TRACE(std::string(scene.family) + " seed " + std::to_string(scene.seed));
    const GeneratedScenario g = GenerateFamilyScenario(scene.family, scene.seed, 0);
    const SimulationSummary s = Simulate(PaperPreset(), g.scenario, healthy, {});
    EXPECT_EQ(s.termination, Termination::kGoalReached) << s.BriefReport() << "\n" << g.yaml;
    EXPECT_EQ(s.collisions, 0) << s.BriefReport();
  }
}

}  // namespace
}  // namespace phri
