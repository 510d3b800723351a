// What a format reader (csv_reader, mat_reader, bag/bag_dataset) gives AssembleDataset: first
// the names of the signals a file has under the mapping (so a missing one is refused before any
// data is read), then its raw columns and the metadata it found (a time vector or a sample
// time, a declared command count, notes). The reader also words the messages that point into
// its file (a CSV line, a MAT variable's element, a bag topic at a time).
#pragma once

#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace phri {

/// One signal as read from a file, before the checks every format shares.
struct RawColumn {
  std::string name;    // our signal name ("t" for the time)
  std::string source;  // where it is: a CSV header, a MAT "VAR" or "VAR:COL", a "/topic:field"
  std::vector<double> values;
};

struct RawLog {
  std::string path;
  /// The signals (not the time), in the order the checks visit them.
  std::vector<RawColumn> columns;
  /// The time vector the file gives; else the rows are t_k = k·sample_time from 0.
  std::optional<RawColumn> time;
  std::optional<double> sample_time;
  std::string sample_time_note;  // the note for a time made from sample_time
  /// How many rows carry a command, when the file says so (the CSV "# phri: num_commands=N"
  /// comment); else commands one sample shorter than the measurements are padded.
  std::optional<size_t> num_commands;
  std::vector<std::string> notes;  // what the reader did (columns ignored, ...), in order
};

class LogReader {
 public:
  virtual ~LogReader() = default;

  /// Our names of the signals the file gives under the mapping (read before any data).
  virtual std::set<std::string> Signals() const = 0;
  /// The error for the required signals `missing` (Signals() lacks them): what the file has and
  /// how to map it.
  virtual std::string MissingSignalsError(const std::vector<std::string>& missing) const = 0;
  /// Reads the columns, once (the reader may close its file then; the messages below still
  /// work). Throws std::runtime_error naming the file and the place at fault.
  virtual RawLog Read() = 0;

  /// Where element k of `column` is, for a message ("log.csv:12: column 'u'"); `t` is the
  /// log's time.
  virtual std::string Element(const RawColumn& column, size_t k,
                              const std::vector<double>& t) const = 0;
  /// The error for a time element k that is not after element k − 1.
  virtual std::string TimeNotIncreasing(const RawColumn& time, size_t k) const = 0;
  /// The errors for a declared command count (RawLog::num_commands) that does not fit `rows`,
  /// and for a padded last command of `name` that differs from the one before.
  virtual std::string BadCommandCount(size_t num_commands, size_t rows) const;
  virtual std::string PaddedCommandDiffers(const std::string& name, size_t num_commands,
                                           const std::vector<double>& values) const;
};

}  // namespace phri
