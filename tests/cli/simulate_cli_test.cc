// `phri simulate --method`: the plant's integrator is chosen on the command line, and an unknown
// method is refused before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/phri_runner.h"

namespace phri::cli {
namespace {

namespace fs = std::filesystem;
using test::PhriCliTest;
using test::ReadFile;

class SimulateCli : public PhriCliTest {};

TEST_F(SimulateCli, MethodChoosesTheIntegrator) {
  nlohmann::json summaries[2];
  std::string logs[2];
  const char* methods[2] = {"adams", "dormand-prince"};
  for (int i = 0; i < 2; ++i) {
    const auto log = dir_ / (std::string(methods[i]) + ".csv");
    const auto summary = dir_ / (std::string(methods[i]) + ".json");
    const auto run = Phri("simulate --scenario door --operator healthy --method " +
                          std::string(methods[i]) + " --out '" + log.string() + "' --summary '" +
                          summary.string() + "'");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    summaries[i] = nlohmann::json::parse(ReadFile(summary));
    logs[i] = ReadFile(log);
    EXPECT_EQ(summaries[i]["termination"], "goal_reached") << methods[i];
    EXPECT_EQ(summaries[i]["collisions"], 0) << methods[i];
  }
  // The same closed loop, integrated otherwise: another log, in fewer plant steps.
  EXPECT_NE(logs[0], logs[1]);
  EXPECT_LT(summaries[1]["integrator_steps"].get<long>(),
            summaries[0]["integrator_steps"].get<long>());
  EXPECT_NEAR(summaries[1]["duration_s"].get<double>(), summaries[0]["duration_s"].get<double>(),
              0.3);
}

TEST_F(SimulateCli, AnUnknownMethodIsRefusedAndNothingIsWritten) {
  const auto log = dir_ / "log.csv";
  const auto run = Phri("simulate --scenario door --method rk4 --out '" + log.string() + "'");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_FALSE(run.signalled);
  EXPECT_NE(run.err.find("--method"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(log));
}

}  // namespace
}  // namespace phri::cli
