// Atomic file replacement: readers see either the old file or the complete new one, never a
// partial write (a crash or a full disk leaves the old file untouched).
#pragma once

#include <string>
#include <vector>

namespace phri {

/// Writes `content` to a unique temporary file in the directory of `path` (path + ".tmp.XXXXXX",
/// created with mkstemp), fsyncs it and renames it over `path`. On any failure the temporary
/// file is removed and std::runtime_error is thrown naming `path` and the errno text. The new
/// file keeps the mode of the file it replaces, or gets 0644 (not mkstemp's 0600).
void WriteFileAtomically(const std::string& path, const std::string& content);

/// One file of WriteFilesAtomically.
struct FileContent {
  std::string path;
  std::string content;
};

/// The outputs of one command: every file is first written and fsynced to its temporary file,
/// and only when all of them succeeded are they renamed in order. A failure while writing (full
/// disk, unwritable directory) therefore leaves every target untouched and no temporary file;
/// only a failing rename (rare: the directory changed under us) can leave the earlier targets
/// replaced. Throws std::runtime_error naming the path, as WriteFileAtomically.
void WriteFilesAtomically(const std::vector<FileContent>& files);

}  // namespace phri
