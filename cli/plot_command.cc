// PLACEHOLDER — this file was accidentally overwritten at 21:40 by the simulator helper, who ran
// `create` on cli/plot_command.cc without noticing that an untracked file of that name existed.
// The original (`phri plot sim|admittance|fit|pareto`) is lost from the working tree; its object
// file survives in build-lead/, build-tune/ and build-id/ (cli/CMakeFiles/phri.dir/). Please
// restore it from the session that wrote it. Until then `phri plot` fails with this message.
#include <stdexcept>

#include "commands.h"

namespace phri::cli {

void RegisterPlotCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("plot", "(unavailable: cli/plot_command.cc must be restored)");
  cmd->allow_extras();
  cmd->callback([] {
    throw std::runtime_error(
        "cli/plot_command.cc was accidentally overwritten by the simulator helper and must be "
        "restored by its author (see the header of cli/plot_command.cc)");
  });
}

}  // namespace phri::cli
