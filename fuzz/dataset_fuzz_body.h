// The body shared by the CSV and the MAT fuzz targets: LoadDataset either returns a Dataset that
// passes Dataset::IsValid or throws std::runtime_error / std::invalid_argument (its documented
// refusals). Any other exception (LoadDataset's own std::logic_error "produced an invalid
// dataset" included) or an invalid result is a defect.
#pragma once

#include <exception>
#include <stdexcept>
#include <string>

#include "fuzz_common.h"
#include "phri/io/dataset_loader.h"

namespace phri::fuzz {

inline void LoadOne(const std::string& path, const DatasetLoadOptions& options) {
  try {
    const Dataset dataset = LoadDataset(path, options);
    std::string error;
    if (!dataset.IsValid(&error)) Fail("LoadDataset returned an invalid dataset:", error);
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    Fail("LoadDataset threw an undocumented exception:", e.what());
  }
}

/// The same bytes under the option sets the commands use: any log (phri plot style), a robot
/// log (identify) and an interaction log (with and without the plausibility check), plus a
/// segment, so that the trimming path sees fuzzed time vectors too.
inline void LoadUnderAllOptions(const std::string& path) {
  DatasetLoadOptions any;
  any.kind = LogKind::kAny;
  LoadOne(path, any);
  DatasetLoadOptions robot;
  robot.kind = LogKind::kRobot;
  LoadOne(path, robot);
  DatasetLoadOptions interaction;
  interaction.kind = LogKind::kInteraction;
  interaction.check_plausibility = false;
  interaction.t_begin = 0.05;
  interaction.t_end = 1e3;
  LoadOne(path, interaction);
}

}  // namespace phri::fuzz
