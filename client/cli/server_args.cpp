#include "server_args.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>

namespace dextwin::cli {

void addServerOptions(CLI::App& cmd, ServerArgs& args, const std::string& timeout_help) {
  cmd.add_option("--server", args.server_url,
                 "dextwin-server URL (http://HOST:PORT, or https://HOST:PORT with TLS)")
      ->capture_default_str();
  cmd.add_option("--token-file", args.token_file,
                 "File whose first line is the server's access token (or $DEXTWIN_TOKEN)");
  cmd.add_option("--ca-file", args.ca_file,
                 "CA certificates (PEM) to trust for an https:// server, besides the system's")
      ->check(CLI::ExistingFile);
  cmd.add_option("--timeout", args.timeout_s, timeout_help)
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
}

sim::Status checkSessionId(const std::string& id) {
  const bool valid =
      !id.empty() && id.size() <= 64 && std::all_of(id.begin(), id.end(), [](unsigned char c) {
        return std::isalnum(c) || c == '_' || c == '-';
      });
  if (valid) return {};
  return sim::Error{"--session \"" + id + "\": an id is 1 to 64 letters, digits, '_' or '-'"};
}

sim::Result<std::string> readTokenFile(const std::string& path) {
  std::ifstream in(path);
  std::string token;
  if (!in || !std::getline(in, token)) {
    return sim::Error{"--token-file " + path + ": cannot read a token from its first line"};
  }
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) token.pop_back();
  if (token.empty()) return sim::Error{"--token-file " + path + ": its first line is empty"};
  return token;
}

sim::Result<ServerUrl> serverUrlOf(const ServerArgs& args) {
  auto url = parseServerUrl(args.server_url);
  if (!url) return url;
  url->ca_file = args.ca_file;
  if (!args.token_file.empty()) {
    auto token = readTokenFile(args.token_file);
    if (!token) return token.error();
    url->token = std::move(token).value();
  } else if (const char* env = std::getenv("DEXTWIN_TOKEN"); env != nullptr) {
    url->token = env;
  }
  return url;
}

sim::Result<ServerUrl> sessionServerUrl(const ServerArgs& args, const std::string& session_id) {
  if (auto id = checkSessionId(session_id); !id) return id.error();
  return serverUrlOf(args);
}

std::chrono::milliseconds timeoutOf(const ServerArgs& args) {
  return std::chrono::milliseconds(static_cast<long>(args.timeout_s * 1000));
}

}  // namespace dextwin::cli
