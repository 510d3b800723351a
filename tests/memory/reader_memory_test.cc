// Every log and configuration reader has a stated memory bound: while it reads a file of n
// bytes, the heap it holds at any moment (every malloc, libmatio's and yaml-cpp's included)
// grows by at most base + per_byte × n. The bounds are those of docs/reliability.md; each
// reader is fed its worst known inputs (the bad-input corpus, every regression input, the
// committed fuzz seeds, the shipped files, and large inputs built to cost the most per byte).
//
// The heap is measured by replacing malloc and its family in this executable (glibc's own
// allocator underneath, through its __libc_* entry points), so a request is counted whether or
// not its pages are ever touched: the 3 GB asked for by a 472-byte MAT file counts in full.
// This executable is not built with the sanitizers, whose allocator replaces malloc itself.
#include <gtest/gtest.h>
#include <malloc.h>
#include <matio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "common/temp_files.h"
#include "common/test_data.h"
#include "phri/config/config_io.h"
#include "phri/io/dataset_loader.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"
#include "phri/tuning/checkpoint.h"
#include "phri/tuning/session.h"

// --- malloc replacement -------------------------------------------------------------------

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* pointer);
}

namespace {

std::atomic<std::size_t> g_live{0};
std::atomic<std::size_t> g_peak{0};

void Track(void* pointer) {
  if (pointer == nullptr) return;
  const std::size_t live =
      g_live.fetch_add(malloc_usable_size(pointer)) + malloc_usable_size(pointer);
  std::size_t peak = g_peak.load();
  while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {
  }
}

void Untrack(void* pointer) {
  if (pointer != nullptr) g_live.fetch_sub(malloc_usable_size(pointer));
}

}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  void* pointer = __libc_malloc(size);
  Track(pointer);
  return pointer;
}
void* calloc(std::size_t count, std::size_t size) {
  void* pointer = __libc_calloc(count, size);
  Track(pointer);
  return pointer;
}
void* realloc(void* pointer, std::size_t size) {
  Untrack(pointer);
  void* moved = __libc_realloc(pointer, size);
  if (moved == nullptr && size != 0) {
    Track(pointer);  // realloc failed: the old block is still held
    return nullptr;
  }
  Track(moved);
  return moved;
}
void free(void* pointer) {
  Untrack(pointer);
  __libc_free(pointer);
}
void* memalign(std::size_t alignment, std::size_t size) {
  void* pointer = __libc_memalign(alignment, size);
  Track(pointer);
  return pointer;
}
void* aligned_alloc(std::size_t alignment, std::size_t size) { return memalign(alignment, size); }
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  void* pointer = memalign(alignment, size);
  if (pointer == nullptr) return 12;  // ENOMEM
  *out = pointer;
  return 0;
}
void* valloc(std::size_t size) { return memalign(4096, size); }
}

namespace phri {
namespace {

using TempDir = test::ScopedTempDir;

namespace fs = std::filesystem;

const fs::path kSource = PHRI_SOURCE_DIR;

/// The most heap a reader may take above what was held before: base + per_byte × file size.
struct MemoryBound {
  double base_bytes;
  double per_byte;
  double For(std::uintmax_t size) const { return base_bytes + per_byte * double(size); }
};

/// Runs `read` (errors are fine: a refusal is a clean outcome) and returns the most heap held
/// above the level before it.
std::size_t PeakHeapOf(const std::function<void()>& read) {
  const std::size_t before = g_live.load();
  g_peak.store(before);
  try {
    read();
  } catch (const std::exception&) {
  }
  return g_peak.load() - before;
}

std::vector<fs::path> Files(const fs::path& dir, const std::string& prefix = "",
                            const std::string& extension = "") {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || name.rfind(prefix, 0) != 0) continue;
    if (!extension.empty() && entry.path().extension() != extension) continue;
    out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

void Append(std::vector<fs::path>* to, const std::vector<fs::path>& more) {
  to->insert(to->end(), more.begin(), more.end());
}

struct ReaderCase {
  const char* reader;
  MemoryBound bound;
  std::function<void(const std::string&)> read;
  std::vector<fs::path> inputs;
};

// Feeds every input to the reader and checks the bound; prints the worst ratio seen.
void ExpectWithinBound(const ReaderCase& c) {
  ASSERT_FALSE(c.inputs.empty()) << c.reader << ": no inputs";
  double worst_share = 0.0;
  std::string worst;
  for (const fs::path& input : c.inputs) {
    const std::uintmax_t size = fs::file_size(input);
    const std::size_t peak = PeakHeapOf([&] { c.read(input.string()); });
    EXPECT_LE(double(peak), c.bound.For(size))
        << c.reader << " held " << peak << " bytes of heap reading " << input << " (" << size
        << " bytes); the bound is " << c.bound.base_bytes << " + " << c.bound.per_byte
        << " per byte";
    const double share = double(peak) / c.bound.For(size);
    if (share > worst_share) {
      worst_share = share;
      worst = input.filename().string() + " (" + std::to_string(size) + " bytes, " +
              std::to_string(peak) + " bytes of heap)";
    }
  }
  std::printf("%-22s %3zu inputs, worst %5.1f %% of its bound: %s\n", c.reader, c.inputs.size(),
              100.0 * worst_share, worst.c_str());
}

std::string Repeat(const std::string& piece, int times) {
  std::string out;
  out.reserve(piece.size() * static_cast<std::size_t>(times));
  for (int i = 0; i < times; ++i) out += piece;
  return out;
}

// Large inputs built to cost the most heap per byte of each format.
struct Synthetic {
  TempDir dir;
  fs::path csv_long, csv_wide, yaml_flow, yaml_block, json_array, scenario_many, mat_zeros,
      mat_plain;

  Synthetic() {
    std::ostringstream rows;
    rows << "t,u_ref,omega_ref,u,omega\n";
    for (int i = 0; i < 100000; ++i) rows << i << ",0,0,0,0\n";  // short rows: most cells/byte
    csv_long = dir.Write("long.csv", rows.str());
    std::string header = "t", row = "0";
    for (int i = 0; i < 4000; ++i) {
      header += ",c" + std::to_string(i);
      row += ",0";
    }
    csv_wide = dir.Write("wide.csv", header + "\n" + Repeat(row + "\n", 20));
    // One-character items: yaml-cpp builds a node per item.
    yaml_flow = dir.Write("flow.yaml", "phri_controller:\n  ros__parameters:\n    x: [" +
                                           Repeat("0,", 100000) + "0]\n");
    yaml_block = dir.Write("block.yaml",
                           "phri_controller:\n  ros__parameters:\n" + Repeat("    - 0\n", 50000));
    json_array = dir.Write("array.json", "{\"phri_controller\": {\"ros__parameters\": {\"x\": [" +
                                             Repeat("0,", 100000) + "0]}}}");
    // Every signal a robot log needs, 10^6 zeros each: deflate's best case (about 1000:1), read
    // in full before the time check refuses it. And the same uncompressed.
    mat_zeros = dir.Write("zeros.mat", "");
    mat_plain = dir.Write("plain.mat", "");
    for (const auto& [path, compression] :
         {std::pair{mat_zeros, MAT_COMPRESSION_ZLIB}, std::pair{mat_plain, MAT_COMPRESSION_NONE}}) {
      mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
      std::vector<double> zeros(1000000, 0.0);
      std::size_t dims[2] = {zeros.size(), 1};
      for (const char* name : {"t", "u_ref", "omega_ref", "u", "omega"}) {
        matvar_t* var = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, zeros.data(),
                                      MAT_F_DONT_COPY_DATA);
        Mat_VarWrite(mat, var, compression);
        Mat_VarFree(var);
      }
      Mat_Close(mat);
    }
    std::string boxes;
    for (int i = 0; i < 5000; ++i) {
      boxes += "    - {center: [" + std::to_string(i) + ", 1], size: [0.1, 0.1]}\n";
    }
    scenario_many = dir.Write("many.yaml",
                              "name: many\nduration: 10.0\nstart: {x: 0.0, y: 0.0, heading_deg: "
                              "0.0}\ngoal: {x: 3.0, y: 0.0, radius: 0.4}\nroute: [[3.0, 0.0]]\n"
                              "map:\n  boxes:\n" +
                                  boxes);
  }
};

const Synthetic& Inputs() {
  static const Synthetic synthetic;  // removed at exit
  return synthetic;
}

const fs::path kBad = kSource / "tests" / "data" / "bad";
const fs::path kRegression = kSource / "tests" / "data" / "regression";
const fs::path kSeeds = kSource / "fuzz" / "seeds";

void ReadDatasetAllKinds(const std::string& path) {
  for (const LogKind kind : {LogKind::kAny, LogKind::kRobot, LogKind::kInteraction}) {
    DatasetLoadOptions options;
    options.kind = kind;
    try {
      LoadDataset(path, options);
    } catch (const std::exception&) {
    }
  }
}

TEST(ReaderMemory, CsvDatasetWithinBound) {
  ReaderCase c{"CSV dataset", {1 << 20, 32.0}, ReadDatasetAllKinds, {}};
  Append(&c.inputs, Files(kSeeds / "dataset_csv"));
  Append(&c.inputs, Files(kBad / "dataset", "", ".csv"));
  Append(&c.inputs, Files(kBad / "dataset", "", ".bin"));
  Append(&c.inputs, Files(kRegression, "dataset_csv_"));
  Append(&c.inputs, Files(kSource / "datasets" / "p3at_synthetic", "", ".csv"));
  c.inputs.push_back(Inputs().csv_long);
  c.inputs.push_back(Inputs().csv_wide);
  ExpectWithinBound(c);
}

TEST(ReaderMemory, MatDatasetWithinBound) {
  ReaderCase c{"MAT dataset", {1 << 20, 4.0}, ReadDatasetAllKinds, {}};
  Append(&c.inputs, Files(kSeeds / "dataset_mat"));
  Append(&c.inputs, Files(kBad / "dataset", "", ".mat"));
  Append(&c.inputs, Files(kRegression, "dataset_mat_"));
  c.inputs.push_back(Inputs().mat_plain);
  ExpectWithinBound(c);

  // Compressed data: the same per inflated byte, and a byte inflates to at most 1032.
  ReaderCase compressed{"MAT dataset, zlib", {1 << 20, 4.0 * 1032}, ReadDatasetAllKinds, {}};
  compressed.inputs.push_back(Inputs().mat_zeros);
  Append(&compressed.inputs, Files(kSeeds / "dataset_mat", "", ".mat"));
  ExpectWithinBound(compressed);
}

// The MAT files of the data folder beside the checkout (tests/common/test_data.h): the real
// Wall3 log and the 472-byte file on which libmatio once asked for 3 GB.
TEST(ReaderMemory, MatDatasetsOfTheDataFolderWithinBound) {
  PHRI_DATA_FILE_OR_SKIP(wall3, test::kWall3Log);
  PHRI_DATA_FILE_OR_SKIP(oom, test::kMatOom3GB);
  ReaderCase c{"MAT dataset, data folder", {1 << 20, 4.0}, ReadDatasetAllKinds, {}};
  Append(&c.inputs, Files(oom.parent_path(), "", ".mat"));
  Append(&c.inputs, Files(wall3.parent_path(), "", ".mat"));
  ExpectWithinBound(c);
}

TEST(ReaderMemory, ControllerConfigWithinBound) {
  ReaderCase c{"controller config",
               {1 << 20, 400.0},
               [](const std::string& path) { LoadConfigFile(path); },
               {}};
  Append(&c.inputs, Files(kSeeds / "config_yaml"));
  Append(&c.inputs, Files(kSeeds / "config_json"));
  Append(&c.inputs, Files(kBad / "config"));
  Append(&c.inputs, Files(kRegression, "config_"));
  c.inputs.push_back(Inputs().yaml_flow);
  c.inputs.push_back(Inputs().yaml_block);
  c.inputs.push_back(Inputs().json_array);
  ExpectWithinBound(c);
}

TEST(ReaderMemory, ScenarioAndOperatorWithinBound) {
  ReaderCase scenario{
      "scenario", {1 << 20, 400.0}, [](const std::string& path) { LoadScenario(path); }, {}};
  Append(&scenario.inputs, Files(kSource / "share" / "scenarios"));
  Append(&scenario.inputs, Files(kBad / "scenario"));
  Append(&scenario.inputs, Files(kRegression, "scenario_"));
  scenario.inputs.push_back(Inputs().scenario_many);
  scenario.inputs.push_back(Inputs().yaml_flow);
  ExpectWithinBound(scenario);

  ReaderCase person{"operator profile",
                    {1 << 20, 400.0},
                    [](const std::string& path) { LoadOperatorProfile(path); },
                    {}};
  Append(&person.inputs, Files(kSource / "share" / "operators"));
  Append(&person.inputs, Files(kBad / "operator"));
  Append(&person.inputs, Files(kRegression, "scenario_"));
  person.inputs.push_back(Inputs().yaml_flow);
  ExpectWithinBound(person);
}

TEST(ReaderMemory, TuningSpecWithinBound) {
  ReaderCase c{"tuning spec",
               {1 << 20, 400.0},
               [](const std::string& path) { tuning::LoadTuningSpec("", path); },
               {}};
  Append(&c.inputs, Files(kSource / "share" / "tuning"));
  Append(&c.inputs, Files(kSource / "share" / "tuning" / "profiles"));
  Append(&c.inputs, Files(kBad / "tuning"));
  c.inputs.push_back(Inputs().yaml_flow);
  c.inputs.push_back(Inputs().yaml_block);
  ExpectWithinBound(c);
}

// A tuning checkpoint (--resume) is JSON read with nlohmann-json.
TEST(ReaderMemory, TuningCheckpointWithinBound) {
  ReaderCase c{"tuning checkpoint",
               {1 << 20, 64.0},
               [](const std::string& path) { tuning::LoadCheckpoint(path); },
               {}};
  Append(&c.inputs, Files(kSeeds / "config_json"));
  Append(&c.inputs, Files(kBad / "config", "", ".json"));
  Append(&c.inputs, Files(kRegression, "config_json_"));
  c.inputs.push_back(Inputs().json_array);
  ExpectWithinBound(c);
}

// The measurement itself: a known allocation is seen in full, untouched or not.
TEST(ReaderMemory, MeasuresEveryRequestedByte) {
  const std::size_t peak = PeakHeapOf([] {
    void* volatile block = std::malloc(std::size_t{1} << 30);  // never touched
    std::free(block);
  });
  EXPECT_GE(peak, std::size_t{1} << 30);
  EXPECT_LT(peak, (std::size_t{1} << 30) + (1 << 20));
}

}  // namespace
}  // namespace phri
