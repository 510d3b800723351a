// `phri identify-person`, run as a process on logs written by `phri simulate` with a known
// operator: the identified profile comes back in the report and in a YAML phri simulate loads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "phri_runner.h"

namespace phri::cli {
namespace {

namespace fs = std::filesystem;
using test::PhriCliTest;
using test::ReadFile;

class IdentifyPersonCli : public PhriCliTest {
 protected:
  std::string Path(const std::string& name) const { return "'" + (dir_ / name).string() + "'"; }
};

TEST_F(IdentifyPersonCli, RecoversTheElderlyOperatorAndWritesALoadableProfile) {
  // The elderly operator on the open floor (the goal requires a stop, so every parameter but the
  // strength, never reached, is determined); the fit starts from the healthy profile.
  const auto sim =
      Phri("simulate --scenario open_floor_load --operator elderly --out " + Path("log.csv"));
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const auto run = Phri("identify-person --data " + Path("log.csv") +
                        " --scenario open_floor_load --operator healthy --name elderly_fit --out " +
                        Path("elderly_fit.yaml") + " --report " + Path("report.json"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("speed_gain"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("apparent admittance"), std::string::npos) << run.out;

  const auto report = nlohmann::json::parse(ReadFile(dir_ / "report.json"));
  auto value = [&](const char* name) { return report["parameters"][name]["value"].get<double>(); };
  auto relative = [](double v, double truth) { return std::abs(v - truth) / truth; };
  EXPECT_LT(relative(value("speed_gain"), 80.0), 0.03) << value("speed_gain");
  EXPECT_LT(relative(value("feedforward"), 70.0), 0.03) << value("feedforward");
  EXPECT_LT(relative(value("reaction_time"), 0.25), 0.03) << value("reaction_time");
  EXPECT_LT(relative(value("preferred_speed"), 0.3), 0.03) << value("preferred_speed");
  EXPECT_LT(relative(value("acceleration_time"), 3.0), 0.03) << value("acceleration_time");
  EXPECT_TRUE(report["parameters"]["speed_gain"]["identifiable"].get<bool>());
  EXPECT_FALSE(report["feedforward_held"].get<bool>());
  // The admittance's own input and output are in a simulate log: the paper's M_h, D_h exactly.
  ASSERT_TRUE(report["admittance_output"]["ok"].get<bool>()) << report.dump(2);
  EXPECT_NEAR(report["admittance_output"]["mass"].get<double>(), 0.1, 1e-3);
  EXPECT_NEAR(report["admittance_output"]["damping"].get<double>(), 1.0, 1e-2);
  EXPECT_TRUE(report["admittance_velocity"]["ok"].get<bool>());
  EXPECT_GT(report["force"]["fit_percent"].get<double>(), 99.0);

  // The profile is one phri simulate accepts, and it behaves like the person it came from.
  const auto again = Phri("simulate --scenario open_floor_load --operator " +
                          Path("elderly_fit.yaml") + " --summary " + Path("summary.json"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto summary = nlohmann::json::parse(ReadFile(dir_ / "summary.json"));
  EXPECT_TRUE(summary["reached_goal"].get<bool>());
  EXPECT_NE(ReadFile(dir_ / "elderly_fit.yaml").find("name: elderly_fit"), std::string::npos);
}

// Other sensor-noise seeds of the same session: seed 2 once stopped in a local minimum (speed
// gain 26, reaction time 0.02 s, force fit 95.6 %) before the extra starts.
TEST_F(IdentifyPersonCli, RecoversTheElderlyOperatorWhateverTheNoiseSeed) {
  for (int seed : {2, 3}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const std::string log = "log" + std::to_string(seed) + ".csv";
    const std::string report = "report" + std::to_string(seed) + ".json";
    ASSERT_EQ(Phri("simulate --scenario open_floor_load --operator elderly --seed " +
                   std::to_string(seed) + " --out " + Path(log))
                  .exit_code,
              0);
    const auto run = Phri("identify-person --data " + Path(log) +
                          " --scenario open_floor_load --operator healthy --report " +
                          Path(report) + " --quiet");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const auto j = nlohmann::json::parse(ReadFile(dir_ / report));
    auto value = [&](const char* name) { return j["parameters"][name]["value"].get<double>(); };
    EXPECT_NEAR(value("speed_gain"), 80.0, 80.0 * 0.03);
    EXPECT_NEAR(value("reaction_time"), 0.25, 0.25 * 0.03);
    EXPECT_GT(j["force"]["fit_percent"].get<double>(), 99.0);
  }
}

TEST_F(IdentifyPersonCli, BadInputFailsWithOneLineAndWritesNothing) {
  Write("robot.csv", "t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.1,0,0,0,0\n0.2,0,0,0,0\n");
  struct Case {
    std::string args;
    std::string expect;  // in the message
  };
  const std::string out = " --out " + Path("op.yaml") + " --report " + Path("r.json");
  const Case cases[] = {
      {"--data " + Path("robot.csv") + out, "'x' missing"},
      {"--data " + Path("robot.csv") + " --fix speed_gain,strength" + out, "strength"},
      {"--data " + Path("robot.csv") + " --operator nobody" + out, "nobody"},
      {"--data " + Path("robot.csv") + " --name 'a b'" + out, "--name"},
      {"--data " + Path("robot.csv") + " --report " + Path("r.json") + " --out " +
           Path("missing/op.yaml"),
       "missing"},
      {"--data " + Path("nothing.csv") + out, "nothing.csv"},
  };
  for (const Case& c : cases) {
    const auto run = Phri("identify-person " + c.args);
    EXPECT_NE(run.exit_code, 0) << c.args;
    EXPECT_FALSE(run.signalled) << c.args;
    // One line; CLI11's own usage errors (a missing --data file) add its "Run with --help" hint.
    const std::string first = run.err.substr(0, run.err.find('\n'));
    const std::string rest = run.err.substr(std::min(run.err.size(), first.size() + 1));
    EXPECT_TRUE(rest.empty() || rest == "Run with --help for more information.\n") << c.args << "\n"
                                                                                   << run.err;
    EXPECT_NE(first.find(c.expect), std::string::npos) << c.args << "\n" << run.err;
    EXPECT_FALSE(fs::exists(dir_ / "op.yaml")) << c.args;
    EXPECT_FALSE(fs::exists(dir_ / "r.json")) << c.args;
  }
}

}  // namespace
}  // namespace phri::cli
