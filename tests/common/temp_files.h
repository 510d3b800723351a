// Files and folders for tests: read and write a whole file, and a temporary folder that removes
// itself. The one place for these helpers across the test executables.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace phri::test {

/// The whole file as bytes ("" when it cannot be read).
inline std::string ReadFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

/// Writes `bytes` to `path` (created or truncated).
inline void WriteFileBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

/// A fresh folder phri_<name>_<pid> in the system's temporary folder, removed with its contents
/// when the object goes (ctest runs each test in its own process, so the pid keeps parallel
/// tests apart).
class ScopedTempDir {
 public:
  explicit ScopedTempDir(const std::string& name = "test")
      : path_(std::filesystem::temp_directory_path() /
              ("phri_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScopedTempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// The path of `file` inside the folder, as a string.
  std::string operator/(const std::string& file) const { return (path_ / file).string(); }
  /// Writes `bytes` to `file` inside the folder and returns its path.
  std::filesystem::path Write(const std::string& file, const std::string& bytes) const {
    WriteFileBytes(path_ / file, bytes);
    return path_ / file;
  }
  /// The names in the folder, sorted.
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(path_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace phri::test
