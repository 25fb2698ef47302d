// ServerClient: what the CLI needs of a running dextwin-server — REST calls over HTTP(S) and the
// binary ingest and viewer WebSockets (WS or WSS) — through Boost.Beast, synchronously, every
// read and connect bounded by a timeout. TLS verifies the server's certificate and host name
// against the system's CAs and, when given, a CA file. Errors say whether the server could not be
// reached (exit code 3) or answered with an error (1).
#pragma once

#include "dextwin/sim/core/error.h"

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

namespace dextwin::cli {

// "http://HOST[:PORT][/]" or "https://HOST[:PORT][/]" (PORT: 8080 when left out, the server's).
struct ServerUrl {
  std::string host;
  std::string port;
  bool tls = false;     // https://: HTTPS and WSS
  std::string ca_file;  // PEM certificates trusted besides the system's (a self-signed server)
  std::string token;    // sent as "Authorization: Bearer TOKEN" when not empty
};
sim::Result<ServerUrl> parseServerUrl(const std::string& url);

struct HttpReply {
  int status = 0;
  std::string body;
  std::string content_type;
  std::map<std::string, std::string> headers;  // names in lower case
};

// What an error reply says, for a person: "GET /api/v1/sessions/x/figures: HTTP 404 no_session:
// no session \"x\"" from the server's {"error": {"code", "message", "field"}}, the body as it is
// otherwise.
std::string describeErrorReply(const std::string& request, const HttpReply& reply);

// A failure to talk to the server at all (refused, timed out, reset): exit code 3.
struct ClientError {
  std::string message;
  bool unreachable = false;
};

template <typename T>
struct ClientResult {
  std::unique_ptr<T> value;  // set on success
  ClientError error;
  bool ok() const { return value != nullptr; }
};

// One request on its own connection.
ClientResult<HttpReply> httpRequest(const ServerUrl& url, const std::string& method,
                                    const std::string& target, const std::string& body,
                                    std::chrono::milliseconds timeout);

// The ingest WebSocket of one session: binary SampleBatch messages out, BatchAck messages in.
class IngestStream {
 public:
  static ClientResult<IngestStream> open(const ServerUrl& url, const std::string& session,
                                         std::chrono::milliseconds timeout);
  ~IngestStream();
  IngestStream(IngestStream&&) noexcept;
  IngestStream& operator=(IngestStream&&) noexcept;

  // Blocks while the server applies backpressure (it stops reading).
  ClientError send(const std::string& batch_bytes);
  // The next acknowledgement's bytes; an error after the timeout or when the stream ends.
  ClientError receive(std::string& ack_bytes);
  void close();

 private:
  struct Impl;
  explicit IngestStream(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// A stream is not thread-safe: one thread at a time uses it (each call runs its own I/O).
// The viewer WebSocket of one session (/ws?session=ID&...): binary frames in (the DXTF header and
// the JPEG), text JSON out (camera and mode).
class ViewerStream {
 public:
  // `query`: further parameters, e.g. "&width=320&height=180&mode=metal". A receive buffer
  // size > 0 makes the socket's that small (a slow viewer's window fills sooner: tests).
  static ClientResult<ViewerStream> open(const ServerUrl& url, const std::string& session,
                                         const std::string& query,
                                         std::chrono::milliseconds timeout,
                                         int receive_buffer_bytes = 0);
  ~ViewerStream();
  ViewerStream(ViewerStream&&) noexcept;
  ViewerStream& operator=(ViewerStream&&) noexcept;

  // The next frame message (header and image); an error after the timeout or at the end.
  ClientError receive(std::string& frame_bytes);
  // The next frame message if one comes within `wait` (`received`); when none did the stream
  // stays usable and the next receive or receiveFor waits on for the same message. An error
  // when the stream fails or ends.
  ClientError receiveFor(std::string& frame_bytes, std::chrono::milliseconds wait, bool& received);
  ClientError sendText(const std::string& json);
  void close();

 private:
  struct Impl;
  explicit ViewerStream(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::cli
