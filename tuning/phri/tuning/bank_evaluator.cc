#include "phri/tuning/bank_evaluator.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <new>
#include <stdexcept>
#include <thread>

#include "phri/tuning/distributed.h"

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
  // This process's threads, or those of every MPI rank (distributed.h); in run order either way.
  return CurrentRunExecutor().Execute(
      runs_.size(), static_cast<int>(workers_.size()), [&](std::size_t i, int worker) {
        return EvaluateRunSafely(*workers_[worker], config, runs_[i]);
      });
}

}  // namespace phri::tuning
