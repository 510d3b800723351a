// The MAT log reader (libmatio, after mat_layout has checked every size the file claims): our
// signals from vector variables or matrix columns ("VAR:COL"), the time from a vector, a scalar
// sample-time variable or --sample-time (docs/datasets.md). Errors name the variable; the
// checks every format shares are AssembleDataset's.
#pragma once

#include <memory>
#include <string>

#include "phri/io/dataset_loader.h"
#include "phri/io/log_reader.h"

namespace phri {

/// Whether LoadDataset reads `path` as a MAT file: a "MATLAB" header or the HDF5 signature, the
/// extension .mat, or a binary file that libmatio opens (a v4 file without a text header, whose
/// first variable header is plausible and fits in the file). `prefix`: the file's first bytes.
bool IsMatFile(const std::string& path, const std::string& prefix);

/// Opens the file and lists its variables (errors for a corrupt or unreadable file); the
/// variables are read by Read().
std::unique_ptr<LogReader> OpenMatLog(const std::string& path, const DatasetLoadOptions& options);

}  // namespace phri
