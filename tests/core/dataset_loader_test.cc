#include "phri/io/dataset_loader.h"

#include <gtest/gtest.h>
#include <matio.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/temp_files.h"
#include "common/test_data.h"
#include "phri/io/csv_writer.h"
#include "phri/io/mat_layout.h"

namespace phri {
namespace {

using TempDir = test::ScopedTempDir;

namespace fs = std::filesystem;

const fs::path kBadDir = fs::path(PHRI_SOURCE_DIR) / "tests/data/bad/dataset";

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// What a load throws; fails the test if it does not throw.
template <typename Exception = std::runtime_error>
std::string LoadError(const std::string& path, const DatasetLoadOptions& options = {}) {
  try {
    LoadDataset(path, options);
  } catch (const Exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "loading " << path << " did not throw";
  return "";
}

// One MAT variable to write with matio: column-major data, rows x cols.
struct MatVar {
  std::string name;
  size_t rows = 1;
  size_t cols = 1;
  std::vector<double> data;
  matio_classes class_type = MAT_C_DOUBLE;
  bool complex = false;
  std::string text;  // non-empty: a char variable instead
};

MatVar Matrix(const std::string& name, size_t rows, size_t cols, std::vector<double> data) {
  MatVar v;
  v.name = name;
  v.rows = rows;
  v.cols = cols;
  v.data = std::move(data);
  return v;
}

MatVar Row(const std::string& name, std::vector<double> values) {
  const size_t n = values.size();
  return Matrix(name, 1, n, std::move(values));
}

template <typename T>
matvar_t* CreateTyped(const MatVar& v, matio_classes c, matio_types t, std::vector<T>* storage) {
  storage->assign(v.data.begin(), v.data.end());
  size_t dims[2] = {v.rows, v.cols};
  return Mat_VarCreate(v.name.c_str(), c, t, 2, dims, storage->data(), 0);
}

void WriteMat(const std::string& path, const std::vector<MatVar>& vars,
              mat_ft version = MAT_FT_MAT5) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, version);
  ASSERT_NE(mat, nullptr) << path;
  for (const auto& v : vars) {
    size_t dims[2] = {v.rows, v.cols};
    matvar_t* var = nullptr;
    std::vector<double> doubles;
    std::vector<float> floats;
    std::vector<mat_int16_t> int16s;
    std::vector<mat_uint8_t> uint8s;
    std::vector<double> imag;
    mat_complex_split_t split{};
    if (!v.text.empty()) {
      size_t text_dims[2] = {1, v.text.size()};
      var = Mat_VarCreate(v.name.c_str(), MAT_C_CHAR, MAT_T_UINT8, 2, text_dims,
                          const_cast<char*>(v.text.data()), 0);
    } else if (v.complex) {
      doubles = v.data;
      imag.assign(v.data.size(), 1.0);
      split.Re = doubles.data();
      split.Im = imag.data();
      var =
          Mat_VarCreate(v.name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &split, MAT_F_COMPLEX);
    } else if (v.class_type == MAT_C_SINGLE) {
      var = CreateTyped(v, MAT_C_SINGLE, MAT_T_SINGLE, &floats);
    } else if (v.class_type == MAT_C_INT16) {
      var = CreateTyped(v, MAT_C_INT16, MAT_T_INT16, &int16s);
    } else if (v.class_type == MAT_C_UINT8) {
      var = CreateTyped(v, MAT_C_UINT8, MAT_T_UINT8, &uint8s);
    } else {
      var = CreateTyped(v, MAT_C_DOUBLE, MAT_T_DOUBLE, &doubles);
    }
    ASSERT_NE(var, nullptr) << v.name;
    ASSERT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0) << v.name;
    Mat_VarFree(var);
  }
  Mat_Close(mat);
}

std::vector<double> Ramp(size_t n, double start, double step) {
  std::vector<double> v(n);
  for (size_t k = 0; k < n; ++k) v[k] = start + step * static_cast<double>(k);
  return v;
}

// A robot log with awkward doubles (full precision matters), optionally a padded last command.
Dataset MakeRobotDataset(size_t n, bool padded) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Dataset d;
  d.source = "synthetic";
  double t = 0.0;
  for (size_t k = 0; k < n; ++k) {
    d.t.push_back(t);
    t += 0.1 + 0.01 * uniform(rng) / 3.0;  // non-uniform, non-representable steps
  }
  for (const char* name : {"u_ref", "omega_ref", "u", "omega", "psi"}) {
    auto& v = d.signals[name];
    for (size_t k = 0; k < n; ++k) v.push_back(uniform(rng) * std::numbers::pi / 7.0);
  }
  d.signals["motor_current"] = Ramp(n, 1.0 / 3.0, 1e-7);
  if (padded) {
    d.num_commands = n - 1;
    for (const char* name : {"u_ref", "omega_ref"}) d.signals[name][n - 1] = d.signals[name][n - 2];
  }
  return d;
}

void ExpectSameData(const Dataset& a, const Dataset& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a.t[k], b.t[k]) << "t row " << k;
  ASSERT_EQ(a.signals.size(), b.signals.size());
  for (const auto& [name, values] : a.signals) {
    ASSERT_TRUE(b.Has(name)) << name;
    const auto& other = b.Get(name);
    for (size_t k = 0; k < values.size(); ++k) ASSERT_EQ(values[k], other[k]) << name << " " << k;
  }
  EXPECT_EQ(a.CommandCount(), b.CommandCount());
}

// ---------------------------------------------------------------------------------------------
// CSV

TEST(DatasetCsv, RoundTripIsExact) {
  TempDir dir("roundtrip");
  for (bool padded : {false, true}) {
    const Dataset original = MakeRobotDataset(57, padded);
    ASSERT_TRUE(original.IsValid());
    const std::string path = dir / (padded ? "padded.csv" : "plain.csv");
    WriteDatasetCsv(path, original);
    const Dataset loaded = LoadDataset(path);
    ExpectSameData(original, loaded);
    EXPECT_EQ(loaded.LastCommandPadded(), padded);
    EXPECT_EQ(loaded.source, path);
    // Writing what was read gives the same bytes.
    const std::string again = dir / "again.csv";
    WriteDatasetCsv(again, loaded);
    ExpectSameData(original, LoadDataset(again));
  }
}

TEST(DatasetCsv, WriterRefusesInvalidDataset) {
  TempDir dir("write_invalid");
  Dataset d = MakeRobotDataset(5, false);
  d.signals["u"].pop_back();
  EXPECT_THROW(WriteDatasetCsv(dir / "x.csv", d), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "x.csv"));
}

TEST(DatasetCsv, SpacesCommentsCrlfAndQuotedHeaderAccepted) {
  TempDir dir("lenient");
  const std::string path = dir / "log.csv";
  WriteText(path,
            "\xEF\xBB\xBF# exported by the robot\r\n"
            "# second comment\r\n"
            " t , \"u_ref\" ,omega_ref, u , omega\r\n"
            " 0 , 0.1 , -0.2 , 0 , 0 \r\n"
            "# a comment between rows\r\n"
            "0.1,+0.1,-0.2,1e-2,-5E-3\r\n"
            "0.2,0.1,-0.2,0.02,-0.01\r\n"
            "\r\n");
  const Dataset d = LoadDataset(path);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d.t[2], 0.2);
  EXPECT_EQ(d.Get("u_ref")[1], 0.1);
  EXPECT_EQ(d.Get("u")[1], 0.01);
  EXPECT_EQ(d.Get("omega")[1], -0.005);
  EXPECT_EQ(d.CommandCount(), 3u);
}

TEST(DatasetCsv, NonUniformTimesKeptAsTheyAre) {
  TempDir dir("nonuniform");
  const std::string path = dir / "log.csv";
  WriteText(path,
            "t,u_ref,omega_ref,u,omega\n"
            "0,0.1,0,0,0\n"
            "0.1,0.1,0,0.01,0\n"
            "0.35,0.1,0,0.02,0\n"
            "0.36,0.1,0,0.03,0\n"
            "1.5,0.1,0,0.04,0\n");
  const Dataset d = LoadDataset(path);
  EXPECT_EQ(d.t, (std::vector<double>{0, 0.1, 0.35, 0.36, 1.5}));
}

TEST(DatasetCsv, MappingRenamesColumnsAndSampleTimeMakesTime) {
  TempDir dir("mapping");
  const std::string path = dir / "log.csv";
  WriteText(path,
            "cmd_v,cmd_w,odom_v,odom_w,comment\n"
            "0.1,0,0,0,start\n"
            "0.1,0.5,0.05,0.1,moving\n"
            "0.1,0.5,0.08,0.3,moving\n");
  DatasetLoadOptions options;
  options.mapping =
      DatasetLoadOptions::ParseMap("u_ref=cmd_v,omega_ref=cmd_w,u=odom_v,omega=odom_w");
  options.sample_time = 0.05;
  const Dataset d = LoadDataset(path, options);
  EXPECT_EQ(d.t, (std::vector<double>{0, 0.05, 0.1}));
  EXPECT_EQ(d.Get("omega"), (std::vector<double>{0, 0.1, 0.3}));
  EXPECT_FALSE(d.Has("cmd_v"));
  EXPECT_FALSE(d.Has("comment"));  // a text column nobody asked for is dropped, with a note
  ASSERT_FALSE(d.notes.empty());
  bool noted = false;
  for (const auto& note : d.notes) noted |= note.find("'comment' ignored") != std::string::npos;
  EXPECT_TRUE(noted);

  // A mapped column that does not exist is named, with the columns found.
  options.mapping["u"] = "odom_u";
  const std::string error = LoadError(path, options);
  EXPECT_NE(error.find("log.csv"), std::string::npos) << error;
  EXPECT_NE(error.find("no column 'odom_u'"), std::string::npos) << error;
  EXPECT_NE(error.find("cmd_v, cmd_w, odom_v"), std::string::npos) << error;

  // A time column named differently.
  const std::string timed = dir / "timed.csv";
  WriteText(timed, "time_s,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.2,0,0,0,0\n");
  DatasetLoadOptions by_name;
  by_name.time_variable = "time_s";
  EXPECT_EQ(LoadDataset(timed, by_name).t, (std::vector<double>{0, 0.2}));
  DatasetLoadOptions by_map;
  by_map.mapping["t"] = "time_s";
  EXPECT_EQ(LoadDataset(timed, by_map).t, (std::vector<double>{0, 0.2}));
}

TEST(DatasetCsv, InteractionLogNeedsForceAndBarAngleAndDerivesFh) {
  TempDir dir("interaction");
  const std::string path = dir / "push.csv";
  WriteText(path,
            "t,u_ref,omega_ref,u,omega,f_push,f_pull,bar_angle\n"
            "0,0,0,0,0,5,1,0.1\n"
            "0.1,0,0,0,0,7,2,-0.1\n");
  DatasetLoadOptions options;
  options.kind = LogKind::kInteraction;
  const Dataset d = LoadDataset(path, options);
  EXPECT_EQ(d.Get("f_h"), (std::vector<double>{4, 5}));  // f_H = f_push − f_pull

  const std::string robot_only = dir / "robot.csv";
  WriteText(robot_only, "t,u_ref,omega_ref,u,omega,f_push\n0,0,0,0,0,1\n0.1,0,0,0,0,1\n");
  const std::string error = LoadError(robot_only, options);
  EXPECT_NE(error.find("robot.csv"), std::string::npos) << error;
  EXPECT_NE(error.find("f_h (or both f_push and f_pull), bar_angle"), std::string::npos) << error;
  EXPECT_NO_THROW(LoadDataset(robot_only));  // a robot log needs neither
}

// Every file under tests/data/bad/dataset has one problem; the message must name the file and
// say what and (for CSV) where.
TEST(DatasetBadInput, EveryBadFileIsRefusedWithAPreciseMessage) {
  const std::map<std::string, std::string> expected = {
      {"missing_column.csv",
       "missing required column omega (columns found: t, u_ref, omega_ref, u)"},
      {"duplicate_column.csv", "dataset/duplicate_column.csv:2: column 'u' appears twice"},
      {"empty_cell.csv", "dataset/empty_cell.csv:4: column 'u': empty cell"},
      {"nan_cell.csv", "nan_cell.csv:4: column 'omega': 'NaN' is not a finite number"},
      {"inf_cell.csv", "inf_cell.csv:5: column 'u': '-inf' is not a finite number"},
      {"text_cell.csv", "text_cell.csv:5: column 'u_ref': 'abc' is not a number"},
      {"out_of_range.csv", "out_of_range.csv:4: column 'u_ref': '1e999' is out of the range"},
      {"wrong_cell_count.csv", "wrong_cell_count.csv:4: 4 cells, expected 5"},
      {"extra_cell.csv", "extra_cell.csv:6: 6 cells, expected 5"},
      {"time_decreasing.csv", "time_decreasing.csv:5: time 't' = 0.1 is not after 0.2 on line 4"},
      {"time_repeated.csv", "time_repeated.csv:5: time 't' = 0.1 is not after 0.1 on line 4"},
      {"empty.csv", "empty.csv: empty file"},
      {"comments_only.csv", "comments_only.csv: no header row"},
      {"header_only.csv", "header_only.csv: header only, no data rows"},
      {"one_row.csv", "one_row.csv: only one data row"},
      {"omega_deg_per_s.csv",
       "omega_deg_per_s.csv:5: column 'omega': |omega| = 28.6 exceeds 20 "
       "rad/s, physically implausible (looks like deg/s?)"},
      {"speed_cm_per_s.csv", "speed_cm_per_s.csv:4: column 'u_ref': |u_ref| = 20 exceeds 10 m/s"},
      {"force_counts.csv", "force_counts.csv:5: column 'f_h': |f_h| = 25000 exceeds 10000 N"},
      {"bar_angle_degrees.csv", "bar_angle_degrees.csv:4: column 'bar_angle': |bar_angle| = 15"},
      {"semicolon.csv", "semicolon.csv:2: the header is separated by ';'"},
      {"empty_line_inside.csv", "empty_line_inside.csv:5: empty line inside the data"},
      {"empty_column_name.csv", "empty_column_name.csv:2: column 3 has an empty name"},
      {"no_time_column.csv", "no_time_column.csv: no time column 't'"},
      {"garbage.bin", "garbage.bin: neither a CSV nor a MAT file"},
      {"garbage.mat", "garbage.mat: not a readable MAT file"},
      {"header_only.mat", "header_only.mat: not a readable MAT file"},
      {"truncated.mat", "truncated.mat: corrupt or truncated MAT file"},
      {"bag_truncated.mcap", "bag_truncated.mcap: no MCAP magic at the end of the file"},
      {"bag_chunk_crc.mcap",
       "bag_chunk_crc.mcap: Chunk record (opcode 0x06) at offset 39: the decompressed records "
       "have CRC"},
      {"bag_record_length_2e62.mcap",
       "bag_record_length_2e62.mcap: Chunk record (opcode 0x06) at offset 39 claims "
       "4611686018427393145 bytes"},
      {"bag_wrong_type.mcap",
       "of the records in the Chunk at offset 39: topic /odom (nav_msgs/msg/Odometry): CDR data "
       "end inside field"},
      {"bag_unknown_type.mcap",
       "/odom (nav_msgs/msg/OdometryWithExtras, which phri cannot decode)"},
      {"bag_truncated.db3", "bag_truncated.db3: cannot read the topics table"},
  };
  std::set<std::string> seen;
  for (const auto& entry : fs::directory_iterator(kBadDir)) {
    const std::string file = entry.path().filename().string();
    seen.insert(file);
    const auto it = expected.find(file);
    ASSERT_NE(it, expected.end()) << "no expected message for " << file << ": add one here";
    const std::string error = LoadError(entry.path().string());
    EXPECT_NE(error.find(entry.path().string()), std::string::npos)
        << file << ": message does not name the file: " << error;
    EXPECT_NE(error.find(it->second), std::string::npos)
        << file << ": expected \"" << it->second << "\" in: " << error;
  }
  EXPECT_EQ(seen.size(), expected.size()) << "a file listed here is missing from " << kBadDir;
}

TEST(DatasetBadInput, MissingFileAndDirectory) {
  EXPECT_NE(LoadError("/nonexistent/log.csv").find("cannot open /nonexistent/log.csv"),
            std::string::npos);
  EXPECT_NE(LoadError(kBadDir.string()).find("is a directory"), std::string::npos);
}

TEST(DatasetBadInput, PlausibilityCheckCanBeSwitchedOff) {
  DatasetLoadOptions options;
  options.check_plausibility = false;
  const Dataset d = LoadDataset((kBadDir / "omega_deg_per_s.csv").string(), options);
  EXPECT_EQ(d.Get("omega").back(), 28.6);
}

// libmatio trusts the sizes a MAT file claims; the loader checks them against the file first
// (FindMatLayoutProblem). Files matio writes pass; a forged size is refused naming the variable.
void PatchWord(const std::string& path, std::streamoff offset, std::uint32_t little_endian) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp(offset);
  for (int b = 0; b < 4; ++b) file.put(static_cast<char>((little_endian >> (8 * b)) & 0xff));
}

TEST(DatasetMatLayout, RealWall3LogPasses) {
  PHRI_DATA_FILE_OR_SKIP(wall3, test::kWall3Log);
  EXPECT_EQ(FindMatLayoutProblem(wall3.string()), "");
}

TEST(DatasetMatLayout, FilesMatioWritesPassAndForgedSizesAreRefused) {
  TempDir dir("mat_layout");
  const std::vector<MatVar> vars = {Row("t", {0, 0.1, 0.2}), Row("u", {1, 2, 3})};
  for (const mat_ft version : {MAT_FT_MAT4, MAT_FT_MAT5}) {
    const std::string path = dir / (version == MAT_FT_MAT4 ? "v4.mat" : "v5.mat");
    WriteMat(path, vars, version);
    EXPECT_EQ(FindMatLayoutProblem(path), "") << path;
  }

  // v4: the second header (after "t": 20 + 2 name bytes + 3 doubles) claims a 1.7 GB name.
  const std::string v4 = dir / "v4.mat";
  PatchWord(v4, 46 + 16, 1717986918u);
  std::string error = LoadError(v4);
  EXPECT_NE(error.find(v4 + ": corrupt or truncated MAT file: v4 variable #2 at byte 46 (after "
                            "'t'): claims a 1717986918-byte name"),
            std::string::npos)
      << error;

  // v5 (uncompressed): the first matrix's name tag (after the 128-byte header, the element tag,
  // array flags and 2 dimensions) claims 2 GB.
  const std::string v5 = dir / "v5.mat";
  PatchWord(v5, 168, 1);  // miINT8, in the long tag form
  PatchWord(v5, 172, 0x7fffffffu);
  error = LoadError(v5);
  EXPECT_NE(error.find(v5 + ": corrupt or truncated MAT file: variable #1 (header at byte 128): "
                            "its name subelement (2147483647 bytes claimed) does not fit"),
            std::string::npos)
      << error;

  // Dimensions a file cannot hold, whatever its compression.
  const std::size_t small[] = {1, 1000};
  const std::size_t huge[] = {100000, 100000};
  EXPECT_TRUE(MatElementsPlausible(small, 2, 100));
  EXPECT_FALSE(MatElementsPlausible(huge, 2, 1000));
  const std::size_t overflow[] = {SIZE_MAX, SIZE_MAX, 0};
  EXPECT_TRUE(MatElementsPlausible(overflow, 3, 100));  // a zero dimension: empty
  EXPECT_FALSE(MatElementsPlausible(overflow, 2, 100));
}

// A compressed element's claims are bounded by what its compressed bytes can inflate to (zlib's
// ratio is at most about 1032): matio inflates the header and allocates by it before anything
// else can check it. The element is built by hand: a matrix matio wrote, patched, deflated.
void SetWord(std::string* bytes, std::size_t offset, std::uint32_t little_endian) {
  for (int b = 0; b < 4; ++b) (*bytes)[offset + b] = static_cast<char>(little_endian >> (8 * b));
}

// A v5 file whose one variable is `element` (tag and data of a miMATRIX) deflated.
void WriteCompressedMat(const std::string& path, const std::string& header,
                        const std::string& element) {
  uLongf size = compressBound(element.size());
  std::string deflated(size, '\0');
  ASSERT_EQ(compress2(reinterpret_cast<Bytef*>(deflated.data()), &size,
                      reinterpret_cast<const Bytef*>(element.data()), element.size(), 6),
            Z_OK);
  deflated.resize(size);
  std::string tag(8, '\0');
  SetWord(&tag, 0, 15);  // miCOMPRESSED
  SetWord(&tag, 4, static_cast<std::uint32_t>(deflated.size()));
  std::ofstream(path, std::ios::binary) << header << tag << deflated;
}

TEST(DatasetMatLayout, CompressedElementsClaimNoMoreThanTheyCanInflateTo) {
  TempDir dir("mat_compressed");
  const std::string plain = dir / "plain.mat";
  WriteMat(plain, {Row("t", {0, 0.1, 0.2, 0.3})}, MAT_FT_MAT5);
  const std::string bytes = test::ReadFileBytes(plain);
  const std::string header = bytes.substr(0, 128), element = bytes.substr(128);

  const std::string good = dir / "good.mat";
  WriteCompressedMat(good, header, element);
  EXPECT_EQ(FindMatLayoutProblem(good), "");
  DatasetLoadOptions any;
  any.kind = LogKind::kAny;
  EXPECT_EQ(LoadDataset(good, any).t.size(), 4u);

  // The name tag (element byte 40, as in the uncompressed case above) claims 2 GB.
  std::string big_name = element;
  SetWord(&big_name, 40, 1);
  SetWord(&big_name, 44, 0x7fffffffu);
  const std::string named = dir / "name.mat";
  WriteCompressedMat(named, header, big_name);
  std::string problem = FindMatLayoutProblem(named);
  EXPECT_NE(problem.find("variable #1 (compressed element at byte 128"), std::string::npos)
      << problem;
  EXPECT_NE(problem.find("its name subelement (2147483647 bytes claimed) does not fit"),
            std::string::npos)
      << problem;

  // The inflated matrix claims more than its few compressed bytes could ever inflate to.
  std::string big_matrix = element;
  SetWord(&big_matrix, 4, 0x7ffffff0u);
  const std::string claimed = dir / "matrix.mat";
  WriteCompressedMat(claimed, header, big_matrix);
  problem = FindMatLayoutProblem(claimed);
  EXPECT_NE(problem.find("claims 2147483632 bytes inflated, more than its compressed bytes can "
                         "inflate to"),
            std::string::npos)
      << problem;

  // A cell whose one element claims a 2 GB name: containers are checked all the way down.
  // (matio writes no cells here; patch the class of the matrix to mxCELL and nest a copy.)
  std::string cell = element;
  SetWord(&cell, 16, 1);       // array flags: mxCELL_CLASS
  cell = cell.substr(0, 48);   // tag, flags, dims (1x4), name "t" (small form)
  SetWord(&cell, 24 + 12, 1);  // dims 1x1: one cell
  cell += big_name;
  SetWord(&cell, 4, static_cast<std::uint32_t>(cell.size() - 8));
  const std::string nested = dir / "cell.mat";
  WriteCompressedMat(nested, header, cell);
  problem = FindMatLayoutProblem(nested);
  EXPECT_NE(problem.find("(in a cell or struct): its name subelement (2147483647 bytes"),
            std::string::npos)
      << problem;

  // The input that made libmatio ask for 3 GB: a 52-byte element claiming a 3 GB name.
  const std::string regression =
      std::string(PHRI_SOURCE_DIR) + "/tests/data/regression/dataset_mat_compressed_name_3GB.mat";
  problem = FindMatLayoutProblem(regression);
  EXPECT_NE(problem.find("variable #3 (compressed element at byte 285, 52 bytes): its name "
                         "subelement (3067401473 bytes claimed)"),
            std::string::npos)
      << problem;
}

// ---------------------------------------------------------------------------------------------
// Segment

TEST(DatasetSegment, KeepsRowsInsideAndOriginalTime) {
  TempDir dir("segment");
  Dataset d;
  d.t = Ramp(11, 0.0, 1.0);
  d.signals["u_ref"] = Ramp(11, 0.0, 0.01);
  d.signals["omega_ref"] = Ramp(11, 0.0, 0.02);
  d.signals["u"] = Ramp(11, 0.0, 0.03);
  d.signals["omega"] = Ramp(11, 0.0, 0.04);
  const std::string path = dir / "log.csv";
  WriteDatasetCsv(path, d);

  DatasetLoadOptions options;
  options.SetSegment("2:5");
  const Dataset s = LoadDataset(path, options);
  EXPECT_EQ(s.t, (std::vector<double>{2, 3, 4, 5}));  // not re-based
  EXPECT_DOUBLE_EQ(s.Get("u")[0], 0.06);
  EXPECT_EQ(s.CommandCount(), 4u);
  EXPECT_NE(s.source.find("segment 2:5"), std::string::npos) << s.source;

  options.SetSegment("7.5:");
  EXPECT_EQ(LoadDataset(path, options).t, (std::vector<double>{8, 9, 10}));
  options.SetSegment(":1");
  EXPECT_EQ(LoadDataset(path, options).t, (std::vector<double>{0, 1}));

  options.SetSegment("3.2:3.9");
  const std::string error = LoadError(path, options);
  EXPECT_NE(error.find("keeps 0 row(s)"), std::string::npos) << error;
  EXPECT_NE(error.find("t = 0 .. 10 s"), std::string::npos) << error;

  // A padded last command stays padded only if the last row is kept.
  d.num_commands = 10;
  d.signals["u_ref"][10] = d.signals["u_ref"][9];
  d.signals["omega_ref"][10] = d.signals["omega_ref"][9];
  WriteDatasetCsv(path, d);
  options.SetSegment("8:");
  const Dataset tail = LoadDataset(path, options);
  EXPECT_EQ(tail.size(), 3u);
  EXPECT_TRUE(tail.LastCommandPadded());
  options.SetSegment("0:9");
  EXPECT_FALSE(LoadDataset(path, options).LastCommandPadded());
}

// ---------------------------------------------------------------------------------------------
// Option parsing

TEST(DatasetOptions, ParseMap) {
  const auto m = DatasetLoadOptions::ParseMap("u_ref=uref_c, omega_ref = wref_c,u=u,omega=w");
  EXPECT_EQ(m, (std::map<std::string, std::string>{
                   {"u_ref", "uref_c"}, {"omega_ref", "wref_c"}, {"u", "u"}, {"omega", "w"}}));
  EXPECT_EQ(DatasetLoadOptions::ParseMap("u=DatosConv:3").at("u"), "DatosConv:3");
  EXPECT_EQ(DatasetLoadOptions::ParseMap(std::vector<std::string>{"u=a", "omega=b:2"}).size(), 2u);

  auto error_of = [](const std::string& spec) {
    try {
      DatasetLoadOptions::ParseMap(spec);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("u_ref").find("'u_ref' has no '='"), std::string::npos);
  EXPECT_NE(error_of("u=").find("no source after 'u='"), std::string::npos);
  EXPECT_NE(error_of("=u").find("is not a valid signal name"), std::string::npos);
  EXPECT_NE(error_of("u=a,,omega=b").find("empty item"), std::string::npos);
  EXPECT_NE(error_of("u=a,u=b").find("'u' is mapped twice"), std::string::npos);
  EXPECT_NE(error_of("u=M:0").find("columns are 1-based"), std::string::npos);
  EXPECT_NE(error_of("u=M:x").find("not a positive integer"), std::string::npos);
  EXPECT_NE(error_of("u=:3").find("no variable before ':'"), std::string::npos);
  EXPECT_NE(error_of("").find("empty mapping"), std::string::npos);
  EXPECT_THROW(DatasetLoadOptions::ParseMap(std::vector<std::string>{"u=a", "u=b"}),
               std::invalid_argument);
}

TEST(DatasetOptions, ParseSegment) {
  auto s = DatasetLoadOptions::ParseSegment("10:40");
  EXPECT_EQ(s.begin, 10.0);
  EXPECT_EQ(s.end, 40.0);
  s = DatasetLoadOptions::ParseSegment(" 2.5 : ");
  EXPECT_EQ(s.begin, 2.5);
  EXPECT_FALSE(s.end.has_value());
  s = DatasetLoadOptions::ParseSegment(":40");
  EXPECT_FALSE(s.begin.has_value());
  EXPECT_EQ(s.end, 40.0);
  for (const char* bad : {"10-40", "40:10", "10:10", ":", "a:3", "1:2:3", "nan:3", ""}) {
    EXPECT_THROW(DatasetLoadOptions::ParseSegment(bad), std::invalid_argument) << bad;
  }
  try {
    DatasetLoadOptions::ParseSegment("10-40");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected BEGIN:END in seconds"), std::string::npos);
  }
}

TEST(DatasetOptions, IsValid) {
  DatasetLoadOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.sample_time = 0.1;
  options.mapping["ts"] = "ts";
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("one time source"), std::string::npos);
  options = {};
  options.sample_time = -1;
  EXPECT_FALSE(options.IsValid(&error));
  options = {};
  options.mapping = {{"u", "w"}, {"omega", "w"}};
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("both"), std::string::npos);
  options = {};
  options.t_begin = 5;
  options.t_end = 1;
  EXPECT_FALSE(options.IsValid(&error));
  // LoadDataset refuses invalid options before touching the file.
  EXPECT_THROW(LoadDataset("/nonexistent.csv", options), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// MAT

TEST(DatasetMat, RealWall3LogWithMappingAndSampleTime) {
  PHRI_DATA_FILE_OR_SKIP(wall3, test::kWall3Log);
  DatasetLoadOptions options;
  options.mapping = DatasetLoadOptions::ParseMap(std::string(test::kWall3Map));
  const Dataset d = LoadDataset(wall3.string(), options);
  // uref_c, wref_c are 1x501; u, w are 1x502: 502 rows, 501 recorded commands.
  ASSERT_EQ(d.size(), 502u);
  EXPECT_EQ(d.CommandCount(), 501u);
  EXPECT_TRUE(d.LastCommandPadded());
  EXPECT_EQ(d.Get("u_ref").size(), 502u);
  EXPECT_DOUBLE_EQ(d.t[1] - d.t[0], 0.1);  // ts = 0.1
  EXPECT_EQ(d.t[0], 0.0);
  EXPECT_DOUBLE_EQ(d.t.back(), 50.1);
  // Values read independently with scipy.io.loadmat (repr of the float; MATLAB index in the
  // comment). No conversion happens for double variables, so equality is exact.
  EXPECT_EQ(d.Get("u")[3], 0.0007231624913401902);         // u(4)
  EXPECT_EQ(d.Get("u")[501], -0.059299323707818985);       // u(502)
  EXPECT_EQ(d.Get("omega")[0], 0.002592802047729492);      // w(1)
  EXPECT_EQ(d.Get("omega")[1], 0.001498205354437232);      // w(2)
  EXPECT_EQ(d.Get("u_ref")[1], 0.013988569467506552);      // uref_c(2)
  EXPECT_EQ(d.Get("u_ref")[500], -0.0856365338992302);     // uref_c(501)
  EXPECT_EQ(d.Get("u_ref")[501], -0.0856365338992302);     // padding repeats it
  EXPECT_EQ(d.Get("omega_ref")[2], -0.03690651675157657);  // wref_c(3)
  EXPECT_EQ(d.signals.size(), 4u);

  // Segment on the real log, and a CSV round trip of it.
  TempDir dir("wall3");
  WriteDatasetCsv(dir / "wall3.csv", d);
  ExpectSameData(d, LoadDataset(dir / "wall3.csv"));
  options.SetSegment("10:40");
  const Dataset s = LoadDataset(wall3.string(), options);
  EXPECT_EQ(s.size(), 301u);
  EXPECT_DOUBLE_EQ(s.t.front(), 10.0);
  EXPECT_FALSE(s.LastCommandPadded());
}

TEST(DatasetMat, Wall3ErrorsExplainWhatToMap) {
  PHRI_DATA_FILE_OR_SKIP(wall3, test::kWall3Log);
  // No mapping: the canonical u exists, the rest does not; available variables are listed.
  std::string error = LoadError(wall3.string());
  EXPECT_NE(error.find(wall3.string()), std::string::npos) << error;
  EXPECT_NE(error.find("no variable for u_ref, omega_ref, omega"), std::string::npos) << error;
  EXPECT_NE(error.find("uref_c (1x501 double)"), std::string::npos) << error;

  // Mapping but no time: suggests --map ts=ts.
  DatasetLoadOptions options;
  options.mapping = DatasetLoadOptions::ParseMap("u_ref=uref_c,omega_ref=wref_c,u=u,omega=w");
  error = LoadError(wall3.string(), options);
  EXPECT_NE(error.find("no time variable 't'"), std::string::npos) << error;
  EXPECT_NE(error.find("--map ts=ts"), std::string::npos) << error;

  // ts is a scalar, not a time vector.
  options.mapping["t"] = "ts";
  error = LoadError(wall3.string(), options);
  EXPECT_NE(error.find("'ts' is a scalar, not a time vector; if it is the sample time, use "
                       "--map ts=ts"),
            std::string::npos)
      << error;
  options.mapping.erase("t");

  // The sample time must be positive (to = 0, stored as uint8).
  options.mapping["ts"] = "to";
  error = LoadError(wall3.string(), options);
  EXPECT_NE(error.find("variable 'to' (the sample time ts) is 0, expected a positive number"),
            std::string::npos)
      << error;

  // Mismatched lengths name the variables: commands of 501 and 502 samples.
  options.mapping = DatasetLoadOptions::ParseMap("u_ref=uref_c,omega_ref=w,u=u,omega=wref_c,ts=ts");
  error = LoadError(wall3.string(), options);
  EXPECT_NE(error.find("arrays of different lengths"), std::string::npos) << error;
  EXPECT_NE(error.find("u_ref (uref_c): 501"), std::string::npos) << error;
  EXPECT_NE(error.find("omega_ref (w): 502"), std::string::npos) << error;

  // The sample time as a number works too.
  options.mapping = DatasetLoadOptions::ParseMap("u_ref=uref_c,omega_ref=wref_c,u=u,omega=w");
  options.sample_time = 0.1;
  EXPECT_EQ(LoadDataset(wall3.string(), options).size(), 502u);
}

TEST(DatasetMat, TruncatedCopiesOfWall3AreRefused) {
  PHRI_DATA_FILE_OR_SKIP(wall3, test::kWall3Log);
  TempDir dir("wall3_cut");
  std::ifstream in(wall3, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 8000u);
  DatasetLoadOptions options;
  options.mapping = DatasetLoadOptions::ParseMap(std::string(test::kWall3Map));
  for (size_t cut : {size_t{100}, size_t{300}, size_t{5000}, bytes.size() - 10}) {
    const std::string path = dir / ("cut" + std::to_string(cut) + ".mat");
    WriteText(path, bytes.substr(0, cut));
    const std::string error = LoadError(path, options);
    EXPECT_NE(error.find(path), std::string::npos) << error;
    const bool says_so = error.find("truncated") != std::string::npos ||
                         error.find("not a readable MAT file") != std::string::npos;
    EXPECT_TRUE(says_so) << "cut at " << cut << ": " << error;
  }
}

TEST(DatasetMat, MatrixColumnsClassesAndTimeVector) {
  TempDir dir("matrix");
  const std::string path = dir / "datos.mat";
  // DatosConv: 4 rows x 3 columns, column-major: column c holds 10c + row.
  MatVar matrix = Matrix("DatosConv", 4, 3, {10, 11, 12, 13, 20, 21, 22, 23, 30, 31, 32, 33});
  for (double& v : matrix.data) v *= 0.01;
  MatVar t_col = Matrix("time", 4, 1, {0, 0.1, 0.3, 0.35});  // a column vector, non-uniform
  MatVar w16 = Row("w_int16", {1, -2, 3, -4});
  w16.class_type = MAT_C_INT16;
  MatVar ref_single = Row("wref", {0.5, 0.25, 0.125, 0.0625});
  ref_single.class_type = MAT_C_SINGLE;
  MatVar flags = Row("flags", {0, 1, 1, 0});
  flags.class_type = MAT_C_UINT8;
  WriteMat(path, {matrix, t_col, w16, ref_single, flags});

  DatasetLoadOptions options;
  options.mapping = DatasetLoadOptions::ParseMap(
      "t=time,u_ref=DatosConv:1,u=DatosConv:3,omega_ref=wref,omega=w_int16,contact=flags");
  const Dataset d = LoadDataset(path, options);
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(d.t, (std::vector<double>{0, 0.1, 0.3, 0.35}));
  EXPECT_EQ(d.Get("u_ref"), (std::vector<double>{0.1, 0.11, 0.12, 0.13}));
  EXPECT_EQ(d.Get("u"), (std::vector<double>{0.3, 0.31, 0.32, 0.33}));
  EXPECT_EQ(d.Get("omega"), (std::vector<double>{1, -2, 3, -4}));
  EXPECT_EQ(d.Get("omega_ref"), (std::vector<double>{0.5, 0.25, 0.125, 0.0625}));
  EXPECT_EQ(d.Get("contact"), (std::vector<double>{0, 1, 1, 0}));
  EXPECT_EQ(d.CommandCount(), 4u);

  auto error_with = [&](const std::string& key, const std::string& source) {
    DatasetLoadOptions o = options;
    o.mapping[key] = source;
    return LoadError(path, o);
  };
  std::string error = error_with("u", "DatosConv:4");
  EXPECT_NE(error.find("variable 'DatosConv' (for 'u') is 4x3: it has no column 4"),
            std::string::npos)
      << error;
  error = error_with("u", "DatosConv");
  EXPECT_NE(error.find("is a 4x3 matrix; pick a column with --map u=DatosConv:COL"),
            std::string::npos)
      << error;
  error = error_with("omega", "w_int16:2");
  EXPECT_NE(error.find("row vector"), std::string::npos) << error;
  error = error_with("u", "Datos:2");
  EXPECT_NE(error.find("--map u=Datos:2: no variable 'Datos'"), std::string::npos) << error;
  EXPECT_NE(error.find("DatosConv (4x3 double)"), std::string::npos) << error;
}

TEST(DatasetMat, RefusesNonNumericComplexNanLengthsAndBadTime) {
  TempDir dir("mat_bad");
  const std::vector<double> ok = {0, 0.01, 0.02, 0.03};
  auto base = [&] {
    return std::vector<MatVar>{Row("t", {0, 0.1, 0.2, 0.3}), Row("u_ref", ok), Row("omega_ref", ok),
                               Row("u", ok), Row("omega", ok)};
  };
  struct Case {
    std::string file;
    std::function<void(std::vector<MatVar>*)> change;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {"complex.mat", [](auto* v) { (*v)[3].complex = true; }, "variable 'u' is complex"},
      {"text.mat", [](auto* v) { (*v)[4].text = "abc"; }, "variable 'omega' is of class char"},
      {"nan.mat", [](auto* v) { (*v)[3].data[2] = std::nan(""); },
       "variable 'u' (for 'u') element 3 is nan"},
      {"inf.mat", [](auto* v) { (*v)[0].data[1] = INFINITY; },
       "variable 't' (for 't') element 2 is inf"},
      {"lengths.mat",
       [](auto* v) {
         (*v)[4] = Row("omega", {0, 0, 0, 0, 0, 0});
       },
       "arrays of different lengths: t: 4, omega: 6, omega_ref: 4, u: 4, u_ref: 4"},
      {"commands_longer.mat",
       [](auto* v) {
         (*v)[1] = Row("u_ref", {0, 0, 0, 0, 0});
         (*v)[2] = Row("omega_ref", {0, 0, 0, 0, 0});
       },
       "arrays of different lengths"},
      {"commands_differ.mat",
       [](auto* v) {
         (*v)[1] = Row("u_ref", {0, 0, 0});
       },
       "u_ref: 3"},
      {"time_back.mat",
       [](auto* v) {
         (*v)[0] = Row("t", {0, 0.2, 0.1, 0.3});
       },
       "time variable 't' is not strictly increasing at element 3 (0.1 after 0.2)"},
      {"omega_deg.mat",
       [](auto* v) {
         (*v)[4] = Row("omega", {0, 10, 45, 90});
       },
       "variable 'omega' (for 'omega') element 3: |omega| = 45 exceeds 20 rad/s"},
      {"missing.mat", [](auto* v) { v->pop_back(); },
       "no variable for omega (variables in the "
       "file: t (1x4 double)"},
      {"scalar_t.mat", [](auto* v) { (*v)[0] = Row("t", {0.1}); },
       "variable 't' is a scalar; if it is the sample time, use --map ts=t"},
  };
  for (const auto& c : cases) {
    auto vars = base();
    c.change(&vars);
    const std::string path = dir / c.file;
    WriteMat(path, vars);
    const std::string error = LoadError(path);
    EXPECT_NE(error.find(path), std::string::npos) << error;
    EXPECT_NE(error.find(c.fragment), std::string::npos)
        << c.file << ": expected \"" << c.fragment << "\" in: " << error;
  }
  // Sanity: the unchanged base loads.
  WriteMat(dir / "good.mat", base());
  EXPECT_EQ(LoadDataset(dir / "good.mat").size(), 4u);
}

TEST(DatasetMat, CommandsOneShorterAreAlignedAndPadded) {
  TempDir dir("mat_pad");
  const std::string path = dir / "log.mat";
  WriteMat(path, {Row("uref", {1, 2, 3}), Row("wref", {-1, -2, -3}), Row("v", {0, 10, 20, 30}),
                  Row("w", {0, -10, -20, -30}), Row("ts", {0.05})});
  DatasetLoadOptions options;
  options.mapping = DatasetLoadOptions::ParseMap("u_ref=uref,omega_ref=wref,u=v,omega=w,ts=ts");
  options.check_plausibility = false;
  const Dataset d = LoadDataset(path, options);
  // Row k: command k (applied on [t_k, t_k+1]) and measurement k; measurement k+1 follows
  // command k. The last row repeats the last command, which is never applied.
  EXPECT_EQ(d.t, (std::vector<double>{0, 0.05, 0.1, 0.15000000000000002}));
  EXPECT_EQ(d.Get("u_ref"), (std::vector<double>{1, 2, 3, 3}));
  EXPECT_EQ(d.Get("omega_ref"), (std::vector<double>{-1, -2, -3, -3}));
  EXPECT_EQ(d.Get("u"), (std::vector<double>{0, 10, 20, 30}));
  EXPECT_EQ(d.num_commands, 3u);
  EXPECT_TRUE(d.LastCommandPadded());
  EXPECT_TRUE(d.IsValid());
}

TEST(DatasetMat, Version73IfMatioSupportsIt) {
  TempDir dir("mat73");
  const std::string path = dir / "log73.mat";
  mat_t* probe = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT73);
  if (probe == nullptr) GTEST_SKIP() << "this libmatio has no HDF5 (v7.3) support";
  Mat_Close(probe);
  fs::remove(path);
  WriteMat(path,
           {Row("t", {0, 0.1, 0.2}), Row("u_ref", {0.1, 0.2, 0.3}), Row("omega_ref", {0, 0, 0}),
            Row("u", {0, 0.1, 0.2}), Row("omega", {0, 0.01, 0.02})},
           MAT_FT_MAT73);
  const Dataset d = LoadDataset(path);
  EXPECT_EQ(d.t, (std::vector<double>{0, 0.1, 0.2}));
  EXPECT_EQ(d.Get("u_ref"), (std::vector<double>{0.1, 0.2, 0.3}));
}

TEST(DatasetMat, Version4IsRecognisedEvenWithoutTheExtension) {
  TempDir dir("mat4");
  const std::vector<MatVar> vars = {Row("t", {0, 0.1, 0.2}), Row("u_ref", {0.1, 0.2, 0.3}),
                                    Row("omega_ref", {0, 0, 0}), Row("u", {0, 0.1, 0.2}),
                                    Row("omega", {0, 0.01, 0.02})};
  WriteMat(dir / "log4.mat", vars, MAT_FT_MAT4);
  EXPECT_EQ(LoadDataset(dir / "log4.mat").Get("u_ref"), (std::vector<double>{0.1, 0.2, 0.3}));
  fs::rename(dir / "log4.mat", dir / "log4.dat");  // v4 has no text header to sniff
  EXPECT_EQ(LoadDataset(dir / "log4.dat").t, (std::vector<double>{0, 0.1, 0.2}));
}

TEST(DatasetIsValid, ChecksInvariants) {
  Dataset d = MakeRobotDataset(6, false);
  std::string error;
  EXPECT_TRUE(d.IsValid(&error)) << error;
  d.num_commands = 3;
  EXPECT_FALSE(d.IsValid(&error));
  d.num_commands = 5;  // padded, but the last command differs from the one before
  EXPECT_FALSE(d.IsValid(&error));
  EXPECT_NE(error.find("padded last command"), std::string::npos);
  d = MakeRobotDataset(6, false);
  d.t[3] = d.t[2];
  EXPECT_FALSE(d.IsValid(&error));
  EXPECT_NE(error.find("row 3"), std::string::npos);
}

}  // namespace
}  // namespace phri
