// What a test does when a file of the data folder (data_dir.h: $PHRI_DATA_DIR, else ../shared
// beside the checkout) is missing: every test that reads such a file starts with
// PHRI_DATA_FILE_OR_SKIP. A missing file skips the test with a message that names the file and
// how to get it; with PHRI_REQUIRE_DATA=1 (set by ctest where the folder was present at
// configure time) a missing file fails the test instead, so that a checkout that has the data
// never skips silently.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string_view>

#include "common/data_dir.h"

namespace phri::test {

/// True if a missing data file must fail the test (PHRI_REQUIRE_DATA=1) rather than skip it.
inline bool DataRequired() {
  const char* env = std::getenv("PHRI_REQUIRE_DATA");
  return env != nullptr && std::string_view(env) == "1";
}

}  // namespace phri::test

/// Skips the test if the data file `file` (a full path inside the data folder) is missing, or
/// fails it under PHRI_REQUIRE_DATA=1, with MissingDataMessage.
#define PHRI_SKIP_WITHOUT_DATA(file)                                            \
  if (const std::filesystem::path phri_data_file_ = (file);                     \
      !std::filesystem::exists(phri_data_file_)) {                              \
    if (::phri::test::DataRequired()) {                                         \
      FAIL() << ::phri::test::MissingDataMessage(phri_data_file_)               \
             << " [PHRI_REQUIRE_DATA=1: this checkout is expected to have it]"; \
    }                                                                           \
    GTEST_SKIP() << ::phri::test::MissingDataMessage(phri_data_file_);          \
  }

/// Declares `const std::filesystem::path var` for the data file `relative` (relative to the data
/// folder); if it is missing, skips the test (or fails it under PHRI_REQUIRE_DATA=1).
#define PHRI_DATA_FILE_OR_SKIP(var, relative)                         \
  const std::filesystem::path var = ::phri::test::DataFile(relative); \
  PHRI_SKIP_WITHOUT_DATA(var)
