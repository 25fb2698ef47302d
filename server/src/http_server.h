// HttpServer: HTTP/1.1 and WebSockets on one port (Boost.Beast) — the browser page, health,
// readiness and metrics, the REST API of sessions, samples, snapshots and figures, the viewers'
// /ws and the producers' /ws/ingest — as DESIGN.md lists them, over TCP or TLS. Errors are JSON
// {"error": {"code", "message", "field"}} with a fitting status. Internal to dextwin_server; the
// only file that includes Beast.
#pragma once

#include "access_tokens.h"
#include "metrics.h"
#include "render_service.h"
#include "session_registry.h"
#include "tls_files.h"

#include <spdlog/logger.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace dextwin::server {

struct HttpOptions {
  std::string address = "127.0.0.1";
  std::uint16_t port = 8080;  // 0: any free port (port() tells which)
  int threads = 2;
  std::size_t max_body_bytes = 64u << 20;  // a request body, a WebSocket message
  std::size_t max_viewers = 64;
  std::size_t ingest_in_flight = 8;  // batches one ingest connection has queued before it waits
  std::chrono::milliseconds snapshot_timeout{10000};  // default wait for min_version
  TlsFiles tls;  // enabled: HTTPS and WSS only (plain HTTP is answered 400 tls_required)
};

struct HttpServices {
  SessionRegistry& registry;
  RenderService& render;
  Metrics& metrics;
  std::shared_ptr<spdlog::logger> logger;
  std::function<bool()> ready;           // /readyz
  const AccessTokens* tokens = nullptr;  // null or open: no token needed
};

class HttpServer {
 public:
  // Binds and listens (errors name the address); serving starts with start().
  static sim::Result<std::unique_ptr<HttpServer>> create(const HttpOptions& options,
                                                         HttpServices services);
  ~HttpServer();  // stops
  std::uint16_t port() const;
  void start();
  void stop();

  // The implementation (http_server.cpp), named here so that its connection classes can hold it.
  struct Impl;

 private:
  explicit HttpServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::server
