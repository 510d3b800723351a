// `phri tune`, run as a process on a tiny problem (the door scenario, one person, three
// variables, a few dozen evaluations): export + manifest, the runtime loads the file, Ctrl-C
// saves the best point and the resumed run equals an uninterrupted one, --pick exports another
// point, a run killed with SIGKILL at any moment leaves only complete files, errors are reported.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "cli/phri_runner.h"
#include "phri/config/config_io.h"
#include "phri/control/controller.h"

namespace phri::cli {
namespace {

namespace fs = std::filesystem;

// The smallest spec (also tests/mpi/mpi_test.sh's): 36 evaluations on one door scene.
const std::string kTinySpec = test::ReadFile(PHRI_SOURCE_DIR "/tests/data/good/tiny_spec.yaml");

constexpr const char* kUngated = "--certify-runs 2 --allow-uncertified";

class TuneCli : public test::PhriCliTest {
 protected:
  // The export gate is tested on its own (ExportGate…): elsewhere a small certification bank whose
  // verdict does not block the export.
  std::string Args(const std::string& extra) const {
    return "tune --spec '" + (dir_ / "tiny.yaml").string() + "' --no-progress " + kUngated + " " +
           extra;
  }
  std::string P(const std::string& name) const { return "'" + (dir_ / name).string() + "'"; }
};

// The configuration of a written file, as canonical text (the header comments differ).
std::string Canonical(const fs::path& path) { return ConfigToYaml(LoadConfigFile(path.string())); }

TEST_F(TuneCli, ExportsAControllerFileTheRuntimeLoadsAndAManifest) {
  Write("tiny.yaml", kTinySpec);
  const auto run = Phri(Args("--out " + P("c.yaml") + " --manifest " + P("m.json")));
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("Tuning completed"), std::string::npos) << run.out;
  // The summary line shows J with four significant digits (the manifest keeps every digit).
  const std::size_t j = run.out.find(": J = ");
  ASSERT_NE(j, std::string::npos) << run.out;
  const std::string shown = run.out.substr(j + 6, run.out.find(' ', j + 6) - (j + 6));
  EXPECT_LE(shown.size(), 6u) << shown;
  const ControllerConfig config = LoadConfigFile((dir_ / "c.yaml").string());
  EXPECT_NO_THROW(Controller controller(config));
  const auto manifest = nlohmann::json::parse(test::ReadFile(dir_ / "m.json"));
  EXPECT_EQ(manifest["schema"], "phri.tuning.manifest/1");
  EXPECT_EQ(manifest["variables"].size(), 3u);
  EXPECT_EQ(manifest["budget"]["max_evaluations"], 36);
  EXPECT_EQ(manifest["variables"][1]["value"].get<double>(), config.human.damping);
  EXPECT_TRUE(fs::exists(dir_ / "c.tuning" / "checkpoint.json"));
  const std::string pareto = test::ReadFile(dir_ / "c.tuning" / "pareto.csv");
  EXPECT_EQ(pareto.substr(0, pareto.find('\n')),
            "id,stage,comfort,error,total,feasible,on_front,chosen,human.mass,human.damping,"
            "kinematic.k_rho");
}

// The collision monitor is a constraint of the search: gains that lean on it more than
// constraints.max_monitor_fraction of a run are infeasible. In `cluttered` the paper's gains are
// limited 3.4 % of the run and the least-limited candidate of this budget 0.8 %; asked for at most
// 0.1 %, none qualifies and nothing is written; at the default (25 %) the same search exports.
TEST_F(TuneCli, GainsThatLeanOnTheCollisionMonitorAreNotExported) {
  std::string spec = kTinySpec;
  spec.replace(spec.find("[door]"), 6, "[cluttered]");
  Write("tiny.yaml", spec + "constraints: {max_monitor_fraction: 0.001}\n");
  const auto strict = Phri(Args("--out " + P("c.yaml") + " --manifest " + P("m.json")));
  EXPECT_NE(strict.exit_code, 0) << strict.out << strict.err;
  EXPECT_NE(strict.out.find("paper gains on the bank: infeasible (the collision monitor limited"),
            std::string::npos)
      << strict.out;
  // Four significant digits for people, and a line on what the ratios are relative to.
  const std::size_t limited = strict.out.find("the collision monitor limited ");
  ASSERT_NE(limited, std::string::npos);
  const std::string percent =
      strict.out.substr(limited + 30, strict.out.find(' ', limited + 30) - (limited + 30));
  EXPECT_LE(percent.size(), 5u) << percent;  // "3.385", not "3.3846153846153846"
  EXPECT_NE(strict.out.find("The paper's gains are infeasible on this bank, so their J includes"),
            std::string::npos)
      << strict.out;
  EXPECT_NE(strict.err.find("nothing exported"), std::string::npos) << strict.err;
  EXPECT_FALSE(fs::exists(dir_ / "c.yaml"));
  EXPECT_FALSE(fs::exists(dir_ / "m.json"));
  Write("tiny.yaml", spec);
  const auto relaxed = Phri(Args("--out " + P("d.yaml") + " --manifest " + P("n.json")));
  ASSERT_EQ(relaxed.exit_code, 0) << relaxed.out << relaxed.err;
  EXPECT_TRUE(fs::exists(dir_ / "d.yaml"));
}

// A bank with a payload variant (φ1, φ2 × 2.5): the exported file's collision monitor assumes that
// load (its stopping distance), the tuner says so, and the manifest notes it.
TEST_F(TuneCli, PayloadVariantsRaiseTheMonitorsPayloadFactor) {
  Write("tiny.yaml",
        std::string(kTinySpec) + "robustness: {enabled: true, payload_factors: [2.5]}\n");
  const auto run = Phri(Args("--out " + P("c.yaml") + " --manifest " + P("m.json")));
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("note: monitor.payload_factor raised from 1 to 2.5"), std::string::npos)
      << run.out;
  EXPECT_EQ(LoadConfigFile((dir_ / "c.yaml").string()).monitor.payload_factor, 2.5);
  const auto manifest = nlohmann::json::parse(test::ReadFile(dir_ / "m.json"));
  EXPECT_NE(manifest.dump().find("monitor.payload_factor raised"), std::string::npos);
}

// --progress into a file: one line per evaluation, counting up to the budget, each with the best
// J so far (never increasing within a stage).
TEST_F(TuneCli, ProgressLinesCountEvaluationsAndTheBestJ) {
  Write("tiny.yaml", kTinySpec);
  std::string args = Args("--progress --out " + P("c.yaml") + " --manifest " + P("m.json"));
  args.replace(args.find(" --no-progress"), 14, "");
  const auto run = Phri(args);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::istringstream lines(run.err);
  int count = 0, last_eval = 0;
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("tune [", 0) != 0) continue;
    ++count;
    int eval = 0, budget = 0;
    const size_t at = line.find(" eval ");
    ASSERT_NE(at, std::string::npos) << line;
    ASSERT_EQ(std::sscanf(line.c_str() + at, " eval %d/%d", &eval, &budget), 2) << line;
    EXPECT_EQ(budget, 36) << line;
    EXPECT_GT(eval, last_eval) << line;
    last_eval = eval;
    EXPECT_NE(line.find("best J "), std::string::npos) << line;
    EXPECT_EQ(line.find('\r'), std::string::npos) << "no terminal control codes in a file";
  }
  EXPECT_EQ(count, 36) << run.err;
  EXPECT_EQ(last_eval, 36);
  // Not both.
  EXPECT_NE(Phri(Args("--progress --out " + P("d.yaml") + " --manifest " + P("d.json"))).exit_code,
            0);
}

// Durability: a tuning run killed with SIGKILL at any moment leaves each of its
// files absent or complete (written to a temporary file and renamed), never half-written, and a
// killed run resumes from its checkpoint to the same result as an uninterrupted one.
TEST_F(TuneCli, KilledAtAnyMomentLeavesOnlyCompleteFiles) {
  Write("tiny.yaml", kTinySpec);
  const auto full = Phri(Args("--checkpoint " + P("full") + " --out " + P("full.yaml") +
                              " --manifest " + P("full.json")));
  ASSERT_EQ(full.exit_code, 0) << full.err;
  int killed_with_checkpoint = 0, killed = 0, resumed_runs = 0;
  // Fixed moments, then (−1) as soon as the first checkpoint exists, so at least one kill lands
  // after it however slow the machine is (sanitizers, load).
  for (int delay_ms : {40, 80, 120, 160, 200, 240, 280, 320, -1}) {
    SCOPED_TRACE("killed after " + std::to_string(delay_ms) + " ms");
    const std::string tag = "k" + std::to_string(delay_ms + 1);
    const fs::path dir = dir_ / tag, out = dir_ / (tag + ".yaml"),
                   manifest = dir_ / (tag + ".json");
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string spec = (dir_ / "tiny.yaml").string(),
                        log = (dir_ / (tag + ".log")).string();
      std::freopen(log.c_str(), "w", stdout);
      std::freopen(log.c_str(), "a", stderr);
      execl(PHRI_BINARY, PHRI_BINARY, "tune", "--spec", spec.c_str(), "--no-progress",
            "--certify-runs", "2", "--allow-uncertified", "--checkpoint", dir.c_str(), "--out",
            out.c_str(), "--manifest", manifest.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    if (delay_ms >= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    } else {
      for (int i = 0; i < 12000 && !fs::exists(dir / "checkpoint.json"); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    killed += WIFSIGNALED(status) ? 1 : 0;
    // Whatever exists is complete: the checkpoint and the manifest parse as JSON with their
    // schema, the controller file loads as a valid configuration.
    const fs::path checkpoint = dir / "checkpoint.json";
    if (fs::exists(checkpoint)) {
      ++killed_with_checkpoint;
      nlohmann::json saved;
      ASSERT_NO_THROW(saved = nlohmann::json::parse(test::ReadFile(checkpoint)));
      EXPECT_TRUE(saved.contains("evaluations"));
    }
    if (fs::exists(manifest)) {
      nlohmann::json m;
      ASSERT_NO_THROW(m = nlohmann::json::parse(test::ReadFile(manifest)));
      EXPECT_EQ(m["schema"], "phri.tuning.manifest/1");
    }
    if (fs::exists(out)) {
      EXPECT_NO_THROW(LoadConfigFile(out.string()));
    }
    // A killed run with a checkpoint resumes to the uninterrupted result.
    if (fs::exists(checkpoint) && WIFSIGNALED(status)) {
      const auto resumed = Phri(Args("--resume '" + dir.string() + "' --out " + P(tag + "r.yaml") +
                                     " --manifest " + P(tag + "r.json")));
      ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
      EXPECT_EQ(Canonical(dir_ / (tag + "r.yaml")), Canonical(dir_ / "full.yaml"));
      ++resumed_runs;
    }
  }
  std::cout << "[ durability ] " << killed << " of 9 runs killed, " << killed_with_checkpoint
            << " with a checkpoint, " << resumed_runs << " resumed to the uninterrupted result\n";
  EXPECT_GT(resumed_runs, 0) << "no kill landed after the first checkpoint";
}

TEST_F(TuneCli, InterruptSavesTheBestPointAndResumeEqualsAnUninterruptedRun) {
  Write("tiny.yaml", kTinySpec);
  // Uninterrupted reference.
  const auto full = Phri(Args("--checkpoint " + P("full") + " --out " + P("full.yaml") +
                              " --manifest " + P("full.json")));
  ASSERT_EQ(full.exit_code, 0) << full.err;

  // The same run, interrupted by SIGINT as soon as the first checkpoint exists.
  const fs::path checkpoint = dir_ / "part" / "checkpoint.json";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string spec = (dir_ / "tiny.yaml").string(), out = (dir_ / "part.yaml").string(),
                      manifest = (dir_ / "part.json").string(), dir = (dir_ / "part").string(),
                      log = (dir_ / "part.log").string();
    std::freopen(log.c_str(), "w", stdout);
    std::freopen(log.c_str(), "a", stderr);
    execl(PHRI_BINARY, PHRI_BINARY, "tune", "--spec", spec.c_str(), "--no-progress",
          "--certify-runs", "2", "--allow-uncertified", "--checkpoint", dir.c_str(), "--out",
          out.c_str(), "--manifest", manifest.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 6000 && !fs::exists(checkpoint); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << test::ReadFile(dir_ / "part.log");
  if (WEXITSTATUS(status) == 0) GTEST_SKIP() << "the run finished before the signal arrived";
  ASSERT_EQ(WEXITSTATUS(status), 130) << test::ReadFile(dir_ / "part.log");
  const std::string log = test::ReadFile(dir_ / "part.log");
  EXPECT_NE(log.find("interrupted"), std::string::npos) << log;
  EXPECT_NE(log.find("--resume"), std::string::npos) << log;
  const auto saved = nlohmann::json::parse(test::ReadFile(checkpoint));
  EXPECT_EQ(saved["termination"], "interrupted");
  EXPECT_FALSE(saved["finished"].get<bool>());
  EXPECT_LT(saved["evaluations"].size(), 36u);
  EXPECT_TRUE(fs::exists(dir_ / "part.yaml"));  // the best point so far, exported

  // Resume: the same result as the uninterrupted run.
  const auto resumed = Phri(Args("--resume " + P("part") + " --out " + P("resumed.yaml") +
                                 " --manifest " + P("resumed.json")));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("replayed"), std::string::npos) << resumed.out;
  EXPECT_EQ(Canonical(dir_ / "resumed.yaml"), Canonical(dir_ / "full.yaml"));
  const auto a = nlohmann::json::parse(test::ReadFile(dir_ / "full.json"));
  const auto b = nlohmann::json::parse(test::ReadFile(dir_ / "resumed.json"));
  EXPECT_EQ(a["chosen_id"], b["chosen_id"]);
  EXPECT_EQ(a["cost"], b["cost"]);
  EXPECT_EQ(a["fingerprint"], b["fingerprint"]);

  // Pick another point of the finished run without re-running the search.
  const auto picked = Phri(Args("--resume " + P("full") + " --pick 2 --out " + P("pick.yaml") +
                                " --manifest " + P("pick.json")));
  ASSERT_EQ(picked.exit_code, 0) << picked.err;
  EXPECT_EQ(nlohmann::json::parse(test::ReadFile(dir_ / "pick.json"))["chosen_id"], 2);
  EXPECT_NE(test::ReadFile(dir_ / "full" / "pareto.csv").find("\n"), std::string::npos);
}

// The export gate: the chosen point is certified (phri certify's bank, disjoint from the tuning
// bank) before anything is written. With an ε-constraint on the error cost, the point tuned on
// the door scene holds it on the tuning bank but not on generated scenes: exit 1, the constraint
// named, no controller file and no manifest. --allow-uncertified writes both and the manifest says
// "certified": false; without the ε-constraint the point certifies and the manifest says so.
TEST_F(TuneCli, ExportGateWritesOnlyACertifiedPointUnlessAllowed) {
  Write("tiny.yaml", kTinySpec);
  Write("gate.yaml", std::string(kTinySpec) + "constraints: {max_error_ratio: 1.05}\n");
  const std::string gate = "tune --spec " + P("gate.yaml") + " --no-progress --certify-runs 6 ";
  const auto refused = Phri(gate + "--checkpoint " + P("run") + " --out " + P("c.yaml") +
                            " --manifest " + P("m.json"));
  ASSERT_EQ(refused.exit_code, 1) << refused.out << refused.err;
  EXPECT_NE(refused.err.find("certification not met: max_error_ratio: error cost"),
            std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("nothing exported"), std::string::npos) << refused.err;
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name != "c.yaml" && name != "m.json" && name.find(".tmp.") == std::string::npos)
        << name;
  }

  const auto allowed = Phri(gate + "--allow-uncertified --resume " + P("run") + " --out " +
                            P("c.yaml") + " --manifest " + P("m.json"));
  ASSERT_EQ(allowed.exit_code, 0) << allowed.out << allowed.err;
  const auto manifest = nlohmann::json::parse(test::ReadFile(dir_ / "m.json"));
  EXPECT_FALSE(manifest.at("certified").get<bool>());
  const auto& certification = manifest.at("certification");
  EXPECT_FALSE(certification.at("certified").get<bool>());
  ASSERT_FALSE(certification.at("failures").empty());
  for (const auto& f : certification.at("failures")) {
    EXPECT_NE(refused.err.find(f.get<std::string>()), std::string::npos) << f;
  }
  EXPECT_EQ(certification.at("bank").at("runs"), 6);
  EXPECT_EQ(certification.at("bank").at("seed"), 1);
  EXPECT_FALSE(certification.at("bank").contains("list"));  // the seeds and sizes, not the runs
  EXPECT_EQ(certification.at("statistics").at("bootstrap").at("resamples"), 2000);
  EXPECT_GT(certification.at("error").at("low").get<double>(), 1.05);
  EXPECT_TRUE(fs::exists(dir_ / "c.yaml"));

  // The gate's other side: a point that meets every constraint of its spec on the certification
  // bank is written and marked certified. This tiny budget's point misses eq. 26 on those runs
  // (|δρ| 0.40 m/s against q_ρ tanh(k_N) = 0.30 m/s), so this spec leaves that condition out.
  Write("lenient.yaml", std::string(kTinySpec) + "constraints: {design_condition: false}\n");
  const auto certified =
      Phri("tune --spec " + P("lenient.yaml") + " --no-progress --certify-runs 6 --out " +
           P("d.yaml") + " --manifest " + P("n.json"));
  ASSERT_EQ(certified.exit_code, 0) << certified.out << certified.err;
  EXPECT_NE(certified.out.find(": certified"), std::string::npos) << certified.out;
  const auto other = nlohmann::json::parse(test::ReadFile(dir_ / "n.json"));
  EXPECT_TRUE(other.at("certified").get<bool>());
  EXPECT_TRUE(other.at("certification").at("failures").empty());
}

// The validation bank picks the exported point among the search's best candidates and gives the
// sensitivity table; both are in the manifest, identical at any thread count.
TEST_F(TuneCli, ValidationPicksTheExportedPointAndReportsSensitivity) {
  std::string spec = kTinySpec;
  spec.replace(spec.find("validation: {runs: 0}"), 21, "validation: {runs: 6, seed: 3}");
  Write("tiny.yaml", spec);
  const auto one = Phri(Args("--threads 1 --out " + P("a.yaml") + " --manifest " + P("a.json")));
  ASSERT_EQ(one.exit_code, 0) << one.out << one.err;
  EXPECT_NE(one.out.find("validation bank (6 runs, seed 3)"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("<- picked"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("sensitivity on the validation bank"), std::string::npos) << one.out;
  const auto a = nlohmann::json::parse(test::ReadFile(dir_ / "a.json"));
  const auto& validation = a.at("validation");
  EXPECT_EQ(validation.at("runs"), 6);
  EXPECT_EQ(validation.at("pick"), a.at("chosen_id"));
  ASSERT_FALSE(validation.at("candidates").empty());
  EXPECT_LE(validation.at("candidates").size(), 8u);
  double lowest = 1e300;
  for (const auto& c : validation.at("candidates")) {
    lowest = std::min(lowest, c.at("validation").at("total").get<double>());
  }
  for (const auto& c : validation.at("candidates")) {
    if (c.at("id") == validation.at("pick")) {
      EXPECT_EQ(c.at("validation").at("total").get<double>(), lowest);
    }
  }
  ASSERT_EQ(a.at("sensitivity").size(), 3u);
  EXPECT_EQ(a.at("sensitivity")[0].at("key"), "human.mass");
  EXPECT_TRUE(a.at("sensitivity")[1].at("dlnC_dlnx").is_number());

  const auto two = Phri(Args("--threads 2 --out " + P("b.yaml") + " --manifest " + P("b.json")));
  ASSERT_EQ(two.exit_code, 0) << two.out << two.err;
  const auto b = nlohmann::json::parse(test::ReadFile(dir_ / "b.json"));
  EXPECT_EQ(a.at("validation"), b.at("validation"));
  EXPECT_EQ(a.at("sensitivity"), b.at("sensitivity"));
  EXPECT_EQ(Canonical(dir_ / "a.yaml"), Canonical(dir_ / "b.yaml"));
}

TEST_F(TuneCli, ReportsBadInputs) {
  const auto profile =
      Phri("tune --profile no_such_profile --out " + P("x.yaml") + " --manifest " + P("x.json"));
  EXPECT_EQ(profile.exit_code, 1);
  EXPECT_NE(profile.err.find("no_such_profile"), std::string::npos) << profile.err;
  EXPECT_NE(profile.err.find("elderly"), std::string::npos) << profile.err;  // the known names
  Write("bad.yaml", "cost:\n  weights: {comfort: 2}\n");
  const auto spec =
      Phri("tune --spec " + P("bad.yaml") + " --out " + P("x.yaml") + " --manifest " + P("x.json"));
  EXPECT_EQ(spec.exit_code, 1);
  EXPECT_NE(spec.err.find("bad.yaml:2"), std::string::npos) << spec.err;
  const auto missing = Phri("tune --profile elderly");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir_ / "x.yaml"));
}

}  // namespace
}  // namespace phri::cli
