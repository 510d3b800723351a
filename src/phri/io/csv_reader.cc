#include "phri/io/csv_reader.h"

#include <charconv>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "phri/io/column_mapping.h"
#include "phri/io/load_util.h"

namespace phri {
namespace {

using internal::CellStatus;
using internal::FirstBinaryByte;
using internal::IsCanonical;
using internal::Join;
using internal::MapFlag;
using internal::Mapped;
using internal::Num;
using internal::ParseNumber;
using internal::ReadPrefix;
using internal::SourceSpec;
using internal::SplitSource;
using internal::Trim;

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

class CsvReader final : public LogReader {
 public:
  CsvReader(const std::string& path, const DatasetLoadOptions& options);

  std::set<std::string> Signals() const override {
    std::set<std::string> have;
    for (const auto& [name, j] : by_name_) have.insert(name);
    return have;
  }
  std::string MissingSignalsError(const std::vector<std::string>& missing) const override {
    return path_ + ": missing required column" + (missing.size() > 1 ? "s " : " ") + Join(missing) +
           " " + found_ + "; map differently named columns with --map NAME=COLUMN";
  }
  RawLog Read() override;

  std::string Element(const RawColumn& column, size_t k,
                      const std::vector<double>& /*t*/) const override {
    return At(row_lines_[k]) + ": column '" + column.source + "'";
  }
  std::string TimeNotIncreasing(const RawColumn& time, size_t k) const override {
    return At(row_lines_[k]) + ": time '" + time.source + "' = " + Num(time.values[k]) +
           " is not after " + Num(time.values[k - 1]) + " on line " +
           std::to_string(row_lines_[k - 1] + 1) + "; time must strictly increase";
  }
  std::string BadCommandCount(size_t num_commands, size_t rows) const override {
    return path_ + ": '# phri: num_commands=" + std::to_string(num_commands) +
           "' but the file has " + std::to_string(rows) + " rows (must be rows or rows - 1)";
  }
  std::string PaddedCommandDiffers(const std::string& name, size_t num_commands,
                                   const std::vector<double>& c) const override {
    const size_t rows = c.size();
    return At(row_lines_[rows - 1]) + ": column '" + name +
           "': '# phri: num_commands=" + std::to_string(num_commands) +
           "' marks the last row's command as a padded copy, but it differs from the row "
           "before (" +
           Num(c[rows - 1]) + " vs " + Num(c[rows - 2]) + ")";
  }

 private:
  // "file:LINE" for a 0-based line index.
  std::string At(size_t index) const { return path_ + ":" + std::to_string(index + 1); }
  // A comment line; records a "# phri: num_commands=N" one.
  bool IsComment(std::string_view trimmed) {
    if (trimmed.empty() || trimmed.front() != '#') return false;
    if (auto n = ParseNumCommandsComment(trimmed)) num_commands_comment_ = n;
    return true;
  }

  std::string path_;
  const DatasetLoadOptions& options_;
  std::string content_;
  std::vector<std::string_view> lines_;  // into content_
  size_t header_index_ = 0;
  std::vector<CsvColumn> columns_;
  std::map<std::string, size_t> by_name_;  // our name -> column
  std::string found_;                      // "(columns found: ...)"
  bool uniform_time_ = false;
  std::string time_header_;
  std::optional<size_t> num_commands_comment_;
  std::vector<std::string> notes_;
  std::vector<size_t> row_lines_;  // line index of each data row
};

CsvReader::CsvReader(const std::string& path, const DatasetLoadOptions& options)
    : path_(path), options_(options) {
  content_ = ReadPrefix(path, 0);
  std::string& content = content_;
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
  {
    std::string_view all(content);
    size_t start = 0;
    while (start <= all.size()) {
      const auto nl = all.find('\n', start);
      lines_.push_back(
          all.substr(start, nl == std::string_view::npos ? std::string_view::npos : nl - start));
      if (nl == std::string_view::npos) break;
      start = nl + 1;
    }
  }

  // Header: first line that is neither blank nor a comment.
  header_index_ = 0;
  while (header_index_ < lines_.size() &&
         (Trim(lines_[header_index_]).empty() || IsComment(Trim(lines_[header_index_])))) {
    ++header_index_;
  }
  if (header_index_ == lines_.size()) {
    throw std::runtime_error(path + ": no header row (only comments or blank lines)");
  }
  const std::string_view header_line = lines_[header_index_];
  if (header_line.find(',') == std::string_view::npos) {
    if (header_line.find(';') != std::string_view::npos) {
      throw std::runtime_error(At(header_index_) +
                               ": the header is separated by ';'; phri reads comma-separated "
                               "values with '.' as decimal point");
    }
    if (header_line.find('\t') != std::string_view::npos) {
      throw std::runtime_error(At(header_index_) +
                               ": the header is tab-separated; phri reads comma-separated values");
    }
  }

  std::map<std::string, size_t> by_header;
  for (const auto cell : SplitCells(header_line)) {
    CsvColumn column;
    column.header = std::string(cell);
    if (column.header.empty()) {
      throw std::runtime_error(At(header_index_) + ": column " +
                               std::to_string(columns_.size() + 1) + " has an empty name");
    }
    const auto [it, inserted] = by_header.emplace(column.header, columns_.size());
    if (!inserted) {
      throw std::runtime_error(At(header_index_) + ": column '" + column.header +
                               "' appears twice (columns " + std::to_string(it->second + 1) +
                               " and " + std::to_string(columns_.size() + 1) + ")");
    }
    column.name = column.header;
    columns_.push_back(std::move(column));
  }
  std::vector<std::string> headers;
  for (const auto& c : columns_) headers.push_back(c.header);
  found_ = "(columns found: " + Join(headers) + ")";

  // Time source.
  if (Mapped(options_, "ts") != nullptr) {
    throw std::runtime_error(path + ": " + MapFlag("ts", *Mapped(options_, "ts")) +
                             " names a scalar sample-time variable, which only MAT files have; "
                             "for a CSV file give the sample time with --sample-time");
  }
  uniform_time_ = options_.sample_time.has_value();
  if (!uniform_time_)
    time_header_ = Mapped(options_, "t") ? *Mapped(options_, "t") : options_.time_variable;

  // Renames from the mapping (our name <- header). "t" is the time column.
  std::map<std::string, std::string> renames;  // header -> our name
  for (const auto& [name, source] : options_.mapping) {
    if (name == "t" && uniform_time_) continue;
    if (!by_header.count(source)) {
      SourceSpec spec;
      const bool column_form = source.find(':') != std::string::npos &&
                               SplitSource(source, &spec).empty() && by_header.count(spec.variable);
      throw std::runtime_error(
          path + ": " + MapFlag(name, source) + ": no column '" + source + "' " + found_ +
          (column_form ? "; VAR:COL selects a column of a MAT matrix variable, in a CSV file map "
                         "the column by its header name"
                       : ""));
    }
    renames[source] = name;
  }
  if (!uniform_time_ && !by_header.count(time_header_)) {
    throw std::runtime_error(path + ": no time column '" + time_header_ + "' " + found_ +
                             "; name it with --map t=COLUMN, or give --sample-time S for "
                             "uniformly sampled rows");
  }
  if (!uniform_time_) renames[time_header_] = "t";
  for (size_t j = 0; j < columns_.size(); ++j) {
    auto& column = columns_[j];
    const auto rename = renames.find(column.header);
    if (rename != renames.end()) column.name = rename->second;
    const bool mapped = rename != renames.end();
    column.strict = mapped || IsCanonical(column.name);
    if (uniform_time_ && column.header == options_.time_variable && !mapped) {
      column.dropped = true;
      notes_.push_back("column '" + column.header + "' ignored: time made from --sample-time");
      continue;
    }
    const auto [it, inserted] = by_name_.emplace(column.name, j);
    if (!inserted) {
      const auto& other = columns_[it->second];
      throw std::runtime_error(path + ": columns '" + other.header + "' and '" + column.header +
                               "' would both be signal '" + column.name +
                               "' (check --map; a column keeps its name unless mapped)");
    }
  }
}

RawLog CsvReader::Read() {
  std::optional<size_t> blank_line;
  for (size_t index = header_index_ + 1; index < lines_.size(); ++index) {
    const std::string_view trimmed = Trim(lines_[index]);
    if (trimmed.empty()) {
      if (!blank_line) blank_line = index;
      continue;
    }
    if (IsComment(trimmed)) continue;
    if (blank_line) {
      throw std::runtime_error(At(*blank_line) +
                               ": empty line inside the data (data continues at "
                               "line " +
                               std::to_string(index + 1) + ")");
    }
    const auto cells = SplitCells(lines_[index]);
    if (cells.size() != columns_.size()) {
      throw std::runtime_error(At(index) + ": " + std::to_string(cells.size()) +
                               " cells, expected " + std::to_string(columns_.size()) +
                               " as in the header at line " + std::to_string(header_index_ + 1));
    }
    for (size_t j = 0; j < columns_.size(); ++j) {
      auto& column = columns_[j];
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
        throw std::runtime_error(At(index) + ": column '" + column.header + "': " + what);
      }
      column.dropped = true;
      column.values.clear();
      notes_.push_back("column '" + column.header + "' ignored (not needed, and line " +
                       std::to_string(index + 1) + " has " + what + ")");
    }
    row_lines_.push_back(index);
  }
  const size_t rows = row_lines_.size();
  if (rows == 0) throw std::runtime_error(path_ + ": header only, no data rows");
  if (rows == 1) throw std::runtime_error(path_ + ": only one data row; a log needs at least 2");

  RawLog raw;
  raw.path = path_;
  for (auto& column : columns_) {
    if (column.dropped) continue;
    RawColumn signal{column.name, column.header, std::move(column.values)};
    if (column.name == "t") {
      raw.time = std::move(signal);
    } else {
      raw.columns.push_back(std::move(signal));
    }
  }
  if (uniform_time_) {
    raw.sample_time = options_.sample_time;
    raw.sample_time_note = "t made from --sample-time " + Num(*options_.sample_time) + " s";
  }
  raw.num_commands = num_commands_comment_;
  raw.notes = std::move(notes_);
  // The text is no longer needed (messages use the line numbers): free it before assembly.
  lines_ = {};
  content_ = {};
  return raw;
}

}  // namespace

std::unique_ptr<LogReader> OpenCsvLog(const std::string& path, const DatasetLoadOptions& options) {
  return std::make_unique<CsvReader>(path, options);
}

}  // namespace phri
