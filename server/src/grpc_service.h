// GrpcServer: the gRPC service dextwin.v1.Twin (proto/dextwin/v1/twin.proto) on gRPC's callback
// API — the same operations as the HTTP server, on the same sessions, renderer and metrics, with
// the same semantics and error texts (a ServiceError's HTTP status becomes a grpc::StatusCode:
// grpcCode()). Internal to dextwin_server; the only file that includes gRPC.
//
// Streams keep one read and one write in flight:
//  - Ingest: batches are submitted to the session in arrival order and acknowledged in that order.
//    While the session's queue is full, the batch waits on a small timer thread and no further
//    message is read (HTTP/2 flow control holds the producer back); at most `ingest_in_flight`
//    batches wait for their acknowledgements before reading stops too.
//  - Frames: one viewer of the renderer with its own view; while a frame is being written, only the
//    newest one that arrives meanwhile is kept (a newer replaces it, counted as replaced).
#pragma once

#include "access_tokens.h"
#include "metrics.h"
#include "render_service.h"
#include "session_registry.h"
#include "tls_files.h"

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/scene/sample_load.h"

#include <spdlog/logger.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace dextwin::server {

// What an IngestRequest may add to its batch: the session id (1 to 64 bytes) and the framing.
inline constexpr std::size_t kIngestEnvelopeBytes = 1024;
// The largest message received: a batch as large as HTTP ingest takes (sim::kMaxSampleBatchBytes,
// 64 MiB) in its IngestRequest. A larger message fails the call with RESOURCE_EXHAUSTED; a batch
// over kMaxSampleBatchBytes inside a message that fits is refused in its ack, as on HTTP.
inline constexpr std::size_t kGrpcMaxReceiveBytes =
    sim::kMaxSampleBatchBytes + kIngestEnvelopeBytes;

struct GrpcOptions {
  std::string address = "127.0.0.1";
  std::uint16_t port = 50051;    // 0: any free port (port() tells which)
  std::size_t max_viewers = 64;  // viewers of /ws and Frames together
  // Batches of one Ingest stream received and not yet acknowledged before it stops reading.
  std::size_t ingest_in_flight = 64;
  std::chrono::milliseconds snapshot_timeout{10000};  // default wait for min_version
  // stop(): how long running calls may take to end before they are cancelled.
  std::chrono::milliseconds shutdown_grace{1000};
  TlsFiles tls;  // enabled: TLS only (no client certificates asked for)
};

struct GrpcServices {
  SessionRegistry& registry;
  RenderService& render;
  Metrics& metrics;
  std::shared_ptr<spdlog::logger> logger;
  const AccessTokens* tokens = nullptr;  // null or open: no token needed
};

// The gRPC status code of a ServiceError's HTTP status: 400 INVALID_ARGUMENT, 401
// UNAUTHENTICATED, 403 PERMISSION_DENIED, 404 NOT_FOUND,
// 409 ALREADY_EXISTS, 413 and 429 RESOURCE_EXHAUSTED, 501 UNIMPLEMENTED, 503 UNAVAILABLE,
// 504 DEADLINE_EXCEEDED, 500 INTERNAL (as int: grpc::StatusCode's value).
int grpcCode(int http_status);

class GrpcServer {
 public:
  // Binds, listens and serves (errors name the address: "--grpc 127.0.0.1:50051: cannot listen").
  static sim::Result<std::unique_ptr<GrpcServer>> start(const GrpcOptions& options,
                                                        GrpcServices services);
  ~GrpcServer();  // stop()
  GrpcServer(const GrpcServer&) = delete;
  GrpcServer& operator=(const GrpcServer&) = delete;

  // The port bound (the one picked when options.port was 0).
  std::uint16_t port() const;
  // No new calls; running ones get shutdown_grace to end, then are cancelled (frame streams
  // never end by themselves); returns once every call is done and the timer thread joined.
  void stop();

  struct Impl;

 private:
  explicit GrpcServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::server
