// `dextwin replay`: streams a recording's batches to a dextwin-server over /ws/ingest, at the
// recorded pace times --speed (or as fast as the server takes them), and checks every
// acknowledgement.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace dextwin::cli {

struct ReplayArgs {
  std::string recording_path;
  std::string server_url = "http://127.0.0.1:8080";
  std::string speed = "1";  // a factor > 0, or "max"
  std::string session_id;   // empty: the server picks one; missing on the server: created
  std::string token_file;   // a file whose first line is a control token ("": none)
  std::string ca_file;      // PEM certificates trusted for https:// ("": the system's only)
  std::size_t window = 32;  // batches sent and not yet acknowledged, at most
  double timeout_s = 30;
};

void addReplayCommand(CLI::App& app, ReplayArgs& args, int& exit_code);
// 0: every batch accepted; 1: a batch refused or an error reply; 2: a bad recording or option;
// 3: the server cannot be reached.
int runReplay(const ReplayArgs& args);

}  // namespace dextwin::cli
