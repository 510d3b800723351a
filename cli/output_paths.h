// Checks of the files a command will write, made before it reads or computes anything, so that
// a bad output path fails at once and never after other outputs were written.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace phri::cli {

/// An output of a command: the flag that names it (for messages) and the path ("" = not asked).
struct OutputPath {
  std::string flag;
  std::string path;
};

/// Throws std::invalid_argument, naming the flag and the path, when a given path cannot be
/// written: it is a directory, its directory does not exist, is not a directory or is not
/// writable, or two outputs name the same file. Writes nothing.
void CheckOutputPaths(const std::vector<OutputPath>& outputs);

/// Throws std::runtime_error(error) unless `error` is empty: the agreed outcome of a write made
/// by rank 0 alone (phri::tuning::RunOnRoot), so that every rank fails with the same message.
void ThrowIfFailed(const std::string& error);

/// ", N MPI ranks" when the command runs on more than one rank, else "".
std::string RanksNote();

}  // namespace phri::cli
