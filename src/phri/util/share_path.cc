#include "phri/util/share_path.h"

#include <algorithm>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <system_error>

namespace phri {

namespace fs = std::filesystem;

namespace {

// Guarded: the Python module may set it while tuning threads of an earlier call look files up.
std::mutex& RelocatedMutex() {
  static std::mutex mutex;
  return mutex;
}
std::string& Relocated() {
  static std::string dir;
  return dir;
}

}  // namespace

void SetRelocatedShareDir(const std::string& dir) {
  const std::lock_guard<std::mutex> lock(RelocatedMutex());
  Relocated() = dir;
}

std::string RelocatedShareDir() {
  const std::lock_guard<std::mutex> lock(RelocatedMutex());
  return Relocated();
}

std::vector<std::string> ShareSearchPath(const std::string& executable_path) {
  std::vector<std::string> dirs;
  std::error_code ec;
  auto add = [&](const fs::path& dir) {
    if (dir.empty() || !fs::is_directory(dir, ec)) return;
    const std::string normal = fs::weakly_canonical(dir, ec).string();
    const std::string shown = normal.empty() ? dir.string() : normal;
    if (std::find(dirs.begin(), dirs.end(), shown) == dirs.end()) dirs.push_back(shown);
  };
  if (const std::string relocated = RelocatedShareDir(); !relocated.empty()) add(relocated);
  if (!executable_path.empty()) {
    add(fs::path(executable_path).parent_path() / ".." / "share" / "phri");
  }
#ifdef PHRI_SHARE_DIR
  add(fs::path(PHRI_SHARE_DIR));
#endif
  return dirs;
}

std::vector<std::string> ListShareNames(const std::string& subdir, const std::string& extension,
                                        const std::string& executable_path) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const std::string& dir : ShareSearchPath(executable_path)) {
    const fs::path folder = fs::path(dir) / subdir;
    if (!fs::is_directory(folder, ec)) continue;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      if (entry.path().extension() == extension) names.push_back(entry.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::string ResolveShareFile(const std::string& name_or_path, const std::string& subdir,
                             const std::string& extension, const std::string& executable_path) {
  std::error_code ec;
  if (fs::is_regular_file(name_or_path, ec)) return name_or_path;
  const bool looks_like_path = name_or_path.find('/') != std::string::npos;
  std::string name = name_or_path;
  if (name.size() > extension.size() &&
      name.compare(name.size() - extension.size(), extension.size(), extension) == 0) {
    name.resize(name.size() - extension.size());
  }
  std::string tried;
  if (!looks_like_path && !name.empty()) {
    for (const std::string& dir : ShareSearchPath(executable_path)) {
      const fs::path candidate = fs::path(dir) / subdir / (name + extension);
      if (fs::is_regular_file(candidate, ec)) return candidate.string();
      tried += "\n  " + candidate.string();
    }
  }
  std::string message = "'" + name_or_path + "' is neither a file nor a name in share/" + subdir;
  if (!tried.empty()) message += "; tried:" + tried;
  const std::vector<std::string> names = ListShareNames(subdir, extension, executable_path);
  if (!names.empty()) {
    message += "\navailable:";
    for (const std::string& n : names) message += " " + n;
  }
  throw std::runtime_error(message);
}

std::string CurrentExecutablePath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

}  // namespace phri
