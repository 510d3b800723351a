// Subcommands of the `phri` program.
//
// Each subcommand lives in its own file, cli/<name>_command.cc, and defines one function
//   void Register<Name>Command(CLI::App& app);
// that adds the subcommand to `app` (app.add_subcommand(...)) and sets its callback. To add one:
// declare the function below, and call it from the list in main.cc. Conventions:
//  - results go to stdout, diagnostics to stderr;
//  - report failure by throwing (std::runtime_error or a subclass with a precise message):
//    main prints "phri: error: <message>" and exits 1; throw CLI::RuntimeError(code) to exit
//    with another code after printing your own diagnostics;
//  - files are written with phri::WriteFileAtomically (phri/util/atomic_file.h);
//  - commands that need a controller configuration take it from --preset/--config/--overlay
//    through cli/config_source.h.
#pragma once

#include <CLI/CLI.hpp>

namespace phri::cli {

/// `phri config show|validate|docs` (cli/config_command.cc).
void RegisterConfigCommand(CLI::App& app);

/// `phri identify` (cli/identify_command.cc).
void RegisterIdentifyCommand(CLI::App& app);

/// `phri identify-person` (cli/identify_person_command.cc).
void RegisterIdentifyPersonCommand(CLI::App& app);

/// `phri generate` (cli/generate_command.cc).
void RegisterGenerateCommand(CLI::App& app);

/// `phri simulate` (cli/simulate_command.cc).
void RegisterSimulateCommand(CLI::App& app);

/// `phri tune` (cli/tune_command.cc).
void RegisterTuneCommand(CLI::App& app);

/// `phri tune-report` (cli/tune_report_command.cc): writes docs/tuning.md.
void RegisterTuneReportCommand(CLI::App& app);

/// `phri plot sim|admittance|fit|pareto` (cli/plot_command.cc): gnuplot figures.
void RegisterPlotCommand(CLI::App& app);

/// `phri bag info` (cli/bag_command.cc): what a ROS 2 bag holds.
void RegisterBagCommand(CLI::App& app);

/// `phri certify` (cli/certify_command.cc): a controller file against the paper's gains on a
/// bank disjoint from the tuning bank; exits 0 / 1 / 2 (certified / not / bad input).
void RegisterCertifyCommand(CLI::App& app);

/// `phri scenarios generate|docs` (cli/scenarios_command.cc): scenario files by family.
void RegisterScenariosCommand(CLI::App& app);

/// True when PHRI_CERES_PROGRESS is set: `identify` and `identify-person` then pass
/// solver_progress to the identification (Ceres' per-iteration log on stdout). The libraries
/// read no environment; this is where the program reads that variable (cli/main.cc).
bool CeresProgressRequested();

}  // namespace phri::cli
