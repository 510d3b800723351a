// The environment variables the `phri` program reads and passes to the libraries (which read
// none; README.md, "Environment variables"): PHRI_SHARE_DIR, PHRI_TIMING_TRACE,
// PHRI_INJECT_FAULT.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "cli/phri_runner.h"

namespace phri {
namespace {

namespace fs = std::filesystem;

const fs::path kShare = fs::path(PHRI_SOURCE_DIR) / "share";
const std::string kTinySpec = test::ReadFile(PHRI_SOURCE_DIR "/tests/data/good/tiny_spec.yaml");

class EnvironmentCli : public test::PhriCliTest {
 protected:
  // Runs `phri <args>` with `name=value` in its environment.
  test::RunResult PhriWith(const char* name, const std::string& value, const std::string& args) {
    EXPECT_EQ(setenv(name, value.c_str(), 1), 0);
    test::RunResult run = Phri(args);
    EXPECT_EQ(unsetenv(name), 0);
    return run;
  }
  std::string P(const std::string& name) const { return "'" + (dir_ / name).string() + "'"; }
  std::string TuneArgs() const {
    return "tune --spec " + P("tiny.yaml") +
           " --no-progress --certify-runs 2 --allow-uncertified --out " + P("c.yaml") +
           " --manifest " + P("m.json");
  }
};

TEST_F(EnvironmentCli, ShareDirIsSearchedFirst) {
  fs::create_directories(dir_ / "share" / "scenarios");
  fs::copy_file(kShare / "scenarios" / "door.yaml",
                dir_ / "share" / "scenarios" / "relocated.yaml");
  const std::string args =
      "simulate --scenario relocated --operator healthy --duration 1 --out " + P("log.csv");
  const auto relocated = PhriWith("PHRI_SHARE_DIR", (dir_ / "share").string(), args);
  EXPECT_EQ(relocated.exit_code, 0) << relocated.err;
  const auto plain = Phri(args);
  EXPECT_EQ(plain.exit_code, 1) << plain.err;
  EXPECT_NE(plain.err.find("relocated"), std::string::npos) << plain.err;
}

TEST_F(EnvironmentCli, TimingTraceIsWrittenAtExit) {
  Write("tiny.yaml", kTinySpec);
  const auto run = PhriWith("PHRI_TIMING_TRACE", (dir_ / "trace.json").string(), TuneArgs());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string trace = test::ReadFile(dir_ / "trace.json");
  EXPECT_EQ(trace.rfind("{\"schema\": \"phri.timing_trace/1\"", 0), 0u) << trace.substr(0, 80);
}

// One process is rank 0: its third bank evaluation faults, and the search stops there.
TEST_F(EnvironmentCli, InjectedFaultStopsTheSearch) {
  Write("tiny.yaml", kTinySpec);
  const auto run = PhriWith("PHRI_INJECT_FAULT", "0:3", TuneArgs());
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find("injected fault"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir_ / "c.yaml"));
}

}  // namespace
}  // namespace phri
