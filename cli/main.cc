// The `phri` command-line program: one binary, one subcommand per file (see commands.h).
#include <exception>
#include <iostream>
#include <string>

#include "commands.h"
#include "phri/version.h"

int main(int argc, char** argv) {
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
  phri::cli::RegisterGenerateCommand(app);
  phri::cli::RegisterSimulateCommand(app);
  phri::cli::RegisterTuneCommand(app);
  phri::cli::RegisterTuneReportCommand(app);
  phri::cli::RegisterPlotCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Usage errors, --help, --version and CLI::RuntimeError thrown by a command.
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "phri: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
