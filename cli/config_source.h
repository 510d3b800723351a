// The shared --preset NAME | --config FILE [--overlay FILE...] options of the subcommands that
// need a ControllerConfig.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"

namespace phri::cli {

struct ConfigSource {
  std::string preset;                 // empty: not given
  std::string file;                   // empty: not given
  std::vector<std::string> overlays;  // partial files applied in order

  /// The configuration: the preset or the file (the preset `paper` when neither is given),
  /// then each overlay. Throws ConfigError / std::invalid_argument with the reason.
  ControllerConfig Resolve() const;
};

/// Adds --preset, --config (mutually exclusive) and --overlay to `command`, storing into
/// `source`, which must outlive the parse.
void AddConfigSourceOptions(CLI::App* command, ConfigSource* source);

}  // namespace phri::cli
