// dextwin-server: the live service. With no flags (or --demo) it also runs the embedded demo and
// prints the URL to open.
#include "dextwin/server/server.h"

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <csignal>
#include <iostream>
#include <string>
#include <thread>

namespace {

volatile std::sig_atomic_t g_stop = 0;  // set by SIGINT/SIGTERM, read by main's wait loop
extern "C" void onSignal(int) {
  g_stop = 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dextwin-server: digital twins of parts being machined, live"};
  dextwin::server::ServerOptions options;
  std::string http = "127.0.0.1:8080";
  std::string log_level = "info";
  bool demo = false, no_demo = false;
  app.add_option("--http", http,
                 "Address and port of HTTP and WebSockets (ADDR:PORT; port 0: any)");
  app.add_flag("--demo", demo,
               "Run the embedded demo session \"demo\" (the default with no flags)");
  app.add_flag("--no-demo", no_demo, "Do not run the demo");
  app.add_option("--device", options.device,
                 "EGL device: an index, a DRM path, surfaceless, or a name");
  app.add_option("--shaders", options.shaders, "Shader directory (default: built in)");
  app.add_option("--max-sessions", options.max_sessions, "Sessions open at most")
      ->check(CLI::Range(1, 4096));
  app.add_option("--max-viewers", options.max_viewers, "Viewers connected at most")
      ->check(CLI::Range(1, 100000));
  app.add_option("--session-threads", options.session_threads,
                 "Cutting and meshing threads of each session")
      ->check(CLI::Range(1, 256));
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  const std::size_t colon = http.rfind(':');
  if (colon == std::string::npos) {
    std::cerr << "dextwin-server: --http " << http << ": expected ADDR:PORT\n";
    return 2;
  }
  options.http_address = http.substr(0, colon);
  try {
    const int port = std::stoi(http.substr(colon + 1));
    if (port < 0 || port > 65535) throw std::out_of_range("port");
    options.http_port = static_cast<std::uint16_t>(port);
  } catch (const std::exception&) {
    std::cerr << "dextwin-server: --http " << http << ": the port must be 0 ... 65535\n";
    return 2;
  }
  // With no flags at all, or --demo, the demo runs (DESIGN.md).
  options.demo = !no_demo && (demo || argc == 1);

  auto server = dextwin::server::Server::start(options);
  if (!server) {
    std::cerr << "dextwin-server: " << server.error().message << "\n";
    return 1;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::cout << "dextwin-server listening on " << (*server)->url() << std::endl;
  if (options.demo) std::cout << "open " << (*server)->url() << std::endl;
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::cout << "dextwin-server: stopping" << std::endl;
  return 0;
}
