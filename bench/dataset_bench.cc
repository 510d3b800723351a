// Loading logs with LoadDataset (the format's reader, then the checks every format shares): the
// Wall3 MAT log, a robot bag (MCAP) and synthetic 100 Hz CSV logs of 10 min and 1 h written by
// the generator of `phri generate`.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <optional>
#include <string>

#include "bench_util.h"
#include "common/data_dir.h"
#include "phri/io/csv_writer.h"
#include "phri/io/dataset_loader.h"
#include "phri/synthetic/robot_log_generator.h"

namespace phri::bench {
namespace {

void LoadFile(benchmark::State& state, const std::string& path, const DatasetLoadOptions& load) {
  size_t rows = 0;
  for (auto _ : state) {
    const Dataset dataset = LoadDataset(path, load);
    rows = dataset.size();
    benchmark::DoNotOptimize(dataset.t.data());
  }
  state.counters["rows"] = static_cast<double>(rows);
  bench::ReportPeakMemory(state);
}

void BM_LoadWall3Mat(benchmark::State& state) {
  bench::ResetPeakMemory();
  const std::optional<std::string> wall3 = bench::DataFileOrSkip(state, test::kWall3Log);
  if (!wall3) return;
  LoadFile(state, *wall3, bench::Wall3LoadOptions());
}
BENCHMARK(BM_LoadWall3Mat)->Unit(benchmark::kMillisecond);

void BM_LoadBagMcap(benchmark::State& state) {
  bench::ResetPeakMemory();
  constexpr std::string_view kBag = "datasets/rosbag2/robot/robot_mcap";
  const std::optional<std::string> bag = bench::DataFileOrSkip(state, kBag);
  if (!bag) return;
  LoadFile(state, *bag, DatasetLoadOptions{});
}
BENCHMARK(BM_LoadBagMcap)->Unit(benchmark::kMillisecond);

// A synthetic robot log of state.range(0) seconds at 100 Hz, written once as CSV.
void BM_LoadCsv100Hz(benchmark::State& state) {
  RobotLogOptions log;
  log.excitation.rate_hz = 100.0;
  log.excitation.duration_s = static_cast<double>(state.range(0));
  log.noise_u = 0.005;
  log.noise_omega = 0.01;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("phri_bench_" + std::to_string(state.range(0)) + "s.csv"))
                               .string();
  WriteDatasetCsv(path, GenerateRobotLog(log));
  bench::ResetPeakMemory();
  LoadFile(state, path, DatasetLoadOptions{});
  std::filesystem::remove(path);
}
BENCHMARK(BM_LoadCsv100Hz)->ArgName("seconds")->Arg(600)->Arg(3600)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace phri::bench
