// phri generate — a synthetic robot log with known answers (φ, delay, noise, seed).
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "config_source.h"
#include "output_paths.h"
#include "phri/io/csv_writer.h"
#include "phri/synthetic/robot_log_generator.h"
#include "phri/util/atomic_file.h"
#include "phri/version.h"

namespace phri::cli {
namespace {

struct GenerateOptions {
  ConfigSource config;
  std::string excitation = "steps";
  RobotLogOptions log;
  std::string out;
  std::string manifest;
};

// The command that regenerates the same file (every option spelled out).
std::string CommandLine(const GenerateOptions& o) {
  const ExcitationOptions& x = o.log.excitation;
  std::ostringstream line;
  line.precision(17);
  line << "phri generate";
  if (!o.config.file.empty()) {
    line << " --config " << o.config.file;
  } else {
    line << " --preset " << (o.config.preset.empty() ? "paper" : o.config.preset);
  }
  for (const std::string& overlay : o.config.overlays) line << " --overlay " << overlay;
  line << " --excitation " << o.excitation << " --rate " << x.rate_hz << " --duration "
       << x.duration_s << " --u-mean " << x.u_mean << " --u-amplitude " << x.u_amplitude
       << " --omega-mean " << x.omega_mean << " --omega-amplitude " << x.omega_amplitude
       << " --min-hold " << x.min_hold_s << " --max-hold " << x.max_hold_s << " --min-frequency "
       << x.min_frequency_hz << " --max-frequency " << x.max_frequency_hz << " --jitter "
       << x.time_jitter << " --noise-u " << o.log.noise_u << " --noise-omega " << o.log.noise_omega
       << " --delay " << o.log.delay_s << " --seed " << o.log.seed << " --out " << o.out;
  return line.str();
}

void Run(const GenerateOptions& o) {
  CheckOutputPaths({{"--out", o.out}, {"--manifest", o.manifest}});
  RobotLogOptions log = o.log;
  log.phi = o.config.Resolve().robot;
  if (!ParseExcitationType(o.excitation, &log.excitation.type)) {
    throw std::invalid_argument("--excitation: expected steps, multisine or chirp");
  }
  const Dataset dataset = GenerateRobotLog(log);
  // The log and its manifest are prepared, then written together.
  std::vector<FileContent> files = {{o.out, DatasetToCsv(o.out, dataset)}};
  if (!o.manifest.empty()) {
    nlohmann::json m;
    m["generator"] = std::string("phri ") + kVersion + " (git " + kGitCommit + ")";
    m["command"] = CommandLine(o);
    m["file"] = o.out;
    m["columns"] = {"t", "u_ref", "omega_ref", "u", "omega", "x", "y", "psi"};
    m["phi"] = log.phi.phi;
    m["delay_s"] = log.delay_s;
    m["noise"] = {{"u", log.noise_u}, {"omega", log.noise_omega}};
    m["seed"] = log.seed;
    m["excitation"] = {{"type", ToString(log.excitation.type)},
                       {"rate_hz", log.excitation.rate_hz},
                       {"duration_s", log.excitation.duration_s},
                       {"u_mean", log.excitation.u_mean},
                       {"u_amplitude", log.excitation.u_amplitude},
                       {"omega_mean", log.excitation.omega_mean},
                       {"omega_amplitude", log.excitation.omega_amplitude},
                       {"time_jitter", log.excitation.time_jitter}};
    files.push_back({o.manifest, m.dump(2) + "\n"});
  }
  WriteFilesAtomically(files);
  std::cerr << "wrote " << o.out << " (" << dataset.size() << " samples, "
            << ToString(log.excitation.type) << ", seed " << log.seed << ")\n";
}

}  // namespace

void RegisterGenerateCommand(CLI::App& app) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "generate",
      "Make a synthetic robot log with known answers: an excitation command sequence, the\n"
      "response of the robot model (phi of the configuration, paper eq. 33-36) with a command\n"
      "delay, and Gaussian noise on the measured velocities. The CSV has the columns\n"
      "t,u_ref,omega_ref,u,omega,x,y,psi and can be fed to phri identify. The same seed gives\n"
      "the same file on every platform.\n\n"
      "Example:\n"
      "  phri generate --preset paper --excitation steps --rate 10 --duration 60 \\\n"
      "      --noise-u 0.005 --noise-omega 0.01 --delay 0.2 --seed 1 --out log.csv");
  AddConfigSourceOptions(cmd, &o->config);
  cmd->add_option("--excitation", o->excitation,
                  "steps (multi-level random steps), multisine (sum of sines, random phases) or "
                  "chirp (frequency sweep)")
      ->check(CLI::IsMember({"steps", "multisine", "chirp"}))
      ->capture_default_str();
  ExcitationOptions& x = o->log.excitation;
  cmd->add_option("--rate", x.rate_hz, "Command and sample rate [Hz]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--duration", x.duration_s, "Length of the log [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--u-mean", x.u_mean, "Mean linear velocity command [m/s]")
      ->capture_default_str();
  cmd->add_option("--u-amplitude", x.u_amplitude, "Amplitude around the mean [m/s]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--omega-mean", x.omega_mean, "Mean angular velocity command [rad/s]")
      ->capture_default_str();
  cmd->add_option("--omega-amplitude", x.omega_amplitude,
                  "Amplitude around the mean [rad/s] (0: omega never excited)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--min-hold", x.min_hold_s, "steps: shortest hold of a level [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-hold", x.max_hold_s, "steps: longest hold of a level [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--min-frequency", x.min_frequency_hz, "multisine/chirp: lowest frequency [Hz]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-frequency", x.max_frequency_hz, "multisine/chirp: highest frequency [Hz]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--jitter", x.time_jitter,
                  "Timestamp jitter as a fraction of the sample period (0: uniform; 0.3 looks "
                  "like a ROS log)")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  cmd->add_option("--noise-u", o->log.noise_u, "Std of the noise on the measured u [m/s]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--noise-omega", o->log.noise_omega,
                  "Std of the noise on the measured omega [rad/s]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--delay", o->log.delay_s,
                  "Command delay of the simulated robot [s]: it executes at t the command sent "
                  "at t - delay")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--seed", o->log.seed, "Random seed (commands, noise, jitter)")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output CSV file")->required()->type_name("FILE");
  cmd->add_option("--manifest", o->manifest,
                  "Also write a JSON manifest (the command, phi, delay, noise, seed, version)")
      ->type_name("FILE");
  cmd->callback([o] { Run(*o); });
}

}  // namespace phri::cli
