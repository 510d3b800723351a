// phri simulate: one closed-loop run of a scenario with a simulated person.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <iterator>
#include <vector>

#include "commands.h"
#include "config_source.h"
#include "output_paths.h"
#include "phri/sim/simulator.h"
#include "phri/util/atomic_file.h"
#include "phri/util/share_path.h"

namespace phri::cli {
namespace {

struct SimulateOptions {
  ConfigSource source;
  std::string scenario;
  std::string person = "healthy";
  std::uint64_t seed = 1;
  bool no_gaussian = false;
  bool no_noise = false;
  bool no_compare = false;
  double duration = 0.0;
  std::string method = OdeMethodName(SimulationOptions{}.integrator, SimulationOptions{}.method);
  double rtol = SimulationOptions{}.relative_tolerance;
  double atol = SimulationOptions{}.absolute_tolerance;
  std::string out;
  std::string summary;
};

void Run(const SimulateOptions& o) {
  CheckOutputPaths({{"--out", o.out}, {"--summary", o.summary}});
  const ControllerConfig config = o.source.Resolve();
  const std::string exe = CurrentExecutablePath();
  const std::string scenario_path = ResolveShareFile(o.scenario, "scenarios", ".yaml", exe);
  const std::string person_path = ResolveShareFile(o.person, "operators", ".yaml", exe);
  const Scenario scenario = LoadScenario(scenario_path);
  const OperatorProfile person = LoadOperatorProfile(person_path);

  SimulationOptions options;
  options.seed = o.seed;
  options.sensor_noise = !o.no_noise;
  if (o.no_gaussian) options.gaussian_zone = false;
  options.compare_gaussian_zone = !o.no_compare;
  options.duration = o.duration;
  if (!SetOdeMethod(o.method, &options)) {
    throw std::invalid_argument("--method: unknown method '" + o.method + "'");
  }
  options.relative_tolerance = o.rtol;
  options.absolute_tolerance = o.atol;
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);

  SimulationLog log;
  const SimulationSummary summary = Simulate(config, scenario, person, options, &log);
  if (summary.termination == Termination::kInvalidInput) {
    throw std::invalid_argument(summary.message);
  }

  // Both outputs are prepared, then written together (none when one cannot be written).
  std::vector<FileContent> files;
  if (!o.out.empty()) files.push_back({o.out, LogToCsv(log)});
  if (!o.summary.empty()) {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(SummaryToJson(summary));
    j["inputs"] = {{"scenario", scenario.name},
                   {"scenario_file", scenario_path},
                   {"operator", person.name},
                   {"operator_file", person_path},
                   {"seed", o.seed},
                   {"sensor_noise", options.sensor_noise},
                   {"gaussian_zone", config.obstacle.gaussian_zone && !o.no_gaussian},
                   {"relative_tolerance", options.relative_tolerance},
                   {"absolute_tolerance", options.absolute_tolerance}};
    files.push_back({o.summary, j.dump(2) + "\n"});
  }
  WriteFilesAtomically(files);
  std::cout << scenario.name << " with " << person.name << ": " << summary.BriefReport() << "\n";
  if (!o.out.empty()) std::cout << "log: " << o.out << " (" << log.size() << " rows)\n";
  if (!o.summary.empty()) std::cout << "summary: " << o.summary << "\n";
  if (summary.termination == Termination::kIntegratorFailure) {
    std::cerr << "phri: error: the integrator failed: " << summary.message << "\n";
    throw CLI::RuntimeError(2);
  }
}

}  // namespace

void RegisterSimulateCommand(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Run a scenario in closed loop: the runtime controller, a simulated person, the robot "
      "model (CVODES) and a laser in a 2D map. Writes a per-sample CSV log and a JSON summary.");
  AddConfigSourceOptions(cmd, &o->source);
  cmd->add_option("--scenario", o->scenario,
                  "Scenario name (share/scenarios: paper_corridor, door, l_turn, open_floor_load, "
                  "cluttered) or a scenario YAML file")
      ->required();
  cmd->add_option("--operator", o->person,
                  "Operator profile name (share/operators: healthy, elderly) or a profile YAML "
                  "file")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the sensor noise (same seed, same run)")
      ->capture_default_str();
  cmd->add_flag("--no-gaussian", o->no_gaussian,
                "Turn the Gaussian zone off (obstacle.gaussian_zone = false; Fig. 16-17 dashed)");
  cmd->add_flag("--no-noise", o->no_noise,
                "Exact sensors (ignore the scenario's and operator's "
                "noise)");
  cmd->add_flag("--no-compare", o->no_compare,
                "Do not compute f_n_alt, f_t_alt (f_N, f_T with the other Gaussian-zone setting)");
  cmd->add_option("--duration", o->duration, "Time limit [s] instead of the scenario's")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--method", o->method,
                  "ODE method of the plant: dormand-prince (explicit Runge-Kutta 5(4): keeps its "
                  "step size across the samples), or CVODES with adams (Adams-Moulton, "
                  "fixed-point iteration) or bdf (BDF, Newton), which restart at each sample's "
                  "command and take 4-6x more steps (docs/simulation.md)")
      ->check(CLI::IsMember(
          std::vector<std::string>(std::begin(kOdeMethodNames), std::end(kOdeMethodNames))))
      ->capture_default_str();
  cmd->add_option("--rtol", o->rtol, "Integrator relative tolerance")->capture_default_str();
  cmd->add_option("--atol", o->atol, "Integrator absolute tolerance")->capture_default_str();
  cmd->add_option("--out", o->out, "Per-sample log (CSV)");
  cmd->add_option("--summary", o->summary, "Summary (JSON)");
  cmd->callback([o] { Run(*o); });
}

}  // namespace phri::cli
