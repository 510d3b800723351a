// Dataset export as CSV, the format the CSV reader loads back exactly (docs/datasets.md).
#pragma once

#include <string>

#include "phri/io/dataset.h"

namespace phri {

/// Writes `dataset` as CSV (t first, then canonical signals, then others by name) with the
/// shortest digits that read back to exactly the same doubles, atomically (temp + rename).
/// A padded last command is recorded in a "# phri: num_commands=N" comment that LoadDataset
/// honours, so the round trip is exact. Throws std::invalid_argument if !dataset.IsValid(),
/// std::runtime_error naming the path if writing fails.
void WriteDatasetCsv(const std::string& path, const Dataset& dataset);

/// The text WriteDatasetCsv writes (`path` only names the file in messages); throws as it does.
std::string DatasetToCsv(const std::string& path, const Dataset& dataset);

}  // namespace phri
