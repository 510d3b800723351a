// phri scenarios generate | docs — random scenario files of one family
// (phri/sim/scenario_family.h).
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "config_source.h"
#include "output_paths.h"
#include "phri/sim/scenario_family.h"
#include "phri/util/atomic_file.h"

namespace phri::cli {
namespace {

struct ScenariosOptions {
  ConfigSource config;
  std::string family;
  int count = 1;
  std::uint64_t seed = 1;
  std::string out_dir;
  std::string output;  // docs
};

std::string KnownFamilies() {
  std::string known;
  for (const std::string& n : ScenarioFamilyNames()) known += (known.empty() ? "" : ", ") + n;
  return known;
}

void Generate(const ScenariosOptions& o) {
  // Every argument is checked before anything is drawn, and every file before any is written.
  if (o.family.empty()) {
    throw std::invalid_argument("--family is required (one of " + KnownFamilies() + ")");
  }
  if (!FindScenarioFamily(o.family)) {
    throw std::invalid_argument("--family: unknown family '" + o.family +
                                "' (known: " + KnownFamilies() + ")");
  }
  if (o.count < 1) {
    throw std::invalid_argument("--count: expected at least 1 scene, got " +
                                std::to_string(o.count));
  }
  if (o.out_dir.empty()) {
    throw std::invalid_argument("--out-dir is required (an existing directory for the files)");
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(o.out_dir, ec)) {
    throw std::invalid_argument("--out-dir " + o.out_dir + ": not an existing directory");
  }
  FamilyOptions options;
  const ControllerConfig config = o.config.Resolve();
  options.footprint.length = config.monitor.footprint_length;
  options.footprint.width = config.monitor.footprint_width;
  options.footprint.offset = config.monitor.footprint_offset;

  std::vector<OutputPath> outputs;
  std::vector<FileContent> files;
  for (int i = 0; i < o.count; ++i) {
    // The file name does not depend on the draw, so it is checked before drawing.
    const std::string path = (fs::path(o.out_dir) / FamilySceneFileName(o.family, i)).string();
    if (fs::exists(path, ec)) {
      throw std::invalid_argument("--out-dir: " + path +
                                  " already exists (scenes are never overwritten; remove it or "
                                  "choose another directory)");
    }
    outputs.push_back({"--out-dir", path});
  }
  CheckOutputPaths(outputs);
  std::vector<int> attempts;
  for (int i = 0; i < o.count; ++i) {
    GeneratedScenario scene = GenerateFamilyScenario(o.family, o.seed, i, options);
    const std::string path = (fs::path(o.out_dir) / scene.file_name).string();
    if (path != outputs[i].path) throw std::logic_error("scene file name mismatch: " + path);
    files.push_back({path, std::move(scene.yaml)});
    attempts.push_back(scene.attempts);
  }
  WriteFilesAtomically(files);
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::cout << files[i].path << "\n";
    std::cerr << "wrote " << files[i].path << " (" << o.family << ", seed " << o.seed << ", draw "
              << attempts[i] << ")\n";
  }
}

void Docs(const ScenariosOptions& o) {
  const std::string markdown = ScenarioFamiliesMarkdown();
  if (o.output.empty()) {
    std::cout << markdown;
  } else {
    CheckOutputPaths({{"--output", o.output}});
    WriteFileAtomically(o.output, markdown);
  }
}

}  // namespace

void RegisterScenariosCommand(CLI::App& app) {
  auto o = std::make_shared<ScenariosOptions>();
  CLI::App* scenarios = app.add_subcommand("scenarios", "Generate scenario files by family");
  scenarios->require_subcommand(1);
  CLI::App* generate = scenarios->add_subcommand(
      "generate",
      "Write COUNT random scenes of one family into OUT-DIR as <family>_<index>.yaml, in the\n"
      "format of share/scenarios/*.yaml. Each scene is passable for the robot's footprint (the\n"
      "configuration's monitor.footprint_*) with a margin, and holds the route a person would\n"
      "walk. The same seed gives byte-identical files on every platform; scene i does not\n"
      "depend on COUNT. Existing files are never overwritten. Families: " +
          KnownFamilies() +
          " (docs/scenarios.md).\n\n"
          "Example:\n"
          "  phri scenarios generate --family door --count 5 --seed 7 --out-dir scenes");
  AddConfigSourceOptions(generate, &o->config);
  generate->add_option("--family", o->family, "Family of scenes (" + KnownFamilies() + ")");
  generate->add_option("--count", o->count, "Number of scenes")->capture_default_str();
  generate->add_option("--seed", o->seed, "Seed of the draws")->capture_default_str();
  generate->add_option("--out-dir", o->out_dir, "Existing directory for the files");
  generate->callback([o] { Generate(*o); });

  CLI::App* docs = scenarios->add_subcommand(
      "docs", "Print the markdown of every family's parameter ranges (docs/scenarios.md)");
  docs->add_option("-o,--output", o->output, "Write to this file instead of stdout");
  docs->callback([o] { Docs(*o); });
}

}  // namespace phri::cli
