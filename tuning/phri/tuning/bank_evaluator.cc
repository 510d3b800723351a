#include "phri/tuning/bank_evaluator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <exception>
#include <iterator>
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

std::string DescribeRun(const RunSpec& run) {
  return "run " + std::to_string(run.index) + " (" +
         (run.label.empty() ? std::string("unlabelled") : run.label) + ", seed " +
         std::to_string(run.seed) + ")";
}

InjectedFault& FaultToInject() {
  static InjectedFault fault;
  return fault;
}

std::atomic<long> g_evaluations{0};
std::atomic<bool> g_fault_injected{false};

}  // namespace

void SetInjectedFault(const InjectedFault& fault) { FaultToInject() = fault; }

InjectedFault ParseInjectedFault(const std::string& text) {
  InjectedFault f;
  const char* begin = text.c_str();
  char* end = nullptr;
  const long rank = std::strtol(begin, &end, 10);
  if (end == begin || *end != ':') return f;
  const char* second = end + 1;
  f.evaluation = std::strtol(second, &end, 10);
  if (end == second || *end != '\0' || f.evaluation < 1) return InjectedFault{};
  f.rank = static_cast<int>(rank);
  return f;
}

RunMetrics EvaluateRunSafely(RunEvaluator& evaluator, const ControllerConfig& config,
                             const RunSpec& run) {
  try {
    RunMetrics m = evaluator.Evaluate(config, run);
    if (m.ok && !MetricsFinite(m)) return FailedRun(run, "non-finite metrics");
    return m;
  } catch (const RunFault& e) {
    throw RunFault(DescribeRun(run) + ": " + e.what());
  } catch (const std::bad_alloc&) {
    // Memory is the node's, not the candidate's: a penalty would make the result depend on
    // where the run ran.
    throw RunFault(DescribeRun(run) + ": out of memory (std::bad_alloc)");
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
  const ControllerConfig* one[] = {&config};
  return std::move(Evaluate(one)[0]);
}

std::vector<std::vector<RunMetrics>> BankEvaluator::EvaluateMany(
    const std::vector<ControllerConfig>& configs) {
  std::vector<const ControllerConfig*> pointers;
  for (const ControllerConfig& c : configs) pointers.push_back(&c);
  return Evaluate(pointers);
}

std::vector<std::vector<RunMetrics>> BankEvaluator::Evaluate(
    std::span<const ControllerConfig* const> configs) {
  RunExecutor& executor = CurrentRunExecutor();
  const long evaluation = ++g_evaluations;
  const InjectedFault& inject = FaultToInject();
  const bool may_inject = inject.rank == executor.rank() && evaluation >= inject.evaluation;
  const std::size_t n = runs_.size();
  // This process's threads, or those of every MPI rank (distributed.h); in run order either way:
  // run i of the batch is run i % n of candidate i / n.
  std::vector<RunMetrics> all = executor.Execute(
      n * configs.size(), static_cast<int>(workers_.size()), [&](std::size_t i, int worker) {
        const RunSpec& run = runs_[i % n];
        if (may_inject && !g_fault_injected.exchange(true)) {
          throw RunFault(DescribeRun(run) + ": injected fault (PHRI_INJECT_FAULT)");
        }
        return EvaluateRunSafely(*workers_[worker], *configs[i / n], run);
      });
  std::vector<std::vector<RunMetrics>> out(configs.size());
  for (std::size_t k = 0; k < configs.size(); ++k) {
    out[k].assign(std::make_move_iterator(all.begin() + static_cast<std::ptrdiff_t>(k * n)),
                  std::make_move_iterator(all.begin() + static_cast<std::ptrdiff_t>((k + 1) * n)));
  }
  return out;
}

}  // namespace phri::tuning
