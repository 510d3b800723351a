#include "phri/util/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace phri {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& what, int error_number) {
  throw std::runtime_error("cannot write " + path + ": " + what + ": " +
                           std::strerror(error_number));
}

// Directory of `path` for fsync after the rename ("." when `path` has no slash).
std::string DirectoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// Writes `content` to a new temporary file beside `path` and fsyncs it; returns its name. On
// failure nothing is left behind and std::runtime_error names `path`.
std::string Stage(const std::string& path, const std::string& content) {
  if (path.empty()) throw std::runtime_error("cannot write a file with an empty path");
  std::string pattern = path + ".tmp.XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) Fail(path, "cannot create a temporary file", errno);
  const std::string temp(name.data());

  // Closes and removes the temporary file, then throws with the saved errno.
  auto abort = [&](const std::string& what, int error_number, bool close_fd) {
    if (close_fd) ::close(fd);
    ::unlink(temp.c_str());
    Fail(path, what + " (" + temp + ")", error_number);
  };

  // mkstemp creates 0600: keep the mode of the file being replaced, else use 0644. (Reading the
  // umask would mean changing it, which is process-wide state.)
  struct stat existing {};
  const mode_t mode = ::stat(path.c_str(), &existing) == 0 ? (existing.st_mode & 07777) : 0644;
  if (::fchmod(fd, mode) != 0) abort("fchmod failed", errno, true);

  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      abort("write failed", errno, true);
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  if (::fsync(fd) != 0) abort("fsync failed", errno, true);
  if (::close(fd) != 0) abort("close failed", errno, false);
  return temp;
}

// Renames the staged `temp` over `path` (removing `temp` on failure) and makes it durable.
void Commit(const std::string& temp, const std::string& path) {
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int error_number = errno;
    ::unlink(temp.c_str());
    Fail(path, "rename failed (" + temp + ")", error_number);
  }
  // Make the rename itself durable; failure here does not undo the (already visible) write.
  const int dir_fd = ::open(DirectoryOf(path).c_str(), O_RDONLY | O_DIRECTORY);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& content) {
  Commit(Stage(path, content), path);
}

void WriteFilesAtomically(const std::vector<FileContent>& files) {
  std::vector<std::string> temps;
  try {
    for (const FileContent& file : files) temps.push_back(Stage(file.path, file.content));
  } catch (...) {
    for (const std::string& temp : temps) ::unlink(temp.c_str());
    throw;
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    try {
      Commit(temps[i], files[i].path);
    } catch (...) {
      for (std::size_t j = i + 1; j < temps.size(); ++j) ::unlink(temps[j].c_str());
      throw;
    }
  }
}

}  // namespace phri
