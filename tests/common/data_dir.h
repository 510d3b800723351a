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

namespace phri::testing {

/// The real Wall3 identification log, relative to the data folder.
inline constexpr std::string_view kWall3Log = "datasets/wall3/IDENTIFICACION_DATOS.mat";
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

}  // namespace phri::testing
