// phri identify — fit the robot model φ1..φ6 (eq. 33–36) to logged commands and velocities.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <iterator>
#include <vector>

#include "commands.h"
#include "config_source.h"
#include "dataset_source.h"
#include "output_paths.h"
#include "phri/config/config_io.h"
#include "phri/config/presets.h"
#include "phri/identification/robot_identification.h"
#include "phri/io/dataset_loader.h"
#include "phri/util/atomic_file.h"
#include "phri/version.h"

namespace phri::cli {

using identification::ExperimentFit;
using identification::ExperimentFromLog;
using identification::IdentifyRobot;
using identification::InitialStateMode;
using identification::RobotExperiment;
using identification::RobotIdentificationOptions;
using identification::RobotIdentificationSummary;

namespace {


struct IdentifyOptions {
  std::vector<std::string> data;
  std::vector<std::string> validate;
  DatasetSource source;
  std::string fix;
  std::string delay = "0";
  double delay_max = 0.5;
  std::string initial_state = "measured";
  std::string start;
  double sigma_u = 0.0, sigma_omega = 0.0;
  std::vector<std::string> compare;
  // Defaults are the library's (robot_identification.h says why).
  std::string method =
      OdeMethodName(RobotIdentificationOptions{}.integrator, RobotIdentificationOptions{}.method);
  double rtol = RobotIdentificationOptions{}.relative_tolerance;
  double atol = RobotIdentificationOptions{}.absolute_tolerance;
  int max_iterations = RobotIdentificationOptions{}.max_num_iterations;
  std::string out, into, report, simulated;
  std::string node = kConfigNodeName;
  bool quiet = false;
};

// "0.4,0.29,-0.03,1,0,1" → RobotParams. `what` names the flag in messages.
RobotParams ParsePhi(const std::string& text, const std::string& what) {
  std::stringstream in(text);
  std::string item;
  std::vector<double> values;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (item.find_first_not_of(" \t", used) != std::string::npos) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw std::invalid_argument(what + ": '" + item + "' is not a number");
    }
  }
  if (values.size() != RobotParams::kSize) {
    throw std::invalid_argument(what + ": expected 6 comma-separated values phi1..phi6, got " +
                                std::to_string(values.size()));
  }
  RobotParams phi;
  for (int i = 0; i < RobotParams::kSize; ++i) phi.phi[i] = values[i];
  if (std::string error; !phi.IsValid(&error)) throw std::invalid_argument(what + ": " + error);
  return phi;
}

std::vector<RobotExperiment> LoadExperiments(const std::vector<std::string>& paths,
                                             const DatasetLoadOptions& load) {
  std::vector<RobotExperiment> experiments;
  for (const std::string& path : paths) {
    const Dataset dataset = LoadDataset(path, load);
    for (const std::string& note : dataset.notes) std::cerr << path << ": " << note << "\n";
    experiments.push_back(ExperimentFromLog(RobotLogFromDataset(dataset)));
  }
  return experiments;
}

std::string Provenance(const IdentifyOptions& o, const RobotIdentificationSummary& s) {
  std::ostringstream out;
  out << "Robot model identified by phri identify " << kVersion << " (git " << kGitCommit << ")\n";
  out << "data:";
  for (const auto& d : o.data) out << " " << d;
  out << "\n";
  out.precision(4);
  out << std::fixed << "fit % u " << s.estimation.fit_percent.u << ", omega "
      << s.estimation.fit_percent.omega;
  if (s.validation) {
    out << "; validation u " << s.validation->fit_percent.u << ", omega "
        << s.validation->fit_percent.omega;
  }
  out << "; delay " << s.delay_s << " s (not part of the controller config)\n";
  out << "termination " << s.termination;
  return out.str();
}

std::string SimulatedCsv(const std::vector<RobotExperiment>& experiments,
                         const std::vector<ExperimentFit>& fits) {
  std::ostringstream out;
  out.precision(17);
  out << "experiment,t,u_ref,omega_ref,u,omega,u_sim,omega_sim\n";
  for (size_t e = 0; e < experiments.size() && e < fits.size(); ++e) {
    const RobotExperiment& x = experiments[e];
    for (size_t k = 0; k < x.size(); ++k) {
      const bool has_command = k < x.u_ref.size();
      out << e << "," << x.t[k] << "," << (has_command ? x.u_ref[k] : NAN) << ","
          << (has_command ? x.omega_ref[k] : NAN) << "," << x.u[k] << "," << x.omega[k] << ","
          << fits[e].simulated(k, 0) << "," << fits[e].simulated(k, 1) << "\n";
    }
  }
  return out.str();
}

// Checks every option, input and output target, then identifies, then writes all outputs at
// the end (WriteFilesAtomically): a bad argument, log or --into file writes nothing, and the
// --into file is only ever replaced by a complete, valid configuration.
void Run(const IdentifyOptions& o) {
  RobotIdentificationOptions options;
  options.solver_progress = CeresProgressRequested();
  std::string error;
  if (!o.fix.empty() && !RobotIdentificationOptions::ParseFixed(o.fix, &options.fixed, &error)) {
    throw std::invalid_argument("--fix: " + error);
  }
  if (o.delay == "auto") {
    options.estimate_delay = true;
    options.delay_max = o.delay_max;
  } else {
    try {
      size_t used = 0;
      options.delay = std::stod(o.delay, &used);
      if (used != o.delay.size()) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw std::invalid_argument("--delay: expected seconds or 'auto', got '" + o.delay + "'");
    }
    if (!(options.delay >= 0.0) || !std::isfinite(options.delay)) {
      throw std::invalid_argument("--delay: expected a finite delay >= 0 s or 'auto', got '" +
                                  o.delay + "'");
    }
  }
  options.initial_state =
      o.initial_state == "estimated" ? InitialStateMode::kEstimated : InitialStateMode::kMeasured;
  if (!o.start.empty()) options.initial_params = ParsePhi(o.start, "--start");
  if ((o.sigma_u > 0.0) != (o.sigma_omega > 0.0)) {
    throw std::invalid_argument("--sigma-u and --sigma-omega go together");
  }
  if (o.sigma_u > 0.0) options.output_sigma = Vector2(o.sigma_u, o.sigma_omega);
  for (const std::string& c : o.compare) {
    const size_t eq = c.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("--compare: expected NAME=phi1,...,phi6, got '" + c + "'");
    }
    options.baselines.push_back({c.substr(0, eq), ParsePhi(c.substr(eq + 1), "--compare"), 0.0});
  }
  if (!SetOdeMethod(o.method, &options)) {
    throw std::invalid_argument("--method: unknown method '" + o.method + "'");
  }
  options.relative_tolerance = o.rtol;
  options.absolute_tolerance = o.atol;
  options.max_num_iterations = o.max_iterations;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const DatasetLoadOptions load = o.source.Options(LogKind::kRobot);

  // Output targets, and the --into file (it must be a valid complete configuration now, not
  // after minutes of fitting).
  CheckOutputPaths(
      {{"--out", o.out}, {"--into", o.into}, {"--report", o.report}, {"--simulated", o.simulated}});
  std::optional<ControllerConfig> into;
  if (!o.into.empty()) into = LoadConfigFile(o.into, o.node);

  const std::vector<RobotExperiment> data = LoadExperiments(o.data, load);
  const std::vector<RobotExperiment> validation = LoadExperiments(o.validate, load);

  const RobotIdentificationSummary s = IdentifyRobot(data, options, validation);
  if (!o.quiet) std::cout << s.FullReport();
  std::cout << s.BriefReport() << "\n";

  // The report and the simulated velocities are written also when the fit failed (they say
  // why); a configuration only from a successful fit.
  std::vector<FileContent> files;
  if (!o.report.empty()) files.push_back({o.report, s.ToJson() + "\n"});
  if (!o.simulated.empty()) files.push_back({o.simulated, SimulatedCsv(data, s.experiments)});
  if (s.success) {
    const std::string header = Provenance(o, s);
    if (!o.out.empty()) {
      ControllerConfig config = PresetByName("paper");
      config.robot = s.phi;
      files.push_back({o.out, ConfigFileText(o.out, config, header, o.node)});
    }
    if (into) {
      into->robot = s.phi;
      files.push_back({o.into, ConfigFileText(o.into, *into, header, o.node)});
    }
  }
  WriteFilesAtomically(files);
  if (!s.success) {
    throw std::runtime_error("identification failed (" + s.termination + "): " + s.message +
                             (o.out.empty() && o.into.empty() ? "" : "; no config written"));
  }
  if (!o.out.empty()) std::cerr << "wrote " << o.out << " (paper preset with the identified phi)\n";
  if (into) std::cerr << "updated the robot section of " << o.into << "\n";
}

}  // namespace

void RegisterIdentifyCommand(CLI::App& app) {
  auto o = std::make_shared<IdentifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "identify",
      "Identify the robot's dynamic model phi1..phi6 (paper eq. 33-36) from logs of the\n"
      "velocity commands sent to the robot (u_ref, omega_ref) and the velocities it measured\n"
      "(u, omega). phri first solves the equation-error least squares (the usual quick method,\n"
      "biased at 10 Hz), then fits the model's free-run simulation to the measured velocities\n"
      "(output error: what the controller will actually see), and reports uncertainty, fit %\n"
      "and which parameters the data cannot determine. See docs/identification.md.\n\n"
      "Examples:\n"
      "  phri identify --data run1.csv --data run2.csv --validate run3.csv --out robot.yaml\n"
      "  phri identify --data IDENTIFICACION_DATOS.mat \\\n"
      "      --map u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts --delay auto --report r.json\n"
      "  phri identify --data my_bag/ --map u=/odom:twist.twist.linear.x --out robot.yaml");
  cmd->add_option("--data", o->data,
                  "Estimation log (CSV with a header t,u_ref,omega_ref,u,omega, a .mat with --map, "
                  "or a ROS 2 bag: directory, .db3 or .mcap); repeat for several experiments, each "
                  "with its own initial state")
      ->required()
      ->check(ExistingLog())
      ->type_name("FILE");
  cmd->add_option("--validate", o->validate,
                  "Validation log: only simulated with the result, to report fit % on data the "
                  "fit has not seen (repeatable)")
      ->check(ExistingLog())
      ->type_name("FILE");
  AddDatasetSourceOptions(cmd, &o->source);
  cmd->add_option("--fix", o->fix,
                  "Parameters held at their start value, e.g. phi3,phi5 (the small coupling terms "
                  "when u and omega are not excited together)")
      ->type_name("LIST");
  cmd->add_option("--delay", o->delay,
                  "Command delay in seconds (the robot executes at t the command sent at t - d), "
                  "or 'auto' to estimate it in [0, --delay-max]; real logs often have 0.1-0.2 s")
      ->capture_default_str()
      ->type_name("S|auto");
  cmd->add_option("--delay-max", o->delay_max, "Upper end of the --delay auto search [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--initial-state", o->initial_state,
                  "Initial velocity of each experiment: 'measured' (its first sample) or "
                  "'estimated' (two extra parameters per experiment; use when the first sample "
                  "is noisy and the robot was moving)")
      ->check(CLI::IsMember({"measured", "estimated"}))
      ->capture_default_str();
  cmd->add_option("--start", o->start,
                  "Start values phi1,...,phi6 (default: the equation-error least-squares fit); "
                  "also the values of --fix parameters")
      ->type_name("LIST");
  cmd->add_option("--sigma-u", o->sigma_u,
                  "Noise std of the measured u [m/s] for the weights (default: estimated from "
                  "the residuals)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--sigma-omega", o->sigma_omega, "Noise std of the measured omega [rad/s]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--compare", o->compare,
                  "Also report the fit % of other parameters on the same data, e.g. "
                  "--compare paper=0.4072,0.2937,-0.0287,0.9979,-0.0004,0.9865 (repeatable)")
      ->type_name("NAME=LIST");
  cmd->add_option("--method", o->method,
                  "ODE method of the simulation: dormand-prince (explicit Runge-Kutta 5(4): no "
                  "restart at the command's switches), or CVODES with adams (Adams-Moulton, "
                  "fixed-point iteration) or bdf (BDF, Newton, for stiff trial points)")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(kOdeMethodNames),
                                                      std::end(kOdeMethodNames))))
      ->capture_default_str();
  cmd->add_option("--rtol", o->rtol, "Relative tolerance of the simulation")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--atol", o->atol, "Absolute tolerance of the simulation")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-iterations", o->max_iterations, "Ceres iterations per fit")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--out", o->out,
                  "Write a complete controller configuration (the paper preset with the "
                  "identified phi) to this ROS 2 parameter file")
      ->type_name("FILE");
  cmd->add_option("--into", o->into,
                  "Update the robot.phi1..phi6 of this existing configuration file, keeping "
                  "every other value")
      ->check(CLI::ExistingFile)
      ->type_name("FILE");
  AddNodeOption(cmd, &o->node, "--out is written for and --into is read and written for");
  cmd->add_option("--report", o->report,
                  "Write the JSON report (phi, phi_std, ci95, correlation, fit_percent, "
                  "validation_fit_percent, delay_s, termination, baselines, ...)")
      ->type_name("FILE");
  cmd->add_option("--simulated", o->simulated,
                  "Write measured and simulated velocities as CSV (experiment,t,u_ref,omega_ref,"
                  "u,omega,u_sim,omega_sim), e.g. for plotting")
      ->type_name("FILE");
  cmd->add_flag("-q,--quiet", o->quiet, "Print only the one-line summary");
  cmd->callback([o] { Run(*o); });
}

}  // namespace phri::cli
