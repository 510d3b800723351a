// The CSV log reader: a header row, comma-separated numbers, '#' comments (docs/datasets.md).
// It maps headers to our signal names (a rename per --map entry), finds the time column, reads
// every cell, and names the line and column of whatever it refuses; the checks every format
// shares are AssembleDataset's.
#pragma once

#include <memory>
#include <string>

#include "phri/io/dataset_loader.h"
#include "phri/io/log_reader.h"

namespace phri {

/// Reads the whole file, its header and the mapping (errors naming the line or the flag). The
/// rows are parsed by Read().
std::unique_ptr<LogReader> OpenCsvLog(const std::string& path, const DatasetLoadOptions& options);

}  // namespace phri
