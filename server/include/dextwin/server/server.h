// Server: dextwin's live service in one object — the sessions, the renderer that owns the EGL
// context, the HTTP/WebSocket endpoints, the gRPC service dextwin.v1.Twin and, when asked, the
// embedded demo. The dextwin-server binary is this with its command-line flags; tests start it
// in-process or as that binary.
#pragma once

#include "dextwin/sim/core/error.h"

#include <spdlog/logger.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace dextwin::server {

struct ServerOptions {
  std::string http_address = "127.0.0.1";
  std::uint16_t http_port = 8080;  // 0: any free port
  int http_threads = 2;
  bool grpc = true;  // serve dextwin.v1.Twin (proto/dextwin/v1/twin.proto) too
  std::string grpc_address = "127.0.0.1";
  std::uint16_t grpc_port = 50051;  // 0: any free port
  bool demo = false;   // the session "demo", fed by a recording of the pocket scene in a loop
  std::string device;  // EGL device ("": automatic)
  std::filesystem::path shaders;  // "": the source tree's if present, else built in
  // The environment new sessions start with (render/environment_source.h): "procedural", a name
  // installed in environment_dirs or Debian's blender-data folder, or an image file; "": interior
  // where installed, else procedural. Checked at start.
  std::string environment;
  // Directories searched for environment names, in order, before blender-data's
  // (render::blenderStudioLightsDirectory()).
  std::vector<std::filesystem::path> environment_dirs;
  std::size_t max_sessions = 32;
  std::size_t max_viewers = 64;
  int session_threads = 1;         // cutting and meshing threads of each session
  std::size_t session_queue = 64;  // batches a session holds before producers wait (backpressure)
  // Levels of detail of live sessions' surfaces (mm; none by default): fewer triangles to draw
  // (the pocket at h = 0.25 with 0.05: 41 instead of 88 ms a frame here) for a dearer re-mesh.
  std::vector<double> lod_errors_mm;
  // Lines `control TOKEN` / `view TOKEN`: ingest and changes need a control token, reading a
  // view (or control) token; "" : no tokens (bind 127.0.0.1 then).
  std::filesystem::path token_file;
  // PEM files: with both, HTTP and WebSockets are HTTPS and WSS only, and gRPC uses TLS.
  std::filesystem::path tls_cert;
  std::filesystem::path tls_key;
  // The sessions' journals (one per session, DESIGN.md "Durability"); "": none, sessions live in
  // memory only. At start every journal there becomes its session again before /readyz says so.
  std::filesystem::path data_dir;
  // When a journal's record counts as durable (and a batch is acknowledged): "batch" (after its
  // fdatasync, group commit), "interval:MS" or "none" (when written; see journal.h).
  std::string sync = "batch";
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
  // The gRPC port bound (the one picked for port 0); 0 when gRPC is off.
  std::uint16_t grpcPort() const;
  // "http://127.0.0.1:8080/" ("https://..." with TLS)
  std::string url() const;

 private:
  struct Impl;
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::server
