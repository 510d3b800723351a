// Where the data that is not in the repository lives (the real Wall3 log, fuzz findings kept
// outside it): $PHRI_DATA_DIR if set, else `../shared` beside the checkout (the compile
// definition PHRI_SHARED_DIR). The folder has the layout of ../shared: datasets/wall3/...,
// reliability/... The one place for that path logic: the tests (through test_data.h, which
// also decides what a test does when a file is missing) and the benchmarks use it.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

namespace phri::test {

/// The real Wall3 identification log, relative to the data folder.
inline constexpr std::string_view kWall3Log = "datasets/wall3/IDENTIFICACION_DATOS.mat";
/// Its variables as phri's signals (the --map of docs/identification.md).
inline constexpr std::string_view kWall3Map = "u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts";
/// The MAT file on which libmatio asked for 3 GB (a fuzz finding kept in the data folder).
inline constexpr std::string_view kMatOom3GB = "reliability/dataset_mat_oom_3GB.mat";

/// $PHRI_DATA_DIR if set and not empty, else ../shared beside the checkout.
inline std::filesystem::path DataDir() {
  const char* env = std::getenv("PHRI_DATA_DIR");
  if (env != nullptr && *env != '\0') return env;
  return PHRI_SHARED_DIR;
}

/// Full path of a file of the data folder (it may not exist).
inline std::filesystem::path DataFile(std::string_view relative) {
  return DataDir() / std::filesystem::path(relative);
}

/// Where a data file comes from, for the message of a test that cannot find it.
inline std::string HowToGet(std::string_view relative) {
  if (relative.starts_with("datasets/rosbag2/upstream/")) {
    return "rosbag2's own test bags, copied unchanged from the ros2/rosbag2 repository (Apache "
           "License 2.0, commit 25304dd36e51): rosbag2_py/test/resources/{sqlite3,mcap}/talker "
           "and rosbag2_tests/resources/{sqlite3,mcap}/cdr_test";
  }
  if (relative == kWall3Log) {
    return "it is public: GitHub repository lfrecalde1/TESIS_REPOSITORIO, file "
           "CONTROLADORES/TESIS_ALGORITMOS_CONTROL/Estimacion_Dinamica/IDENTIFICACION_DATOS.mat "
           "(commit 82c7eaaf45fab1f72232c95fa78478c730805222); it has no licence file, so phri "
           "does not redistribute it";
  }
  return "it is part of the shared data folder that sits beside the development checkout";
}

/// The message of a test or benchmark that cannot find a data file.
inline std::string MissingDataMessage(std::string_view relative) {
  return "missing data file " + DataFile(relative).string() + " (" + HowToGet(relative) +
         "); put it at " + std::string(relative) +
         " under ../shared beside the checkout, or set PHRI_DATA_DIR to a folder that has it";
}

/// The same for a path given in full: relative to the data folder when it is inside it.
inline std::string MissingDataMessage(const std::filesystem::path& path) {
  const std::filesystem::path relative = path.lexically_relative(DataDir());
  if (relative.empty() || *relative.begin() == "..") {
    return "missing data file " + path.string() + " (not under the data folder " +
           DataDir().string() + ")";
  }
  return MissingDataMessage(std::string_view(relative.string()));
}

}  // namespace phri::test
