// Where the shipped data (share/: scenarios, operator profiles, presets) is found.
//
// Search order: the relocated share directory when one is set (SetRelocatedShareDir: a relocated
// installation, or a host program such as the Python module that knows where its prefix is),
// then the installed tree next to the executable (<exe dir>/../share/phri, as laid out by
// `cmake --install`), then the source tree the library was built from (the PHRI_SHARE_DIR compile
// definition of phri_core). An installed binary thus prefers its own data.
//
// The library reads no environment: the `phri` program and the Python module pass
// $PHRI_SHARE_DIR to SetRelocatedShareDir.
#pragma once

#include <string>
#include <vector>

namespace phri {

/// Sets the relocated share directory searched first ("" for none, the default). Process-wide,
/// as every lookup in the libraries (tuning's banks and profiles among them) must see it; set it
/// at start-up, before the first lookup.
void SetRelocatedShareDir(const std::string& dir);
std::string RelocatedShareDir();

/// The share directories to search, in order (only those that exist). `executable_path` is the
/// running program's path (e.g. from /proc/self/exe); empty skips the installed-tree entry.
std::vector<std::string> ShareSearchPath(const std::string& executable_path = "");

/// Resolves a NAME|FILE argument: an existing file is returned as given; otherwise NAME (with or
/// without the extension) is looked up as <share>/<subdir>/<NAME><extension> along
/// ShareSearchPath. Throws std::runtime_error naming what was tried and the available names.
std::string ResolveShareFile(const std::string& name_or_path, const std::string& subdir,
                             const std::string& extension = ".yaml",
                             const std::string& executable_path = "");

/// Names (file stems) of the <subdir>/*<extension> files along the search path, sorted, unique.
std::vector<std::string> ListShareNames(const std::string& subdir,
                                        const std::string& extension = ".yaml",
                                        const std::string& executable_path = "");

/// The path of the running executable (/proc/self/exe), or "" when unknown.
std::string CurrentExecutablePath();

}  // namespace phri
