// `phri plot`: images are made from phri's own files, and bad input names the file.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli/phri_runner.h"

namespace phri::cli {
namespace {

namespace fs = std::filesystem;
using test::PhriCliTest;
using test::ReadFile;

bool IsPng(const fs::path& path) {
  const std::string bytes = ReadFile(path);
  return bytes.size() > 1000 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

class PlotCli : public PhriCliTest {};

TEST_F(PlotCli, SimulationLogGivesTheTrajectoryAndThePapersFigures) {
  const auto log = dir_ / "log.csv", summary = dir_ / "summary.json", figs = dir_ / "figs";
  const auto sim =
      Phri("simulate --preset paper --scenario door --operator healthy --seed 3 --out '" +
           log.string() + "' --summary '" + summary.string() + "'");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const auto run = Phri("plot sim --log '" + log.string() + "' --scenario door --out-dir '" +
                        figs.string() + "' --format both");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* name : {"trajectory", "fig12_uvifh_fh", "fig13_uvifh_ur_fn", "fig14_u_err",
                           "fig15_theta_err", "fig16_fn_gaussian", "fig17_ft_gaussian"}) {
    EXPECT_TRUE(IsPng(figs / (std::string(name) + ".png"))) << name;
    EXPECT_NE(ReadFile(figs / (std::string(name) + ".svg")).find("<svg"), std::string::npos)
        << name;
    EXPECT_TRUE(fs::exists(figs / (std::string(name) + ".png.gp"))) << "script kept: " << name;
  }
  for (const auto& entry : fs::directory_iterator(figs)) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
  }
}

TEST_F(PlotCli, AdmittanceFigure) {
  const auto run = Phri("plot admittance --out-dir '" + dir_.string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(IsPng(dir_ / "fig3_admittance.png"));
}

TEST_F(PlotCli, ALogWithoutTheColumnsIsRefusedNamingFileAndColumn) {
  const auto bad = Write("not_a_log.csv", "t,a,b\n0,1,2\n");
  const auto run =
      Phri("plot sim --log '" + bad.string() + "' --out-dir '" + (dir_ / "out").string() + "'");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_FALSE(run.signalled);
  EXPECT_NE(run.err.find(bad.string()), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("missing column 'x'"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "trajectory.png"));
  const auto missing = Phri("plot fit --simulated '" + (dir_ / "nope.csv").string() + "'");
  EXPECT_NE(missing.exit_code, 0);
}

}  // namespace
}  // namespace phri::cli
