// Shared helpers for the benchmarks: peak resident memory as a counter.
#pragma once

#include <sys/resource.h>

#include <benchmark/benchmark.h>

namespace phri::bench {

/// Peak resident set size of the process so far [MiB] (getrusage ru_maxrss).
inline double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

inline void ReportPeakMemory(benchmark::State& state) {
  state.counters["peak_rss_MiB"] = benchmark::Counter(PeakRssMiB());
}

}  // namespace phri::bench
