// Shared helpers for the benchmarks: peak resident memory of each benchmark as a counter.
#pragma once

#include <benchmark/benchmark.h>

#include <fstream>
#include <string>

namespace phri::bench {

/// Resets the kernel's peak-RSS mark of this process (Linux: /proc/self/clear_refs, "5"), so the
/// next PeakRssMiB() is the peak since this call, not since the first benchmark of the run.
inline void ResetPeakMemory() { std::ofstream("/proc/self/clear_refs") << "5"; }

/// Peak resident set size since the last ResetPeakMemory() (or process start) [MiB], VmHWM.
inline double PeakRssMiB() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  }
  return 0.0;
}

/// Call after the timed loop of a benchmark that called ResetPeakMemory() before its set-up.
inline void ReportPeakMemory(benchmark::State& state) {
  state.counters["peak_rss_MiB"] = benchmark::Counter(PeakRssMiB());
}

}  // namespace phri::bench
