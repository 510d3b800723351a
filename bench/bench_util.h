// Shared helpers for the benchmarks: peak resident memory of each benchmark as a counter, and
// the Wall3 log from the data folder.
#pragma once

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>

#include "common/data_dir.h"
#include "phri/io/dataset_loader.h"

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

/// The Wall3 log's load options (its variables mapped to phri's signals).
inline DatasetLoadOptions Wall3LoadOptions() {
  DatasetLoadOptions load;
  load.mapping = DatasetLoadOptions::ParseMap(std::string(test::kWall3Map));
  return load;
}

/// The path of a file of the data folder (e.g. test::kWall3Log), or nothing when the folder
/// lacks it (`state` then skips, saying where the file comes from).
inline std::optional<std::string> DataFileOrSkip(benchmark::State& state,
                                                 std::string_view relative) {
  const std::string path = test::DataFile(relative).string();
  if (std::filesystem::exists(path)) return path;
  state.SkipWithError(test::MissingDataMessage(relative).c_str());
  return std::nullopt;
}

}  // namespace phri::bench
