// dextwin-server: the live service. With no flags (or --demo) it also runs the embedded demo and
// prints the URL to open.
#include "dextwin/server/server.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <iostream>
#include <string>
#include <thread>

namespace {

volatile std::sig_atomic_t g_stop = 0;  // set by SIGINT/SIGTERM, read by main's wait loop
extern "C" void onSignal(int) {
  g_stop = 1;
}

// "ADDR:PORT" of option `flag`; false (and why on stderr) when it is not one.
bool parseAddress(const std::string& flag, const std::string& text, std::string& address,
                  std::uint16_t& port) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos) {
    std::cerr << "dextwin-server: " << flag << " " << text << ": expected ADDR:PORT\n";
    return false;
  }
  address = text.substr(0, colon);
  try {
    std::size_t used = 0;
    const int p = std::stoi(text.substr(colon + 1), &used);
    if (p < 0 || p > 65535 || used != text.size() - colon - 1) throw std::out_of_range("port");
    port = static_cast<std::uint16_t>(p);
  } catch (const std::exception&) {
    std::cerr << "dextwin-server: " << flag << " " << text << ": the port must be 0 ... 65535\n";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dextwin-server: digital twins of parts being machined, live"};
  dextwin::server::ServerOptions options;
  std::string http = "127.0.0.1:8080";
  std::string grpc = "127.0.0.1:50051";
  std::string log_level = "info";
  bool demo = false, no_demo = false, no_grpc = false;
  app.add_option("--http", http,
                 "Address and port of HTTP and WebSockets (ADDR:PORT; port 0: any)");
  app.add_option("--grpc", grpc,
                 "Address and port of the gRPC service dextwin.v1.Twin (ADDR:PORT; port 0: any)");
  app.add_flag("--no-grpc", no_grpc, "Do not serve gRPC");
  app.add_flag("--demo", demo,
               "Run the embedded demo session \"demo\" (the default with no flags)");
  app.add_flag("--no-demo", no_demo, "Do not run the demo");
  app.add_option("--device", options.device,
                 "EGL device: an index, a DRM path, surfaceless, or a name");
  app.add_option("--shaders", options.shaders, "Shader directory (default: built in)");
  app.add_option("--environment", options.environment,
                 "Environment new sessions start with: procedural (the built-in studio), a name "
                 "installed in --environment-dir or blender-data's "
                 "/usr/share/blender/datafiles/studiolights/world (city, courtyard, forest, "
                 "interior, night, studio, sunrise, sunset), or an equirectangular .exr/.hdr file "
                 "(default: interior where installed, else procedural); PUT /params changes a "
                 "session's");
  app.add_option("--environment-dir", options.environment_dirs,
                 "A directory of environments (*.exr, *.hdr, named by their stems), searched "
                 "before blender-data's; repeatable")
      ->check(CLI::ExistingDirectory);
  app.add_option("--max-sessions", options.max_sessions, "Sessions open at most")
      ->check(CLI::Range(1, 4096));
  app.add_option("--max-viewers", options.max_viewers, "Viewers connected at most")
      ->check(CLI::Range(1, 100000));
  app.add_option("--session-threads", options.session_threads,
                 "Cutting and meshing threads of each session")
      ->check(CLI::Range(1, 256));
  app.add_option("--session-queue", options.session_queue,
                 "Sample batches a session queues before its producers wait (backpressure)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--lod", options.lod_errors_mm,
                 "Levels of detail of live surfaces, mm (e.g. 0.05): faster frames, slower "
                 "re-meshing (default: none)")
      ->check(CLI::PositiveNumber);
  app.add_option("--token-file", options.token_file,
                 "Access tokens, lines `control TOKEN` and `view TOKEN` (default: none needed)")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-cert", options.tls_cert,
                 "Certificate chain (PEM): serve HTTPS, WSS and gRPC over TLS; needs --tls-key")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", options.tls_key, "Private key (PEM) of --tls-cert")
      ->check(CLI::ExistingFile);
  app.add_option("--data", options.data_dir,
                 "Directory of the sessions' journals: what they accepted survives a restart "
                 "(default: none, memory only)");
  app.add_option("--sync", options.sync,
                 "When a batch is acknowledged: batch (after its fdatasync; nothing acknowledged "
                 "is lost), interval:MS (fdatasync every MS; a power loss loses up to MS), none "
                 "(the kernel writes back; a power loss loses what it had not)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  // Logs go to stderr: stdout carries only the lines a user or a script reads (the URL, the ports).
  spdlog::set_default_logger(spdlog::stderr_color_mt("dextwin"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  if (!parseAddress("--http", http, options.http_address, options.http_port)) return 2;
  options.grpc = !no_grpc;
  if (options.grpc && !parseAddress("--grpc", grpc, options.grpc_address, options.grpc_port)) {
    return 2;
  }
  // With no flags at all, or --demo, the demo runs (DESIGN.md).
  options.demo = !no_demo && (demo || argc == 1);

  // A file-size limit (ulimit -f) makes a journal write fail with EFBIG, refused like a full disk,
  // instead of killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
  auto server = dextwin::server::Server::start(options);
  if (!server) {
    std::cerr << "dextwin-server: " << server.error().message << "\n";
    return 1;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::cout << "dextwin-server listening on " << (*server)->url() << std::endl;
  if (options.grpc) {
    std::cout << "dextwin-server gRPC on " << options.grpc_address << ":" << (*server)->grpcPort()
              << std::endl;
  }
  if (options.demo) std::cout << "open " << (*server)->url() << std::endl;
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::cout << "dextwin-server: stopping" << std::endl;
  return 0;
}
