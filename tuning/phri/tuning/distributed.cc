#include "phri/tuning/distributed.h"

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

namespace phri::tuning {
namespace {

std::mutex g_executor_mutex;
std::shared_ptr<RunExecutor> g_executor;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU time of the calling thread [s]: what a run costs on a core of its own (the trace keeps
// it beside the wall time, which a loaded machine inflates).
double ThreadCpuNow() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double ProcessCpuNow() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

template <typename T>
void AppendPod(const T& v, std::string* out) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <typename T>
T ReadPod(const std::string& in, std::size_t* offset) {
  if (in.size() < *offset + sizeof(T)) throw std::runtime_error("truncated run result");
  T v;
  std::memcpy(&v, in.data() + *offset, sizeof v);
  *offset += sizeof v;
  return v;
}

// The timing trace (EnableTimingTrace): kept in memory, written once at exit.
struct TraceRun {
  long evaluation;
  std::size_t index;
  int worker;
  double start, wall, cpu, sim_s;
};
struct TraceEvaluationRow {
  long evaluation;
  std::size_t n;
  double start, end;
  std::size_t bytes;
  double cpu_end;  // the process's CPU time at the end
};

class TimingTrace {
 public:
  explicit TimingTrace(std::string path) : path_(std::move(path)) {
    origin_ = Now();
    cpu_origin_ = ProcessCpuNow();
  }
  ~TimingTrace() { Write(); }
  bool enabled() const { return !path_.empty(); }
  void AddRun(std::size_t index, int worker, double start, double wall, double cpu, double sim_s) {
    std::lock_guard<std::mutex> lock(mutex_);
    runs_.push_back({evaluation_, index, worker, start - origin_, wall, cpu, sim_s});
  }
  void AddEvaluation(int rank, int size, std::size_t n, double start, double end,
                     std::size_t bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    rank_ = rank;
    size_ = size;
    evaluations_.push_back(
        {evaluation_, n, start - origin_, end - origin_, bytes, ProcessCpuNow() - cpu_origin_});
    ++evaluation_;
  }
  void SetThreads(int threads) { threads_ = threads; }

 private:
  void Write() {
    if (!enabled()) return;
    const std::string path = size_ > 1 ? path_ + "." + std::to_string(rank_) : path_;
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) return;
    std::fprintf(f,
                 "{\"schema\": \"phri.timing_trace/1\", \"rank\": %d, \"ranks\": %d, "
                 "\"threads\": %d, \"total_s\": %.6f, \"total_cpu_s\": %.6f,\n \"evaluations\": [",
                 rank_, size_, threads_, Now() - origin_, ProcessCpuNow() - cpu_origin_);
    for (std::size_t i = 0; i < evaluations_.size(); ++i) {
      const TraceEvaluationRow& e = evaluations_[i];
      std::fprintf(f, "%s\n  [%ld, %zu, %.6f, %.6f, %zu, %.6f]", i ? "," : "", e.evaluation, e.n,
                   e.start, e.end, e.bytes, e.cpu_end);
    }
    std::fprintf(f,
                 "],\n \"evaluation_columns\": [\"evaluation\", \"runs\", \"start_s\", "
                 "\"end_s\", \"bytes_gathered\", \"process_cpu_s\"],\n \"runs\": [");
    for (std::size_t i = 0; i < runs_.size(); ++i) {
      const TraceRun& r = runs_[i];
      std::fprintf(f, "%s\n  [%ld, %zu, %d, %.6f, %.6f, %.6f, %.3f]", i ? "," : "", r.evaluation,
                   r.index, r.worker, r.start, r.wall, r.cpu, r.sim_s);
    }
    std::fprintf(f,
                 "],\n \"run_columns\": [\"evaluation\", \"index\", \"worker\", "
                 "\"start_s\", \"wall_s\", \"cpu_s\", \"simulated_s\"]}\n");
    std::fclose(f);
  }

  std::string path_;
  double origin_ = 0.0;
  double cpu_origin_ = 0.0;
  std::mutex mutex_;
  long evaluation_ = 0;  // the evaluation the runs being recorded belong to
  int rank_ = 0, size_ = 1, threads_ = 0;
  std::vector<TraceRun> runs_;
  std::vector<TraceEvaluationRow> evaluations_;
};

std::string& TracePath() {
  static std::string path;
  return path;
}

// Made at the first bank evaluation, as the trace's times count from there.
TimingTrace& Trace() {
  static TimingTrace trace(TracePath());
  return trace;
}

}  // namespace

void EnableTimingTrace(const std::string& path) { TracePath() = path; }

bool TimingTraceEnabled() { return Trace().enabled(); }

void TraceEvaluation(int rank, int size, std::size_t n, double start, double end,
                     std::size_t bytes) {
  if (Trace().enabled()) Trace().AddEvaluation(rank, size, n, start, end, bytes);
}

std::string RunExecutor::RunOnRoot(const std::function<void()>& write) {
  try {
    write();
    return "";
  } catch (const std::exception& e) {
    return e.what()[0] ? e.what() : "unknown error";
  } catch (...) {
    return "unknown error";
  }
}

std::string RunShare(std::size_t n, int num_workers, const std::function<std::uint64_t()>& fetch,
                     const std::function<RunMetrics(std::size_t, int)>& run,
                     std::vector<RunMetrics>* results, std::vector<char>* done,
                     ExecutorStats* stats) {
  num_workers = std::max(1, num_workers);
  std::vector<double> busy(static_cast<std::size_t>(num_workers), 0.0);
  std::mutex fault_mutex;
  std::size_t fault_index = n;  // the lowest faulted run of this process
  std::string fault;
  std::atomic<bool> faulted{false};
  const bool tracing = Trace().enabled();
  if (tracing) Trace().SetThreads(num_workers);
  auto work = [&](int worker) {
    for (std::uint64_t i = fetch(); i < n; i = fetch()) {
      if (faulted.load()) continue;  // drain the queue: the other ranks wait for its end
      const double t = Now();
      const double cpu = tracing ? ThreadCpuNow() : 0.0;
      std::string what;
      try {
        (*results)[i] = run(static_cast<std::size_t>(i), worker);
        (*done)[i] = 1;
      } catch (const std::exception& e) {
        what = e.what()[0] ? e.what() : "unknown error";
      } catch (...) {
        what = "unknown exception";
      }
      const double wall = Now() - t;
      busy[static_cast<std::size_t>(worker)] += wall;
      if (tracing && what.empty()) {
        const RunMetrics& m = (*results)[i];
        Trace().AddRun(static_cast<std::size_t>(i), worker, t, wall, ThreadCpuNow() - cpu,
                       m.ok ? m.terms[static_cast<std::size_t>(Term::kTimeToGoal)] : 0.0);
      }
      if (!what.empty()) {
        std::lock_guard<std::mutex> lock(fault_mutex);
        if (i < fault_index) {
          fault_index = static_cast<std::size_t>(i);
          fault = std::move(what);
        }
        faulted = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < num_workers; ++w) {
    try {
      threads.emplace_back(work, w);
    } catch (const std::system_error&) {
      break;  // fewer threads: same results, only slower
    }
  }
  work(0);  // this thread is worker 0
  for (std::thread& t : threads) t.join();
  double total = 0.0;
  for (double b : busy) total += b;
  stats->threads = num_workers;
  stats->busy_s += total / static_cast<double>(num_workers);
  if (fault_index == n) return "";
  // The message of a run that names itself ("run I (label, seed S): …") is kept as it is.
  return fault.rfind("run ", 0) == 0 ? fault : "run " + std::to_string(fault_index) + ": " + fault;
}

std::vector<RunMetrics> LocalExecutor::Execute(
    std::size_t n, int num_workers, const std::function<RunMetrics(std::size_t, int)>& run) {
  const double start = Now();
  std::vector<RunMetrics> results(n);
  std::vector<char> done(n, 0);
  std::atomic<std::uint64_t> next{0};
  const std::string fault = RunShare(
      n, num_workers, [&] { return next.fetch_add(1); }, run, &results, &done, &stats_);
  const double end = Now();
  stats_.wall_s += end - start;
  ++stats_.evaluations;
  TraceEvaluation(0, 1, n, start, end, 0);
  if (!fault.empty()) throw RunFault(fault);
  return results;
}

RunExecutor& CurrentRunExecutor() {
  std::lock_guard<std::mutex> lock(g_executor_mutex);
  if (!g_executor) g_executor = std::make_shared<LocalExecutor>();
  return *g_executor;
}

void SetRunExecutor(std::shared_ptr<RunExecutor> executor) {
  std::lock_guard<std::mutex> lock(g_executor_mutex);
  g_executor = std::move(executor);
}

bool IsRootProcess() { return CurrentRunExecutor().rank() == 0; }

std::string RunOnRoot(const std::function<void()>& write) {
  return CurrentRunExecutor().RunOnRoot(write);
}

bool StopRequestedOnAnyRank(const std::atomic<bool>* flag) {
  return CurrentRunExecutor().AnyRank(flag != nullptr && flag->load());
}

void AppendRunMetrics(const RunMetrics& m, std::string* out) {
  AppendPod<std::uint8_t>(m.ok ? 1 : 0, out);
  AppendPod<std::uint64_t>(m.failure.size(), out);
  out->append(m.failure);
  for (double v : m.terms) AppendPod(v, out);
  AppendPod<std::uint8_t>(m.reached_goal ? 1 : 0, out);
  AppendPod<std::int64_t>(m.collisions, out);
  AppendPod(m.min_clearance_m, out);
  AppendPod(m.max_speed, out);
  AppendPod(m.monitor_limited_fraction, out);
  AppendPod(m.monitor_limited_s, out);
  AppendPod(m.tracking_error_u, out);
}

RunMetrics ReadRunMetrics(const std::string& in, std::size_t* offset) {
  RunMetrics m;
  m.ok = ReadPod<std::uint8_t>(in, offset) != 0;
  const auto length = ReadPod<std::uint64_t>(in, offset);
  if (in.size() - *offset < length) throw std::runtime_error("truncated run result");
  m.failure = in.substr(*offset, length);
  *offset += length;
  for (double& v : m.terms) v = ReadPod<double>(in, offset);
  m.reached_goal = ReadPod<std::uint8_t>(in, offset) != 0;
  m.collisions = static_cast<int>(ReadPod<std::int64_t>(in, offset));
  m.min_clearance_m = ReadPod<double>(in, offset);
  m.max_speed = ReadPod<double>(in, offset);
  m.monitor_limited_fraction = ReadPod<double>(in, offset);
  m.monitor_limited_s = ReadPod<double>(in, offset);
  m.tracking_error_u = ReadPod<double>(in, offset);
  return m;
}

#ifndef PHRI_WITH_MPI
bool BuiltWithMpi() { return false; }

std::unique_ptr<ProcessGroup> StartProcessGroup(int*, char***) {
  return std::make_unique<ProcessGroup>();
}
#endif

}  // namespace phri::tuning
