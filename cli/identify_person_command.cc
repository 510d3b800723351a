// phri identify-person — fit the simulated person (phri/sim/person.h) and the apparent admittance
// (eq. 1) to an interaction log, and write an operator profile phri simulate and phri tune load.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "dataset_source.h"
#include "phri/identification/person_identification.h"
#include "phri/io/dataset_loader.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"
#include "phri/util/atomic_file.h"
#include "phri/util/number_format.h"
#include "phri/util/share_path.h"
#include "phri/version.h"

namespace phri::cli {

using identification::IdentifyPerson;
using identification::PersonIdentificationOptions;
using identification::PersonIdentificationSummary;

namespace {

struct IdentifyPersonOptions {
  std::string data;
  DatasetSource source;
  std::string scenario;
  std::string person = "healthy";
  std::string fix;
  std::string force_column;
  double force_scale = 100.0;
  int max_iterations = 100;
  std::string name = "identified";
  std::string out, report, simulated;
  bool quiet = false;
};

std::string Header(const IdentifyPersonOptions& o, const PersonIdentificationSummary& s) {
  std::ostringstream out;
  out << "Operator profile identified by phri identify-person " << kVersion << " (git "
      << kGitCommit << ")\n";
  out << "data: " << o.data << (o.scenario.empty() ? "" : ", scenario: " + o.scenario)
      << ", start values: " << o.person << "\n";
  out << "force fit " << FormatShortest(std::round(s.force_fit_percent * 100) / 100)
      << " %, rms residual " << FormatShortest(std::round(s.force_rms_residual * 1000) / 1000)
      << " N; not fitted (kept from the start profile): heading_gain, max_bar_angle, "
         "waypoint_radius, patience, step_back_*, bar_angle_noise_std\n";
  for (const std::string& note : s.notes) out << "note: " << note << "\n";
  return out.str();
}

// ResolveShareFile with its several-line message on one line, naming the flag.
std::string Resolve(const std::string& name, const std::string& flag, const std::string& subdir) {
  try {
    return ResolveShareFile(name, subdir, ".yaml", CurrentExecutablePath());
  } catch (const std::runtime_error& e) {
    std::string message = e.what();
    for (size_t at = message.find('\n'); at != std::string::npos; at = message.find('\n', at)) {
      size_t end = at + 1;
      while (end < message.size() && message[end] == ' ') ++end;
      message.replace(at, end - at, end < message.size() ? "; " : "");
    }
    throw std::runtime_error(flag + " " + message);
  }
}

void CheckWritable(const std::string& path, const std::string& flag) {
  if (path.empty()) return;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw std::invalid_argument(flag + " " + path + ": directory '" + parent.string() +
                                "' does not exist");
  }
  if (std::filesystem::is_directory(path)) {
    throw std::invalid_argument(flag + " " + path + ": is a directory");
  }
}

void Run(const IdentifyPersonOptions& o) {
  if (o.name.empty() ||
      o.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                               "0123456789_-.") != std::string::npos) {
    throw std::invalid_argument("--name: '" + o.name +
                                "': expected letters, digits, '_', '-' or '.' only");
  }
  CheckWritable(o.out, "--out");
  CheckWritable(o.report, "--report");
  CheckWritable(o.simulated, "--simulated");

  PersonIdentificationOptions options;
  options.solver_progress = CeresProgressRequested();
  std::string error;
  if (!o.fix.empty() && !PersonIdentificationOptions::ParseFixed(o.fix, &options.fixed, &error)) {
    throw std::invalid_argument("--fix: " + error);
  }
  options.initial = LoadOperatorProfile(Resolve(o.person, "--operator", "operators"));
  if (!o.scenario.empty()) {
    options.scenario = LoadScenario(Resolve(o.scenario, "--scenario", "scenarios"));
  }
  options.admittance.force_scale = o.force_scale;
  options.max_num_iterations = o.max_iterations;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);

  const Dataset dataset = LoadDataset(o.data, o.source.Options(LogKind::kAny));
  for (const std::string& note : dataset.notes) std::cerr << o.data << ": " << note << "\n";
  const InteractionLog log = InteractionLogFromDataset(dataset, o.force_column);
  for (const std::string& note : log.notes) std::cerr << o.data << ": " << note << "\n";

  PersonIdentificationSummary s = IdentifyPerson(log, options);
  if (!o.quiet) std::cout << s.FullReport();
  std::cout << s.BriefReport() << "\n";
  if (!s.success) {
    throw std::runtime_error("person fit failed (" + s.termination + "): " + s.message +
                             "; nothing written");
  }
  s.profile.name = o.name;
  std::string file = std::filesystem::path(o.data).filename().string();
  for (char& ch : file) {
    if (ch == '"' || ch == '\\' || static_cast<unsigned char>(ch) < 0x20) ch = '_';
  }
  s.profile.description = "identified from " + file;

  // Everything is built and checked before the first file is written.
  std::vector<std::pair<std::string, std::string>> files;
  if (!o.out.empty()) {
    const std::string yaml = OperatorProfileToYaml(s.profile, Header(o, s));
    ParseOperatorProfileYaml(yaml, o.out);  // throws if phri could not load it back
    files.emplace_back(o.out, yaml);
  }
  if (!o.report.empty()) files.emplace_back(o.report, s.ToJson() + "\n");
  if (!o.simulated.empty()) {
    std::ostringstream csv;
    csv << "t,f_h,f_h_sim\n";
    for (size_t k = 0; k < log.size(); ++k) {
      csv << FormatShortest(log.t[k]) << "," << FormatShortest(log.force[k]) << ","
          << FormatShortest(s.simulated_force[k]) << "\n";
    }
    files.emplace_back(o.simulated, csv.str());
  }
  std::vector<std::string> written;
  try {
    for (const auto& [path, content] : files) {
      WriteFileAtomically(path, content);
      written.push_back(path);
    }
  } catch (...) {
    for (const std::string& path : written) std::filesystem::remove(path);
    throw;
  }
  for (const std::string& path : written) std::cerr << "wrote " << path << "\n";
}

}  // namespace

void RegisterIdentifyPersonCommand(CLI::App& app) {
  auto o = std::make_shared<IdentifyPersonOptions>();
  CLI::App* cmd = app.add_subcommand(
      "identify-person",
      "Fit the simulated person (force gain, feedforward, reaction time, preferred speed,\n"
      "acceleration time, strength; docs/simulation.md, \"Person\") and the apparent admittance\n"
      "M_h, D_h (paper eq. 1) to an interaction log, and write an operator profile that\n"
      "phri simulate --operator and phri tune load. The log needs t, u, x, y, psi, bar_angle and\n"
      "a force (f_h, or f_push and f_pull; a phri simulate log's f_human is used when present).\n"
      "The report says which parameters the log does not determine (strength never reached, no\n"
      "stop in the log). See docs/identification.md, \"The person\".\n\n"
      "Examples:\n"
      "  phri identify-person --data run.csv --scenario paper_corridor --out me.yaml\n"
      "  phri identify-person --data walk.mat --map f_h=F,bar_angle=beta,ts=ts --report r.json");
  cmd->add_option("--data", o->data,
                  "Interaction log (CSV with a header, .mat with --map, or a ROS 2 bag with --map "
                  "f_h=/topic:field,bar_angle=/topic:field)")
      ->required()
      ->check(ExistingLog())
      ->type_name("FILE");
  AddDatasetSourceOptions(cmd, &o->source);
  cmd->add_option("--scenario", o->scenario,
                  "Scenario the log was recorded in (name in share/scenarios or a YAML file): "
                  "the person's route and start time. Default: the route is the logged path "
                  "and the start time is fitted")
      ->type_name("NAME|FILE");
  cmd->add_option("--operator", o->person,
                  "Operator profile with the start values, and the values of what is not "
                  "fitted (heading gain, bar travel, waypoint radius, patience)")
      ->capture_default_str()
      ->type_name("NAME|FILE");
  cmd->add_option("--fix", o->fix,
                  "Parameters held at their start value: speed_gain, feedforward, "
                  "reaction_time, preferred_speed, acceleration_time, start_time, "
                  "push_strength, pull_strength (comma-separated)")
      ->type_name("LIST");
  cmd->add_option("--force-column", o->force_column,
                  "Signal with the person's force [N] (default: f_human, else f_h, else "
                  "f_push - f_pull)")
      ->type_name("NAME");
  cmd->add_option("--force-scale", o->force_scale,
                  "Force scale of the admittance [N] (human.force_scale of the configuration)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-iterations", o->max_iterations, "Ceres iterations per fit")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--name", o->name, "Name of the written operator profile")->capture_default_str();
  cmd->add_option("--out", o->out, "Write the identified operator profile (YAML)")
      ->type_name("FILE");
  cmd->add_option("--report", o->report,
                  "Write the JSON report (parameters with std and ci95, correlation, "
                  "wanted_push_n, force fit, admittance_output, admittance_velocity, notes)")
      ->type_name("FILE");
  cmd->add_option("--simulated", o->simulated,
                  "Write measured and fitted force as CSV (t,f_h,f_h_sim), e.g. for plotting")
      ->type_name("FILE");
  cmd->add_flag("-q,--quiet", o->quiet, "Print only the one-line summary");
  cmd->callback([o] { Run(*o); });
}

}  // namespace phri::cli
