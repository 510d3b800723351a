// `phri certify`, run as a process on small banks: the paper's gains certify themselves (ratios
// of 1, exit 0), the report does not depend on the thread count, a constraint that does not hold
// is named on stderr and in the report (exit 1), and bad input exits 2 and writes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/phri_runner.h"

namespace phri::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class CertifyCli : public test::PhriCliTest {
 protected:
  std::string P(const std::string& name) const { return "'" + (dir_ / name).string() + "'"; }
  // A controller file: the paper preset with D_h scaled.
  void WriteController(const std::string& name, double damping_factor) {
    const auto shown = Phri("config show --preset paper");
    ASSERT_EQ(shown.exit_code, 0) << shown.err;
    std::string text = shown.out;
    if (damping_factor != 1.0) {
      const auto at = text.find("damping: ");
      ASSERT_NE(at, std::string::npos) << text;
      const auto end = text.find('\n', at);
      const double d = std::stod(text.substr(at + 9, end - at - 9));
      text.replace(at, end - at, "damping: " + std::to_string(d * damping_factor));
    }
    Write(name, text);
  }
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string n = e.path().filename().string();
      if (n != "stdout.txt" && n != "stderr.txt") names.push_back(n);
    }
    std::sort(names.begin(), names.end());
    return names;
  }
};

TEST_F(CertifyCli, PaperGainsCertifyThemselvesWithRatiosOfOne) {
  WriteController("paper.yaml", 1.0);
  const auto run = Phri("certify --config " + P("paper.yaml") +
                        " --profile healthy --runs 6 --threads 1 --report " + P("r.json") +
                        " --markdown " + P("r.md"));
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("certified"), std::string::npos) << run.out;
  const json r = json::parse(test::ReadFile(dir_ / "r.json"));
  EXPECT_EQ(r.at("schema"), "phri.certification/1");
  EXPECT_TRUE(r.at("certified").get<bool>());
  EXPECT_EQ(r.at("bank").at("runs"), 6);
  EXPECT_EQ(r.at("statistics").at("bootstrap").at("resamples"), 2000);
  ASSERT_EQ(r.at("terms").size(), 9u);
  for (const json& t : r.at("terms")) {
    EXPECT_EQ(t.at("ratio"), 1.0) << t;
    EXPECT_EQ(t.at("low"), 1.0) << t;
    EXPECT_EQ(t.at("high"), 1.0) << t;
  }
  EXPECT_EQ(r.at("comfort").at("ratio"), 1.0);
  EXPECT_EQ(r.at("safety").at("paper"), r.at("safety").at("controller"));
  EXPECT_NE(test::ReadFile(dir_ / "r.md").find("**Certified**"), std::string::npos);
}

TEST_F(CertifyCli, ReportIsByteIdenticalAtOneAndTwoThreads) {
  WriteController("tuned.yaml", 1.5);
  const std::string args = "certify --config " + P("tuned.yaml") + " --profile healthy --runs 6";
  const auto one = Phri(args + " --threads 1 --report " + P("one.json"));
  const auto two = Phri(args + " --threads 2 --report " + P("two.json"));
  ASSERT_LE(one.exit_code, 1) << one.err;
  ASSERT_EQ(one.exit_code, two.exit_code) << two.err;
  const std::string a = test::ReadFile(dir_ / "one.json");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, test::ReadFile(dir_ / "two.json"));
  const json r = json::parse(a);
  EXPECT_NE(r.at("comfort").at("ratio"), 1.0);  // D_h × 1.5 changes the effort
}

TEST_F(CertifyCli, AConstraintThatDoesNotHoldIsNamedAndExitsOne) {
  WriteController("paper.yaml", 1.0);
  Write("strict.yaml", "constraints: {max_speed: 0.05}\n");
  const auto run =
      Phri("certify --config " + P("paper.yaml") + " --profile healthy --spec " + P("strict.yaml") +
           " --runs 2 --threads 1 --report " + P("r.json") + " --markdown " + P("r.md"));
  ASSERT_EQ(run.exit_code, 1) << run.out << run.err;
  EXPECT_NE(run.err.find("not met: max_speed: speed"), std::string::npos) << run.err;
  const json r = json::parse(test::ReadFile(dir_ / "r.json"));
  EXPECT_FALSE(r.at("certified").get<bool>());
  bool named = false;
  for (const json& f : r.at("failures")) {
    named = named || f.get<std::string>().rfind("max_speed: ", 0) == 0;
  }
  EXPECT_TRUE(named) << r.at("failures");
  bool listed = false;
  for (const json& c : r.at("constraints")) {
    if (c.at("name") == "max_speed") {
      listed = true;
      EXPECT_FALSE(c.at("holds").get<bool>());
      EXPECT_EQ(c.at("limit"), 0.05);
    }
  }
  EXPECT_TRUE(listed);
  EXPECT_NE(test::ReadFile(dir_ / "r.md").find("**Not certified**"), std::string::npos);
}

TEST_F(CertifyCli, BadInputExitsTwoNamesTheProblemAndWritesNothing) {
  WriteController("paper.yaml", 1.0);
  Write("bad.yaml", "controller:\n  ros__parameters:\n    human:\n      mass: -1.0\n");
  const std::string good = " --profile healthy --runs 1 --report " + P("r.json");
  const struct {
    std::string args;
    std::string fragment;
  } cases[] = {
      {"--config " + P("missing.yaml") + good, "missing.yaml"},
      {"--config " + P("bad.yaml") + good, "bad.yaml"},
      {"--config " + P("paper.yaml") + " --profile no_such_profile --report " + P("r.json"),
       "no_such_profile"},
      {"--config " + P("paper.yaml") + " --profile healthy --runs 0 --report " + P("r.json"),
       "--runs"},
      {"--config " + P("paper.yaml") + " --profile healthy --seed x --report " + P("r.json"),
       "--seed"},
      {"--config " + P("paper.yaml") + " --profile healthy --runs 1", "--report"},
      {"--profile healthy --runs 1 --report " + P("r.json"), "--config"},
      {"--config " + P("paper.yaml") + " --profile healthy --runs 1 --report " +
           P("no/such/dir/r.json"),
       "r.json"},
      {"--config " + P("paper.yaml") + " --spec " + P("none.yaml") + good, "none.yaml"},
      {"--config " + P("paper.yaml") + good + " --unknown-flag", "--unknown-flag"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const auto run = Phri("certify " + c.args);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find(c.fragment), std::string::npos) << run.err;
    EXPECT_EQ(Entries(), (std::vector<std::string>{"bad.yaml", "paper.yaml"}));
  }
}

}  // namespace
}  // namespace phri::cli
