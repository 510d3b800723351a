// Every input the fuzzers (fuzz/) found to break a reader, kept in tests/data/regression/ and fed
// to the same reader here: each must now be refused cleanly, with the documented exception type
// and a message that names the file. The file name says which reader it is for:
//   dataset_csv_*, dataset_mat_*  → LoadDataset (std::runtime_error)
//   config_yaml_*, config_json_*  → LoadConfigFile and ApplyConfigOverlay (ConfigError)
//   scenario_yaml_*               → LoadScenario and LoadOperatorProfile (ScenarioLoadError)
// A new regression is a new file; nothing here changes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "phri/config/config_io.h"
#include "phri/config/controller_config.h"
#include "phri/io/dataset_loader.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"
#include "phri/sim/yaml_reader.h"

namespace phri {
namespace {

namespace fs = std::filesystem;

const fs::path kRegressionDir = fs::path(PHRI_SOURCE_DIR) / "tests" / "data" / "regression";

std::vector<std::string> RegressionFiles() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(kRegressionDir)) {
    if (entry.is_regular_file()) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// Runs `read` expecting exactly an exception of type E whose message names `path`.
template <class E, class Read>
void ExpectCleanRefusal(const std::string& path, const char* what, Read&& read) {
  SCOPED_TRACE(what);
  try {
    read();
    ADD_FAILURE() << what << " accepted " << path;
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos)
        << "message does not name the file: " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << " threw an undocumented exception type: " << e.what();
  }
}

class FuzzRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzRegression, RefusedCleanly) {
  const std::string name = GetParam();
  const std::string path = (kRegressionDir / name).string();
  if (StartsWith(name, "dataset_")) {
    for (const LogKind kind : {LogKind::kAny, LogKind::kRobot, LogKind::kInteraction}) {
      DatasetLoadOptions options;
      options.kind = kind;
      ExpectCleanRefusal<std::runtime_error>(path, "LoadDataset",
                                             [&] { LoadDataset(path, options); });
    }
  } else if (StartsWith(name, "config_")) {
    ExpectCleanRefusal<ConfigError>(path, "LoadConfigFile", [&] { LoadConfigFile(path); });
    ControllerConfig base = PaperPreset();
    ExpectCleanRefusal<ConfigError>(path, "ApplyConfigOverlay",
                                    [&] { ApplyConfigOverlay(base, path); });
    EXPECT_EQ(base, PaperPreset()) << "a failed overlay changed its base";
  } else if (StartsWith(name, "scenario_")) {
    ExpectCleanRefusal<ScenarioLoadError>(path, "LoadScenario", [&] { LoadScenario(path); });
    ExpectCleanRefusal<ScenarioLoadError>(path, "LoadOperatorProfile",
                                          [&] { LoadOperatorProfile(path); });
  } else {
    FAIL() << name << ": unknown reader prefix (see the comment at the top of this file)";
  }
}

std::string InputName(const ::testing::TestParamInfo<std::string>& param) {
  std::string id = param.param;
  for (char& c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return id;
}

INSTANTIATE_TEST_SUITE_P(Inputs, FuzzRegression, ::testing::ValuesIn(RegressionFiles()), InputName);

}  // namespace
}  // namespace phri
