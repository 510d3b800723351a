#include "output_paths.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "phri/tuning/distributed.h"

namespace phri::cli {
namespace fs = std::filesystem;

namespace {

void CheckOne(const OutputPath& out) {
  auto fail = [&](const std::string& why) {
    throw std::invalid_argument(out.flag + " " + out.path + ": " + why);
  };
  std::error_code error;
  if (fs::is_directory(out.path, error)) fail("is a directory, expected a file name");
  const fs::path parent = fs::path(out.path).parent_path();
  const std::string dir = parent.empty() ? "." : parent.string();
  const fs::file_status status = fs::status(dir, error);
  if (!fs::exists(status)) fail("cannot write: the directory " + dir + " does not exist");
  if (!fs::is_directory(status)) fail("cannot write: " + dir + " is not a directory");
  // The file is written as a temporary file in that directory, then renamed.
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    fail("cannot write in the directory " + dir + ": " + std::strerror(errno));
  }
}

// `path` made absolute and without . and .. (symbolic links resolved where they exist).
fs::path Normal(const std::string& path) {
  std::error_code error;
  fs::path normal = fs::weakly_canonical(path, error);
  if (error) normal = fs::absolute(path, error).lexically_normal();
  return normal;
}

void CheckAll(const std::vector<OutputPath>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].path.empty()) continue;
    CheckOne(outputs[i]);
    for (std::size_t j = 0; j < i; ++j) {
      if (outputs[j].path.empty()) continue;
      if (Normal(outputs[i].path) == Normal(outputs[j].path)) {
        throw std::invalid_argument(outputs[i].flag + " " + outputs[i].path +
                                    ": the same file as " + outputs[j].flag + " " +
                                    outputs[j].path);
      }
    }
  }
}

}  // namespace

void CheckOutputPaths(const std::vector<OutputPath>& outputs) {
  // Only rank 0 writes, so only its view of the file system counts (the same error on all).
  const std::string error = tuning::RunOnRoot([&] { CheckAll(outputs); });
  if (!error.empty()) throw std::invalid_argument(error);
}

void ThrowIfFailed(const std::string& error) {
  if (!error.empty()) throw std::runtime_error(error);
}

std::string RanksNote() {
  const int ranks = tuning::CurrentRunExecutor().size();
  return ranks > 1 ? ", " + std::to_string(ranks) + " MPI ranks" : "";
}

}  // namespace phri::cli
