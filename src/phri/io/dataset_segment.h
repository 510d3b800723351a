// Cutting a dataset to the rows of a time segment (DatasetLoadOptions::t_begin, t_end).
#pragma once

#include <optional>

#include "phri/io/dataset.h"

namespace phri {

/// Keeps the rows with t in [begin, end] (either bound optional; both unset: nothing to do).
/// t keeps its original values; a padded last command stays padded only if the last row is
/// kept. Adds a note and " (segment B:E s)" to the source. Throws std::runtime_error naming the
/// source if fewer than 2 rows are kept.
void CutSegment(std::optional<double> begin, std::optional<double> end, Dataset* dataset);

}  // namespace phri
