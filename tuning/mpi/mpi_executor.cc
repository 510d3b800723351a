// The MPI implementation of distributed.h, compiled only with PHRI_WITH_MPI.
//
// Scheduling: rank 0 owns the queue (an atomic counter of run indices). Its own threads take
// from the counter directly; one service thread answers the other ranks' requests (MPI_Send /
// MPI_Recv) from the same counter, so a rank that drew short runs simply asks again. The
// one-sided alternative (MPI_Fetch_and_op on a window at rank 0) was not taken: over TCP Open
// MPI completes passive-target atomics only when the target enters MPI, and rank 0 spends its
// time simulating, so requests would wait for a whole run. The service thread polls (MPI_Test,
// then a 0.2 ms sleep) instead of blocking in MPI_Recv, which in Open MPI spins a core that
// rank 0's simulations need. The threads' loop is RunShare (distributed.h), the one
// LocalExecutor runs; only where the next index comes from differs.
//
// Faults: a rank whose run threw stops running the evaluation's runs but keeps asking until the
// queue is empty (rank 0 serves every rank to the end), prints the fault on its own stderr, and
// sends it ahead of its results in the gather; every rank then throws the same RunFault.
//
// Threads: only one thread of a process calls MPI at a time (rank 0: the service thread during
// an evaluation, the main thread outside it; other ranks: a mutex), so MPI_THREAD_SERIALIZED is
// enough.
#include <fcntl.h>
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include "phri/tuning/distributed.h"

namespace phri::tuning {
namespace {

constexpr int kRequestTag = 1;
constexpr int kReplyTag = 2;
// At the end, how long a rank waits for the others before it aborts the job. The ranks leave
// their last collective step together; only printing separates it from the end.
constexpr double kFinishWaitS = 60.0;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// mpirun (Open MPI), srun (PMIx or PMI-2) and MPICH's hydra set one of these in every rank.
// Detecting the launcher is part of starting MPI, so it stays here, next to MPI_Init, rather
// than in the program: only this file knows MPI, and these are the launcher's variables, not
// options of phri.
bool LaunchedByMpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

class MpiExecutor final : public RunExecutor {
 public:
  explicit MpiExecutor(MPI_Comm comm) : comm_(comm) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::vector<RunMetrics> Execute(std::size_t n, int num_workers,
                                  const std::function<RunMetrics(std::size_t, int)>& run) override {
    const double start = Now();
    std::vector<RunMetrics> results(n);
    std::vector<char> mine(n, 0);

    std::atomic<std::uint64_t> next{0};  // the queue (rank 0 only)
    std::mutex mpi_mutex;                // other ranks: one request in flight
    bool exhausted = false;
    auto fetch = [&]() -> std::uint64_t {
      if (rank_ == 0) return next.fetch_add(1);
      std::lock_guard<std::mutex> lock(mpi_mutex);
      if (exhausted) return n;
      int request = 0;
      std::uint64_t index = 0;
      MPI_Send(&request, 1, MPI_INT, 0, kRequestTag, comm_);
      MPI_Recv(&index, 1, MPI_UINT64_T, 0, kReplyTag, comm_, MPI_STATUS_IGNORE);
      exhausted = index >= n;
      return index;
    };
    // Rank 0 answers each other rank until it has told every one that the queue is empty.
    auto serve = [&] {
      for (int ended = 0; ended < size_ - 1;) {
        int request = 0;
        MPI_Request pending;
        MPI_Status status;
        MPI_Irecv(&request, 1, MPI_INT, MPI_ANY_SOURCE, kRequestTag, comm_, &pending);
        for (int done = 0;;) {
          MPI_Test(&pending, &done, &status);
          if (done) break;
          std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
        const std::uint64_t index = next.fetch_add(1);
        MPI_Send(&index, 1, MPI_UINT64_T, status.MPI_SOURCE, kReplyTag, comm_);
        if (index >= n) ++ended;
      }
    };

    std::thread server;
    if (rank_ == 0 && size_ > 1) server = std::thread(serve);
    std::string fault = RunShare(n, num_workers, fetch, run, &results, &mine, &stats_);
    if (server.joinable()) server.join();
    if (!fault.empty()) {
      fault = "rank " + std::to_string(rank_) + " of " + std::to_string(size_) + ": " + fault;
      // Said at once on this rank's own stderr too: rank 0 prints the job's error only once
      // every rank has come to the gather.
      if (rank_ != 0 && own_stderr_ != nullptr) {
        std::fprintf(own_stderr_, "phri: %s\n", fault.c_str());
        std::fflush(own_stderr_);
      }
    }

    std::size_t bytes = 0;
    const std::string faults = Gather(mine, fault, &results, &bytes);
    const double end = Now();
    stats_.wall_s += end - start;
    ++stats_.evaluations;
    TraceEvaluation(rank_, size_, n, start, end, bytes);
    if (!faults.empty()) throw RunFault(faults);
    return results;
  }

  void set_own_stderr(FILE* f) { own_stderr_ = f; }

  bool AnyRank(bool local) override {
    int mine = local ? 1 : 0;
    int any = 0;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, comm_);
    return any != 0;
  }

  std::string RunOnRoot(const std::function<void()>& write) override {
    std::string error;
    if (rank_ == 0) error = RunExecutor::RunOnRoot(write);
    std::uint64_t length = error.size();
    MPI_Bcast(&length, 1, MPI_UINT64_T, 0, comm_);
    error.resize(length);
    MPI_Bcast(error.data(), static_cast<int>(length), MPI_CHAR, 0, comm_);
    return error;
  }

 private:
  // Every rank's fault message and results (index, bytes) to every rank, each result stored at
  // its run's index. Returns the ranks' faults joined in rank order ("" when there was none);
  // then the results are incomplete and not checked.
  std::string Gather(const std::vector<char>& mine, const std::string& fault,
                     std::vector<RunMetrics>* results, std::size_t* bytes) const {
    std::string packed;
    const std::uint64_t fault_length = fault.size();
    packed.append(reinterpret_cast<const char*>(&fault_length), sizeof fault_length);
    packed.append(fault);
    for (std::size_t i = 0; i < mine.size(); ++i) {
      if (!mine[i]) continue;
      const std::uint64_t index = i;
      packed.append(reinterpret_cast<const char*>(&index), sizeof index);
      AppendRunMetrics((*results)[i], &packed);
    }
    int length = static_cast<int>(packed.size());
    std::vector<int> lengths(static_cast<std::size_t>(size_));
    MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, comm_);
    std::vector<int> offsets(static_cast<std::size_t>(size_), 0);
    for (int r = 1; r < size_; ++r) offsets[r] = offsets[r - 1] + lengths[r - 1];
    std::string all(static_cast<std::size_t>(offsets.back() + lengths.back()), '\0');
    MPI_Allgatherv(packed.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(),
                   MPI_CHAR, comm_);
    *bytes = all.size();
    std::string faults;
    std::size_t filled = 0;
    for (int r = 0; r < size_; ++r) {
      std::size_t at = static_cast<std::size_t>(offsets[r]);
      const std::size_t end = at + static_cast<std::size_t>(lengths[r]);
      std::uint64_t fl = 0;
      std::memcpy(&fl, all.data() + at, sizeof fl);
      at += sizeof fl;
      if (fl > 0) faults += (faults.empty() ? "" : "; ") + all.substr(at, fl);
      at += fl;
      while (at < end) {
        std::uint64_t index = 0;
        std::memcpy(&index, all.data() + at, sizeof index);
        at += sizeof index;
        if (index >= results->size()) throw std::runtime_error("MPI gather: bad run index");
        (*results)[index] = ReadRunMetrics(all, &at);
        ++filled;
      }
    }
    if (!faults.empty()) return faults;
    if (filled != results->size()) {
      throw std::runtime_error("MPI gather: " + std::to_string(filled) + " results for " +
                               std::to_string(results->size()) + " runs");
    }
    return "";
  }

  MPI_Comm comm_;
  int rank_ = 0;
  int size_ = 1;
  FILE* own_stderr_ = nullptr;  // this rank's stderr (the others' stderr is /dev/null)
};

class MpiProcessGroup final : public ProcessGroup {
 public:
  MpiProcessGroup(int* argc, char*** argv) {
    int provided = 0;
    MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided);
    if (provided < MPI_THREAD_SERIALIZED) {
      std::fprintf(stderr,
                   "phri: error: the MPI library does not support threads "
                   "(MPI_THREAD_SERIALIZED)\n");
      MPI_Abort(MPI_COMM_WORLD, 2);
    }
    MPI_Comm_dup(MPI_COMM_WORLD, &comm_);
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    executor_ = std::make_shared<MpiExecutor>(comm_);
    SetRunExecutor(executor_);
    saved_stderr_ = stderr;
    if (rank_ != 0) {
      // Rank 0 prints for the job; the others compute the same thing silently and keep their
      // stderr only for what concerns them alone.
      const int copy = dup(STDERR_FILENO);
      if (copy >= 0) {
        FILE* f = fdopen(copy, "w");
        if (f != nullptr) saved_stderr_ = f;
      }
      const int null = open("/dev/null", O_WRONLY);
      if (null >= 0) {
        std::fflush(stdout);
        std::fflush(stderr);
        dup2(null, STDOUT_FILENO);
        dup2(null, STDERR_FILENO);
        close(null);
      }
    }
    executor_->set_own_stderr(saved_stderr_);
  }
  ~MpiProcessGroup() override {
    SetRunExecutor(nullptr);
    executor_.reset();
    MPI_Comm_free(&comm_);
    MPI_Finalize();
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }

  int Finish(int exit_code) override {
    // The ranks agree on the status. A rank that failed alone (an input only it could not read)
    // arrives here while the others wait in a bank evaluation for it: rather than hang, the job
    // is aborted once the others have not arrived within kFinishWaitS.
    int agreed = exit_code;
    MPI_Request pending;
    MPI_Iallreduce(&exit_code, &agreed, 1, MPI_INT, MPI_MAX, comm_, &pending);
    const double deadline = Now() + kFinishWaitS;
    for (int done = 0;;) {
      MPI_Test(&pending, &done, MPI_STATUS_IGNORE);
      if (done) break;
      if (Now() > deadline) {
        std::fprintf(saved_stderr_,
                     "phri: rank %d of %d ended with status %d but the other "
                     "ranks went on (an input that differs between the nodes?); aborting the "
                     "job\n",
                     rank_, size_, exit_code);
        std::fflush(saved_stderr_);
        MPI_Abort(comm_, exit_code != 0 ? exit_code : 1);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const ExecutorStats& s = executor_->stats();
    const double mine[3] = {s.busy_s, s.wall_s, static_cast<double>(s.threads)};
    std::vector<double> all(3 * static_cast<std::size_t>(size_));
    MPI_Gather(mine, 3, MPI_DOUBLE, all.data(), 3, MPI_DOUBLE, 0, comm_);
    if (rank_ == 0 && size_ > 1 && s.evaluations > 0) {
      std::fprintf(stderr, "phri: %d MPI ranks, %d bank evaluations, %.2f s in them (rank 0)\n",
                   size_, s.evaluations, s.wall_s);
      for (int r = 0; r < size_; ++r) {
        const double* x = &all[3 * static_cast<std::size_t>(r)];
        std::fprintf(stderr, "phri: rank %d: %d threads, busy %.2f s of %.2f s (%.1f %%)\n", r,
                     static_cast<int>(x[2]), x[0], x[1], x[1] > 0 ? 100.0 * x[0] / x[1] : 0.0);
      }
      std::fflush(stderr);
    }
    return agreed;
  }

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0;
  int size_ = 1;
  std::shared_ptr<MpiExecutor> executor_;
  FILE* saved_stderr_ = nullptr;  // this rank's own stderr
};

}  // namespace

bool BuiltWithMpi() { return true; }

std::unique_ptr<ProcessGroup> StartProcessGroup(int* argc, char*** argv) {
  if (!LaunchedByMpi()) return std::make_unique<ProcessGroup>();
  return std::make_unique<MpiProcessGroup>(argc, argv);
}

}  // namespace phri::tuning
