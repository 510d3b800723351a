#include "phri/io/assemble_dataset.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "phri/io/dataset_segment.h"
#include "phri/io/load_util.h"
#include "phri/io/typed_logs.h"

namespace phri {

using internal::Join;
using internal::Num;

std::string LogReader::BadCommandCount(size_t num_commands, size_t rows) const {
  return "num_commands is " + std::to_string(num_commands) + " for " + std::to_string(rows) +
         " rows (must be rows or rows - 1)";
}

std::string LogReader::PaddedCommandDiffers(const std::string& name, size_t /*num_commands*/,
                                            const std::vector<double>& /*values*/) const {
  return "the padded last command of '" + name + "' must repeat the one before";
}

namespace {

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

// Throws naming the reader's place of the first implausible value of `column`.
void CheckPlausible(const LogReader& reader, const RawColumn& column,
                    const std::vector<double>& t) {
  const auto limit = PlausibilityLimit(column.name);
  if (!limit) return;
  const std::vector<double>& values = column.values;
  for (size_t k = 0; k < values.size(); ++k) {
    if (std::abs(values[k]) > limit->max) {
      throw std::runtime_error(reader.Element(column, k, t) + ": |" + column.name +
                               "| = " + Num(std::abs(values[k])) + " exceeds " + Num(limit->max) +
                               " " + limit->unit + ", physically implausible (looks like " +
                               limit->hint + "?). Convert to SI units.");
    }
  }
}

// Measurements (and a time vector) share one length n; commands have n or n − 1 (the first
// measurement is the state before the first command, as in the Wall3 log). Returns n and the
// command length, if the log has commands.
size_t CheckLengths(const RawLog& raw, std::optional<size_t>* command_length) {
  auto describe_lengths = [&] {
    std::vector<std::string> items;
    if (raw.time) {
      items.push_back("t" + (raw.time->source == "t" ? "" : " (" + raw.time->source + ")") + ": " +
                      std::to_string(raw.time->values.size()));
    }
    for (const auto& s : raw.columns) {
      items.push_back(s.name + (s.source == s.name ? "" : " (" + s.source + ")") + ": " +
                      std::to_string(s.values.size()));
    }
    return Join(items);
  };
  size_t rows = 0;
  if (raw.time) rows = raw.time->values.size();
  for (const auto& s : raw.columns) rows = std::max(rows, s.values.size());
  bool lengths_ok = true;
  if (raw.time && raw.time->values.size() != rows) lengths_ok = false;
  for (const auto& s : raw.columns) {
    if (IsCommandSignal(s.name)) {
      if (*command_length && **command_length != s.values.size()) lengths_ok = false;
      *command_length = s.values.size();
      if (s.values.size() != rows && s.values.size() + 1 != rows) lengths_ok = false;
    } else if (s.values.size() != rows) {
      lengths_ok = false;
    }
  }
  if (!lengths_ok) {
    throw std::runtime_error(raw.path + ": arrays of different lengths: " + describe_lengths() +
                             ". All must have the same length, except that the commands " +
                             "(u_ref, omega_ref) may be one sample shorter than the measurements");
  }
  if (rows < 2) {
    throw std::runtime_error(raw.path + ": the arrays have " + std::to_string(rows) +
                             " sample(s); a log needs at least 2");
  }
  return rows;
}

void DeriveHumanForce(Dataset* dataset) {
  if (dataset->Has("f_h") || !dataset->Has("f_push") || !dataset->Has("f_pull")) return;
  // f_H = f_Ht − f_Hr: push minus pull (paper, section 2; design/model-notes.md).
  dataset->signals["f_h"] =
      HumanForce(dataset->signals.at("f_push"), dataset->signals.at("f_pull"));
  dataset->notes.push_back("f_h derived as f_push - f_pull");
}

}  // namespace

Dataset AssembleDataset(LogReader& reader, const DatasetLoadOptions& options) {
  if (const auto missing = MissingSignals(options.kind, reader.Signals()); !missing.empty()) {
    throw std::runtime_error(reader.MissingSignalsError(missing));
  }
  RawLog raw = reader.Read();
  if (!raw.time && !raw.sample_time) {
    throw std::logic_error(raw.path + ": the reader gave neither a time nor a sample time");
  }
  std::optional<size_t> command_length;
  const size_t rows = CheckLengths(raw, &command_length);

  Dataset dataset;
  dataset.source = raw.path;
  dataset.notes = std::move(raw.notes);
  if (!raw.time) {
    dataset.t.resize(rows);
    for (size_t k = 0; k < rows; ++k) dataset.t[k] = static_cast<double>(k) * *raw.sample_time;
  }
  const std::vector<double>& t = raw.time ? raw.time->values : dataset.t;
  if (options.check_plausibility) {
    for (const auto& column : raw.columns) CheckPlausible(reader, column, t);
  }

  // Commands one sample shorter than the measurements: the last row's command is a copy of the
  // one before, never applied (Dataset::num_commands).
  dataset.num_commands = command_length.value_or(rows);
  if (dataset.num_commands + 1 == rows) {
    dataset.notes.push_back(
        "commands have " + std::to_string(rows - 1) + " samples, measurements " +
        std::to_string(rows) +
        ": row k holds command k and measurement k (measurement k+1 follows command k); the last "
        "row's command repeats the one before and is never applied");
  }
  for (auto& column : raw.columns) {
    if (column.values.size() + 1 == rows) column.values.push_back(column.values.back());
    dataset.signals[column.name] = std::move(column.values);
  }

  if (raw.time) {
    for (size_t k = 1; k < rows; ++k) {
      if (!(t[k] > t[k - 1])) throw std::runtime_error(reader.TimeNotIncreasing(*raw.time, k));
    }
    dataset.t = std::move(raw.time->values);
  } else {
    dataset.notes.push_back(raw.sample_time_note);
  }

  if (raw.num_commands) {
    const size_t declared = *raw.num_commands;
    if (declared != rows && declared + 1 != rows) {
      throw std::runtime_error(reader.BadCommandCount(declared, rows));
    }
    dataset.num_commands = declared;
    // A padded last command is a copy of the one before (what WriteDatasetCsv writes); a file
    // edited since then is refused here rather than failing Dataset::IsValid later.
    if (dataset.LastCommandPadded()) {
      for (const char* name : {"u_ref", "omega_ref"}) {
        const auto it = dataset.signals.find(name);
        if (it == dataset.signals.end()) continue;
        const std::vector<double>& c = it->second;
        if (c[rows - 1] != c[rows - 2]) {
          throw std::runtime_error(reader.PaddedCommandDiffers(name, declared, c));
        }
      }
    }
  }

  DeriveHumanForce(&dataset);
  CutSegment(options.t_begin, options.t_end, &dataset);
  if (std::string error; !dataset.IsValid(&error)) {
    throw std::logic_error("LoadDataset produced an invalid dataset: " + error);
  }
  return dataset;
}

}  // namespace phri
