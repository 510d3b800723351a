// `phri scenarios generate`: files that load, the same bytes for the same seed, and one-line
// errors that leave nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "cli/phri_runner.h"
#include "phri/sim/scenario.h"

namespace phri::cli {
namespace {

namespace fs = std::filesystem;
using test::PhriCliTest;
using test::ReadFile;

class ScenariosCli : public PhriCliTest {
 protected:
  // The command's diagnostic is one line, naming the problem.
  static void ExpectOneLineError(const test::RunResult& run, const std::string& needle) {
    EXPECT_NE(run.exit_code, 0);
    EXPECT_FALSE(run.signalled);
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_NE(run.err.find(needle), std::string::npos) << run.err;
  }
  std::size_t Files(const fs::path& dir) const {
    return static_cast<std::size_t>(
        std::distance(fs::directory_iterator(dir), fs::directory_iterator{}));
  }
};

TEST_F(ScenariosCli, WritesScenesThatLoadAndRepeatByteForByte) {
  const auto a = dir_ / "a", b = dir_ / "b";
  fs::create_directories(a);
  fs::create_directories(b);
  const auto run =
      Phri("scenarios generate --family door --count 3 --seed 9 --out-dir '" + a.string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto again =
      Phri("scenarios generate --family door --count 2 --seed 9 --out-dir '" + b.string() + "'");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(Files(a), 3u);
  for (const char* name : {"door_000.yaml", "door_001.yaml", "door_002.yaml"}) {
    const Scenario s = LoadScenario((a / name).string());
    EXPECT_FALSE(s.route.empty()) << name;
    EXPECT_NE(run.out.find((a / name).string()), std::string::npos) << run.out;
  }
  // Scene i does not depend on how many were asked for.
  EXPECT_EQ(ReadFile(a / "door_000.yaml"), ReadFile(b / "door_000.yaml"));
  EXPECT_EQ(ReadFile(a / "door_001.yaml"), ReadFile(b / "door_001.yaml"));
  EXPECT_NE(ReadFile(a / "door_000.yaml"), ReadFile(a / "door_001.yaml"));
}

TEST_F(ScenariosCli, FootprintComesFromTheConfiguration) {
  const auto overlay = Write("wide.yaml",
                             "phri_controller:\n  ros__parameters:\n    monitor:\n"
                             "      footprint_width: 0.7\n");
  const auto run = Phri("scenarios generate --preset paper --overlay '" + overlay.string() +
                        "' --family door --count 2 --seed 4 --out-dir '" + dir_.string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* name : {"door_000.yaml", "door_001.yaml"}) {
    const Scenario s = LoadScenario((dir_ / name).string());
    EXPECT_EQ(s.footprint.width, 0.7) << name;
    const Box right = s.map.primitive(s.map.FindPrimitive("door1_right")).bounds;
    const Box left = s.map.primitive(s.map.FindPrimitive("door1_left")).bounds;
    EXPECT_GE(left.lo.y - right.hi.y, 0.7 + 0.2 - 1e-9) << name;
  }
}

TEST_F(ScenariosCli, UnknownFamilyListsTheKnownOnes) {
  const auto run =
      Phri("scenarios generate --family maze --count 1 --out-dir '" + dir_.string() + "'");
  ExpectOneLineError(run,
                     "unknown family 'maze' (known: corridor, door, turn, room, open_floor, "
                     "clutter_ramp)");
}

TEST_F(ScenariosCli, CountBelowOneIsRefused) {
  const auto run =
      Phri("scenarios generate --family turn --count 0 --out-dir '" + dir_.string() + "'");
  ExpectOneLineError(run, "--count");
}

TEST_F(ScenariosCli, OutDirIsRequiredAndMustExist) {
  ExpectOneLineError(Phri("scenarios generate --family turn --count 1"), "--out-dir is required");
  ExpectOneLineError(
      Phri("scenarios generate --family turn --out-dir '" + (dir_ / "missing").string() + "'"),
      "not an existing directory");
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
}

TEST_F(ScenariosCli, ExistingFilesAreNotOverwrittenAndNothingIsWritten) {
  const auto out = dir_ / "out";
  fs::create_directories(out);
  Write("out/room_001.yaml", "mine\n");
  const auto run =
      Phri("scenarios generate --family room --count 3 --seed 2 --out-dir '" + out.string() + "'");
  ExpectOneLineError(run, "room_001.yaml already exists");
  EXPECT_EQ(ReadFile(out / "room_001.yaml"), "mine\n");
  EXPECT_EQ(Files(out), 1u) << "no other scene may be written";
}

TEST_F(ScenariosCli, DocsPrintEveryFamily) {
  const auto run = Phri("scenarios docs");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* family : {"corridor", "door", "turn", "room", "open_floor", "clutter_ramp"}) {
    EXPECT_NE(run.out.find(std::string("### `") + family + "`"), std::string::npos) << family;
  }
}

}  // namespace
}  // namespace phri::cli
