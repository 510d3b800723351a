// Named configurations shipped with phri.
#pragma once

#include <string>
#include <vector>

#include "phri/config/controller_config.h"

namespace phri {

/// The names PresetByName accepts, e.g. "paper" (PaperPreset()).
std::vector<std::string> PresetNames();

/// The preset called `name`; throws std::invalid_argument listing the known names otherwise.
ControllerConfig PresetByName(const std::string& name);

}  // namespace phri
