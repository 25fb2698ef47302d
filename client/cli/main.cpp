// dextwin: the command-line client of the digital-twin render service.
#include "figures_command.h"
#include "record_command.h"
#include "replay_command.h"
#include "server_args.h"
#include "simulate_command.h"
#include "snapshot_command.h"
#include "watch_command.h"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"dextwin: machining digital twin (offline simulation; client of dextwin-server)"};
  app.require_subcommand(1);
  app.footer(
      "Exit status: 0 success, 1 a failure while running (a file that cannot be written, an error "
      "reply), 2 a refused input or usage, 3 the server cannot be reached.");
  int exit_code = 0;
  dextwin::cli::SimulateArgs simulate;
  dextwin::cli::addSimulateCommand(app, simulate, exit_code);
  dextwin::cli::RecordArgs record;
  dextwin::cli::addRecordCommand(app, record, exit_code);
  dextwin::cli::ReplayArgs replay;
  dextwin::cli::addReplayCommand(app, replay, exit_code);
  dextwin::cli::SnapshotArgs snapshot;
  dextwin::cli::addSnapshotCommand(app, snapshot, exit_code);
  dextwin::cli::WatchArgs watch;
  dextwin::cli::addWatchCommand(app, watch, exit_code);
  dextwin::cli::FiguresArgs figures;
  dextwin::cli::addFiguresCommand(app, figures, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (app.get_subcommands().empty() && argc > 1 && argv[1][0] != '-') {
      std::cerr << "dextwin: \"" << argv[1]
                << "\" is not a subcommand (simulate, record, replay, snapshot, watch, figures); "
                   "dextwin --help says more\n";
      return dextwin::cli::kExitRefused;
    }
    // --help (CLI11 code 0) prints and succeeds; any other refusal of the command line is a
    // usage error: DESIGN.md's 2, whatever CLI11's own number for it.
    return app.exit(e) == 0 ? dextwin::cli::kExitOk : dextwin::cli::kExitRefused;
  }
  return exit_code;
}
