// phri config show | validate | docs
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "config_source.h"
#include "phri/config/config_io.h"
#include "phri/sim/operator_profile.h"
#include "phri/tuning/tuning_spec.h"
#include "phri/util/atomic_file.h"
#include "phri/util/share_path.h"

namespace phri::cli {
namespace {

struct ConfigOptions {
  ConfigSource source;
  std::string format = "yaml";
  std::vector<std::string> files;
  bool partial = false;
  std::string output;
  bool operators = false;    // docs: docs/operators.md instead of docs/config.md
  bool tuning_spec = false;  // docs: docs/tuning-spec.md instead of docs/config.md
};

void Show(const ConfigOptions& options) {
  const ControllerConfig config = options.source.Resolve();
  const std::string& node = options.source.node;
  std::cout << (options.format == "json" ? ConfigToJson(config, node)
                                         : ConfigToYaml(config, "", node));
}

void Validate(const ConfigOptions& options) {
  int invalid = 0;
  for (const std::string& file : options.files) {
    try {
      if (options.partial) {
        ControllerConfig config = options.source.Resolve();
        ApplyConfigOverlay(config, file, nullptr, options.source.node);
      } else {
        LoadConfigFile(file, options.source.node);
      }
      std::cout << file << ": valid\n";
    } catch (const ConfigError& e) {
      ++invalid;
      std::cerr << e.what() << "\n";
    }
  }
  if (invalid > 0) {
    std::cerr << "phri: error: " << invalid << " of " << options.files.size()
              << " file(s) invalid\n";
    throw CLI::RuntimeError(1);
  }
}

// docs/operators.md shows the shipped healthy and elderly profiles beside the defaults.
std::string OperatorDocs() {
  std::vector<OperatorProfile> shipped;
  for (const char* name : {"healthy", "elderly"}) {
    shipped.push_back(LoadOperatorProfile(ResolveShareFile(name, "operators")));
  }
  return OperatorProfileDocsMarkdown(shipped);
}

void Docs(const ConfigOptions& options) {
  const std::string markdown = options.operators     ? OperatorDocs()
                               : options.tuning_spec ? tuning::TuningSpecDocsMarkdown()
                                                     : ConfigDocsMarkdown();
  if (options.output.empty()) {
    std::cout << markdown;
  } else {
    WriteFileAtomically(options.output, markdown);
  }
}

}  // namespace

void RegisterConfigCommand(CLI::App& app) {
  auto options = std::make_shared<ConfigOptions>();
  CLI::App* config =
      app.add_subcommand("config", "Show, validate and document controller configurations");
  config->require_subcommand(1);

  CLI::App* show = config->add_subcommand(
      "show",
      "Print a configuration (a preset, or a file normalised) as a ROS 2 parameter file for the "
      "node --node");
  AddConfigSourceOptions(show, &options->source);
  show->add_option("--format", options->format, "Output format")
      ->check(CLI::IsMember({"yaml", "json"}))
      ->capture_default_str();
  show->callback([options] { Show(*options); });

  CLI::App* validate = config->add_subcommand(
      "validate", "Check configuration files: exit 0 when all are valid, else 1 with the reasons");
  validate->add_option("files", options->files, "Configuration files (.yaml, .yml, .json)")
      ->required();
  validate->add_flag("--partial", options->partial,
                     "Check the files as overlays over --preset (default paper): missing keys "
                     "are allowed");
  validate->add_option("--preset", options->source.preset, "Base preset for --partial");
  AddNodeOption(validate, &options->source.node, "the files are read for");
  validate->callback([options] { Validate(*options); });

  CLI::App* docs =
      config->add_subcommand("docs", "Print the markdown of docs/config.md (every field)");
  docs->add_option("-o,--output", options->output, "Write to this file instead of stdout");
  CLI::Option* operators =
      docs->add_flag("--operators", options->operators,
                     "Print docs/operators.md instead (every key of an operator profile)");
  docs->add_flag("--tuning-spec", options->tuning_spec,
                 "Print docs/tuning-spec.md instead (every key of a tuning spec file)")
      ->excludes(operators);
  docs->callback([options] { Docs(*options); });
}

}  // namespace phri::cli
