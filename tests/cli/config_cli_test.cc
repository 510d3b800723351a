// `phri config ...` and the program's framework (--version, errors, exit codes), run as a process.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli/phri_runner.h"
#include "phri/config/config_io.h"
#include "phri/config/controller_config.h"
#include "phri/sim/operator_profile.h"
#include "phri/tuning/tuning_spec.h"
#include "phri/version.h"

namespace phri {

void PrintTo(const ControllerConfig& config, std::ostream* os) {
  *os << "\n" << ConfigToYaml(config);
}

}  // namespace phri

namespace phri::cli {
namespace {

namespace fs = std::filesystem;

const fs::path kBadDir = fs::path(PHRI_SOURCE_DIR) / "tests" / "data" / "bad" / "config";

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

using test::RunResult;
class ConfigCli : public test::PhriCliTest {};

TEST_F(ConfigCli, VersionNamesVersionAndCommit) {
  const RunResult run = Phri("--version");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(Contains(run.out, std::string("phri ") + kVersion)) << run.out;
  EXPECT_TRUE(Contains(run.out, kGitCommit)) << run.out;
}

TEST_F(ConfigCli, UsageErrorsExitNonZeroWithAMessage) {
  RunResult run = Phri("");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_TRUE(Contains(run.err, "subcommand")) << run.err;
  run = Phri("config show --format xml");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_TRUE(Contains(run.err, "--format")) << run.err;
  run = Phri("no-such-command");
  EXPECT_NE(run.exit_code, 0);
  run = Phri("config show --preset paper --config x.yaml");
  EXPECT_NE(run.exit_code, 0);
}

TEST_F(ConfigCli, ShowPaperPresetAsJsonAndYaml) {
  RunResult run = Phri("config show --preset paper --format json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(ParseConfigJson(run.out, "stdout"), PaperPreset());
  run = Phri("config show --preset paper");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, ConfigToYaml(PaperPreset()));
  EXPECT_EQ(ParseConfigYaml(run.out, "stdout"), PaperPreset());
}

TEST_F(ConfigCli, ShowUnknownPresetFailsListingTheNames) {
  const RunResult run = Phri("config show --preset papr");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_TRUE(
      Contains(run.err, "phri: error: unknown preset 'papr' (known presets: paper, paper_literal)"))
      << run.err;
  EXPECT_TRUE(run.out.empty()) << run.out;
}

TEST_F(ConfigCli, ShowAFileWithOverlay) {
  ControllerConfig config = PaperPreset();
  config.human.damping = 2.5;
  const fs::path base = Write("base.json", ConfigToJson(config));
  const fs::path overlay =
      Write("robot.yaml", "phri_controller:\n  ros__parameters:\n    robot:\n      phi1: 0.2604\n");
  const RunResult run = Phri("config show --config '" + base.string() + "' --overlay '" +
                             overlay.string() + "' --format json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  config.robot.phi[0] = 0.2604;
  EXPECT_EQ(ParseConfigJson(run.out, "stdout"), config);
}

TEST_F(ConfigCli, ValidateAcceptsAValidFile) {
  const fs::path good = Write("good.yaml", ConfigToYaml(PaperPreset()));
  const fs::path good_json = Write("good.json", ConfigToJson(PaperPreset()));
  const RunResult run =
      Phri("config validate '" + good.string() + "' '" + good_json.string() + "'");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, good.string() + ": valid\n" + good_json.string() + ": valid\n");
  EXPECT_TRUE(run.err.empty()) << run.err;
}

TEST_F(ConfigCli, ValidateRejectsBadFilesWithTheReasons) {
  const fs::path good = Write("good.yaml", ConfigToYaml(PaperPreset()));
  std::string yaml = ConfigToYaml(PaperPreset());
  yaml.replace(yaml.find("damping: 1.0"), 12, "damping: -1.5");
  const fs::path bad = Write("gains.yaml", yaml);
  const RunResult run = Phri("config validate '" + good.string() + "' '" + bad.string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_TRUE(Contains(run.out, good.string() + ": valid")) << run.out;
  EXPECT_TRUE(Contains(run.err,
                       bad.string() + ":13: human.damping = -1.5 is out of bounds [0.01, 100] (1)"))
      << run.err;
  EXPECT_TRUE(Contains(run.err, "1 of 2 file(s) invalid")) << run.err;
}

TEST_F(ConfigCli, ValidateReportsEachKindOfBadFile) {
  struct Case {
    const char* file;
    const char* expected;
  };
  const Case cases[] = {
      {"unknown_key.yaml", "unknown key human.masss"},
      {"int_for_double.yaml", "human.damping: expected a double written with a decimal point"},
      {"wrong_array_length.yaml", "dynamic.k_d: expected a sequence of 2 doubles"},
      {"missing_node.yaml", "no node key applies to the node /phri_controller"},
      {"extra_key_under_node.yaml", "expected a map holding ros__parameters"},
      {"empty.yaml", "the file is empty"},
      {"binary_garbage.yaml", "not a text file"},
      {"not_json.json", "not valid JSON"},
      {"incomplete.yaml", "missing key human.mass ("},
  };
  for (const Case& c : cases) {
    const std::string path = (kBadDir / c.file).string();
    const RunResult run = Phri("config validate '" + path + "'");
    EXPECT_EQ(run.exit_code, 1) << c.file;
    EXPECT_TRUE(Contains(run.err, path)) << run.err;
    EXPECT_TRUE(Contains(run.err, c.expected)) << c.file << ":\n" << run.err;
    EXPECT_FALSE(Contains(run.out, "valid")) << run.out;
  }
  // --partial checks an overlay: the incomplete file is then valid, the bad ones are not.
  RunResult run =
      Phri("config validate --partial '" + (kBadDir / "incomplete.yaml").string() + "'");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  run = Phri("config validate --partial '" + (kBadDir / "out_of_bounds.yaml").string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_TRUE(Contains(run.err, "human.damping = -1.5 is out of bounds")) << run.err;
  run = Phri("config validate '" + (dir_ / "absent.yaml").string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_TRUE(Contains(run.err, "absent.yaml: cannot read the file")) << run.err;
}

// --node: a file written for a namespaced node, read back for it; a file with two nodes; a /**
// file; and a file whose keys do not apply to the node asked for.
TEST_F(ConfigCli, NodeOptionWritesAndReadsTheKeyRos2Applies) {
  RunResult run = Phri("config show --preset paper --node /robot1/phri_controller");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out.rfind("/robot1/phri_controller:\n  ros__parameters:\n", 0), 0u) << run.out;
  const fs::path robot1 = Write("robot1.yaml", run.out);
  EXPECT_EQ(ParseConfigYaml(run.out, "stdout", "/robot1/phri_controller"), PaperPreset());

  run = Phri("config validate --node /robot1/phri_controller '" + robot1.string() + "'");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(Contains(run.out, robot1.string() + ": valid")) << run.out;

  // Read for the default node, which ROS 2 would give none of these values: refused, naming the
  // file and every key it holds.
  run = Phri("config validate '" + robot1.string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_TRUE(Contains(run.err, robot1.string() +
                                    ": no node key applies to the node /phri_controller (ROS 2 "
                                    "would give it none of these values); the file holds "
                                    "/robot1/phri_controller (line 1)"))
      << run.err;

  // Two nodes in one file: each reads its own values.
  ControllerConfig slow = PaperPreset();
  slow.sample_time = 0.05;
  const fs::path two =
      Write("two.yaml", ConfigToYaml(PaperPreset(), "", "/robot1/phri_controller") +
                            ConfigToYaml(slow, "", "/robot2/phri_controller"));
  run = Phri("config show --config '" + two.string() + "' --node /robot2/phri_controller");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(ParseConfigYaml(run.out, "stdout", "/robot2/phri_controller"), slow);
  run = Phri("config show --config '" + two.string() + "' --node /robot1/phri_controller");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(ParseConfigYaml(run.out, "stdout", "/robot1/phri_controller"), PaperPreset());
  run = Phri("config validate --node /robot3/phri_controller '" + two.string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_TRUE(Contains(run.err,
                       "the file holds /robot1/phri_controller (line 1), "
                       "/robot2/phri_controller (line "))
      << run.err;

  // A /** file applies to every node; read for /** it is the key written that way.
  run = Phri("config show --preset paper --format json --node '/**'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(Contains(run.out, "\"/**\": {")) << run.out;
  run = Phri("config show --preset paper --node '/**'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const fs::path all = Write("all.yaml", run.out);
  for (const char* node : {"phri_controller", "/robot1/phri_controller", "/**"}) {
    run = Phri("config validate --node '" + std::string(node) + "' '" + all.string() + "'");
    EXPECT_EQ(run.exit_code, 0) << node << ": " << run.err;
  }

  // An invalid name is refused before anything runs.
  run = Phri("config show --preset paper --node 'robot 1'");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_TRUE(Contains(run.err, "--node: node name \"robot 1\"")) << run.err;
  EXPECT_TRUE(run.out.empty()) << run.out;
}

TEST_F(ConfigCli, DocsPrintsTheGeneratedMarkdown) {
  RunResult run = Phri("config docs");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, ConfigDocsMarkdown());
  const fs::path out = dir_ / "config.md";
  run = Phri("config docs -o '" + out.string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(test::ReadFile(out), ConfigDocsMarkdown());
}

TEST_F(ConfigCli, DocsOfTheOperatorProfiles) {
  const RunResult run = Phri("config docs --operators");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string share = std::string(PHRI_SOURCE_DIR) + "/share/operators/";
  EXPECT_EQ(run.out, OperatorProfileDocsMarkdown({LoadOperatorProfile(share + "healthy.yaml"),
                                                  LoadOperatorProfile(share + "elderly.yaml")}));
}

TEST_F(ConfigCli, DocsOfTheTuningSpec) {
  const RunResult run = Phri("config docs --tuning-spec");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, tuning::TuningSpecDocsMarkdown());
  EXPECT_NE(Phri("config docs --tuning-spec --operators").exit_code, 0);
}

}  // namespace
}  // namespace phri::cli
