// The steps every log format shares, after its reader (csv_reader, mat_reader,
// bag/bag_dataset): required signals, lengths and command padding, plausibility, the time from
// a vector (strictly increasing) or a sample time, f_h from f_push − f_pull, the segment.
#pragma once

#include "phri/io/dataset.h"
#include "phri/io/dataset_loader.h"
#include "phri/io/log_reader.h"

namespace phri {

/// Refuses required signals `reader` lacks (before reading anything), reads its columns and
/// makes of them a Dataset that satisfies Dataset::IsValid, or throws std::runtime_error with
/// the reader's words for the place at fault (docs/datasets.md).
Dataset AssembleDataset(LogReader& reader, const DatasetLoadOptions& options);

}  // namespace phri
