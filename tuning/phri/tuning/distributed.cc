#include "phri/tuning/distributed.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace phri::tuning {
namespace {

std::mutex g_executor_mutex;
std::shared_ptr<RunExecutor> g_executor;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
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

}  // namespace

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

std::vector<RunMetrics> LocalExecutor::Execute(
    std::size_t n, int num_workers, const std::function<RunMetrics(std::size_t, int)>& run) {
  const double start = Now();
  std::vector<RunMetrics> results(n);
  std::atomic<std::size_t> next{0};
  std::vector<double> busy(static_cast<std::size_t>(std::max(1, num_workers)), 0.0);
  auto work = [&](int worker) {
    for (std::size_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
      const double t = Now();
      results[i] = run(i, worker);
      busy[static_cast<std::size_t>(worker)] += Now() - t;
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
  stats_.threads = static_cast<int>(busy.size());
  stats_.busy_s += total / static_cast<double>(busy.size());
  stats_.wall_s += Now() - start;
  ++stats_.evaluations;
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
