#include "phri/tuning/bank_evaluator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <new>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace phri::tuning {
namespace {

bool MetricsFinite(const RunMetrics& m) {
  for (double v : m.terms) {
    if (!std::isfinite(v)) return false;
  }
  return std::isfinite(m.max_speed) && !std::isnan(m.min_clearance_m);
}

RunMetrics FailedRun(const RunSpec& run, const std::string& why) {
  RunMetrics m;
  m.ok = false;
  m.failure = (run.label.empty() ? "run " + std::to_string(run.index) : run.label) + ": " + why;
  return m;
}

}  // namespace

RunMetrics EvaluateRunSafely(RunEvaluator& evaluator, const ControllerConfig& config,
                             const RunSpec& run) noexcept {
  try {
    RunMetrics m = evaluator.Evaluate(config, run);
    if (m.ok && !MetricsFinite(m)) return FailedRun(run, "non-finite metrics");
    return m;
  } catch (const std::bad_alloc&) {
    try {
      return FailedRun(run, "out of memory (std::bad_alloc)");
    } catch (...) {
      RunMetrics m;  // cannot even build the message
      m.ok = false;
      return m;
    }
  } catch (const std::exception& e) {
    try {
      return FailedRun(run, e.what());
    } catch (...) {
      RunMetrics m;
      m.ok = false;
      return m;
    }
  } catch (...) {
    try {
      return FailedRun(run, "unknown exception");
    } catch (...) {
      RunMetrics m;
      m.ok = false;
      return m;
    }
  }
}

BankEvaluator::BankEvaluator(std::vector<RunSpec> runs, const RunEvaluatorFactory& factory,
                             int num_threads)
    : runs_(std::move(runs)) {
  if (runs_.empty()) throw std::invalid_argument("the scenario bank has no runs");
  if (!factory) throw std::invalid_argument("BankEvaluator needs a run evaluator factory");
  for (std::size_t i = 0; i < runs_.size(); ++i) runs_[i].index = static_cast<int>(i);
  int n = num_threads > 0 ? num_threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  n = std::min<int>(n, static_cast<int>(runs_.size()));
  for (int i = 0; i < n; ++i) {
    workers_.push_back(factory());
    if (!workers_.back()) throw std::invalid_argument("the run evaluator factory returned null");
  }
}

BankEvaluator::~BankEvaluator() = default;

std::vector<RunMetrics> BankEvaluator::EvaluateAll(const ControllerConfig& config) {
  std::vector<RunMetrics> results(runs_.size());
  std::atomic<std::size_t> next{0};
  auto work = [&](RunEvaluator* worker) {
    for (std::size_t i = next.fetch_add(1); i < runs_.size(); i = next.fetch_add(1)) {
      results[i] = EvaluateRunSafely(*worker, config, runs_[i]);
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t w = 1; w < workers_.size(); ++w) {
    try {
      threads.emplace_back(work, workers_[w].get());
    } catch (const std::system_error&) {
      break;  // fewer threads: same results, only slower
    }
  }
  work(workers_[0].get());  // this thread is worker 0
  for (std::thread& t : threads) t.join();
  return results;
}

}  // namespace phri::tuning
