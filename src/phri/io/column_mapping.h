// The column mapping every format reader shares: how a mapping source is written ("VAR",
// "VAR:COL", "/topic:field"), which source a signal has, and how a message names the flag.
// DatasetLoadOptions' own checks and parsers are defined beside these (column_mapping.cc).
#pragma once

#include <cstddef>
#include <string>

#include "phri/io/dataset_loader.h"

namespace phri::internal {

/// "VAR" or "VAR:COL" (COL 1-based); column 0 means the whole variable. A bag topic source
/// ("/topic:field") is kept whole in `variable`.
struct SourceSpec {
  std::string variable;
  size_t column = 0;
};

/// Empty on success, else what is wrong with `source`.
std::string SplitSource(const std::string& source, SourceSpec* spec);

/// The mapping entry for `name`, if any.
const std::string* Mapped(const DatasetLoadOptions& options, const std::string& name);

/// "--map NAME=SOURCE", as messages quote it.
std::string MapFlag(const std::string& name, const std::string& source);

}  // namespace phri::internal
