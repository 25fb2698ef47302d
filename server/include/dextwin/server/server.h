// Server: dextwin's live service in one object — the sessions, the renderer that owns the EGL
// context, the HTTP/WebSocket endpoints and, when asked, the embedded demo. The dextwin-server
// binary is this with its command-line flags; tests start it in-process or as that binary.
#pragma once

#include "dextwin/sim/core/error.h"

#include <spdlog/logger.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace dextwin::server {

struct ServerOptions {
  std::string http_address = "127.0.0.1";
  std::uint16_t http_port = 8080;  // 0: any free port
  int http_threads = 2;
  bool demo = false;   // the session "demo", fed by a recording of the pocket scene in a loop
  std::string device;  // EGL device ("": automatic)
  std::filesystem::path shaders;  // "": the source tree's if present, else built in
  std::size_t max_sessions = 32;
  std::size_t max_viewers = 64;
  int session_threads = 1;                 // cutting and meshing threads of each session
  std::shared_ptr<spdlog::logger> logger;  // null: spdlog's default logger
};

class Server {
 public:
  // Listens and starts serving; errors name the option at fault (an address in use, ...).
  static sim::Result<std::unique_ptr<Server>> start(const ServerOptions& options);
  ~Server();  // stops: no new requests, the sessions' queues finished, the threads joined
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  std::uint16_t httpPort() const;
  // "http://127.0.0.1:8080/"
  std::string url() const;

 private:
  struct Impl;
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::server
