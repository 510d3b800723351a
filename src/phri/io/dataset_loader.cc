#include "phri/io/dataset_loader.h"

#include <matio.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "phri/io/bag/bag_dataset.h"
#include "phri/io/bag/ros_message.h"
#include "phri/io/mat_layout.h"
#include "phri/model/admittance.h"
#include "phri/util/atomic_file.h"

namespace phri {
namespace {

// ---------------------------------------------------------------------------------------------
// Small text helpers

std::string_view Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\f\v");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\f\v");
  return s.substr(first, last - first + 1);
}

bool IsIdentifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

bool IsCanonical(std::string_view name) {
  return std::find(std::begin(kCanonicalSignals), std::end(kCanonicalSignals), name) !=
         std::end(kCanonicalSignals);
}

std::string Join(const std::vector<std::string>& items, const std::string& separator = ", ") {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

std::string Num(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

enum class CellStatus { kOk, kEmpty, kNotFinite, kText, kOutOfRange };

CellStatus ParseNumber(std::string_view text, double* value) {
  if (text.empty()) return CellStatus::kEmpty;
  if (text.front() == '+') text.remove_prefix(1);
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *value);
  if (result.ec == std::errc::result_out_of_range) return CellStatus::kOutOfRange;
  if (result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    return CellStatus::kText;
  }
  return std::isfinite(*value) ? CellStatus::kOk : CellStatus::kNotFinite;
}

// "VAR" or "VAR:COL" (COL 1-based). column == 0 means the whole variable.
struct SourceSpec {
  std::string variable;
  size_t column = 0;
};

// Returns an empty string on success, else what is wrong with `source`.
std::string SplitSource(const std::string& source, SourceSpec* spec) {
  if (IsTopicSource(source)) {
    // A bag topic: /topic or /topic:field.path (the field is checked against the topic's type
    // when the bag is read).
    const auto colon = source.find(':');
    spec->variable = source;
    spec->column = 0;
    if (source.size() == 1 || colon == 1) return "no topic name after '/'";
    if (colon != std::string::npos && colon + 1 == source.size()) {
      return "no field after ':' (expected /topic:field, e.g. /odom:twist.twist.linear.x)";
    }
    return "";
  }
  const auto colon = source.rfind(':');
  if (colon == std::string::npos) {
    spec->variable = source;
    spec->column = 0;
    return source.empty() ? "empty source" : "";
  }
  const std::string variable(Trim(std::string_view(source).substr(0, colon)));
  const std::string column(Trim(std::string_view(source).substr(colon + 1)));
  if (variable.empty()) return "no variable before ':' (expected VAR:COL)";
  size_t value = 0;
  const auto result = std::from_chars(column.data(), column.data() + column.size(), value);
  if (column.empty() || result.ec != std::errc() || result.ptr != column.data() + column.size()) {
    return "column '" + column +
           "' after ':' is not a positive integer (expected VAR:COL, COL "
           "1-based as in MATLAB)";
  }
  if (value == 0) return "column 0: columns are 1-based, as in MATLAB";
  spec->variable = variable;
  spec->column = value;
  return "";
}

// ---------------------------------------------------------------------------------------------
// Required signals and plausibility (shared by CSV and MAT)

// Names of missing required signals, in canonical order; an alternative is written out.
std::vector<std::string> MissingSignals(LogKind kind, const std::set<std::string>& have) {
  std::vector<std::string> missing;
  if (kind == LogKind::kAny) return missing;
  for (const char* name : {"u_ref", "omega_ref", "u", "omega"}) {
    if (!have.count(name)) missing.push_back(name);
  }
  if (kind == LogKind::kInteraction) {
    if (!have.count("f_h") && !(have.count("f_push") && have.count("f_pull"))) {
      missing.push_back("f_h (or both f_push and f_pull)");
    }
    if (!have.count("bar_angle")) missing.push_back("bar_angle");
  }
  return missing;
}

struct Limit {
  double max;
  const char* unit;
  const char* hint;
};

std::optional<Limit> PlausibilityLimit(std::string_view name) {
  using L = PlausibilityLimits;
  if (name == "u" || name == "u_ref") return Limit{L::kMaxLinearSpeed, "m/s", "cm/s or mm/s"};
  if (name == "omega" || name == "omega_ref") return Limit{L::kMaxAngularSpeed, "rad/s", "deg/s"};
  if (name == "f_push" || name == "f_pull" || name == "f_h") {
    return Limit{L::kMaxForce, "N", "raw sensor counts or mN"};
  }
  if (name == "bar_angle") return Limit{L::kMaxBarAngle, "rad", "degrees"};
  return std::nullopt;
}

// Throws naming `where(k)` at the first implausible value of signal `name`.
template <typename Where>
void CheckPlausible(const DatasetLoadOptions& options, const std::string& name,
                    const std::vector<double>& values, Where where) {
  const auto limit = PlausibilityLimit(name);
  if (!limit || !options.check_plausibility) return;
  for (size_t k = 0; k < values.size(); ++k) {
    if (std::abs(values[k]) > limit->max) {
      throw std::runtime_error(where(k) + ": |" + name + "| = " + Num(std::abs(values[k])) +
                               " exceeds " + Num(limit->max) + " " + limit->unit +
                               ", physically implausible (looks like " + limit->hint +
                               "?). Convert to SI units.");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// File access and format detection

std::string ReadPrefix(const std::string& path, size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error("cannot read " + path + ": is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  std::string content;
  if (max_bytes == 0) {
    std::ostringstream buffer;
    buffer << in.rdbuf();
    content = buffer.str();
  } else {
    content.resize(max_bytes);
    in.read(content.data(), static_cast<std::streamsize>(max_bytes));
    content.resize(static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error("cannot read " + path + ": I/O error");
  return content;
}

// Offset of the first byte that cannot be in a text file (NUL or a control character).
std::optional<size_t> FirstBinaryByte(std::string_view content) {
  for (size_t i = 0; i < content.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(content[i]);
    if (c == 0 || (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v')) {
      return i;
    }
  }
  return std::nullopt;
}

bool HasMatExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".mat";
}

bool LooksLikeMat(const std::string& prefix) {
  // v5 and v7.3 start with a text header "MATLAB 5.0 MAT-file" / "MATLAB 7.3 MAT-file";
  // a bare HDF5 file (v7.3 without the user block) starts with the HDF5 signature.
  return prefix.rfind("MATLAB", 0) == 0 || prefix.rfind("\x89HDF\r\n\x1a\n", 0) == 0;
}

// A MAT v4 file has no text header: it starts with the header of its first variable, five
// int32 (type MOPT, mrows, ncols, imagf, namlen) in the file's byte order. libmatio's v4 probe
// (Mat_Open on a file without a v5/v7.3 header) trusts mrows × ncols and can allocate and clear
// gigabytes for a few bytes of garbage (fuzz/dataset_csv_fuzzer: a 272-byte file took 1.9 GB and
// 16 s). So matio only sees such a file when that first header is plausible and its data fits in
// the file.
bool PlausibleMat4Header(const std::string& prefix, std::uintmax_t file_size) {
  if (prefix.size() < 20) return false;
  static constexpr std::uint64_t kBytesPerElement[] = {8, 4, 4, 2, 2, 1};  // P = 0 … 5
  // The byte order matio will use, not any order that looks plausible (see Mat4BigEndian).
  const std::optional<bool> order = Mat4BigEndian(prefix);
  if (!order) return false;
  for (const bool big_endian : {*order}) {
    auto word = [&](int i) {
      std::uint32_t w = 0;
      for (int b = 0; b < 4; ++b) {
        const auto byte = static_cast<unsigned char>(prefix[4 * i + (big_endian ? b : 3 - b)]);
        w = (w << 8) | byte;
      }
      return static_cast<std::int32_t>(w);
    };
    const std::int32_t type = word(0), mrows = word(1), ncols = word(2), imagf = word(3),
                       namlen = word(4);
    if (type < 0 || type >= 5000) continue;  // M (machine) 0…4
    const int o = (type / 100) % 10, p = (type / 10) % 10, t = type % 10;
    if (o != 0 || p > 5 || t > 2) continue;
    if (mrows < 0 || ncols < 0 || (imagf != 0 && imagf != 1) || namlen < 1 || namlen > 4096) {
      continue;
    }
    const std::uint64_t data = static_cast<std::uint64_t>(mrows) *
                               static_cast<std::uint64_t>(ncols) * kBytesPerElement[p] *
                               static_cast<std::uint64_t>(1 + imagf);
    if (20 + static_cast<std::uint64_t>(namlen) + data <= file_size) return true;
  }
  return false;
}

// LooksLikeMat, or a plausible v4 file (see PlausibleMat4Header).
bool SafeForMatio(const std::string& path, const std::string& prefix) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  return LooksLikeMat(prefix) || (!ec && PlausibleMat4Header(prefix, size));
}

// ---------------------------------------------------------------------------------------------
// Options helpers

// The mapping entry for a name, if any.
const std::string* Mapped(const DatasetLoadOptions& options, const std::string& name) {
  const auto it = options.mapping.find(name);
  return it == options.mapping.end() ? nullptr : &it->second;
}

std::string MapFlag(const std::string& name, const std::string& source) {
  return "--map " + name + "=" + source;
}

// ---------------------------------------------------------------------------------------------
// CSV

struct CsvColumn {
  std::string header;  // as in the file
  std::string name;    // our name after mapping ("t" for the time column)
  bool strict = true;  // time, canonical or mapped: every cell must be a finite number
  bool dropped = false;
  std::vector<double> values;
};

std::vector<std::string_view> SplitCells(std::string_view line) {
  std::vector<std::string_view> cells;
  size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    std::string_view cell = Trim(line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') {
      cell = Trim(cell.substr(1, cell.size() - 2));
    }
    cells.push_back(cell);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

// "# phri: num_commands=N" written by WriteDatasetCsv for logs with a padded last command.
std::optional<size_t> ParseNumCommandsComment(std::string_view comment) {
  constexpr std::string_view kKey = "phri: num_commands=";
  comment = Trim(comment.substr(1));
  if (comment.rfind(kKey, 0) != 0) return std::nullopt;
  comment = Trim(comment.substr(kKey.size()));
  size_t value = 0;
  const auto result = std::from_chars(comment.data(), comment.data() + comment.size(), value);
  if (result.ec != std::errc() || result.ptr != comment.data() + comment.size()) {
    return std::nullopt;
  }
  return value;
}

Dataset LoadCsv(const std::string& path, const DatasetLoadOptions& options) {
  std::string content = ReadPrefix(path, 0);
  if (content.rfind("\xEF\xBB\xBF", 0) == 0) content.erase(0, 3);  // UTF-8 byte order mark
  if (const auto i = FirstBinaryByte(content)) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "%02x", static_cast<unsigned char>(content[*i]));
    throw std::runtime_error(path + ": neither a CSV nor a MAT file (binary byte 0x" + hex +
                             " at offset " + std::to_string(*i) +
                             "; a CSV log is text with a header row, a MAT file starts with "
                             "'MATLAB' or has the extension .mat)");
  }
  if (Trim(content).empty()) throw std::runtime_error(path + ": empty file (no header, no data)");

  // Split into lines, 1-based line numbers.
  std::vector<std::string_view> lines;
  {
    std::string_view all(content);
    size_t start = 0;
    while (start <= all.size()) {
      const auto nl = all.find('\n', start);
      lines.push_back(
          all.substr(start, nl == std::string_view::npos ? std::string_view::npos : nl - start));
      if (nl == std::string_view::npos) break;
      start = nl + 1;
    }
  }
  auto at = [&](size_t index) { return path + ":" + std::to_string(index + 1); };

  std::optional<size_t> num_commands_comment;
  auto is_comment = [&](std::string_view trimmed) {
    if (trimmed.empty() || trimmed.front() != '#') return false;
    if (auto n = ParseNumCommandsComment(trimmed)) num_commands_comment = n;
    return true;
  };

  // Header: first line that is neither blank nor a comment.
  size_t header_index = 0;
  while (header_index < lines.size() &&
         (Trim(lines[header_index]).empty() || is_comment(Trim(lines[header_index])))) {
    ++header_index;
  }
  if (header_index == lines.size()) {
    throw std::runtime_error(path + ": no header row (only comments or blank lines)");
  }
  const std::string_view header_line = lines[header_index];
  if (header_line.find(',') == std::string_view::npos) {
    if (header_line.find(';') != std::string_view::npos) {
      throw std::runtime_error(at(header_index) +
                               ": the header is separated by ';'; phri reads comma-separated "
                               "values with '.' as decimal point");
    }
    if (header_line.find('\t') != std::string_view::npos) {
      throw std::runtime_error(at(header_index) +
                               ": the header is tab-separated; phri reads comma-separated values");
    }
  }

  std::vector<CsvColumn> columns;
  std::map<std::string, size_t> by_header;
  for (const auto cell : SplitCells(header_line)) {
    CsvColumn column;
    column.header = std::string(cell);
    if (column.header.empty()) {
      throw std::runtime_error(at(header_index) + ": column " + std::to_string(columns.size() + 1) +
                               " has an empty name");
    }
    const auto [it, inserted] = by_header.emplace(column.header, columns.size());
    if (!inserted) {
      throw std::runtime_error(at(header_index) + ": column '" + column.header +
                               "' appears twice (columns " + std::to_string(it->second + 1) +
                               " and " + std::to_string(columns.size() + 1) + ")");
    }
    column.name = column.header;
    columns.push_back(std::move(column));
  }
  std::vector<std::string> headers;
  for (const auto& c : columns) headers.push_back(c.header);
  const std::string found = "(columns found: " + Join(headers) + ")";

  // Time source.
  std::vector<std::string> notes;
  if (Mapped(options, "ts") != nullptr) {
    throw std::runtime_error(path + ": " + MapFlag("ts", *Mapped(options, "ts")) +
                             " names a scalar sample-time variable, which only MAT files have; "
                             "for a CSV file give the sample time with --sample-time");
  }
  const bool uniform_time = options.sample_time.has_value();
  std::string time_header;
  if (!uniform_time)
    time_header = Mapped(options, "t") ? *Mapped(options, "t") : options.time_variable;

  // Renames from the mapping (our name <- header). "t" is the time column.
  std::map<std::string, std::string> renames;  // header -> our name
  for (const auto& [name, source] : options.mapping) {
    if (name == "t" && uniform_time) continue;
    if (!by_header.count(source)) {
      SourceSpec spec;
      const bool column_form = source.find(':') != std::string::npos &&
                               SplitSource(source, &spec).empty() && by_header.count(spec.variable);
      throw std::runtime_error(
          path + ": " + MapFlag(name, source) + ": no column '" + source + "' " + found +
          (column_form ? "; VAR:COL selects a column of a MAT matrix variable, in a CSV file map "
                         "the column by its header name"
                       : ""));
    }
    renames[source] = name;
  }
  if (!uniform_time && !by_header.count(time_header)) {
    throw std::runtime_error(path + ": no time column '" + time_header + "' " + found +
                             "; name it with --map t=COLUMN, or give --sample-time S for "
                             "uniformly sampled rows");
  }
  if (!uniform_time) renames[time_header] = "t";
  std::map<std::string, size_t> by_name;
  for (size_t j = 0; j < columns.size(); ++j) {
    auto& column = columns[j];
    const auto rename = renames.find(column.header);
    if (rename != renames.end()) column.name = rename->second;
    const bool mapped = rename != renames.end();
    column.strict = mapped || IsCanonical(column.name);
    if (uniform_time && column.header == options.time_variable && !mapped) {
      column.dropped = true;
      notes.push_back("column '" + column.header + "' ignored: time made from --sample-time");
      continue;
    }
    const auto [it, inserted] = by_name.emplace(column.name, j);
    if (!inserted) {
      const auto& other = columns[it->second];
      throw std::runtime_error(path + ": columns '" + other.header + "' and '" + column.header +
                               "' would both be signal '" + column.name +
                               "' (check --map; a column keeps its name unless mapped)");
    }
  }

  std::set<std::string> have;
  for (const auto& [name, j] : by_name) have.insert(name);
  if (const auto missing = MissingSignals(options.kind, have); !missing.empty()) {
    throw std::runtime_error(path + ": missing required column" +
                             (missing.size() > 1 ? "s " : " ") + Join(missing) + " " + found +
                             "; map differently named columns with --map NAME=COLUMN");
  }

  // Data rows.
  std::vector<size_t> row_lines;  // line index of each data row
  std::optional<size_t> blank_line;
  for (size_t index = header_index + 1; index < lines.size(); ++index) {
    const std::string_view trimmed = Trim(lines[index]);
    if (trimmed.empty()) {
      if (!blank_line) blank_line = index;
      continue;
    }
    if (is_comment(trimmed)) continue;
    if (blank_line) {
      throw std::runtime_error(at(*blank_line) +
                               ": empty line inside the data (data continues at "
                               "line " +
                               std::to_string(index + 1) + ")");
    }
    const auto cells = SplitCells(lines[index]);
    if (cells.size() != columns.size()) {
      throw std::runtime_error(at(index) + ": " + std::to_string(cells.size()) +
                               " cells, expected " + std::to_string(columns.size()) +
                               " as in the header at line " + std::to_string(header_index + 1));
    }
    for (size_t j = 0; j < columns.size(); ++j) {
      auto& column = columns[j];
      if (column.dropped) continue;
      double value = 0.0;
      const CellStatus status = ParseNumber(cells[j], &value);
      if (status == CellStatus::kOk) {
        column.values.push_back(value);
        continue;
      }
      std::string what;
      switch (status) {
        case CellStatus::kEmpty:
          what = "empty cell";
          break;
        case CellStatus::kNotFinite:
          what = "'" + std::string(cells[j]) + "' is not a finite number (NaN/Inf are refused)";
          break;
        case CellStatus::kOutOfRange:
          what = "'" + std::string(cells[j]) + "' is out of the range of a double";
          break;
        default:
          what = "'" + std::string(cells[j]) + "' is not a number";
      }
      if (column.strict) {
        throw std::runtime_error(at(index) + ": column '" + column.header + "': " + what);
      }
      column.dropped = true;
      column.values.clear();
      notes.push_back("column '" + column.header + "' ignored (not needed, and line " +
                      std::to_string(index + 1) + " has " + what + ")");
    }
    row_lines.push_back(index);
  }
  const size_t rows = row_lines.size();
  if (rows == 0) throw std::runtime_error(path + ": header only, no data rows");
  if (rows == 1) throw std::runtime_error(path + ": only one data row; a log needs at least 2");

  Dataset dataset;
  dataset.source = path;
  for (auto& column : columns) {
    if (column.dropped) continue;
    if (column.name == "t") {
      dataset.t = std::move(column.values);
    } else {
      CheckPlausible(options, column.name, column.values, [&](size_t k) {
        return at(row_lines[k]) + ": column '" + column.header + "'";
      });
      dataset.signals[column.name] = std::move(column.values);
    }
  }
  if (uniform_time) {
    dataset.t.resize(rows);
    for (size_t k = 0; k < rows; ++k) dataset.t[k] = static_cast<double>(k) * *options.sample_time;
    notes.push_back("t made from --sample-time " + Num(*options.sample_time) + " s");
  } else {
    for (size_t k = 1; k < rows; ++k) {
      if (!(dataset.t[k] > dataset.t[k - 1])) {
        throw std::runtime_error(
            at(row_lines[k]) + ": time '" + time_header + "' = " + Num(dataset.t[k]) +
            " is not after " + Num(dataset.t[k - 1]) + " on line " +
            std::to_string(row_lines[k - 1] + 1) + "; time must strictly increase");
      }
    }
  }
  dataset.num_commands = rows;
  if (num_commands_comment) {
    if (*num_commands_comment != rows && *num_commands_comment + 1 != rows) {
      throw std::runtime_error(
          path + ": '# phri: num_commands=" + std::to_string(*num_commands_comment) +
          "' but the file has " + std::to_string(rows) + " rows (must be rows or rows - 1)");
    }
    dataset.num_commands = *num_commands_comment;
    // A padded last command is a copy of the one before (what WriteDatasetCsv writes); a file
    // edited since then is refused here rather than failing Dataset::IsValid later.
    if (dataset.LastCommandPadded()) {
      for (const char* name : {"u_ref", "omega_ref"}) {
        const auto it = dataset.signals.find(name);
        if (it == dataset.signals.end()) continue;
        const std::vector<double>& c = it->second;
        if (c[rows - 1] != c[rows - 2]) {
          throw std::runtime_error(
              at(row_lines[rows - 1]) + ": column '" + name +
              "': '# phri: num_commands=" + std::to_string(*num_commands_comment) +
              "' marks the last row's command as a padded copy, but it differs from the row "
              "before (" +
              Num(c[rows - 1]) + " vs " + Num(c[rows - 2]) + ")");
        }
      }
    }
  }
  dataset.notes = std::move(notes);
  return dataset;
}

// ---------------------------------------------------------------------------------------------
// MAT (libmatio)

// matio reports problems (a truncated stream, a failed inflate) only through its logger, which
// is process-wide and has no user pointer: the handler forwards to the sink of the calling
// thread, so concurrent loads do not mix their messages.
thread_local std::vector<std::string>* mat_log_sink = nullptr;

void MatLogHandler(int level, char* message) {
  if (mat_log_sink != nullptr) {
    if (level <= MATIO_LOG_LEVEL_WARNING) mat_log_sink->push_back(message ? message : "");
    return;
  }
  std::fprintf(stderr, "matio: %s\n", message ? message : "");
}

class MatLogCapture {
 public:
  MatLogCapture() {
    static std::once_flag once;
    std::call_once(once, [] { Mat_LogInitFunc("phri", MatLogHandler); });
    previous_ = mat_log_sink;
    mat_log_sink = &messages_;
  }
  ~MatLogCapture() { mat_log_sink = previous_; }
  MatLogCapture(const MatLogCapture&) = delete;
  MatLogCapture& operator=(const MatLogCapture&) = delete;

  bool Empty() const { return messages_.empty(); }
  std::string First() const { return messages_.empty() ? "" : messages_.front(); }

 private:
  std::vector<std::string> messages_;
  std::vector<std::string>* previous_ = nullptr;
};

struct MatCloser {
  void operator()(mat_t* mat) const { Mat_Close(mat); }
};
struct MatVarFreer {
  void operator()(matvar_t* var) const { Mat_VarFree(var); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using MatVarPtr = std::unique_ptr<matvar_t, MatVarFreer>;

const char* ClassName(matio_classes c) {
  switch (c) {
    case MAT_C_EMPTY:
      return "empty";
    case MAT_C_CELL:
      return "cell";
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_OBJECT:
      return "object";
    case MAT_C_CHAR:
      return "char";
    case MAT_C_SPARSE:
      return "sparse";
    case MAT_C_DOUBLE:
      return "double";
    case MAT_C_SINGLE:
      return "single";
    case MAT_C_INT8:
      return "int8";
    case MAT_C_UINT8:
      return "uint8";
    case MAT_C_INT16:
      return "int16";
    case MAT_C_UINT16:
      return "uint16";
    case MAT_C_INT32:
      return "int32";
    case MAT_C_UINT32:
      return "uint32";
    case MAT_C_INT64:
      return "int64";
    case MAT_C_UINT64:
      return "uint64";
    case MAT_C_FUNCTION:
      return "function";
    case MAT_C_OPAQUE:
      return "opaque";
  }
  return "unknown";
}

bool IsNumericClass(matio_classes c) { return c >= MAT_C_DOUBLE && c <= MAT_C_UINT64; }

struct MatVarInfo {
  std::string name;
  matio_classes class_type = MAT_C_EMPTY;
  std::vector<size_t> dims;
  bool complex = false;
  bool logical = false;

  size_t rows() const { return dims.empty() ? 0 : dims[0]; }
  size_t cols() const {
    size_t c = 1;
    for (size_t i = 1; i < dims.size(); ++i) c *= dims[i];
    return dims.empty() ? 0 : c;
  }
  size_t numel() const { return rows() * cols(); }
  std::string Shape() const {
    std::vector<std::string> d;
    for (size_t v : dims) d.push_back(std::to_string(v));
    return Join(d, "x");
  }
  std::string Describe() const {
    return name + " (" + Shape() + " " + (complex ? "complex " : "") +
           (logical ? "logical" : ClassName(class_type)) + ")";
  }
};

// A matrix variable converted to double, column-major (element (r, c) at c·rows + r).
struct MatMatrix {
  MatVarInfo info;
  std::vector<double> data;
};

template <typename T>
void ConvertData(const void* data, size_t n, std::vector<double>* out) {
  const T* typed = static_cast<const T*>(data);
  out->resize(n);
  for (size_t i = 0; i < n; ++i) (*out)[i] = static_cast<double>(typed[i]);
}

class MatReader {
 public:
  explicit MatReader(std::string path) : path_(std::move(path)) {
    if (!SafeForMatio(path_, ReadPrefix(path_, 512))) {
      throw std::runtime_error(path_ +
                               ": not a readable MAT file (no MATLAB 5/7.3 header, and the first "
                               "bytes are not a MAT v4 variable header whose data fits in the "
                               "file: corrupt, truncated, or not a MAT file)");
    }
    // libmatio trusts the sizes a file claims (a 514-byte file claiming a 1.7 GB name cost
    // 12 s and 1.7 GB): check them against the file first.
    if (const std::string problem = FindMatLayoutProblem(path_); !problem.empty()) {
      throw std::runtime_error(path_ + ": corrupt or truncated MAT file: " + problem);
    }
    std::error_code size_error;
    const std::uintmax_t file_size = std::filesystem::file_size(path_, size_error);
    mat_.reset(Mat_Open(path_.c_str(), MAT_ACC_RDONLY));
    if (!mat_) {
      throw std::runtime_error(path_ +
                               ": not a readable MAT file (matio cannot open it: corrupt, "
                               "truncated, or not a MAT file" +
                               (log_.Empty() ? std::string() : "; matio: " + log_.First()) + ")");
    }
    while (true) {
      MatVarPtr var(Mat_VarReadNextInfo(mat_.get()));
      if (!var) break;
      // A corrupt header can claim millions of dimensions; copying them would cost gigabytes.
      if (var->rank < 0 || var->rank > kMaxMatRank) {
        throw std::runtime_error(path_ + ": corrupt MAT file (variable '" +
                                 std::string(var->name ? var->name : "") + "' claims " +
                                 std::to_string(var->rank) + " dimensions)");
      }
      // A compressed variable's dimensions are only seen here: cap them before Mat_VarRead.
      if (!size_error && !MatElementsPlausible(var->dims, var->rank, file_size)) {
        std::string shape;
        for (int i = 0; i < var->rank; ++i) {
          shape += (i ? "x" : "") + std::to_string(var->dims[i]);
        }
        throw std::runtime_error(path_ + ": corrupt MAT file (variable '" +
                                 std::string(var->name ? var->name : "") + "' claims " + shape +
                                 " elements, more than a " + std::to_string(file_size) +
                                 "-byte file can hold)");
      }
      MatVarInfo info;
      info.name = var->name ? var->name : "";
      info.class_type = var->class_type;
      info.dims.assign(var->dims, var->dims + var->rank);
      info.complex = var->isComplex != 0;
      info.logical = var->isLogical != 0;
      catalog_.push_back(std::move(info));
    }
    CheckLog("listing the variables");
  }

  const std::string& path() const { return path_; }

  const MatVarInfo* Find(const std::string& name) const {
    for (const auto& info : catalog_) {
      if (info.name == name) return &info;
    }
    return nullptr;
  }

  std::string Available() const {
    std::vector<std::string> items;
    for (const auto& info : catalog_) items.push_back(info.Describe());
    return items.empty() ? "(the file has no variables)"
                         : "(variables in the file: " + Join(items) + ")";
  }

  // Reads a real numeric variable, cached. Throws naming the variable otherwise.
  const MatMatrix& Read(const std::string& name) {
    if (auto it = cache_.find(name); it != cache_.end()) return it->second;
    const MatVarInfo* info = Find(name);
    if (info == nullptr) {
      throw std::runtime_error(path_ + ": no variable '" + name + "' " + Available());
    }
    const std::string where = path_ + ": variable '" + name + "'";
    if (info->complex) throw std::runtime_error(where + " is complex; phri reads real data");
    if (!IsNumericClass(info->class_type)) {
      throw std::runtime_error(where + " is of class " + ClassName(info->class_type) +
                               "; phri reads numeric vectors and matrices");
    }
    if (info->dims.size() != 2) {
      throw std::runtime_error(where + " has " + std::to_string(info->dims.size()) +
                               " dimensions (" + info->Shape() +
                               "); phri reads vectors and 2-D matrices");
    }
    if (info->numel() == 0) throw std::runtime_error(where + " is empty (" + info->Shape() + ")");
    MatVarPtr var(Mat_VarRead(mat_.get(), name.c_str()));
    CheckLog("reading variable '" + name + "'");
    if (!var || var->data == nullptr) {
      throw std::runtime_error(where + " cannot be read (corrupt or truncated MAT file)");
    }
    MatMatrix matrix;
    matrix.info = *info;
    const size_t n = info->numel();
    const size_t element = Mat_SizeOf(var->data_type);
    if (element == 0 || var->nbytes < n * element) {
      throw std::runtime_error(where + " holds fewer bytes than its size " + info->Shape() +
                               " needs (corrupt MAT file)");
    }
    switch (var->data_type) {
      case MAT_T_DOUBLE:
        ConvertData<double>(var->data, n, &matrix.data);
        break;
      case MAT_T_SINGLE:
        ConvertData<float>(var->data, n, &matrix.data);
        break;
      case MAT_T_INT8:
        ConvertData<mat_int8_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_UINT8:
        ConvertData<mat_uint8_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_INT16:
        ConvertData<mat_int16_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_UINT16:
        ConvertData<mat_uint16_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_INT32:
        ConvertData<mat_int32_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_UINT32:
        ConvertData<mat_uint32_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_INT64:
        ConvertData<mat_int64_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_UINT64:
        ConvertData<mat_uint64_t>(var->data, n, &matrix.data);
        break;
      default:
        throw std::runtime_error(where + " has an unsupported storage type " +
                                 std::to_string(static_cast<int>(var->data_type)));
    }
    return cache_.emplace(name, std::move(matrix)).first->second;
  }

 private:
  void CheckLog(const std::string& doing) const {
    if (!log_.Empty()) {
      throw std::runtime_error(path_ + ": corrupt or truncated MAT file (matio, " + doing + ": " +
                               log_.First() + ")");
    }
  }

  std::string path_;
  MatLogCapture log_;  // before mat_: messages from Mat_Open are captured too
  MatPtr mat_;
  std::vector<MatVarInfo> catalog_;
  std::map<std::string, MatMatrix> cache_;
};

// For binary files without a MAT header or extension (a v4 file renamed): can matio open it?
bool MatioCanOpen(const std::string& path) {
  if (!SafeForMatio(path, ReadPrefix(path, 512))) return false;
  MatLogCapture quiet;
  MatPtr mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  return mat != nullptr;
}

// One signal taken from the MAT file.
struct MatSignal {
  std::string name;    // ours
  std::string source;  // "uref_c" or "DatosConv:3", for messages
  std::vector<double> values;
};

MatSignal ExtractSignal(MatReader& reader, const std::string& name, const std::string& source) {
  SourceSpec spec;
  if (const std::string error = SplitSource(source, &spec); !error.empty()) {
    throw std::runtime_error(reader.path() + ": " + MapFlag(name, source) + ": " + error);
  }
  if (reader.Find(spec.variable) == nullptr) {
    throw std::runtime_error(reader.path() + ": " + MapFlag(name, source) + ": no variable '" +
                             spec.variable + "' " + reader.Available());
  }
  const MatMatrix& m = reader.Read(spec.variable);
  const size_t rows = m.info.rows();
  const size_t cols = m.info.cols();
  const std::string where = reader.path() + ": variable '" + spec.variable + "'";
  MatSignal signal{name, source, {}};
  if (spec.column == 0) {
    if (rows != 1 && cols != 1) {
      throw std::runtime_error(where + " (for '" + name + "') is a " + m.info.Shape() +
                               " matrix; pick a column with " +
                               MapFlag(name, spec.variable + ":COL"));
    }
    signal.values = m.data;  // a vector: column-major order is its natural order
  } else {
    if (rows == 1 && cols > 1) {
      throw std::runtime_error(where + " (for '" + name + "') is a 1x" + std::to_string(cols) +
                               " row vector, it has no column " + std::to_string(spec.column) +
                               " of data; map it without ':" + std::to_string(spec.column) + "'");
    }
    if (spec.column > cols) {
      throw std::runtime_error(where + " (for '" + name + "') is " + m.info.Shape() +
                               ": it has no column " + std::to_string(spec.column));
    }
    const auto begin = m.data.begin() + static_cast<std::ptrdiff_t>((spec.column - 1) * rows);
    signal.values.assign(begin, begin + static_cast<std::ptrdiff_t>(rows));
  }
  for (size_t k = 0; k < signal.values.size(); ++k) {
    if (!std::isfinite(signal.values[k])) {
      throw std::runtime_error(where + " (for '" + name + "') element " + std::to_string(k + 1) +
                               " is " + Num(signal.values[k]) +
                               "; NaN/Inf are refused (element numbers are 1-based)");
    }
  }
  return signal;
}

Dataset LoadMat(const std::string& path, const DatasetLoadOptions& options) {
  MatReader reader(path);
  std::vector<std::string> notes;

  // Which source gives each signal: the mapping, else a variable of the same canonical name.
  std::map<std::string, std::string> sources;
  for (const auto& [name, source] : options.mapping) {
    if (name != "t" && name != "ts") sources[name] = source;
  }
  for (const auto name : kCanonicalSignals) {
    const std::string n(name);
    if (!sources.count(n) && reader.Find(n) != nullptr) sources[n] = n;
  }
  std::set<std::string> have;
  for (const auto& [name, source] : sources) have.insert(name);
  if (const auto missing = MissingSignals(options.kind, have); !missing.empty()) {
    throw std::runtime_error(path + ": no variable for " + Join(missing) + " " +
                             reader.Available() + "; map them with --map NAME=VARIABLE or " +
                             "--map NAME=VARIABLE:COLUMN");
  }

  // Time source, in this order: --map t=VAR (vector), --map ts=VAR (scalar), --sample-time,
  // else the default time variable if the file has it.
  std::optional<MatSignal> time_vector;
  std::optional<double> sample_time = options.sample_time;
  std::string time_origin;
  if (const std::string* t = Mapped(options, "t")) {
    if (const MatVarInfo* info = reader.Find(*t); info != nullptr && info->numel() == 1) {
      throw std::runtime_error(path + ": " + MapFlag("t", *t) + ": variable '" + *t +
                               "' is a scalar, not a time vector; if it is the sample time, use " +
                               MapFlag("ts", *t));
    }
    time_vector = ExtractSignal(reader, "t", *t);
  } else if (const std::string* ts = Mapped(options, "ts")) {
    if (reader.Find(*ts) == nullptr) {
      throw std::runtime_error(path + ": " + MapFlag("ts", *ts) + ": no variable '" + *ts + "' " +
                               reader.Available());
    }
    const MatMatrix& m = reader.Read(*ts);
    if (m.info.numel() != 1) {
      throw std::runtime_error(path + ": variable '" + *ts + "' (for the sample time ts) is " +
                               m.info.Shape() + ", expected a scalar; for a time vector use " +
                               MapFlag("t", *ts));
    }
    if (!(std::isfinite(m.data[0]) && m.data[0] > 0)) {
      throw std::runtime_error(path + ": variable '" + *ts + "' (the sample time ts) is " +
                               Num(m.data[0]) + ", expected a positive number of seconds");
    }
    sample_time = m.data[0];
    time_origin = "variable '" + *ts + "'";
  } else if (sample_time) {
    time_origin = "--sample-time";
  } else if (const MatVarInfo* info = reader.Find(options.time_variable)) {
    if (info->numel() == 1) {
      throw std::runtime_error(path + ": variable '" + options.time_variable + "' is a scalar; " +
                               "if it is the sample time, use " +
                               MapFlag("ts", options.time_variable));
    }
    time_vector = ExtractSignal(reader, "t", options.time_variable);
  } else {
    std::vector<std::string> scalars;
    for (const auto& name : {std::string("ts"), std::string("Ts"), std::string("dt")}) {
      const MatVarInfo* candidate = reader.Find(name);
      if (candidate != nullptr && candidate->numel() == 1) scalars.push_back(name);
    }
    throw std::runtime_error(
        path + ": no time variable '" + options.time_variable + "' " + reader.Available() +
        "; give a time vector with --map t=VARIABLE, a scalar sample-time variable with " +
        (scalars.empty() ? std::string("--map ts=VARIABLE") : MapFlag("ts", scalars.front())) +
        ", or --sample-time S");
  }
  if (sample_time && reader.Find(options.time_variable) != nullptr && !Mapped(options, "t")) {
    notes.push_back("variable '" + options.time_variable + "' ignored: time from " + time_origin);
  }

  std::vector<MatSignal> signals;
  for (const auto& [name, source] : sources) {
    signals.push_back(ExtractSignal(reader, name, source));
  }

  // Lengths: measurements (and a time vector) share one length n; commands have n or n − 1
  // (the first measurement is the state before the first command, as in the Wall3 log).
  auto describe_lengths = [&] {
    std::vector<std::string> items;
    if (time_vector) {
      items.push_back("t" + (time_vector->source == "t" ? "" : " (" + time_vector->source + ")") +
                      ": " + std::to_string(time_vector->values.size()));
    }
    for (const auto& s : signals) {
      items.push_back(s.name + (s.source == s.name ? "" : " (" + s.source + ")") + ": " +
                      std::to_string(s.values.size()));
    }
    return Join(items);
  };
  size_t rows = 0;
  if (time_vector) rows = time_vector->values.size();
  for (const auto& s : signals) rows = std::max(rows, s.values.size());
  std::optional<size_t> command_length;
  bool lengths_ok = true;
  if (time_vector && time_vector->values.size() != rows) lengths_ok = false;
  for (const auto& s : signals) {
    if (IsCommandSignal(s.name)) {
      if (command_length && *command_length != s.values.size()) lengths_ok = false;
      command_length = s.values.size();
      if (s.values.size() != rows && s.values.size() + 1 != rows) lengths_ok = false;
    } else if (s.values.size() != rows) {
      lengths_ok = false;
    }
  }
  if (!lengths_ok) {
    throw std::runtime_error(path + ": arrays of different lengths: " + describe_lengths() +
                             ". All must have the same length, except that the commands " +
                             "(u_ref, omega_ref) may be one sample shorter than the measurements");
  }
  if (rows < 2) {
    throw std::runtime_error(path + ": the arrays have " + std::to_string(rows) +
                             " sample(s); a log needs at least 2");
  }

  Dataset dataset;
  dataset.source = path;
  dataset.num_commands = command_length.value_or(rows);
  if (dataset.num_commands + 1 == rows) {
    notes.push_back("commands have " + std::to_string(rows - 1) + " samples, measurements " +
                    std::to_string(rows) +
                    ": row k holds command k and measurement k (measurement k+1 follows command "
                    "k); the last row's command repeats the one before and is never applied");
  }
  for (auto& s : signals) {
    CheckPlausible(options, s.name, s.values, [&](size_t k) {
      SourceSpec spec;
      SplitSource(s.source, &spec);
      return path + ": variable '" + spec.variable + "' (for '" + s.name + "') element " +
             std::to_string(k + 1);
    });
    if (s.values.size() + 1 == rows) s.values.push_back(s.values.back());
    dataset.signals[s.name] = std::move(s.values);
  }
  if (time_vector) {
    dataset.t = std::move(time_vector->values);
    for (size_t k = 1; k < rows; ++k) {
      if (!(dataset.t[k] > dataset.t[k - 1])) {
        throw std::runtime_error(path + ": time variable '" + time_vector->source +
                                 "' is not strictly increasing at element " +
                                 std::to_string(k + 1) + " (" + Num(dataset.t[k]) + " after " +
                                 Num(dataset.t[k - 1]) + ")");
      }
    }
  } else {
    dataset.t.resize(rows);
    for (size_t k = 0; k < rows; ++k) dataset.t[k] = static_cast<double>(k) * *sample_time;
    notes.push_back("t_k = k * " + Num(*sample_time) + " s from " + time_origin);
  }
  dataset.notes = std::move(notes);
  return dataset;
}

// ---------------------------------------------------------------------------------------------
// ROS 2 bags (src/phri/io/bag/): topics → columns on one time base, then the same checks as
// CSV and MAT.

Dataset LoadBag(const std::string& path, const DatasetLoadOptions& options) {
  bag::Bag bag = bag::Bag::Open(path);
  const std::vector<bag::BagSignalSource> plan = bag::PlanBagSignals(bag, options);
  std::set<std::string> have;
  for (const auto& source : plan) have.insert(source.name);
  if (const auto missing = MissingSignals(options.kind, have); !missing.empty()) {
    std::string topics;
    for (const auto& topic : bag.topics()) {
      topics +=
          (topics.empty() ? "" : ", ") + topic.name + " (" + topic.type +
          (bag::FindRosMessageType(topic.type) == nullptr ? ", which phri cannot decode" : "") +
          ")";
    }
    throw std::runtime_error(path + ": no topic for " + Join(missing) + " (the bag has " +
                             (topics.empty() ? std::string("no topics") : topics) +
                             "); map them with --map NAME=/topic:field, e.g. "
                             "--map u=/odom:twist.twist.linear.x");
  }
  bag::BagTable table = bag::ReadBagSignals(bag, plan, options);
  Dataset dataset;
  dataset.source = path;
  dataset.t = std::move(table.t);
  for (auto& entry : table.signals) {
    const std::string& name = entry.first;  // named, not bound: the lambda captures it
    std::vector<double>& values = entry.second;
    const std::vector<double>& t = dataset.t;
    CheckPlausible(options, name, values, [&](size_t k) {
      return path + ": " + table.origin.at(name) + " (for '" + name + "') at t = " + Num(t[k]) +
             " s";
    });
    dataset.signals[name] = std::move(values);
  }
  dataset.num_commands = dataset.t.size();
  for (const auto& note : bag.notes()) dataset.notes.push_back(note);
  for (auto& note : table.notes) dataset.notes.push_back(std::move(note));
  return dataset;
}

// ---------------------------------------------------------------------------------------------
// Shared post-processing

void DeriveHumanForce(Dataset* dataset) {
  if (dataset->Has("f_h") || !dataset->Has("f_push") || !dataset->Has("f_pull")) return;
  // f_H = f_Ht − f_Hr: push minus pull (paper, section 2; design/model-notes.md).
  const auto& push = dataset->signals.at("f_push");
  const auto& pull = dataset->signals.at("f_pull");
  std::vector<double> f_h(push.size());
  for (size_t k = 0; k < push.size(); ++k) f_h[k] = HumanForce(push[k], pull[k]);
  dataset->signals["f_h"] = std::move(f_h);
  dataset->notes.push_back("f_h derived as f_push - f_pull");
}

void ApplySegment(const DatasetLoadOptions& options, Dataset* dataset) {
  if (!options.t_begin && !options.t_end) return;
  const std::string range = (options.t_begin ? Num(*options.t_begin) : std::string()) + ":" +
                            (options.t_end ? Num(*options.t_end) : std::string());
  const auto& t = dataset->t;
  size_t first = 0;
  while (first < t.size() && options.t_begin && t[first] < *options.t_begin) ++first;
  size_t last = first;  // one past the last kept row
  while (last < t.size() && (!options.t_end || t[last] <= *options.t_end)) ++last;
  const size_t kept = last - first;
  if (kept < 2) {
    throw std::runtime_error(dataset->source + ": segment " + range + " s keeps " +
                             std::to_string(kept) + " row(s), a log needs at least 2 (the log " +
                             "spans t = " + Num(t.front()) + " .. " + Num(t.back()) + " s)");
  }
  const bool padded = dataset->LastCommandPadded() && last == t.size();
  auto cut = [&](std::vector<double>* v) {
    v->erase(v->begin() + static_cast<std::ptrdiff_t>(last), v->end());
    v->erase(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(first));
  };
  cut(&dataset->t);
  for (auto& [name, values] : dataset->signals) cut(&values);
  dataset->num_commands = padded ? kept - 1 : kept;
  dataset->source += " (segment " + range + " s)";
  dataset->notes.push_back("kept rows with t in [" + Num(dataset->t.front()) + ", " +
                           Num(dataset->t.back()) + "] s (" + std::to_string(kept) +
                           " rows; t keeps its original values)");
}

}  // namespace

// -----------------------------------------------------------------------------------------------
// DatasetLoadOptions

bool DatasetLoadOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  std::map<std::string, std::string> source_owner;
  for (const auto& [name, source] : mapping) {
    if (!IsIdentifier(name)) {
      return fail("mapping: '" + name + "' is not a valid signal name (letters, digits, '_')");
    }
    SourceSpec spec;
    if (const std::string what = SplitSource(source, &spec); !what.empty()) {
      return fail("mapping " + name + "=" + source + ": " + what);
    }
    const auto [it, inserted] = source_owner.emplace(source, name);
    if (!inserted) {
      return fail("mapping: both '" + it->second + "' and '" + name + "' map to '" + source + "'");
    }
  }
  if (sample_time && !(std::isfinite(*sample_time) && *sample_time > 0)) {
    return fail("sample_time must be a positive number of seconds, got " + Num(*sample_time));
  }
  const int time_sources = static_cast<int>(mapping.count("t")) +
                           static_cast<int>(mapping.count("ts")) +
                           static_cast<int>(sample_time.has_value());
  if (time_sources > 1) {
    return fail(
        "give one time source: --map t=VAR (a time vector), --map ts=VAR (a scalar "
        "sample-time variable) or --sample-time S, not several");
  }
  if (time_variable.empty()) return fail("time_variable is empty");
  if (bag_max_gap && !(std::isfinite(*bag_max_gap) && *bag_max_gap > 0)) {
    return fail("the largest gap (--max-gap) must be a positive number of seconds, got " +
                Num(*bag_max_gap));
  }
  if (!bag_time_base.empty() && !IsTopicSource(bag_time_base)) {
    return fail("the time base (--time-base) is a topic, /name; got '" + bag_time_base + "'");
  }
  for (const auto* bound : {&t_begin, &t_end}) {
    if (*bound && !std::isfinite(**bound)) return fail("segment bounds must be finite numbers");
  }
  if (t_begin && t_end && !(*t_begin < *t_end)) {
    return fail("segment begin " + Num(*t_begin) + " s is not before its end " + Num(*t_end) +
                " s");
  }
  return true;
}

std::map<std::string, std::string> DatasetLoadOptions::ParseMap(const std::string& spec) {
  std::map<std::string, std::string> mapping;
  const auto bad = [&](const std::string& what) {
    return std::invalid_argument("--map '" + spec + "': " + what +
                                 " (expected NAME=VARIABLE or NAME=VARIABLE:COLUMN, comma "
                                 "separated, e.g. u_ref=uref_c,u=DatosConv:3)");
  };
  if (Trim(spec).empty()) throw bad("empty mapping");
  size_t start = 0;
  while (start <= spec.size()) {
    const auto comma = spec.find(',', start);
    const std::string item(Trim(std::string_view(spec).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start)));
    start = comma == std::string::npos ? spec.size() + 1 : comma + 1;
    if (item.empty()) throw bad("empty item (a stray comma?)");
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw bad("'" + item + "' has no '='");
    const std::string name(Trim(std::string_view(item).substr(0, eq)));
    const std::string source(Trim(std::string_view(item).substr(eq + 1)));
    if (!IsIdentifier(name)) {
      throw bad("'" + name + "' is not a valid signal name (letters, digits, '_')");
    }
    if (source.empty()) throw bad("no source after '" + name + "='");
    SourceSpec parsed;
    if (const std::string what = SplitSource(source, &parsed); !what.empty()) {
      throw bad("'" + item + "': " + what);
    }
    if (!mapping.emplace(name, source).second) throw bad("'" + name + "' is mapped twice");
  }
  return mapping;
}

std::map<std::string, std::string> DatasetLoadOptions::ParseMap(
    const std::vector<std::string>& specs) {
  std::map<std::string, std::string> merged;
  for (const auto& spec : specs) {
    for (auto& [name, source] : ParseMap(spec)) {
      if (!merged.emplace(name, source).second) {
        throw std::invalid_argument("--map: '" + name + "' is mapped twice (to '" +
                                    merged.at(name) + "' and to '" + source + "')");
      }
    }
  }
  return merged;
}

DatasetLoadOptions::Segment DatasetLoadOptions::ParseSegment(const std::string& spec) {
  const auto bad = [&](const std::string& what) {
    return std::invalid_argument("--segment '" + spec + "': " + what +
                                 " (expected BEGIN:END in seconds, e.g. 10:40, 10: or :40)");
  };
  const auto colon = spec.find(':');
  if (colon == std::string::npos) throw bad("no ':'");
  if (spec.find(':', colon + 1) != std::string::npos) throw bad("more than one ':'");
  Segment segment;
  auto parse = [&](std::string_view text, std::optional<double>* out) {
    text = Trim(text);
    if (text.empty()) return;
    double value = 0.0;
    if (ParseNumber(text, &value) != CellStatus::kOk) {
      throw bad("'" + std::string(text) + "' is not a finite number");
    }
    *out = value;
  };
  parse(std::string_view(spec).substr(0, colon), &segment.begin);
  parse(std::string_view(spec).substr(colon + 1), &segment.end);
  if (!segment.begin && !segment.end) throw bad("neither bound given");
  if (segment.begin && segment.end && !(*segment.begin < *segment.end)) {
    throw bad("begin is not before end");
  }
  return segment;
}

void DatasetLoadOptions::SetSegment(const std::string& spec) {
  const Segment segment = ParseSegment(spec);
  t_begin = segment.begin;
  t_end = segment.end;
}

// -----------------------------------------------------------------------------------------------
// LoadDataset / WriteDatasetCsv

Dataset LoadDataset(const std::string& path, const DatasetLoadOptions& options) {
  if (std::string error; !options.IsValid(&error)) {
    throw std::invalid_argument("loading " + path + ": " + error);
  }
  if (bag::LooksLikeBag(path)) {
    Dataset dataset = LoadBag(path, options);
    DeriveHumanForce(&dataset);
    ApplySegment(options, &dataset);
    if (std::string error; !dataset.IsValid(&error)) {
      throw std::logic_error("LoadDataset produced an invalid dataset: " + error);
    }
    return dataset;
  }
  const std::string prefix = ReadPrefix(path, 512);
  const bool mat = LooksLikeMat(prefix) || HasMatExtension(path) ||
                   (FirstBinaryByte(prefix).has_value() && MatioCanOpen(path));
  Dataset dataset = mat ? LoadMat(path, options) : LoadCsv(path, options);
  DeriveHumanForce(&dataset);
  ApplySegment(options, &dataset);
  if (std::string error; !dataset.IsValid(&error)) {
    throw std::logic_error("LoadDataset produced an invalid dataset: " + error);
  }
  return dataset;
}

void WriteDatasetCsv(const std::string& path, const Dataset& dataset) {
  WriteFileAtomically(path, DatasetToCsv(path, dataset));
}

std::string DatasetToCsv(const std::string& path, const Dataset& dataset) {
  if (std::string error; !dataset.IsValid(&error)) {
    throw std::invalid_argument("cannot write " + path + ": " + error);
  }
  std::vector<const std::string*> names;
  for (const auto name : kCanonicalSignals) {
    if (auto it = dataset.signals.find(std::string(name)); it != dataset.signals.end()) {
      names.push_back(&it->first);
    }
  }
  for (const auto& [name, values] : dataset.signals) {
    if (!IsCanonical(name)) names.push_back(&name);
  }
  for (const auto* name : names) {
    if (*name == "t" || name->find_first_of(",\"\r\n") != std::string::npos ||
        Trim(*name) != *name || name->front() == '#') {
      throw std::invalid_argument("cannot write " + path + ": signal name '" + *name +
                                  "' cannot be a CSV header");
    }
  }
  std::string out;
  std::string source = dataset.source;
  std::replace_if(
      source.begin(), source.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  out += "# phri dataset" + (source.empty() ? std::string() : "; source: " + source) + "\n";
  if (dataset.LastCommandPadded()) {
    out += "# phri: num_commands=" + std::to_string(dataset.CommandCount()) + "\n";
  }
  out += "t";
  for (const auto* name : names) out += "," + *name;
  out += "\n";
  char buffer[64];
  auto append = [&](double value) {
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out.append(buffer, result.ptr);
  };
  for (size_t k = 0; k < dataset.size(); ++k) {
    append(dataset.t[k]);
    for (const auto* name : names) {
      out += ',';
      append(dataset.signals.at(*name)[k]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace phri
