// Atomic file replacement: readers see either the old file or the complete new one, never a
// partial write (a crash or a full disk leaves the old file untouched).
#pragma once

#include <string>

namespace phri {

/// Writes `content` to a unique temporary file in the directory of `path` (path + ".tmp.XXXXXX",
/// created with mkstemp), fsyncs it and renames it over `path`. On any failure the temporary
/// file is removed and std::runtime_error is thrown naming `path` and the errno text. The new
/// file keeps the mode of the file it replaces, or gets 0644 (not mkstemp's 0600).
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace phri
