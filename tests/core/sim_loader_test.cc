// Scenario and operator-profile files: the shipped ones load, bad ones fail with file, line, key
// and expectation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/temp_files.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"
#include "phri/sim/yaml_reader.h"
#include "phri/util/share_path.h"

namespace phri {
namespace {

const std::string kShare = std::string(PHRI_SOURCE_DIR) + "/share";

const char* kMinimal = R"(name: tiny
duration: 10.0
start: {x: 0.0, y: 0.0}
route:
  - [1.0, 0.0]
)";

// Parses `text` expecting a ScenarioLoadError whose message contains every fragment.
void ExpectScenarioError(const std::string& text, std::initializer_list<const char*> fragments) {
  try {
    ParseScenarioYaml(text, "test.yaml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ScenarioLoadError& e) {
    const std::string message = e.what();
    for (const char* f : fragments) {
      EXPECT_NE(message.find(f), std::string::npos) << "'" << f << "' not in: " << message;
    }
  }
}

TEST(ScenarioLoaderTest, ShippedScenariosLoad) {
  for (const char* name : {"paper_corridor", "door", "l_turn", "open_floor_load", "cluttered"}) {
    SCOPED_TRACE(name);
    const std::string path = ResolveShareFile(name, "scenarios");
    const Scenario s = LoadScenario(path);
    EXPECT_EQ(s.name, name);
    EXPECT_TRUE(s.IsValid());
    EXPECT_FALSE(s.route.empty());
  }
  const Scenario paper = LoadScenario(kShare + "/scenarios/paper_corridor.yaml");
  EXPECT_GE(paper.map.FindPrimitive("obstacle1"), 0);
  EXPECT_GE(paper.map.FindPrimitive("obstacle2"), 0);
  int steer_into = 0;
  for (const Waypoint& w : paper.route) steer_into += w.steer_into;
  EXPECT_EQ(steer_into, 1);
  const Scenario load = LoadScenario(kShare + "/scenarios/open_floor_load.yaml");
  ASSERT_TRUE(load.plant_params.has_value());
  EXPECT_NEAR(load.plant_params->phi[0], 2.5 * RobotParams::Pioneer3AT().phi[0], 1e-9);
}

TEST(ScenarioLoaderTest, MinimalDefaults) {
  const Scenario s = ParseScenarioYaml(kMinimal, "test.yaml");
  EXPECT_EQ(s.goal.centre.x, 1.0);  // defaults to the last waypoint
  EXPECT_EQ(s.map.num_primitives(), 0);
  EXPECT_FALSE(s.plant_params.has_value());
  EXPECT_EQ(s.footprint.length, 0.5);
}

TEST(ScenarioLoaderTest, ErrorsNameFileLineKeyAndExpectation) {
  ExpectScenarioError("duration: 10.0\nstart: {x: 0, y: 0}\nroute: [[1, 0]]\n",
                      {"test.yaml", "missing key 'name'"});
  ExpectScenarioError(std::string(kMinimal) + "speed: 3\n",
                      {"test.yaml:6", "unknown key 'speed'", "expected one of"});
  ExpectScenarioError(
      std::string(kMinimal) + "map:\n  circles:\n    - {center: [1, 2], radius: -1}\n",
      {"test.yaml:8", "key 'map.circles[0].radius'", "expected a number in (0"});
  ExpectScenarioError(std::string(kMinimal) + "map:\n  boxes:\n    - {center: [1, 2], size: [1]}\n",
                      {"key 'map.boxes[0].size'", "expected a sequence of 2 numbers"});
  ExpectScenarioError("name: x\nduration: ten\nstart: {x: 0, y: 0}\nroute: [[1, 0]]\n",
                      {"test.yaml:2", "key 'duration'", "\"ten\""});
  ExpectScenarioError("name: x\nduration: 1\nstart: {x: 0, y: 0}\nroute: [[1, 0, 2]]\n",
                      {"key 'route[0]'", "a point [x, y]"});
  ExpectScenarioError("name: x\nduration: 1\nstart: {x: 0, y: 0}\nroute: []\n",
                      {"key 'route'", "at least one waypoint"});
  ExpectScenarioError(std::string(kMinimal) + "robot: {phi: [1, 1, 0, 1, 0]}\n",
                      {"key 'robot.phi'", "6 numbers"});
  ExpectScenarioError(std::string(kMinimal) + "robot: {phi: [-1, 1, 0, 1, 0, 1]}\n",
                      {"key 'robot.phi'", "valid robot parameters"});
  ExpectScenarioError(std::string(kMinimal) + "map:\n  walls:\n    - [[0, 0], [0, 0]]\n",
                      {"map.walls[0][1]", "zero length"});
  ExpectScenarioError("name: [unclosed\n", {"test.yaml", "YAML syntax error"});
  ExpectScenarioError("", {"test.yaml", "empty file"});
  EXPECT_THROW(LoadScenario("/nonexistent/phri/scenario.yaml"), ScenarioLoadError);
}

TEST(OperatorLoaderTest, ShippedProfiles) {
  const OperatorProfile healthy = LoadOperatorProfile(kShare + "/operators/healthy.yaml");
  const OperatorProfile elderly = LoadOperatorProfile(kShare + "/operators/elderly.yaml");
  EXPECT_TRUE(healthy.IsValid());
  EXPECT_TRUE(elderly.IsValid());
  // The elderly profile is weaker, slower and reacts later.
  EXPECT_LT(elderly.push_strength, healthy.push_strength);
  EXPECT_LT(elderly.preferred_speed, healthy.preferred_speed);
  EXPECT_GT(elderly.reaction_time, healthy.reaction_time);
  // The built-in healthy profile carries the same numbers as the file.
  const OperatorProfile builtin = HealthyOperator();
  EXPECT_EQ(builtin.preferred_speed, healthy.preferred_speed);
  EXPECT_EQ(builtin.speed_gain, healthy.speed_gain);
  EXPECT_EQ(builtin.feedforward, healthy.feedforward);
  EXPECT_EQ(builtin.push_strength, healthy.push_strength);
  EXPECT_EQ(builtin.reaction_time, healthy.reaction_time);
  EXPECT_NEAR(builtin.max_bar_angle, healthy.max_bar_angle, 1e-4);
  EXPECT_NEAR(builtin.bar_angle_noise_std, healthy.bar_angle_noise_std, 1e-4);
}

TEST(OperatorLoaderTest, Errors) {
  auto message = [](const std::string& text) {
    try {
      ParseOperatorProfileYaml(text, "op.yaml");
    } catch (const ScenarioLoadError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("preferred_speed: 0.5\n").find("missing key 'name'"), std::string::npos);
  const std::string negative = message("name: x\nreaction_time: -0.1\n");
  EXPECT_NE(negative.find("op.yaml:2"), std::string::npos) << negative;
  EXPECT_NE(negative.find("key 'reaction_time'"), std::string::npos) << negative;
  EXPECT_NE(message("name: x\nstrength: 3\n").find("unknown key 'strength'"), std::string::npos);
  EXPECT_NE(message("name: x\nmax_bar_angle_deg: 120\n").find("(0, 90]"), std::string::npos);
  EXPECT_NE(message("name: x\nspeed_gain: 0\nfeedforward: 0\n").find("speed_gain + feedforward"),
            std::string::npos);
}

TEST(OperatorLoaderTest, DeclaredBoundsAreTheLoadersBounds) {
  const OperatorFieldBounds speed = DeclaredOperatorBounds("preferred_speed");
  EXPECT_EQ(speed.lower, 0.0);
  EXPECT_TRUE(speed.lower_open);
  const std::string too_fast =
      "name: x\npreferred_speed: " + std::to_string(speed.upper + 1) + "\n";
  EXPECT_THROW(ParseOperatorProfileYaml(too_fast, "op.yaml"), ScenarioLoadError);
  EXPECT_NEAR(DeclaredOperatorBounds("max_bar_angle_deg").upper, std::numbers::pi / 2, 1e-15);
  EXPECT_THROW(DeclaredOperatorBounds("strength"), std::invalid_argument);
}

// docs/operators.md is generated; this fails when it differs from the declaration.
// Regenerate with: phri config docs --operators -o docs/operators.md
TEST(OperatorDocs, CommittedDocsMatchTheGeneratedText) {
  const std::filesystem::path doc = std::filesystem::path(PHRI_SOURCE_DIR) / "docs/operators.md";
  ASSERT_TRUE(std::filesystem::exists(doc)) << doc;
  std::ifstream in(doc, std::ios::binary);
  const std::string committed{std::istreambuf_iterator<char>(in), {}};
  const std::string generated =
      OperatorProfileDocsMarkdown({LoadOperatorProfile(kShare + "/operators/healthy.yaml"),
                                   LoadOperatorProfile(kShare + "/operators/elderly.yaml")});
  EXPECT_TRUE(committed == generated)
      << "docs/operators.md is out of date: run `phri config docs --operators -o "
         "docs/operators.md`";
  OperatorProfile p;
  VisitOperatorFields(p, [&](const char* key, auto&&...) {
    EXPECT_NE(committed.find(std::string("| `") + key + "` |"), std::string::npos) << key;
  });
}

TEST(SharePathTest, NamesResolveAndUnknownNamesListTheAvailableOnes) {
  EXPECT_EQ(ResolveShareFile("door", "scenarios"), kShare + "/scenarios/door.yaml");
  EXPECT_EQ(ResolveShareFile("door.yaml", "scenarios"), kShare + "/scenarios/door.yaml");
  const std::string file = kShare + "/operators/elderly.yaml";
  EXPECT_EQ(ResolveShareFile(file, "operators"), file);
  try {
    ResolveShareFile("no_such_scenario", "scenarios");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("paper_corridor"), std::string::npos) << e.what();
  }
}

// A relocated share folder (the program's $PHRI_SHARE_DIR) is searched first (before the
// executable's and the source tree's), so that a host program that knows its prefix finds its
// own data.
TEST(SharePathTest, TheRelocatedShareFolderComesFirst) {
  namespace fs = std::filesystem;
  const test::ScopedTempDir temp("share_env_test");
  const fs::path& folder = temp.path();
  fs::create_directories(folder / "scenarios");
  fs::copy_file(kShare + "/scenarios/door.yaml", folder / "scenarios/door.yaml");
  fs::copy_file(kShare + "/scenarios/door.yaml", folder / "scenarios/only_relocated.yaml");
  SetRelocatedShareDir(folder.string());
  const std::string relocated_door = ResolveShareFile("door", "scenarios");
  const std::string relocated_only = ResolveShareFile("only_relocated", "scenarios");
  const std::vector<std::string> names = ListShareNames("scenarios");
  SetRelocatedShareDir("");
  EXPECT_EQ(fs::path(relocated_door), fs::weakly_canonical(folder) / "scenarios/door.yaml");
  EXPECT_EQ(fs::path(relocated_only).filename(), "only_relocated.yaml");
  EXPECT_NE(std::find(names.begin(), names.end(), "paper_corridor"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "only_relocated"), names.end());
  EXPECT_EQ(ResolveShareFile("door", "scenarios"), kShare + "/scenarios/door.yaml");
  EXPECT_THROW(ResolveShareFile("only_relocated", "scenarios"), std::runtime_error);
}

// The library reads no environment: only the program passes $PHRI_SHARE_DIR on.
TEST(SharePathTest, TheLibraryIgnoresTheEnvironment) {
  namespace fs = std::filesystem;
  const test::ScopedTempDir temp("share_env_ignored_test");
  const fs::path& folder = temp.path();
  fs::create_directories(folder / "scenarios");
  fs::copy_file(kShare + "/scenarios/door.yaml", folder / "scenarios/door.yaml");
  ASSERT_EQ(setenv("PHRI_SHARE_DIR", folder.c_str(), 1), 0);
  const std::string door = ResolveShareFile("door", "scenarios");
  ASSERT_EQ(unsetenv("PHRI_SHARE_DIR"), 0);
  EXPECT_EQ(door, kShare + "/scenarios/door.yaml");
}

}  // namespace
}  // namespace phri
