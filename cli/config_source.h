// The shared --preset NAME | --config FILE [--overlay FILE...] options of the subcommands that
// need a ControllerConfig.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "phri/config/config_io.h"
#include "phri/config/controller_config.h"

namespace phri::cli {

struct ConfigSource {
  std::string preset;                  // empty: not given
  std::string file;                    // empty: not given
  std::vector<std::string> overlays;   // partial files applied in order
  std::string node = kConfigNodeName;  // the ROS 2 node the files are read (and written) for

  /// The configuration: the preset or the file (the preset `paper` when neither is given),
  /// then each overlay. Throws ConfigError / std::invalid_argument with the reason.
  ControllerConfig Resolve() const;
};

/// Adds --preset, --config (mutually exclusive), --overlay and --node to `command`, storing into
/// `source`, which must outlive the parse.
void AddConfigSourceOptions(CLI::App* command, ConfigSource* source);

/// Adds --node NAME (checked by NodeNameProblem) to `command`: the ROS 2 node that the parameter
/// files the command reads and writes are for. `what` completes the help text.
CLI::Option* AddNodeOption(CLI::App* command, std::string* node, const std::string& what);

}  // namespace phri::cli
