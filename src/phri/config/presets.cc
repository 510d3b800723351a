#include "phri/config/presets.h"

#include <stdexcept>

namespace phri {
namespace {

struct Preset {
  const char* name;
  ControllerConfig (*make)();
};

// Add a preset here: its name and the function that builds it.
constexpr Preset kPresets[] = {
    {"paper", &PaperPreset},
    {"paper_literal", &PaperLiteralPreset},
};

}  // namespace

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const Preset& p : kPresets) names.emplace_back(p.name);
  return names;
}

ControllerConfig PresetByName(const std::string& name) {
  for (const Preset& p : kPresets) {
    if (name == p.name) return p.make();
  }
  std::string known;
  for (const Preset& p : kPresets) known += (known.empty() ? "" : ", ") + std::string(p.name);
  throw std::invalid_argument("unknown preset '" + name + "' (known presets: " + known + ")");
}

}  // namespace phri
