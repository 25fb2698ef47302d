#include "http_server.h"

#include "assets.h"
#include "surface_data.h"

#include "dextwin/render/legend_ranges.h"
#include "dextwin/sim/core/format.h"
#include "dextwin/sim/process/figures.h"
#include "dextwin/sim/scene/sample_load.h"
#include "dextwin/sim/scene/scene_load.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <charconv>
#include <deque>
#include <map>
#include <thread>
#include <type_traits>

namespace dextwin::server {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;
using Reply = std::function<void(Response)>;
// A connection is plain TCP, or TLS over it (--tls-cert): each connection class is written once
// for both.
using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;
template <typename Stream>
constexpr bool kIsTls = std::is_same_v<Stream, TlsStream>;
// Without permessage-deflate: frames are compressed images already and acks are small, so it would
// only cost CPU (and its code a quarter of this file's compile time).
template <typename Stream>
using WebSocket = websocket::stream<Stream, /*deflateSupported=*/false>;

constexpr std::chrono::seconds kIdleTimeout{120};
constexpr int kViewerSendBufferBytes = 64 * 1024;
constexpr std::size_t kMaxViewerMessageBytes = 64 * 1024;
constexpr std::size_t kMaxQueuedTexts = 16;
constexpr std::chrono::milliseconds kRetryInterval{2};
constexpr std::chrono::seconds kQueueWait{60};  // how long a full queue may hold a batch back
constexpr std::chrono::seconds kHandshakeTimeout{30};  // the TLS handshake, its shutdown

struct Target {
  std::string path;
  std::map<std::string, std::string> query;
};

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string percentDecoded(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') {
      out += ' ';
    } else if (s[i] == '%' && i + 2 < s.size() && hexValue(s[i + 1]) >= 0 &&
               hexValue(s[i + 2]) >= 0) {
      out += static_cast<char>(hexValue(s[i + 1]) * 16 + hexValue(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

Target parseTarget(std::string_view target) {
  Target t;
  const std::size_t q = target.find('?');
  t.path = percentDecoded(target.substr(0, q));
  if (q == std::string_view::npos) return t;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const std::size_t amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const std::size_t eq = pair.find('=');
    t.query[percentDecoded(pair.substr(0, eq))] =
        eq == std::string_view::npos ? "" : percentDecoded(pair.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return t;
}

// Splits "/api/v1/sessions/abc/samples" into its segments after the prefix.
std::vector<std::string> segments(const std::string& path, std::string_view prefix) {
  std::vector<std::string> out;
  std::string_view rest = std::string_view(path).substr(prefix.size());
  while (!rest.empty()) {
    if (rest.front() == '/') {
      rest.remove_prefix(1);
      continue;
    }
    const std::size_t slash = rest.find('/');
    out.emplace_back(rest.substr(0, slash));
    if (slash == std::string_view::npos) break;
    rest = rest.substr(slash);
  }
  return out;
}

Response textResponse(http::status status, std::string body, std::string_view type,
                      unsigned version, bool keep_alive) {
  Response r{status, version};
  r.set(http::field::server, "dextwin");
  r.set(http::field::content_type, type);
  r.set(http::field::cache_control, "no-store");
  r.keep_alive(keep_alive);
  r.body() = std::move(body);
  r.prepare_payload();
  return r;
}

Response jsonResponse(int status, const boost::json::value& body, const Request& req) {
  return textResponse(static_cast<http::status>(status), boost::json::serialize(body),
                      "application/json", req.version(), req.keep_alive());
}

boost::json::object errorBody(const ServiceError& e) {
  return {
      {"error", boost::json::object{{"code", e.code}, {"message", e.message}, {"field", e.field}}}};
}

Response errorResponse(const ServiceError& e, const Request& req) {
  Response r = jsonResponse(e.status, errorBody(e), req);
  if (e.status == 401) r.set(http::field::www_authenticate, "Bearer realm=\"dextwin\"");
  return r;
}

// The token a request presents: its bearer token, else its `token` query parameter.
std::string presentedToken(const Request& req, const Target& target) {
  const auto header = req.find(http::field::authorization);
  if (header != req.end()) {
    return std::string(
        AccessTokens::fromHeader(std::string_view(header->value().data(), header->value().size())));
  }
  const auto it = target.query.find("token");
  return it == target.query.end() ? std::string() : it->second;
}

// A refusal before the batch reached the session (it could not be read).
sim::BatchOutcome unreadable(const std::string& message) {
  sim::BatchOutcome o;
  o.field = "batch";
  o.reason = message;
  return o;
}

// Until no journal exists, the durable sequence is the one the session applied.
std::uint64_t durableOf(const sim::BatchOutcome& o) {
  return o.accepted ? o.sequence : 0;
}

boost::json::object sessionInfo(const SessionHost& host, const RenderService& render) {
  const auto state = host.state();
  const render::LegendRanges legends = render::legendRanges(sim::patchSources(*host.analyses()));
  const auto range = [](const glm::vec2& r) { return boost::json::array{r.x, r.y}; };
  return {{"id", host.id()},
          {"version", state->version},
          {"scene", host.scene().name},
          {"trajectory_samples", state->trajectory_samples},
          {"last_sequence", state->last_sequence},
          {"viewers", render.viewersOf(host)},
          {"legends", {{"height_um", range(legends.height_um)}, {"ra_um", range(legends.ra_um)}}}};
}

std::optional<std::uint64_t> parseUnsigned(const std::string& text) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) return std::nullopt;
  return v;
}

}  // namespace

struct HttpServer::Impl {
  Impl(const HttpOptions& o, HttpServices s) : options(o), services(std::move(s)) {}

  HttpOptions options;
  HttpServices services;
  net::io_context ioc{std::max(1, options.threads)};
  tcp::acceptor acceptor{ioc};
  // After a failed accept (out of file descriptors: the connection stays queued, so accepting
  // again at once would fail again at once), the next waits a little.
  net::steady_timer accept_pause{ioc};
  std::uint64_t accept_failures = 0;
  std::optional<net::ssl::context> tls;  // set: every connection speaks TLS (HTTPS, WSS)
  std::vector<std::thread> threads;

  void accept();
  void route(const Request& req, const Reply& reply, net::any_io_executor executor);
  template <typename Stream>
  void upgrade(Stream stream, Request req);
  // Submits `batch` to `host`, retrying on `executor` while its queue is full; `done` runs on
  // the session's writer.
  void submit(const std::shared_ptr<SessionHost>& host, sim::SampleBatch batch,
              Clock::time_point arrival, net::any_io_executor executor,
              std::function<void(const sim::BatchOutcome&)> done);
};

namespace {

// Ends a stream's sending side: TCP's shutdown, or TLS's close_notify first (bounded).
template <typename Stream>
void shutdownStream(std::shared_ptr<Stream> stream) {
  if constexpr (kIsTls<Stream>) {
    beast::get_lowest_layer(*stream).expires_after(kHandshakeTimeout);
    stream->async_shutdown([stream](beast::error_code) {
      beast::error_code ignored;
      beast::get_lowest_layer(*stream).socket().shutdown(tcp::socket::shutdown_send, ignored);
    });
  } else {
    beast::error_code ignored;
    stream->socket().shutdown(tcp::socket::shutdown_send, ignored);
  }
}

// One HTTP connection: requests one at a time, each answered (maybe later, from another thread)
// through its Reply. A TLS connection's handshake is done (TlsDetector) before it starts.
template <typename Stream>
class HttpConnection : public std::enable_shared_from_this<HttpConnection<Stream>> {
 public:
  HttpConnection(Stream stream, beast::flat_buffer buffer, HttpServer::Impl& server)
      : stream_(std::make_shared<Stream>(std::move(stream))),
        buffer_(std::move(buffer)),
        server_(server) {}

  void run() {
    net::dispatch(stream_->get_executor(), [self = this->shared_from_this()] { self->read(); });
  }

 private:
  void read() {
    parser_.emplace();
    parser_->body_limit(server_.options.max_body_bytes);
    parser_->header_limit(16 * 1024);
    beast::get_lowest_layer(*stream_).expires_after(kIdleTimeout);
    http::async_read(
        *stream_, buffer_, *parser_,
        [self = this->shared_from_this()](beast::error_code ec, std::size_t) { self->onRead(ec); });
  }

  void onRead(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == net::error::eof || ec == beast::error::timeout ||
        ec == net::error::operation_aborted) {
      shutdownStream(stream_);
      return;
    }
    if (ec) {
      const bool too_big = ec == http::error::body_limit || ec == http::error::header_limit;
      Request req;
      req.version(11);
      req.keep_alive(false);
      write(errorResponse(
          too_big ? ServiceError{413, "too_large",
                                 "the request is larger than the " +
                                     std::to_string(server_.options.max_body_bytes) +
                                     "-byte body limit (or 16 KiB of headers)",
                                 ""}
                  : ServiceError{400, "bad_request", "malformed HTTP: " + ec.message(), ""},
          req));
      return;
    }
    Request req = parser_->release();
    server_.services.metrics.http_requests.fetch_add(1, std::memory_order_relaxed);
    if (websocket::is_upgrade(req)) {
      beast::get_lowest_layer(*stream_).expires_never();
      server_.upgrade(std::move(*stream_), std::move(req));
      return;
    }
    // The reply keeps the connection until it is written (it may come from another thread).
    const net::any_io_executor executor = stream_->get_executor();
    Reply reply = [self = this->shared_from_this(), executor](Response r) {
      net::post(executor, [self, r = std::move(r)]() mutable { self->write(std::move(r)); });
    };
    server_.route(req, reply, executor);
  }

  void write(Response r) {
    auto response = std::make_shared<Response>(std::move(r));
    http::async_write(
        *stream_, *response,
        [self = this->shared_from_this(), response](beast::error_code ec, std::size_t) {
          if (ec || !response->keep_alive()) {
            shutdownStream(self->stream_);
            return;
          }
          self->read();
        });
  }

  std::shared_ptr<Stream> stream_;  // shared with a TLS shutdown that outlives the connection
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  HttpServer::Impl& server_;
};

// The first bytes of a connection to a TLS server: a TLS ClientHello gets the handshake and then
// HTTPS; anything else (plain HTTP to an https:// port) gets a plain 400 that says so.
class TlsDetector : public std::enable_shared_from_this<TlsDetector> {
 public:
  TlsDetector(tcp::socket socket, HttpServer::Impl& server)
      : stream_(std::move(socket)), server_(server) {}

  void run() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
      self->stream_.expires_after(kHandshakeTimeout);
      beast::async_detect_ssl(self->stream_, self->buffer_,
                              [self](beast::error_code ec, bool tls) { self->detected(ec, tls); });
    });
  }

 private:
  void detected(beast::error_code ec, bool tls);

  PlainStream stream_;
  beast::flat_buffer buffer_;
  HttpServer::Impl& server_;
};

// A viewer on /ws: frames out (the newest only), view changes in.
template <typename Stream>
class ViewerConnection : public std::enable_shared_from_this<ViewerConnection<Stream>> {
 public:
  ViewerConnection(Stream stream, HttpServer::Impl& server)
      : ws_(std::move(stream)), server_(server) {}

  // `may_control`: its token (or no token file) allows setting the session's parameters.
  void start(Request req, std::shared_ptr<SessionHost> host, ViewSettings view, bool may_control) {
    may_control_ = may_control;
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kMaxViewerMessageBytes);
    ws_.auto_fragment(false);
    auto& socket = beast::get_lowest_layer(ws_).socket();
    socket.set_option(tcp::no_delay(true));
    // A small kernel send buffer: a slow viewer's frames wait here, where the newest replaces
    // the pending one, not in the kernel, where they would queue stale (Linux doubles it).
    beast::error_code ignored;
    socket.set_option(net::socket_base::send_buffer_size(kViewerSendBufferBytes), ignored);
    ws_.async_accept(req, [self = this->shared_from_this(), host = std::move(host),
                           view](beast::error_code ec) mutable {
      if (ec) return;
      self->accepted(std::move(host), view);
    });
  }

  // (The renderer lets go of the viewer when its read ends, before this runs.)
  ~ViewerConnection() {
    if (viewer_) server_.services.metrics.viewers.fetch_sub(1, std::memory_order_relaxed);
  }

 private:
  void accepted(std::shared_ptr<SessionHost> host, ViewSettings view) {
    std::weak_ptr<ViewerConnection> weak = this->shared_from_this();
    const net::any_io_executor executor = ws_.get_executor();
    viewer_ = std::make_shared<Viewer>(
        std::move(host), view, [weak, executor](std::shared_ptr<const EncodedFrame> frame) {
          net::post(executor, [weak, frame = std::move(frame)]() mutable {
            if (auto self = weak.lock()) self->deliver(std::move(frame));
          });
        });
    server_.services.metrics.viewers.fetch_add(1, std::memory_order_relaxed);
    server_.services.render.add(viewer_);
    read();
  }

  void read() {
    ws_.async_read(in_, [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
      self->onRead(ec);
    });
  }

  void onRead(beast::error_code ec) {
    if (ec) {
      closed_ = true;
      if (viewer_) server_.services.render.remove(viewer_);
      return;
    }
    const std::string text = beast::buffers_to_string(in_.data());
    in_.consume(in_.size());
    ViewerMessage message = readViewerMessage(text, viewer_->view());
    if (message.params) setParams(*message.params);
    if (message.error) {
      sendText(errorBody(*message.error));
    } else {
      viewer_->setView(message.view);
      server_.services.render.wake();
    }
    read();
  }

  // {"params": {"materials": {...}}}: what PUT /params takes, for the whole session.
  void setParams(const boost::json::value& params) {
    if (!may_control_) {
      sendText(errorBody(
          {403, "forbidden", "params: setting shader parameters needs a control token", "params"}));
      return;
    }
    const std::shared_ptr<SessionHost>& host = viewer_->host();
    if (auto refused = host->setParams(params, *server_.services.render.parameters())) {
      refused->field = "params." + refused->field;
      sendText(errorBody(*refused));
      return;
    }
    server_.services.render.wake();
  }

  void sendText(const boost::json::object& body) {
    if (texts_.size() >= kMaxQueuedTexts) return;  // a viewer flooding errors gets the first ones
    texts_.push_back(boost::json::serialize(body));
    if (!writing_) writeNext();
  }

  void deliver(std::shared_ptr<const EncodedFrame> frame) {
    if (closed_) return;
    if (!frame) {  // the session was deleted
      closed_ = true;
      ws_.async_close({websocket::close_code::going_away, "session deleted"},
                      [self = this->shared_from_this()](beast::error_code) {});
      return;
    }
    if (pending_) server_.services.metrics.frames_replaced.fetch_add(1, std::memory_order_relaxed);
    pending_ = std::move(frame);
    if (!writing_) writeNext();
    updateBusy();
  }

  // Busy while a frame waits behind the one being written (the renderer skips this viewer).
  void updateBusy() {
    if (!viewer_) return;
    const bool busy = pending_ != nullptr && !closed_;
    if (viewer_->setBusy(busy) && !busy) server_.services.render.wake();
  }

  void writeNext() {
    if (closed_) return;
    if (!texts_.empty()) {
      writing_ = true;
      auto text = std::make_shared<std::string>(std::move(texts_.front()));
      texts_.pop_front();
      ws_.text(true);
      ws_.async_write(net::buffer(*text),
                      [self = this->shared_from_this(), text](beast::error_code ec, std::size_t) {
                        self->written(ec, false, false);
                      });
      return;
    }
    if (!pending_) return;
    writing_ = true;
    std::shared_ptr<const EncodedFrame> frame = std::move(pending_);
    pending_.reset();
    ws_.binary(true);
    const std::array<net::const_buffer, 2> buffers{net::buffer(frame->header_bytes),
                                                   net::buffer(*frame->jpeg)};
    ws_.async_write(buffers,
                    [self = this->shared_from_this(), frame](beast::error_code ec, std::size_t) {
                      self->written(ec, true, frame->still);
                    });
  }

  void written(beast::error_code ec, bool frame, bool still) {
    writing_ = false;
    if (ec) {
      closed_ = true;
      return;
    }
    if (frame) {
      server_.services.metrics.frames_sent.fetch_add(1, std::memory_order_relaxed);
      if (still) server_.services.metrics.frames_still.fetch_add(1, std::memory_order_relaxed);
    }
    writeNext();
    updateBusy();
  }

  WebSocket<Stream> ws_;
  beast::flat_buffer in_;
  HttpServer::Impl& server_;
  std::shared_ptr<Viewer> viewer_;
  std::shared_ptr<const EncodedFrame> pending_;
  std::deque<std::string> texts_;
  bool writing_ = false;
  bool closed_ = false;
  bool may_control_ = false;
};

// A producer on /ws/ingest: binary SampleBatch messages in, binary BatchAcks out, in order. At
// most ingest_in_flight batches wait for their acks; then it stops reading (backpressure).
template <typename Stream>
class IngestConnection : public std::enable_shared_from_this<IngestConnection<Stream>> {
 public:
  IngestConnection(Stream stream, HttpServer::Impl& server, std::shared_ptr<SessionHost> host)
      : ws_(std::move(stream)), server_(server), host_(std::move(host)) {}

  void start(Request req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(server_.options.max_body_bytes);
    ws_.auto_fragment(false);
    beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true));
    ws_.async_accept(req, [self = this->shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->server_.services.metrics.ingest_connections.fetch_add(1, std::memory_order_relaxed);
      self->counted_ = true;
      self->read();
    });
  }

  ~IngestConnection() {
    if (counted_) {
      server_.services.metrics.ingest_connections.fetch_sub(1, std::memory_order_relaxed);
    }
  }

 private:
  void read() {
    if (reading_ || closed_ || in_flight_ >= server_.options.ingest_in_flight) return;
    reading_ = true;
    ws_.async_read(in_, [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
      self->onRead(ec);
    });
  }

  void onRead(beast::error_code ec) {
    reading_ = false;
    if (ec) {
      if (ec != websocket::error::closed) {
        server_.services.logger->info("session {}: ingest stream ended: {}", host_->id(),
                                      ec.message());
      }
      closed_ = true;
      return;
    }
    const Clock::time_point arrival = Clock::now();
    const std::uint64_t index = received_++;
    ++in_flight_;
    const std::string bytes = beast::buffers_to_string(in_.data());
    in_.consume(in_.size());
    auto batch = sim::parseSampleBatch(bytes);
    if (!batch) {
      server_.services.metrics.countRejected(RejectReason::Malformed);
      acked(index, unreadable(batch.error().message));
    } else {
      // The pending acknowledgement holds the connection: while the in-flight bound stops the
      // reads, nothing else does.
      const net::any_io_executor executor = ws_.get_executor();
      server_.submit(
          host_, std::move(batch).value(), arrival, executor,
          [self = this->shared_from_this(), executor, index](const sim::BatchOutcome& outcome) {
            net::post(executor, [self, index, outcome] { self->acked(index, outcome); });
          });
    }
    read();
  }

  void acked(std::uint64_t index, const sim::BatchOutcome& outcome) {
    ready_[index] = sim::serializeBatchAck(outcome, durableOf(outcome));
    --in_flight_;
    writeNext();
    read();
  }

  void writeNext() {
    if (writing_ || closed_) return;
    const auto it = ready_.find(next_ack_);
    if (it == ready_.end()) return;
    writing_ = true;
    auto ack = std::make_shared<std::string>(std::move(it->second));
    ready_.erase(it);
    ++next_ack_;
    ws_.binary(true);
    ws_.async_write(net::buffer(*ack),
                    [self = this->shared_from_this(), ack](beast::error_code ec, std::size_t) {
                      self->writing_ = false;
                      if (ec) {
                        self->closed_ = true;
                        return;
                      }
                      self->writeNext();
                    });
  }

  WebSocket<Stream> ws_;
  beast::flat_buffer in_;
  HttpServer::Impl& server_;
  std::shared_ptr<SessionHost> host_;
  std::uint64_t received_ = 0, next_ack_ = 0;
  std::size_t in_flight_ = 0;
  std::map<std::uint64_t, std::string> ready_;
  bool reading_ = false, writing_ = false, closed_ = false, counted_ = false;
};

// Refuses a WebSocket upgrade with an HTTP error (the client sees the status and the JSON).
template <typename Stream>
void refuseUpgrade(Stream plain_or_tls, const Request& req, const ServiceError& e) {
  auto stream = std::make_shared<Stream>(std::move(plain_or_tls));
  auto response = std::make_shared<Response>(errorResponse(e, req));
  response->keep_alive(false);
  http::async_write(*stream, *response,
                    [stream, response](beast::error_code, std::size_t) { shutdownStream(stream); });
}

void TlsDetector::detected(beast::error_code ec, bool tls) {
  if (ec) return;  // closed, or silent for kHandshakeTimeout
  if (!tls) {
    Request req;
    req.version(11);
    req.keep_alive(false);
    refuseUpgrade(std::move(stream_), req,
                  {400, "tls_required",
                   "this port speaks TLS (the server has --tls-cert): use https:// or wss://", ""});
    return;
  }
  auto stream = std::make_shared<TlsStream>(std::move(stream_), *server_.tls);
  // (The default argument satisfies Boost 1.81's constraint on the buffered handshake, which
  // names the unbuffered signature.)
  stream->async_handshake(
      net::ssl::stream_base::server, buffer_.data(),
      [self = shared_from_this(), stream](beast::error_code e, std::size_t used = 0) {
        if (e) {
          self->server_.services.logger->debug("TLS handshake refused: {}", e.message());
          return;
        }
        self->buffer_.consume(used);
        std::make_shared<HttpConnection<TlsStream>>(std::move(*stream), std::move(self->buffer_),
                                                    self->server_)
            ->run();
      });
}

}  // namespace

void HttpServer::Impl::accept() {
  acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted) return;
    if (ec) {
      if (accept_failures++ % 1000 == 0) {
        services.logger->warn("accepting a connection failed ({} times so far): {}",
                              accept_failures, ec.message());
      }
      accept_pause.expires_after(std::chrono::milliseconds(20));
      accept_pause.async_wait([this](beast::error_code e) {
        if (!e) accept();
      });
      return;
    }
    if (tls) {
      std::make_shared<TlsDetector>(std::move(socket), *this)->run();
    } else {
      std::make_shared<HttpConnection<PlainStream>>(PlainStream(std::move(socket)),
                                                    beast::flat_buffer(), *this)
          ->run();
    }
    accept();
  });
}

void HttpServer::Impl::submit(const std::shared_ptr<SessionHost>& host, sim::SampleBatch batch,
                              Clock::time_point arrival, net::any_io_executor executor,
                              std::function<void(const sim::BatchOutcome&)> done) {
  // The batch waits on a timer while the writer's queue is full: the producer is held back,
  // nothing is dropped (within kQueueWait; then it is refused, saying so).
  struct Retry {
    std::shared_ptr<SessionHost> host;
    sim::SampleBatch batch;
    Clock::time_point arrival;
    std::function<void(const sim::BatchOutcome&)> done;
    std::shared_ptr<net::steady_timer> timer;
  };
  auto retry = std::make_shared<Retry>(Retry{host, std::move(batch), arrival, std::move(done),
                                             std::make_shared<net::steady_timer>(executor)});
  auto attempt = std::make_shared<std::function<void()>>();
  *attempt = [retry, attempt] {
    if (retry->host->submit(std::move(retry->batch), retry->arrival, retry->done)) {
      *attempt = nullptr;  // break the cycle
      return;
    }
    if (retry->host->stopped() || Clock::now() - retry->arrival > kQueueWait) {
      sim::BatchOutcome o;
      o.sequence = retry->batch.sequence;
      o.field = "batch";
      o.reason = retry->host->stopped() ? "the session was deleted"
                                        : "the session's queue stayed full for 60 s";
      retry->done(o);
      *attempt = nullptr;
      return;
    }
    retry->timer->expires_after(kRetryInterval);
    retry->timer->async_wait([attempt](beast::error_code ec) {
      if (!ec && *attempt) (*attempt)();
    });
  };
  (*attempt)();
}

template <typename Stream>
void HttpServer::Impl::upgrade(Stream socket, Request req) {
  const Target target = parseTarget(req.target());
  if (target.path != "/ws" && target.path != "/ws/ingest") {
    refuseUpgrade(std::move(socket), req,
                  {404, "not_found", "no WebSocket at " + target.path + " (/ws, /ws/ingest)", ""});
    return;
  }
  if (services.tokens) {
    const Access need = target.path == "/ws/ingest" ? Access::Control : Access::View;
    if (auto refused = services.tokens->check(presentedToken(req, target), need)) {
      refuseUpgrade(std::move(socket), req, *refused);
      return;
    }
  }
  const auto it = target.query.find("session");
  if (it == target.query.end()) {
    refuseUpgrade(std::move(socket), req,
                  {400, "missing_session", "?session=ID names the session", "session"});
    return;
  }
  std::shared_ptr<SessionHost> host = services.registry.find(it->second);
  if (!host) {
    refuseUpgrade(std::move(socket), req,
                  {404, "no_session", "no session \"" + it->second + "\"", "session"});
    return;
  }
  if (target.path == "/ws/ingest") {
    std::make_shared<IngestConnection<Stream>>(std::move(socket), *this, std::move(host))
        ->start(std::move(req));
    return;
  }
  if (static_cast<std::size_t>(services.metrics.viewers.load()) >= options.max_viewers) {
    refuseUpgrade(std::move(socket), req,
                  {429, "too_many_viewers",
                   "the server has " + std::to_string(options.max_viewers) +
                       " viewers, the most it takes (--max-viewers)",
                   ""});
    return;
  }
  ViewSettings view;
  if (auto s = applyQuery(target.query, view); !s) {
    const std::string& m = s.error().message;
    refuseUpgrade(std::move(socket), req, {400, "bad_view", m, m.substr(0, m.find(':'))});
    return;
  }
  const bool may_control =
      !services.tokens || !services.tokens->check(presentedToken(req, target), Access::Control);
  std::make_shared<ViewerConnection<Stream>>(std::move(socket), *this)
      ->start(std::move(req), std::move(host), view, may_control);
}

void HttpServer::Impl::route(const Request& req, const Reply& reply,
                             net::any_io_executor executor) {
  const Target target = parseTarget(req.target());
  const std::string& path = target.path;
  const auto method = req.method();
  const auto fail = [&](const ServiceError& e) { reply(errorResponse(e, req)); };
  const auto wrongMethod = [&] {
    fail({405, "method_not_allowed",
          std::string(req.method_string()) + " is not allowed on " + path, ""});
  };

  // The browser monitor's files (no token: the page asks for one when the API wants it).
  if (const WebAsset* asset = findWebAsset(path)) {
    if (method != http::verb::get) return wrongMethod();
    auto res = textResponse(http::status::ok, std::string(asset->body), asset->content_type,
                            req.version(), req.keep_alive());
    res.set(http::field::cache_control, "no-cache");
    return reply(std::move(res));
  }
  if (path == "/healthz") {
    return reply(jsonResponse(200, boost::json::object{{"status", "ok"}}, req));
  }
  if (path == "/readyz") {
    const bool ready = !services.ready || services.ready();
    return reply(jsonResponse(ready ? 200 : 503,
                              boost::json::object{{"status", ready ? "ready" : "starting"}}, req));
  }
  // Everything below needs a token when the server has a token file: reading (view) or
  // changing (control).
  if (services.tokens) {
    const bool changes = method == http::verb::post || method == http::verb::put ||
                         method == http::verb::delete_ || method == http::verb::patch;
    if (auto refused = services.tokens->check(presentedToken(req, target),
                                              changes ? Access::Control : Access::View)) {
      return fail(*refused);
    }
  }
  if (path == "/metrics") {
    return reply(textResponse(http::status::ok, services.metrics.exposition(),
                              "text/plain; version=0.0.4", req.version(), req.keep_alive()));
  }
  if (!path.starts_with("/api/v1/sessions")) {
    return fail({404, "not_found", "no resource at " + path, ""});
  }
  const std::vector<std::string> parts = segments(path, "/api/v1/sessions");
  if (parts.empty()) {
    if (method == http::verb::get) {
      boost::json::array list;
      for (const auto& host : services.registry.list())
        list.push_back(sessionInfo(*host, services.render));
      return reply(jsonResponse(200, boost::json::object{{"sessions", std::move(list)}}, req));
    }
    if (method != http::verb::post) return wrongMethod();
    boost::system::error_code ec;
    const boost::json::value body = boost::json::parse(req.body(), ec);
    if (ec || !body.is_object()) {
      return fail({400, "bad_json",
                   "the body must be a JSON object {\"id\", \"scene\"}: " +
                       (ec ? ec.message() : std::string("not an object")),
                   ""});
    }
    const boost::json::object& o = body.as_object();
    std::string id;
    if (const auto* v = o.if_contains("id")) {
      if (!v->is_string()) return fail({400, "bad_id", "id must be a string", "id"});
      id = std::string(v->as_string());
    }
    const auto* scene_json = o.if_contains("scene");
    if (!scene_json || !scene_json->is_object()) {
      return fail({400, "missing_scene", "scene: a dextwin.v1.Scene object is required", "scene"});
    }
    const std::string scene_text = boost::json::serialize(*scene_json);
    auto scene = sim::loadSceneJson(scene_text);
    if (!scene) {
      const std::string& m = scene.error().message;
      return fail({400, "bad_scene", "scene." + m, "scene." + m.substr(0, m.find(':'))});
    }
    auto made = services.registry.create(id, *scene, scene_text);
    if (auto* e = std::get_if<ServiceError>(&made)) return fail(*e);
    const auto& host = std::get<std::shared_ptr<SessionHost>>(made);
    return reply(jsonResponse(
        201, boost::json::object{{"id", host->id()}, {"version", host->state()->version}}, req));
  }

  std::shared_ptr<SessionHost> host = services.registry.find(parts[0]);
  if (!host) return fail({404, "no_session", "no session \"" + parts[0] + "\"", "id"});
  if (parts.size() == 1) {
    if (method == http::verb::get)
      return reply(jsonResponse(200, sessionInfo(*host, services.render), req));
    if (method == http::verb::delete_) {
      services.registry.remove(parts[0]);
      Response r{http::status::no_content, req.version()};
      r.keep_alive(req.keep_alive());
      return reply(std::move(r));
    }
    return wrongMethod();
  }
  const std::string& what = parts[1];
  if (what == "surfaces" && parts.size() <= 3) {
    if (method != http::verb::get) return wrongMethod();
    const std::shared_ptr<const sim::ProcessAnalyses> analyses = host->analyses();
    if (parts.size() == 2) return reply(jsonResponse(200, surfaceList(*analyses), req));
    const auto index = parseUnsigned(parts[2]);
    if (!index) {
      return fail({404, "no_surface", "surface \"" + parts[2] + "\" is not an index", "index"});
    }
    std::uint64_t limits[2] = {kDefaultProfilePoints, kDefaultHeightCells};
    const std::pair<const char*, std::size_t> bounds[2] = {{"max_points", kMaxProfilePoints},
                                                           {"max_cells", kMaxHeightCells}};
    for (int i = 0; i < 2; ++i) {
      const auto q = target.query.find(bounds[i].first);
      if (q == target.query.end()) continue;
      const auto n = parseUnsigned(q->second);
      if (!n || *n < 2 || *n > bounds[i].second) {
        return fail({400, std::string("bad_") + bounds[i].first,
                     std::string(bounds[i].first) + ": \"" + q->second + "\" is not 2 ... " +
                         std::to_string(bounds[i].second),
                     bounds[i].first});
      }
      limits[i] = *n;
    }
    auto data = surfaceData(*analyses, *index, limits[0], limits[1]);
    if (auto* e = std::get_if<ServiceError>(&data)) return fail(*e);
    return reply(jsonResponse(200, std::get<boost::json::object>(data), req));
  }
  if (parts.size() != 2) return fail({404, "not_found", "no resource at " + path, ""});

  if (what == "samples") {
    if (method != http::verb::post) return wrongMethod();
    const Clock::time_point arrival = Clock::now();
    auto batch = sim::loadSampleBatchJson(req.body());
    if (!batch) {
      services.metrics.countRejected(RejectReason::Malformed);
      const sim::BatchOutcome o = unreadable(batch.error().message);
      boost::json::object body = errorBody({400, "bad_batch", o.reason, o.field});
      return reply(jsonResponse(400, body, req));
    }
    const unsigned version = req.version();
    const bool keep_alive = req.keep_alive();
    submit(host, std::move(batch).value(), arrival, executor,
           [reply, version, keep_alive](const sim::BatchOutcome& outcome) {
             boost::system::error_code ec;
             boost::json::value ack =
                 boost::json::parse(sim::batchAckJson(outcome, durableOf(outcome)), ec);
             Request fake;
             fake.version(version);
             fake.keep_alive(keep_alive);
             if (outcome.accepted) return reply(jsonResponse(200, ack, fake));
             boost::json::object body =
                 errorBody({422, "batch_refused", outcome.reason, outcome.field});
             body["ack"] = std::move(ack);
             reply(jsonResponse(422, body, fake));
           });
    return;
  }
  if (what == "figures") {
    if (method != http::verb::get) return wrongMethod();
    SessionHost* raw = host.get();  // the task runs on its writer: the host outlives it
    const unsigned version = req.version();
    const bool keep_alive = req.keep_alive();
    host->post([raw, reply, version, keep_alive](sim::Session& session) {
      const boost::json::object f = raw->figures(session);
      Request fake;
      fake.version(version);
      fake.keep_alive(keep_alive);
      reply(jsonResponse(200, f, fake));
    });
    return;
  }
  if (what == "snapshot") {
    if (method != http::verb::get) return wrongMethod();
    SnapshotRequest request;
    request.host = host;
    if (auto s = applyQuery(target.query, request.view); !s) {
      const std::string& m = s.error().message;
      return fail({400, "bad_view", m, m.substr(0, m.find(':'))});
    }
    std::string format = "png";
    if (auto f = target.query.find("format"); f != target.query.end()) format = f->second;
    std::string content_type;
    if (format == "png") {
      request.format = render::ImageFormat::Png8;
      content_type = "image/png";
    } else if (format == "jpg" || format == "jpeg") {
      request.format = render::ImageFormat::Jpeg;
      content_type = "image/jpeg";
    } else if (format == "exr") {
      request.format = render::ImageFormat::Exr;
      content_type = "image/x-exr";
    } else {
      return fail(
          {400, "bad_format", "format: \"" + format + "\" is not png, jpg or exr", "format"});
    }
    if (auto v = target.query.find("min_version"); v != target.query.end()) {
      const auto n = parseUnsigned(v->second);
      if (!n) {
        return fail({400, "bad_min_version",
                     "min_version: \"" + v->second + "\" is not an unsigned integer",
                     "min_version"});
      }
      request.min_version = *n;
    }
    std::chrono::milliseconds timeout = options.snapshot_timeout;
    if (auto t = target.query.find("timeout_ms"); t != target.query.end()) {
      const auto n = parseUnsigned(t->second);
      if (!n || *n > 600000) {
        return fail({400, "bad_timeout", "timeout_ms: \"" + t->second + "\" is not 0 ... 600000",
                     "timeout_ms"});
      }
      timeout = std::chrono::milliseconds(*n);
    }
    if (const std::string why = services.render.unavailable(); !why.empty()) {
      return fail({503, "no_renderer", why, ""});
    }
    request.deadline = Clock::now() + timeout;
    const unsigned version = req.version();
    const bool keep_alive = req.keep_alive();
    services.render.snapshot(std::move(request), [reply, version, keep_alive,
                                                  content_type](sim::Result<SnapshotImage> image) {
      Request fake;
      fake.version(version);
      fake.keep_alive(keep_alive);
      if (!image) {
        const std::string& m = image.error().message;
        const bool timed_out = m.starts_with("timed out");
        return reply(errorResponse({timed_out ? 504 : 500, timed_out ? "timeout" : "render_failed",
                                    m, timed_out ? "min_version" : ""},
                                   fake));
      }
      Response r{http::status::ok, version};
      r.set(http::field::server, "dextwin");
      r.set(http::field::content_type, content_type);
      r.set(http::field::cache_control, "no-store");
      r.set("X-Dextwin-Version", std::to_string(image->version));
      r.set("X-Dextwin-Sequence", std::to_string(image->last_sequence));
      r.keep_alive(keep_alive);
      r.body().assign(image->bytes.begin(), image->bytes.end());
      r.prepare_payload();
      reply(std::move(r));
    });
    return;
  }
  if (what == "params") {
    if (method == http::verb::put) {
      boost::system::error_code ec;
      const boost::json::value body = boost::json::parse(req.body(), ec);
      if (ec) return fail({400, "bad_json", "the body is not JSON: " + ec.message(), ""});
      if (auto refused = host->setParams(body, *services.render.parameters())) {
        return fail(*refused);
      }
      services.render.wake();
    } else if (method != http::verb::get) {
      return wrongMethod();
    }
    return reply(jsonResponse(200, host->params(*services.render.parameters()), req));
  }
  fail({404, "not_found", "no resource at " + path, ""});
}

sim::Result<std::unique_ptr<HttpServer>> HttpServer::create(const HttpOptions& options,
                                                            HttpServices services) {
  auto impl = std::make_unique<Impl>(options, std::move(services));
  beast::error_code ec;
  if (options.tls.enabled()) {
    net::ssl::context& tls = impl->tls.emplace(net::ssl::context::tls_server);
    // TLS 1.2 and 1.3 only.
    tls.set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 |
                    net::ssl::context::no_sslv3 | net::ssl::context::no_tlsv1 |
                    net::ssl::context::no_tlsv1_1 | net::ssl::context::single_dh_use);
    tls.use_certificate_chain(net::buffer(options.tls.cert_pem), ec);
    if (ec) return sim::Error{"--tls-cert " + options.tls.cert_path + ": " + ec.message()};
    tls.use_private_key(net::buffer(options.tls.key_pem), net::ssl::context::pem, ec);
    // (OpenSSL checks the pair as it loads the key: "key values mismatch".)
    const bool mismatch = ec ? ec.message().find("mismatch") != std::string::npos
                             : SSL_CTX_check_private_key(tls.native_handle()) != 1;
    if (mismatch) {
      return sim::Error{"--tls-key " + options.tls.key_path +
                        ": does not match the certificate in " + options.tls.cert_path};
    }
    if (ec) return sim::Error{"--tls-key " + options.tls.key_path + ": " + ec.message()};
  }
  const auto address = net::ip::make_address(options.address, ec);
  if (ec) return sim::Error{"--http " + options.address + ": not an IP address: " + ec.message()};
  const tcp::endpoint endpoint{address, options.port};
  impl->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl->acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) impl->acceptor.bind(endpoint, ec);
  if (!ec) impl->acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    return sim::Error{"--http " + options.address + ":" + std::to_string(options.port) +
                      ": cannot listen: " + ec.message()};
  }
  return std::unique_ptr<HttpServer>(new HttpServer(std::move(impl)));
}

HttpServer::HttpServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

HttpServer::~HttpServer() {
  stop();
}

std::uint16_t HttpServer::port() const {
  return impl_->acceptor.local_endpoint().port();
}

void HttpServer::start() {
  impl_->accept();
  for (int i = 0; i < std::max(1, impl_->options.threads); ++i) {
    impl_->threads.emplace_back([this] { impl_->ioc.run(); });
  }
}

void HttpServer::stop() {
  if (impl_->ioc.stopped() && impl_->threads.empty()) return;
  beast::error_code ignored;
  impl_->acceptor.close(ignored);
  impl_->ioc.stop();
  for (std::thread& t : impl_->threads) t.join();
  impl_->threads.clear();
}

}  // namespace dextwin::server
