// The run executor of bank evaluations (phri/tuning/distributed.h): results travel between ranks
// as bytes and must come back bit for bit, and the bank's results must not depend on where or in
// which order its runs were executed. The MPI executor itself is tested by running
// `mpirun phri …` (tests/mpi/mpi_test.sh).
#include "phri/tuning/distributed.h"

#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/same_bits.h"
#include "phri/config/controller_config.h"
#include "phri/tuning/bank_evaluator.h"
#include "tuning/synthetic_evaluator.h"

namespace phri::tuning {
namespace {

using test::SyntheticFactory;
using test::SyntheticRuns;

using test::SameBits;

void ExpectSameBits(const RunMetrics& a, const RunMetrics& b) {
  EXPECT_EQ(a.ok, b.ok);
  EXPECT_EQ(a.failure, b.failure);
  for (std::size_t k = 0; k < a.terms.size(); ++k) EXPECT_TRUE(SameBits(a.terms[k], b.terms[k]));
  EXPECT_EQ(a.reached_goal, b.reached_goal);
  EXPECT_EQ(a.collisions, b.collisions);
  EXPECT_TRUE(SameBits(a.min_clearance_m, b.min_clearance_m));
  EXPECT_TRUE(SameBits(a.max_speed, b.max_speed));
  EXPECT_TRUE(SameBits(a.monitor_limited_fraction, b.monitor_limited_fraction));
  EXPECT_TRUE(SameBits(a.monitor_limited_s, b.monitor_limited_s));
  EXPECT_TRUE(SameBits(a.tracking_error_u, b.tracking_error_u));
}

TEST(RunMetricsBytes, RoundTripBitForBit) {
  RunMetrics a;
  for (std::size_t k = 0; k < a.terms.size(); ++k) a.terms[k] = 0.1 * static_cast<double>(k + 1);
  a.terms[2] = -0.0;
  a.terms[3] = std::numeric_limits<double>::denorm_min();
  a.collisions = -3;
  a.reached_goal = false;
  a.max_speed = 1.0 / 3.0;
  RunMetrics b;  // a failed run: infinite clearance, NaN tracking error, a message with a NUL
  b.ok = false;
  b.failure = std::string("door/healthy#1: diverged\0here", 29);
  std::string bytes;
  AppendRunMetrics(a, &bytes);
  AppendRunMetrics(b, &bytes);
  std::size_t at = 0;
  ExpectSameBits(ReadRunMetrics(bytes, &at), a);
  ExpectSameBits(ReadRunMetrics(bytes, &at), b);
  EXPECT_EQ(at, bytes.size());
  EXPECT_TRUE(std::isnan(b.tracking_error_u));
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, bytes.size() - 1}) {
    std::size_t from = 0;
    const std::string truncated = bytes.substr(0, cut);
    EXPECT_THROW(
        {
          ReadRunMetrics(truncated, &from);
          ReadRunMetrics(truncated, &from);
        },
        std::runtime_error)
        << cut;
  }
}

// Runs the indices backwards on one thread and sends every result through its bytes, as the MPI
// executor does with the runs of other ranks.
class BackwardsExecutor final : public RunExecutor {
 public:
  std::vector<RunMetrics> Execute(std::size_t n, int,
                                  const std::function<RunMetrics(std::size_t, int)>& run) override {
    std::vector<RunMetrics> results(n);
    for (std::size_t i = n; i-- > 0;) {
      std::string bytes;
      AppendRunMetrics(run(i, 0), &bytes);
      std::size_t at = 0;
      results[i] = ReadRunMetrics(bytes, &at);
    }
    ++calls;
    return results;
  }
  int calls = 0;
};

// Restores the process's executor at the end of a test.
struct ExecutorGuard {
  ~ExecutorGuard() { SetRunExecutor(nullptr); }
};

TEST(RunExecutor, BankResultsDoNotDependOnWhereOrInWhichOrderRunsRan) {
  ControllerConfig c = PaperPreset();
  c.human.damping = 1.7;
  BankEvaluator local(SyntheticRuns(11), SyntheticFactory(), 3);
  const std::vector<RunMetrics> expected = local.EvaluateAll(c);
  ExecutorGuard guard;
  auto backwards = std::make_shared<BackwardsExecutor>();
  SetRunExecutor(backwards);
  BankEvaluator bank(SyntheticRuns(11), SyntheticFactory(), 3);
  const std::vector<RunMetrics> got = bank.EvaluateAll(c);
  EXPECT_EQ(backwards->calls, 1);  // the bank's runs went through the installed executor
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) ExpectSameBits(got[i], expected[i]);
}

TEST(RunExecutor, LocalExecutorCountsBusyAndWallTime) {
  LocalExecutor executor;
  const auto results = executor.Execute(5, 2, [](std::size_t i, int worker) {
    EXPECT_TRUE(worker == 0 || worker == 1);
    RunMetrics m;
    m.terms[0] = static_cast<double>(i);
    return m;
  });
  ASSERT_EQ(results.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(results[i].terms[0], static_cast<double>(i));
  EXPECT_EQ(executor.stats().evaluations, 1);
  EXPECT_EQ(executor.stats().threads, 2);
  EXPECT_GE(executor.stats().busy_s, 0.0);
  EXPECT_LE(executor.stats().busy_s, executor.stats().wall_s);
}

TEST(RunExecutor, RunOnRootReportsTheWritersError) {
  EXPECT_TRUE(IsRootProcess());
  EXPECT_EQ(RunOnRoot([] {}), "");
  EXPECT_EQ(RunOnRoot([] { throw std::runtime_error("out.yaml: disk full"); }),
            "out.yaml: disk full");
}

TEST(RunExecutor, ARunThatThrowsIsAFaultNamingTheRun) {
  for (const int threads : {1, 2}) {
    LocalExecutor executor;
    std::atomic<int> calls{0};
    try {
      executor.Execute(40, threads, [&](std::size_t i, int) {
        ++calls;
        if (i == 3) throw std::runtime_error("node out of scratch space");
        return RunMetrics{};
      });
      FAIL() << "no RunFault";
    } catch (const RunFault& e) {
      EXPECT_STREQ(e.what(), "run 3: node out of scratch space");
    }
    // After the fault the threads only drain the queue (with two, the other thread may have
    // run the rest while run 3 was under way).
    if (threads == 1) {
      EXPECT_EQ(calls.load(), 4);
    }
    EXPECT_EQ(executor.stats().evaluations, 1);
  }
}

TEST(BankEvaluator, OutOfMemoryIsAFaultNotAFailedRun) {
  test::SyntheticOptions s;
  s.bad_alloc_above_damping = 2.0;
  BankEvaluator bank(SyntheticRuns(3), SyntheticFactory(s), 2);
  ControllerConfig c = PaperPreset();
  c.human.damping = 3.0;
  try {
    bank.EvaluateAll(c);
    FAIL() << "no RunFault";
  } catch (const RunFault& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("run ", 0), 0u) << what;
    EXPECT_NE(what.find(" (" + bank.runs()[0].label.substr(0, 3)), std::string::npos) << what;
    EXPECT_NE(what.find(", seed "), std::string::npos) << what;
    EXPECT_NE(what.find("out of memory"), std::string::npos) << what;
  }
}

TEST(BankEvaluator, ManyCandidatesInOneBatchGiveEachItsOwnResults) {
  std::vector<ControllerConfig> configs(3, PaperPreset());
  configs[1].human.damping = 1.7;
  configs[2].kinematic.k_rho = 0.9;
  BankEvaluator one(SyntheticRuns(7), SyntheticFactory(), 1);
  ExecutorGuard guard;
  auto backwards = std::make_shared<BackwardsExecutor>();
  SetRunExecutor(backwards);
  BankEvaluator bank(SyntheticRuns(7), SyntheticFactory(), 2);
  const std::vector<std::vector<RunMetrics>> got = bank.EvaluateMany(configs);
  EXPECT_EQ(backwards->calls, 1);  // one batch of 3 × 7 runs
  ASSERT_EQ(got.size(), configs.size());
  SetRunExecutor(nullptr);
  for (std::size_t k = 0; k < configs.size(); ++k) {
    const std::vector<RunMetrics> expected = one.EvaluateAll(configs[k]);
    ASSERT_EQ(got[k].size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) ExpectSameBits(got[k][i], expected[i]);
  }
}

}  // namespace
}  // namespace phri::tuning
