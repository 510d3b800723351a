#include "config_source.h"

#include "phri/config/config_io.h"
#include "phri/config/presets.h"

namespace phri::cli {

ControllerConfig ConfigSource::Resolve() const {
  ControllerConfig config =
      file.empty() ? PresetByName(preset.empty() ? "paper" : preset) : LoadConfigFile(file, node);
  for (const std::string& overlay : overlays) ApplyConfigOverlay(config, overlay, nullptr, node);
  return config;
}

void AddConfigSourceOptions(CLI::App* command, ConfigSource* source) {
  std::string names;
  for (const std::string& name : PresetNames()) names += (names.empty() ? "" : ", ") + name;
  CLI::Option* preset = command->add_option(
      "--preset", source->preset, "Named configuration (" + names + "); the default is paper");
  CLI::Option* file =
      command
          ->add_option("--config", source->file, "Controller configuration file (.yaml or .json)")
          ->check(CLI::ExistingFile);
  preset->excludes(file);
  command
      ->add_option("--overlay", source->overlays,
                   "Partial configuration file applied on top (repeatable, in order)")
      ->check(CLI::ExistingFile)
      ->allow_extra_args(false)  // one file per --overlay, so positionals stay positionals
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  AddNodeOption(command, &source->node, "--config and --overlay files are read for");
}

CLI::Option* AddNodeOption(CLI::App* command, std::string* node, const std::string& what) {
  return command
      ->add_option("--node", *node,
                   "ROS 2 node that " + what +
                       ": a name such as /robot1/phri_controller (written as that key), or a "
                       "wildcard key such as /**. A file read takes the keys ROS 2 applies to "
                       "this node")
      ->check(CLI::Validator(
          [](const std::string& name) {
            const std::string problem = NodeNameProblem(name);
            return problem.empty() ? std::string() : "node name \"" + name + "\": " + problem;
          },
          ""))
      ->type_name("NAME")
      ->capture_default_str();
}

}  // namespace phri::cli
