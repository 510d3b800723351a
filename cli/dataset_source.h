// The shared --map / --sample-time / --segment options of the subcommands that read a log
// (identify, plot, fit-operator, …). The log paths themselves (--data, --validate) stay with
// each command. Formats and rules: docs/datasets.md.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "phri/io/dataset_loader.h"

namespace phri::cli {

struct DatasetSource {
  std::vector<std::string> maps;  // each "NAME=SOURCE[,NAME=SOURCE…]"; flags merge
  double sample_time = 0.0;       // [s]; 0: not given
  std::string segment;            // "BEGIN:END"; empty: the whole log
  std::string bag_time = "header";  // bags: "header" or "receive"
  std::string time_base;            // bags: the topic whose times are the rows
  double max_gap = 0.0;             // bags: [s]; 0: 3 median periods

  /// LoadDataset options for a log of `kind`. Throws std::invalid_argument naming the flag.
  DatasetLoadOptions Options(LogKind kind = LogKind::kRobot) const;
};

/// For --data / --validate: an existing file, or a ROS 2 bag directory (with metadata.yaml).
CLI::Validator ExistingLog();

/// Adds --map (repeatable), --sample-time, --segment (alias --trim) and, for ROS 2 bags,
/// --bag-time, --time-base and --max-gap to `command`, storing
/// into `source`, which must outlive the parse.
void AddDatasetSourceOptions(CLI::App* command, DatasetSource* source);

}  // namespace phri::cli
