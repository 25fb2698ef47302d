// ServerArgs: the options every subcommand that talks to a running dextwin-server shares
// (--server, --token-file, --ca-file, --timeout), the URL they make, and DESIGN.md's exit codes
// (what a failure to reach the server gives).
#pragma once

#include "server_client.h"

#include "dextwin/sim/core/error.h"

#include <CLI/CLI.hpp>

#include <chrono>
#include <string>

namespace dextwin::cli {

// The exit codes of DESIGN.md.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;       // a failure while running: a file, an error reply
inline constexpr int kExitRefused = 2;      // a refused input or usage
inline constexpr int kExitUnreachable = 3;  // the server cannot be reached

struct ServerArgs {
  std::string server_url = "http://127.0.0.1:8080";
  std::string token_file;  // a file whose first line is a token ("": $DEXTWIN_TOKEN, or none)
  std::string ca_file;     // PEM certificates trusted for https:// ("": the system's only)
  double timeout_s = 30;   // the longest wait for the server
};

// Adds --server, --token-file, --ca-file and --timeout (what `timeout_help` says it bounds).
void addServerOptions(CLI::App& cmd, ServerArgs& args, const std::string& timeout_help);

// The URL with the token (--token-file's first line, else $DEXTWIN_TOKEN) and CA file; errors
// name the option and the value.
sim::Result<ServerUrl> serverUrlOf(const ServerArgs& args);
std::chrono::milliseconds timeoutOf(const ServerArgs& args);

// A session id as the server takes one (1 to 64 letters, digits, '_' or '-'; server/src/
// session_registry.cpp): refused here, naming it, before it becomes part of a request's path.
sim::Status checkSessionId(const std::string& id);
// serverUrlOf for a command about one session: the session id checked first.
sim::Result<ServerUrl> sessionServerUrl(const ServerArgs& args, const std::string& session_id);

// The token on the first line of `path`, trailing blanks and CR dropped.
sim::Result<std::string> readTokenFile(const std::string& path);

// 3 when the server could not be reached, else 1.
inline int exitCodeOf(const ClientError& error) {
  return error.unreachable ? kExitUnreachable : kExitFailed;
}

}  // namespace dextwin::cli
