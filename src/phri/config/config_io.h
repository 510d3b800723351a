// Reading and writing ControllerConfig files.
//
// Format: a ROS 2 parameter file, so a robot program can pass it straight to its node:
//
//   phri_controller:
//     ros__parameters:
//       sample_time: 0.1
//       human:
//         mass: 0.1
//         damping: 1.0
//       dynamic:
//         k_d: [2.8, 1.8]
//
// Groups nest by the dotted key of VisitConfigFields (a dotted key written flat, `human.mass: 0.1`,
// is accepted too). Doubles are always written with a decimal point (rclcpp types `1` as an
// integer and rejects it for a double parameter) and with round-trip precision; arrays are flow
// sequences, bools true/false, integers plain. The JSON form holds the same tree:
// {"phri_controller": {"ros__parameters": {...}}}.
//
// Reading is strict, and every problem of a file is reported at once (ConfigError, one line
// each, "file:line: message" when the line is known): unknown keys, anything other than
// ros__parameters under the node or other than the node at the top, wrong types (including an
// integer literal for a double, and bools other than true/false), arrays of the wrong length,
// missing keys (a complete file is required unless it is an overlay), out-of-bounds values and
// the cross-field rules of FindConfigProblems, empty, binary or unparsable files.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"

namespace phri {

/// The ROS 2 node name the files are written for.
inline constexpr const char* kConfigNodeName = "phri_controller";

/// A configuration file that cannot be used. what() holds every problem, one per line.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<std::string> problems);
  /// The individual lines of what().
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

/// Loads a complete configuration. The format follows the extension (.yaml/.yml, .json);
/// otherwise a file whose first non-blank character is '{' is JSON, anything else YAML.
/// Throws ConfigError (also when the file cannot be read).
ControllerConfig LoadConfigFile(const std::string& path);

/// Parses complete configurations from text; `source` names the text in messages.
ControllerConfig ParseConfigYaml(const std::string& text, const std::string& source);
ControllerConfig ParseConfigJson(const std::string& text, const std::string& source);

/// Applies a partial file (same format, same strictness on keys, types and bounds) over `base`:
/// keys the file does not name keep their value in `base`. The result is validated as a whole
/// (so a cross-field rule may fail against a base value). `base` is unchanged on error.
/// `keys`, when given, receives the dotted keys the file sets (sorted).
void ApplyConfigOverlay(ControllerConfig& base, const std::string& path,
                        std::vector<std::string>* keys = nullptr);
void ApplyConfigOverlayYaml(ControllerConfig& base, const std::string& text,
                            const std::string& source);
void ApplyConfigOverlayJson(ControllerConfig& base, const std::string& text,
                            const std::string& source);

/// The file text. `header_comment` (YAML only) is written first, each line prefixed by "# ".
/// Neither validates: SaveConfigFile does.
std::string ConfigToYaml(const ControllerConfig& config, const std::string& header_comment = "");
std::string ConfigToJson(const ControllerConfig& config);

/// The text SaveConfigFile writes to `path`: validates `config` (throwing ConfigError naming
/// `path` when invalid) and formats it for the extension (.json, else YAML). For commands that
/// prepare all their outputs before writing any.
std::string ConfigFileText(const std::string& path, const ControllerConfig& config,
                           const std::string& header_comment = "");

/// Validates `config` (throwing ConfigError naming `path`, and writing nothing, when invalid),
/// then writes it atomically in the format of the extension (.json, else YAML).
void SaveConfigFile(const std::string& path, const ControllerConfig& config,
                    const std::string& header_comment = "");

/// The markdown of docs/config.md, generated from VisitConfigFields.
std::string ConfigDocsMarkdown();

}  // namespace phri
