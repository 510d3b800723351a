// `phri generate` and `phri identify`, run as processes: a synthetic log with known answers goes
// in, the identified φ comes out in the report and in configuration files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli/phri_runner.h"
#include "common/test_data.h"
#include "phri/config/config_io.h"
#include "phri/config/presets.h"
#include "phri/io/dataset_loader.h"

namespace phri::cli {
namespace {

namespace fs = std::filesystem;

using test::RunResult;
class IdentifyCli : public test::PhriCliTest {
 protected:
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
};

TEST_F(IdentifyCli, GenerateWritesAReproducibleLogAndManifest) {
  const std::string args =
      "generate --preset paper --excitation multisine --rate 10 --duration 5 --noise-u 0.005 "
      "--noise-omega 0.01 --delay 0.1 --seed 3 ";
  RunResult run = Phri(args + "--out " + Path("a.csv") + " --manifest " + Path("a.json"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  run = Phri(args + "--out " + Path("b.csv"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(test::ReadFile(Path("a.csv")), test::ReadFile(Path("b.csv")));
  DatasetLoadOptions load;
  load.kind = LogKind::kRobot;
  const Dataset log = LoadDataset(Path("a.csv"), load);
  EXPECT_EQ(log.size(), 51u);
  for (const char* name : {"u_ref", "omega_ref", "u", "omega", "x", "y", "psi"}) {
    EXPECT_TRUE(log.Has(name)) << name;
  }
  const nlohmann::json manifest = nlohmann::json::parse(test::ReadFile(Path("a.json")));
  EXPECT_EQ(manifest["seed"], 3);
  EXPECT_DOUBLE_EQ(manifest["phi"][0].get<double>(), 0.4072);
  EXPECT_NE(manifest["command"].get<std::string>().find("--excitation multisine"),
            std::string::npos);
  run = Phri("generate --excitation sawtooth --out " + Path("c.csv"));
  EXPECT_NE(run.exit_code, 0);
}

TEST_F(IdentifyCli, IdentifyWritesReportAndConfigs) {
  RunResult run = Phri(
      "generate --preset paper --excitation steps --duration 30 --u-mean 0.35 --u-amplitude "
      "0.35 --noise-u 0.005 --noise-omega 0.01 --seed 4 --out " +
      Path("est.csv"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  run = Phri(
      "generate --preset paper --excitation chirp --duration 20 --u-mean 0.35 --u-amplitude "
      "0.35 --noise-u 0.005 --noise-omega 0.01 --seed 5 --out " +
      Path("val.csv"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // An existing controller file with a non-default gain, for a namespaced node: --into must
  // keep the gain, and both files are written for the node --node names.
  ControllerConfig existing = PresetByName("paper");
  existing.kinematic.k_rho = 0.77;
  const std::string node = "/robot1/phri_controller";
  SaveConfigFile(Path("controller.yaml"), existing, "", node);

  run = Phri("identify --data " + Path("est.csv") + " --validate " + Path("val.csv") +
             " --fix phi3,phi5 --report " + Path("report.json") + " --out " + Path("robot.yaml") +
             " --into " + Path("controller.yaml") + " --simulated " + Path("sim.csv") + " --node " +
             node);
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("validation"), std::string::npos) << run.out;

  const nlohmann::json report = nlohmann::json::parse(test::ReadFile(Path("report.json")));
  for (const char* key : {"phi", "phi_std", "ci95", "correlation", "fit_percent",
                          "validation_fit_percent", "delay_s", "termination", "baselines"}) {
    EXPECT_TRUE(report.contains(key)) << key;
  }
  EXPECT_EQ(report["termination"], "CONVERGENCE");
  EXPECT_GT(report["validation_fit_percent"]["u"].get<double>(), 95.0);
  EXPECT_TRUE(report["phi_std"][2].is_null());  // fixed
  EXPECT_NEAR(report["phi"][0].get<double>(), 0.4072, 0.02 * 0.4072);
  // Without --start a fixed parameter keeps the Pioneer 3AT preset value.
  EXPECT_DOUBLE_EQ(report["phi"][2].get<double>(), -0.0287);

  for (const char* file : {"robot.yaml", "controller.yaml"}) {
    EXPECT_NE(test::ReadFile(Path(file)).find("\n" + node + ":\n  ros__parameters:\n"),
              std::string::npos)
        << file;
  }
  const ControllerConfig robot = LoadConfigFile(Path("robot.yaml"), node);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(robot.robot.phi[i], report["phi"][i].get<double>());
  EXPECT_EQ(robot.kinematic.k_rho, PresetByName("paper").kinematic.k_rho);
  const ControllerConfig updated = LoadConfigFile(Path("controller.yaml"), node);
  EXPECT_EQ(updated.kinematic.k_rho, 0.77);
  EXPECT_EQ(updated.robot, robot.robot);
  EXPECT_TRUE(fs::exists(Path("sim.csv")));
}

// `phri bag info` on ROS 2's own talker bag (MCAP) and the robot bag (SQLite): storage, topics,
// types, counts and rates as the bags hold them; a missing bag is refused naming it.
TEST_F(IdentifyCli, BagInfoListsTopicsTypesCountsAndRates) {
  PHRI_DATA_FILE_OR_SKIP(talker, "datasets/rosbag2/upstream/talker_mcap");
  const auto info = Phri("bag info '" + talker.string() + "'");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("storage:  mcap"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("messages: 20"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("/topic             std_msgs/msg/String  count 10"), std::string::npos)
      << info.out;
  PHRI_DATA_FILE_OR_SKIP(robot, "datasets/rosbag2/robot/robot_sqlite3");
  const auto robot_info = Phri("bag info '" + robot.string() + "'");
  ASSERT_EQ(robot_info.exit_code, 0) << robot_info.err;
  EXPECT_NE(robot_info.out.find("storage:  sqlite3"), std::string::npos) << robot_info.out;
  EXPECT_NE(robot_info.out.find("/cmd_vel  geometry_msgs/msg/Twist  count 901  rate 10 Hz"),
            std::string::npos)
      << robot_info.out;
  EXPECT_NE(robot_info.out.find("/odom     nav_msgs/msg/Odometry  count 901"), std::string::npos)
      << robot_info.out;
  const auto missing = Phri("bag info '" + Path("no_such_bag") + "'");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("no_such_bag"), std::string::npos) << missing.err;
}

TEST_F(IdentifyCli, BadArgumentsAreRefusedWithTheReason) {
  RunResult run = Phri("generate --duration 5 --out " + Path("log.csv"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  run = Phri("identify --data " + Path("log.csv") + " --fix phi9");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("phi9"), std::string::npos) << run.err;
  run = Phri("identify --data " + Path("log.csv") + " --delay soon");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("--delay"), std::string::npos) << run.err;
  // An --into file whose keys do not apply to the node: refused before fitting, nothing written.
  SaveConfigFile(Path("other.yaml"), PresetByName("paper"), "", "/robot2/phri_controller");
  const std::string before = test::ReadFile(Path("other.yaml"));
  run = Phri("identify --data " + Path("log.csv") + " --into " + Path("other.yaml") +
             " --node /robot1/phri_controller");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(Path("other.yaml") +
                         ": no node key applies to the node /robot1/phri_controller"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("the file holds /robot2/phri_controller (line 1)"), std::string::npos)
      << run.err;
  EXPECT_EQ(test::ReadFile(Path("other.yaml")), before);
  run = Phri("identify --data " + Path("log.csv") + " --node 'a b'");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.err.find("--node"), std::string::npos) << run.err;
  run = Phri("identify --data " + Path("missing.csv"));
  EXPECT_NE(run.exit_code, 0);
  run = Phri("identify --help");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("--delay"), std::string::npos);
}

}  // namespace
}  // namespace phri::cli
