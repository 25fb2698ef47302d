// dextwin: the command-line client of the digital-twin render service.
#include "record_command.h"
#include "replay_command.h"
#include "simulate_command.h"

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  CLI::App app{"dextwin: machining digital twin (offline simulation; client of dextwin-server)"};
  app.require_subcommand(1);
  int exit_code = 0;
  dextwin::cli::SimulateArgs simulate;
  dextwin::cli::addSimulateCommand(app, simulate, exit_code);
  dextwin::cli::RecordArgs record;
  dextwin::cli::addRecordCommand(app, record, exit_code);
  dextwin::cli::ReplayArgs replay;
  dextwin::cli::addReplayCommand(app, replay, exit_code);
  CLI11_PARSE(app, argc, argv);
  return exit_code;
}
