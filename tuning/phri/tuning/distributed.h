// Where the runs of a bank evaluation are executed: this process's threads, or the threads of
// every rank of an MPI job (`mpirun -np N phri tune|certify`).
//
// Every rank runs the same deterministic program on the same inputs (same bank, same NLopt
// sequence); only the runs of each bank evaluation are shared out. The results are gathered back
// into run order on every rank, byte for byte, so whatever aggregates them afterwards sees
// exactly what the single-process path sees: the outcome does not depend on the number of ranks,
// threads or on who ran which run.
//
// MPI never appears in this header: the MPI implementation is compiled only when phri is built
// with it (PHRI_WITH_MPI, tuning/mpi/), and the rest of phri talks to a RunExecutor.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "phri/tuning/cost.h"

namespace phri::tuning {

/// Time a process spent on bank evaluations: `busy_s` is the run time summed over its threads
/// divided by the number of threads, `wall_s` the time from the start of each evaluation to the
/// moment all results were on this process (gather included).
struct ExecutorStats {
  double busy_s = 0.0;
  double wall_s = 0.0;
  int threads = 0;
  int evaluations = 0;
};

/// A fault of the process that executed a run, not of the candidate: the run could not be
/// executed here (out of memory, an injected fault), so its result would depend on where it ran.
/// A bank evaluation with a fault ends on every rank with this exception, whose message names
/// the rank(s) and the run(s); the search stops there (checkpoint written, `--resume` goes on).
class RunFault : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RunExecutor {
 public:
  virtual ~RunExecutor() = default;

  /// Evaluates runs 0..n-1: `run(i, worker)` is called once for each index this process is
  /// given, from `num_workers` threads (worker w in [0, num_workers) uses only its own state).
  /// Returns the n results in run order, the same on every process. A `run` that throws is a
  /// fault: this process runs no further run of the evaluation, and once every process has
  /// ended it, Execute throws RunFault on every process, with the same message (each fault as
  /// "rank R of N: " + what the run threw, ordered by rank).
  virtual std::vector<RunMetrics> Execute(
      std::size_t n, int num_workers,
      const std::function<RunMetrics(std::size_t index, int worker)>& run) = 0;

  /// Runs `write` on rank 0 only; "" when it succeeded, else its error, the same on every rank.
  virtual std::string RunOnRoot(const std::function<void()>& write);

  /// Whether `local` is true on any rank (every rank must call it at the same point).
  virtual bool AnyRank(bool local) { return local; }

  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  const ExecutorStats& stats() const { return stats_; }

 protected:
  ExecutorStats stats_;
};

/// The threads of this process, which take the next run from an atomic counter.
class LocalExecutor final : public RunExecutor {
 public:
  std::vector<RunMetrics> Execute(std::size_t n, int num_workers,
                                  const std::function<RunMetrics(std::size_t, int)>& run) override;
};

/// The run loop of every executor: `num_workers` threads (fewer if the system refuses more) each
/// take the next index from `fetch` (an index ≥ n: none left; `fetch` is called until it says
/// so, also after a fault) and store `run(index, worker)` at `(*results)[index]`, marking
/// `(*done)[index]`. Returns the first fault of this process ("run I: what"; "" without), after
/// which its threads only drain `fetch`. Adds to `stats`.
std::string RunShare(std::size_t n, int num_workers, const std::function<std::uint64_t()>& fetch,
                     const std::function<RunMetrics(std::size_t, int)>& run,
                     std::vector<RunMetrics>* results, std::vector<char>* done,
                     ExecutorStats* stats);

/// Timing trace of the bank evaluations for the scaling model (bench/scaling_model.py), on after
/// EnableTimingTrace(FILE) ("" leaves it off): every run (its evaluation, index, worker, start
/// and wall time, simulated time) and every evaluation (its runs, start, end, the bytes
/// gathered) of this process, written as JSON at exit to FILE (one process) or FILE.R (rank R of
/// an MPI job). Clock readings only: the trace never changes a result. Process-wide; call it
/// before the first bank evaluation (the `phri` program does when PHRI_TIMING_TRACE=FILE is
/// set).
void EnableTimingTrace(const std::string& path);
bool TimingTraceEnabled();
/// Called by the executors: one evaluation of `n` runs from `start` to `end` (steady clock, s)
/// that gathered `bytes` (0 in one process).
void TraceEvaluation(int rank, int size, std::size_t n, double start, double end,
                     std::size_t bytes);

/// The executor bank evaluations use: a LocalExecutor unless SetRunExecutor installed another
/// (the `phri` program does under an MPI launcher).
RunExecutor& CurrentRunExecutor();
void SetRunExecutor(std::shared_ptr<RunExecutor> executor);

/// True on rank 0 (and in a single process): the one process that writes files and prints.
bool IsRootProcess();

/// Runs `write` on rank 0 only; returns "" when it succeeded, else its error message, the same
/// on every rank (so that all ranks fail together and none waits for the others).
std::string RunOnRoot(const std::function<void()>& write);

/// Whether a stop was requested (`flag`, e.g. set by Ctrl-C) on any rank: the ranks receive the
/// signal at different moments, and must all stop at the same evaluation.
bool StopRequestedOnAnyRank(const std::atomic<bool>* flag);

/// The process group of the `phri` program. Under an MPI launcher (and when phri is built with
/// MPI) it initialises MPI and installs the MPI executor; otherwise it is one process.
class ProcessGroup {
 public:
  virtual ~ProcessGroup() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  /// The exit status every rank returns: the highest of the ranks' statuses. Also prints (rank
  /// 0, stderr) each rank's efficiency when the job had more than one rank. Call once, at the
  /// end, on every rank.
  virtual int Finish(int exit_code) { return exit_code; }
};

/// True when phri was built with MPI.
bool BuiltWithMpi();

/// Starts MPI when launched by mpirun/srun and phri has it; else a one-process group.
std::unique_ptr<ProcessGroup> StartProcessGroup(int* argc, char*** argv);

/// Bytes of a RunMetrics, bit for bit (the doubles as they are), and back.
void AppendRunMetrics(const RunMetrics& m, std::string* out);
/// Reads one RunMetrics at `*offset` and advances it; throws std::runtime_error on truncation.
RunMetrics ReadRunMetrics(const std::string& in, std::size_t* offset);

}  // namespace phri::tuning
