// The `phri` command-line program: one binary, one subcommand per file (see commands.h).
#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "phri/tuning/bank_evaluator.h"
#include "phri/tuning/distributed.h"
#include "phri/util/share_path.h"
#include "phri/version.h"

bool phri::cli::CeresProgressRequested() { return std::getenv("PHRI_CERES_PROGRESS") != nullptr; }

namespace {

// The variable's value, "" when it is not set.
std::string Environment(const char* name) {
  const char* value = std::getenv(name);
  return value == nullptr ? std::string() : std::string(value);
}

// The libraries read no environment (README.md, "Environment variables"): the program
// passes each on. PHRI_CERES_PROGRESS is read by the commands that run a fit
// (CeresProgressRequested).
void PassEnvironmentToLibraries() {
  phri::SetRelocatedShareDir(Environment("PHRI_SHARE_DIR"));
  phri::tuning::EnableTimingTrace(Environment("PHRI_TIMING_TRACE"));
  phri::tuning::SetInjectedFault(
      phri::tuning::ParseInjectedFault(Environment("PHRI_INJECT_FAULT")));
}

int RunCommand(int argc, char** argv) {
  CLI::App app{
      "phri: physical human-robot interaction controller (Leica et al.): configuration, "
      "simulation, identification and tuning.",
      "phri"};
  app.set_version_flag("--version",
                       std::string("phri ") + phri::kVersion + " (git " + phri::kGitCommit + ")");
  app.require_subcommand(1);

  // Every subcommand registers here (declared in commands.h).
  phri::cli::RegisterConfigCommand(app);
  phri::cli::RegisterIdentifyCommand(app);
  phri::cli::RegisterIdentifyPersonCommand(app);
  phri::cli::RegisterGenerateCommand(app);
  phri::cli::RegisterSimulateCommand(app);
  phri::cli::RegisterTuneCommand(app);
  phri::cli::RegisterTuneReportCommand(app);
  phri::cli::RegisterPlotCommand(app);
  phri::cli::RegisterBagCommand(app);
  phri::cli::RegisterScenariosCommand(app);
  phri::cli::RegisterCertifyCommand(app);

  // CLI11 answers an unknown first word only with "A subcommand is required": name it.
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || sub->check_name(word);
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "phri: error: unknown subcommand '" << word << "' (expected one of " << names
                << "; see phri --help)\n";
      return static_cast<int>(CLI::ExitCodes::ExtrasError);
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Usage errors, --help, --version and CLI::RuntimeError thrown by a command.
    const int code = app.exit(e);
    // phri certify's statuses mean 0 certified, 1 not, 2 bad input: its usage errors are 2.
    const bool usage_error = code != 0 && dynamic_cast<const CLI::RuntimeError*>(&e) == nullptr;
    if (usage_error && app.got_subcommand("certify")) return 2;
    return code;
  } catch (const std::exception& e) {
    std::cerr << "phri: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  PassEnvironmentToLibraries();
  // Under mpirun every rank runs the same command; the ranks share the runs of each bank
  // evaluation (phri/tuning/distributed.h) and all return the same status.
  std::unique_ptr<phri::tuning::ProcessGroup> group = phri::tuning::StartProcessGroup(&argc, &argv);
  return group->Finish(RunCommand(argc, argv));
}
