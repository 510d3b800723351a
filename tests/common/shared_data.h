// Where the tests find the data shared beside the checkout (real logs and bags): one function,
// so that every test looks in the same place.
#pragma once

#include <filesystem>

namespace phri::test {

/// The shared data folder (../shared beside the source tree).
inline std::filesystem::path SharedDataDir() { return std::filesystem::path(PHRI_SHARED_DIR); }

}  // namespace phri::test
