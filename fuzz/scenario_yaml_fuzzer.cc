// libFuzzer target: the simulator's YAML readers. The same text goes to the scenario loader
// (ParseScenarioYaml) and to the operator-profile loader (ParseOperatorProfileYaml). Contract
// (scenario.h, operator_profile.h): a parse throws ScenarioLoadError or returns an object that
// passes its IsValid; a laser scan of an accepted map from the scenario's start pose gives, for
// every beam, a range in [0, max_range] or +inf (no return).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"
#include "phri/sim/yaml_reader.h"
#include "phri/world/laser_scanner.h"

namespace {

void CheckScan(const phri::Scenario& scenario) {
  static phri::LaserScanner scanner;  // default geometry: 181 beams, 8 m
  static std::vector<double> ranges(scanner.geometry().num_beams);
  scanner.Scan(scenario.map, scenario.start, ranges);
  for (double r : ranges) {
    const bool no_return = r == std::numeric_limits<double>::infinity();
    if (!no_return && !(r >= 0.0 && r <= scanner.geometry().max_range)) {
      phri::fuzz::Fail("laser range outside [0, max_range] on an accepted map:", std::to_string(r));
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const phri::Scenario scenario = phri::ParseScenarioYaml(text, "fuzz.yaml");
    std::string error;
    if (!scenario.IsValid(&error)) phri::fuzz::Fail("accepted scenario is invalid:", error);
    CheckScan(scenario);
  } catch (const phri::ScenarioLoadError&) {
  } catch (const std::exception& e) {
    phri::fuzz::Fail("ParseScenarioYaml threw something other than ScenarioLoadError:", e.what());
  }
  try {
    const phri::OperatorProfile profile = phri::ParseOperatorProfileYaml(text, "fuzz.yaml");
    std::string error;
    if (!profile.IsValid(&error)) phri::fuzz::Fail("accepted operator profile is invalid:", error);
  } catch (const phri::ScenarioLoadError&) {
  } catch (const std::exception& e) {
    phri::fuzz::Fail("ParseOperatorProfileYaml threw something other than ScenarioLoadError:",
                     e.what());
  }
  return 0;
}
