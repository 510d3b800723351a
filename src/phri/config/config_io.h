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
// Node keys: a file is written for one node (`phri_controller` unless told otherwise) under its
// key as given: a fully qualified name such as `/robot1/phri_controller` (the form `ros2 param
// dump` writes) or a wildcard (`/**`, `/*/phri_controller`). A reader takes the parameters of
// every key that ROS 2 applies to the node it is asked for (its full name, with or without the
// leading `/`; `/*` one name token, `/**` any number; namespaces nested as maps); keys for other
// nodes are skipped, and a file where no key applies is refused with the list of its keys. A
// requested name holding a wildcard selects the key written that way.
//
// Reading is strict, and every problem of a file is reported at once (ConfigError, one line
// each, "file:line: message" when the line is known): unknown keys, anything other than
// ros__parameters under a node key, wrong types, arrays of the wrong length, missing keys (a
// complete file is required unless it is an overlay), out-of-bounds values and the cross-field
// rules of FindConfigProblems, empty, binary or unparsable files. Plain scalars are typed as ROS
// 2's parameter parser types them (bools, then strtoll with base 0, then strtod, else a string),
// and the forms where that typing differs from what a reader of the file would expect are
// refused with the rule: a leading 0 (`010` is octal 8 to ROS 2, `0181` a double), bool words
// other than true/false (`yes`, `on`), tags (`!!float 1` is an integer to ROS 2); so are the
// constructs ROS 2 rejects (anchors, empty maps, text that is not valid UTF-8).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"

namespace phri {

/// The ROS 2 node name the files are written and read for unless another is given.
inline constexpr const char* kConfigNodeName = "phri_controller";

/// Why `node` cannot be a node key ("" when it can): tokens separated by '/' (a leading '/'
/// optional), each a name ([A-Za-z_][A-Za-z0-9_]*), `*` or `**`; a key that starts with `*` must
/// start with '/' (a YAML plain scalar cannot start with `*`).
std::string NodeNameProblem(const std::string& node);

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
/// `node` is the node the file is read for (see the node keys above); an invalid name throws
/// std::invalid_argument.
ControllerConfig LoadConfigFile(const std::string& path, const std::string& node = kConfigNodeName);

/// Parses complete configurations from text; `source` names the text in messages.
ControllerConfig ParseConfigYaml(const std::string& text, const std::string& source,
                                 const std::string& node = kConfigNodeName);
ControllerConfig ParseConfigJson(const std::string& text, const std::string& source,
                                 const std::string& node = kConfigNodeName);

/// Applies a partial file (same format, same strictness on keys, types and bounds) over `base`:
/// keys the file does not name keep their value in `base`. The result is validated as a whole
/// (so a cross-field rule may fail against a base value). `base` is unchanged on error.
/// `keys`, when given, receives the dotted keys the file sets (sorted).
void ApplyConfigOverlay(ControllerConfig& base, const std::string& path,
                        std::vector<std::string>* keys = nullptr,
                        const std::string& node = kConfigNodeName);
void ApplyConfigOverlayYaml(ControllerConfig& base, const std::string& text,
                            const std::string& source, const std::string& node = kConfigNodeName);
void ApplyConfigOverlayJson(ControllerConfig& base, const std::string& text,
                            const std::string& source, const std::string& node = kConfigNodeName);

/// The file text, for the node key `node` (std::invalid_argument when NodeNameProblem finds
/// one). `header_comment` (YAML only) is written first, each line prefixed by "# ". Neither
/// validates the configuration: SaveConfigFile does.
std::string ConfigToYaml(const ControllerConfig& config, const std::string& header_comment = "",
                         const std::string& node = kConfigNodeName);
std::string ConfigToJson(const ControllerConfig& config, const std::string& node = kConfigNodeName);

/// The text SaveConfigFile writes to `path`: validates `config` (throwing ConfigError naming
/// `path` when invalid) and formats it for the extension (.json, else YAML). For commands that
/// prepare all their outputs before writing any.
std::string ConfigFileText(const std::string& path, const ControllerConfig& config,
                           const std::string& header_comment = "",
                           const std::string& node = kConfigNodeName);

/// Validates `config` (throwing ConfigError naming `path`, and writing nothing, when invalid),
/// then writes it atomically in the format of the extension (.json, else YAML).
void SaveConfigFile(const std::string& path, const ControllerConfig& config,
                    const std::string& header_comment = "",
                    const std::string& node = kConfigNodeName);

/// The markdown of docs/config.md, generated from VisitConfigFields.
std::string ConfigDocsMarkdown();

}  // namespace phri
