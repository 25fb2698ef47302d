#include "server_client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <boost/json/parse.hpp>

#include <cctype>
#include <optional>
#include <type_traits>
#include <variant>

namespace dextwin::cli {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;
// Without permessage-deflate, which frames (compressed images already) gain nothing from.
template <typename Stream>
using WebSocket = websocket::stream<Stream, /*deflateSupported=*/false>;

// Runs one asynchronous operation on `io` for at most `timeout` (Asio's synchronous calls cannot
// be bounded: they wait in poll() whatever the socket's timeouts). On timeout the socket's
// operations are cancelled and beast::error::timeout returned; the stream is then unusable.
template <typename Start>
beast::error_code bounded(net::io_context& io, tcp::socket& socket,
                          std::chrono::milliseconds timeout, Start start) {
  beast::error_code result;
  bool done = false;
  start([&](beast::error_code ec, std::size_t) {
    result = ec;
    done = true;
  });
  io.restart();
  // Until this operation is done (another, such as a viewer's pending read, may go on).
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done && io.run_one_until(deadline) > 0) {
  }
  if (done) return result;
  beast::error_code ignored;
  socket.cancel(ignored);
  io.restart();
  io.run();  // the cancelled handler
  return beast::error::timeout;
}

ClientError connectTo(net::io_context& io, beast::tcp_stream& stream, const ServerUrl& url,
                      std::chrono::milliseconds timeout, int receive_buffer_bytes = 0) {
  beast::error_code ec;
  tcp::resolver resolver(io);
  const auto endpoints = resolver.resolve(url.host, url.port, ec);
  if (ec) return {"cannot resolve " + url.host + ": " + ec.message(), true};
  if (receive_buffer_bytes > 0 && !endpoints.empty()) {  // before connecting: the window
    const tcp::endpoint first = *endpoints.begin();
    stream.socket().open(first.protocol(), ec);
    stream.socket().set_option(net::socket_base::receive_buffer_size(receive_buffer_bytes), ec);
    ec = bounded(io, stream.socket(), timeout, [&](auto handler) {
      stream.socket().async_connect(first, [handler](beast::error_code e) { handler(e, 0); });
    });
  } else {
    ec = bounded(io, stream.socket(), timeout, [&](auto handler) {
      stream.async_connect(endpoints,
                           [handler](beast::error_code e, const tcp::endpoint&) { handler(e, 0); });
    });
  }
  if (ec) {
    return {"cannot reach dextwin-server at " + url.host + ":" + url.port + ": " + ec.message(),
            true};
  }
  // Without Nagle: a WebSocket message goes out in more than one write (header, payload), and a
  // batch held back until the server's delayed ACK (40 ms on Linux) is a batch acknowledged late.
  stream.socket().set_option(tcp::no_delay(true), ec);
  return {};
}

// The client side of TLS: the system's CAs and url.ca_file, the peer verified, its name checked.
sim::Result<net::ssl::context> tlsContext(const ServerUrl& url) {
  net::ssl::context context(net::ssl::context::tls_client);
  beast::error_code ec;
  context.set_default_verify_paths(ec);
  if (!url.ca_file.empty()) {
    context.load_verify_file(url.ca_file, ec);
    if (ec) return sim::Error{"--ca-file " + url.ca_file + ": " + ec.message()};
  }
  context.set_verify_mode(net::ssl::verify_peer);
  return context;
}

// The transport of one connection: TCP, or TLS over it with its context.
template <typename Stream>
struct Transport;

template <>
struct Transport<PlainStream> {
  net::io_context io;
  PlainStream stream{io};
};

template <>
struct Transport<TlsStream> {
  net::io_context io;
  net::ssl::context context;
  TlsStream stream;
  explicit Transport(net::ssl::context c) : context(std::move(c)), stream(io, context) {}
};

// Connects (and for TLS shakes hands, checking the certificate against url.host).
template <typename Stream>
ClientError open(net::io_context& io, Stream& stream, const ServerUrl& url,
                 std::chrono::milliseconds timeout, int receive_buffer_bytes = 0) {
  if (ClientError e =
          connectTo(io, beast::get_lowest_layer(stream), url, timeout, receive_buffer_bytes);
      !e.message.empty()) {
    return e;
  }
  if constexpr (std::is_same_v<Stream, TlsStream>) {
    beast::error_code ec;
    (void)net::ip::make_address(url.host, ec);
    if (ec) {  // a name: sent (SNI) and matched; an address is matched against the IP SANs
      // (SSL_set_tlsext_host_name, without its macro's C cast)
      SSL_ctrl(stream.native_handle(), SSL_CTRL_SET_TLSEXT_HOSTNAME, TLSEXT_NAMETYPE_host_name,
               const_cast<char*>(url.host.c_str()));
    }
    stream.set_verify_callback(net::ssl::host_name_verification(url.host));
    ec = bounded(io, beast::get_lowest_layer(stream).socket(), timeout, [&](auto handler) {
      stream.async_handshake(net::ssl::stream_base::client,
                             [handler](beast::error_code e) { handler(e, 0); });
    });
    if (ec) {
      return {"TLS with dextwin-server at " + url.host + ":" + url.port + ": " + ec.message(),
              true};
    }
  }
  return {};
}

template <typename Stream>
ClientResult<HttpReply> exchange(net::io_context& io, Stream& stream, const ServerUrl& url,
                                 const std::string& method, const std::string& target,
                                 const std::string& body, std::chrono::milliseconds timeout) {
  ClientResult<HttpReply> out;
  if (ClientError e = open(io, stream, url, timeout); !e.message.empty()) {
    out.error = e;
    return out;
  }
  tcp::socket& socket = beast::get_lowest_layer(stream).socket();
  http::request<http::string_body> request(http::string_to_verb(method), target, 11);
  request.set(http::field::host, url.host);
  request.set(http::field::user_agent, "dextwin-cli");
  if (!url.token.empty()) request.set(http::field::authorization, "Bearer " + url.token);
  if (!body.empty()) {
    request.set(http::field::content_type, "application/json");
    request.body() = body;
  }
  request.prepare_payload();
  beast::error_code ec = bounded(
      io, socket, timeout, [&](auto handler) { http::async_write(stream, request, handler); });
  // A server may answer before it has read the whole body (413: too large) and close: the
  // write then fails, and the answer is still there to read.
  const beast::error_code write_error = ec;
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(1u << 30);
  ec = bounded(io, socket, timeout,
               [&](auto handler) { http::async_read(stream, buffer, parser, handler); });
  if (ec && write_error) ec = write_error;
  if (ec) {
    out.error = {method + " " + target + ": " + ec.message(), true};
    return out;
  }
  const auto& response = parser.get();
  out.value = std::make_unique<HttpReply>();
  out.value->status = static_cast<int>(response.result_int());
  out.value->body = response.body();
  out.value->content_type = std::string(response[http::field::content_type]);
  for (const auto& field : response) {
    std::string name(field.name_string());
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    out.value->headers[name] = std::string(field.value());
  }
  socket.shutdown(tcp::socket::shutdown_both, ec);
  return out;
}

}  // namespace

sim::Result<ServerUrl> parseServerUrl(const std::string& url) {
  ServerUrl out;
  std::string rest;
  if (url.starts_with("http://")) {
    rest = url.substr(7);
  } else if (url.starts_with("https://")) {
    rest = url.substr(8);
    out.tls = true;
  } else {
    return sim::Error{"--server " + url + ": expected http://HOST:PORT or https://HOST:PORT"};
  }
  if (const std::size_t slash = rest.find('/'); slash != std::string::npos) {
    if (rest.substr(slash) != "/") {
      return sim::Error{"--server " + url + ": expected http(s)://HOST:PORT with no path"};
    }
    rest.resize(slash);
  }
  const std::size_t colon = rest.rfind(':');
  out.host = colon == std::string::npos ? rest : rest.substr(0, colon);
  out.port = colon == std::string::npos ? "8080" : rest.substr(colon + 1);
  if (out.host.empty() || out.port.empty() ||
      out.port.find_first_not_of("0123456789") != std::string::npos) {
    return sim::Error{"--server " + url + ": expected http://HOST:PORT or https://HOST:PORT"};
  }
  return out;
}

std::string describeErrorReply(const std::string& request, const HttpReply& reply) {
  std::string out = request + ": HTTP " + std::to_string(reply.status);
  boost::system::error_code ec;
  const boost::json::value body = boost::json::parse(reply.body, ec);
  const boost::json::object* error = nullptr;
  if (!ec && body.is_object()) {
    if (const boost::json::value* e = body.as_object().if_contains("error"); e && e->is_object()) {
      error = &e->as_object();
    }
  }
  if (error == nullptr) return reply.body.empty() ? out : out + " " + reply.body;
  const auto text = [&](const char* key) -> std::string {
    const boost::json::value* v = error->if_contains(key);
    return v != nullptr && v->is_string() ? std::string(v->as_string()) : std::string();
  };
  if (const std::string code = text("code"); !code.empty()) out += " " + code;
  if (const std::string message = text("message"); !message.empty()) out += ": " + message;
  if (const std::string field = text("field"); !field.empty()) out += " (field " + field + ")";
  return out;
}

ClientResult<HttpReply> httpRequest(const ServerUrl& url, const std::string& method,
                                    const std::string& target, const std::string& body,
                                    std::chrono::milliseconds timeout) {
  if (!url.tls) {
    Transport<PlainStream> t;
    return exchange(t.io, t.stream, url, method, target, body, timeout);
  }
  auto context = tlsContext(url);
  if (!context) return {nullptr, {context.error().message, false}};
  Transport<TlsStream> t(std::move(context).value());
  return exchange(t.io, t.stream, url, method, target, body, timeout);
}

namespace {

template <typename Stream>
struct WebSocketConnection {
  static constexpr bool kTls = std::is_same_v<Stream, TlsStream>;
  WebSocketConnection() requires(!kTls) : ws(io) {}
  explicit WebSocketConnection(net::ssl::context c) requires kTls : context(std::move(c)),
                                                                    ws(io, *context) {}

  net::io_context io;
  std::optional<net::ssl::context> context;  // TLS only (before ws, which uses it)
  WebSocket<Stream> ws;
  beast::flat_buffer buffer;
  std::chrono::milliseconds timeout{30000};
  // A read started and not yet completed (it goes on at the next wait), and how it ended.
  bool read_pending = false;
  bool read_done = false;
  beast::error_code read_error;
  tcp::socket& socket() { return beast::get_lowest_layer(ws).socket(); }
};

// Connects and upgrades; the refusal's HTTP status and body when the server answers one.
template <typename Stream>
ClientError openWebSocket(WebSocketConnection<Stream>& c, const ServerUrl& url,
                          const std::string& target, std::size_t max_message,
                          std::chrono::milliseconds timeout, int receive_buffer_bytes) {
  if (ClientError e = open(c.io, c.ws.next_layer(), url, timeout, receive_buffer_bytes);
      !e.message.empty()) {
    return e;
  }
  beast::error_code ec;
  c.ws.read_message_max(max_message);
  if (!url.token.empty()) {
    c.ws.set_option(
        websocket::stream_base::decorator([token = url.token](websocket::request_type& r) {
          r.set(http::field::authorization, "Bearer " + token);
        }));
  }
  websocket::response_type response;
  c.timeout = timeout;
  ec = bounded(c.io, c.socket(), timeout, [&](auto handler) {
    c.ws.async_handshake(response, url.host + ":" + url.port, target,
                         [handler](beast::error_code e) { handler(e, 0); });
  });
  if (ec) {
    if (response.result_int() != 0) {  // refused: the server's reason
      HttpReply refusal;
      refusal.status = static_cast<int>(response.result_int());
      refusal.body = response.body();
      return {describeErrorReply(target, refusal), false};
    }
    return {target + ": " + ec.message(), false};
  }
  return {};
}

// Waits at most `wait` for the next message: `received` says whether it came. A read that has
// not completed stays pending (the stream stays usable) and the next call waits on for it.
template <typename Stream>
ClientError waitForMessage(WebSocketConnection<Stream>& c, std::string& bytes,
                           std::chrono::milliseconds wait, bool& received, const char* what) {
  received = false;
  if (!c.read_pending) {
    c.buffer.clear();
    c.read_pending = true;
    c.read_done = false;
    c.ws.async_read(c.buffer, [&c](beast::error_code ec, std::size_t) {
      c.read_error = ec;
      c.read_done = true;
    });
  }
  c.io.restart();
  c.io.run_for(wait);
  if (!c.read_done) return {};
  c.read_pending = false;
  if (c.read_error)
    return {std::string("waiting for ") + what + ": " + c.read_error.message(), true};
  bytes = beast::buffers_to_string(c.buffer.data());
  received = true;
  return {};
}

// The next message within the stream's timeout; after a timeout the stream is unusable.
template <typename Stream>
ClientError readMessage(WebSocketConnection<Stream>& c, std::string& bytes, const char* what) {
  bool received = false;
  if (ClientError e = waitForMessage(c, bytes, c.timeout, received, what); !e.message.empty()) {
    return e;
  }
  if (received) return {};
  beast::error_code ignored;
  c.socket().cancel(ignored);
  c.io.restart();
  c.io.run();  // the cancelled read's handler
  c.read_pending = false;
  return {std::string("waiting for ") + what + ": " +
              beast::error_code(beast::error::timeout).message(),
          true};
}

template <typename Stream>
ClientError writeMessage(WebSocketConnection<Stream>& c, const std::string& bytes, bool binary,
                         const char* what) {
  c.ws.binary(binary);
  const beast::error_code ec = bounded(c.io, c.socket(), c.timeout, [&](auto handler) {
    c.ws.async_write(net::buffer(bytes), handler);
  });
  if (ec) return {std::string(what) + ": " + ec.message(), true};
  return {};
}

template <typename Stream>
void closeWebSocket(WebSocketConnection<Stream>& c) {
  if (!c.ws.is_open()) return;
  (void)bounded(c.io, c.socket(), c.timeout, [&](auto handler) {
    c.ws.async_close(websocket::close_code::normal,
                     [handler](beast::error_code e) { handler(e, 0); });
  });
}

// A WebSocket over TCP or TLS, whichever the URL asks for.
struct AnyWebSocket {
  std::variant<std::unique_ptr<WebSocketConnection<PlainStream>>,
               std::unique_ptr<WebSocketConnection<TlsStream>>>
      connection;

  static ClientResult<AnyWebSocket> open(const ServerUrl& url, const std::string& target,
                                         std::size_t max_message, std::chrono::milliseconds timeout,
                                         int receive_buffer_bytes) {
    ClientResult<AnyWebSocket> out;
    auto ws = std::make_unique<AnyWebSocket>();
    if (url.tls) {
      auto context = tlsContext(url);
      if (!context) {
        out.error = {context.error().message, false};
        return out;
      }
      auto c = std::make_unique<WebSocketConnection<TlsStream>>(std::move(context).value());
      out.error = openWebSocket(*c, url, target, max_message, timeout, receive_buffer_bytes);
      ws->connection = std::move(c);
    } else {
      auto c = std::make_unique<WebSocketConnection<PlainStream>>();
      out.error = openWebSocket(*c, url, target, max_message, timeout, receive_buffer_bytes);
      ws->connection = std::move(c);
    }
    if (out.error.message.empty()) out.value = std::move(ws);
    return out;
  }
  template <typename F>
  auto visit(F&& f) {
    return std::visit([&](auto& c) { return f(*c); }, connection);
  }
};

}  // namespace

struct IngestStream::Impl : AnyWebSocket {};
struct ViewerStream::Impl : AnyWebSocket {};

IngestStream::IngestStream(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
IngestStream::~IngestStream() {
  close();
}
IngestStream::IngestStream(IngestStream&&) noexcept = default;
IngestStream& IngestStream::operator=(IngestStream&&) noexcept = default;

ClientResult<IngestStream> IngestStream::open(const ServerUrl& url, const std::string& session,
                                              std::chrono::milliseconds timeout) {
  ClientResult<IngestStream> out;
  auto ws = AnyWebSocket::open(url, "/ws/ingest?session=" + session, 1u << 20, timeout, 0);
  out.error = ws.error;
  if (!ws.ok()) return out;
  auto impl = std::make_unique<Impl>();
  impl->connection = std::move(ws.value->connection);
  out.value = std::unique_ptr<IngestStream>(new IngestStream(std::move(impl)));
  return out;
}

ClientError IngestStream::send(const std::string& batch_bytes) {
  return impl_->visit(
      [&](auto& c) { return writeMessage(c, batch_bytes, true, "sending a batch"); });
}

ClientError IngestStream::receive(std::string& ack_bytes) {
  return impl_->visit([&](auto& c) { return readMessage(c, ack_bytes, "an acknowledgement"); });
}

void IngestStream::close() {
  if (impl_) impl_->visit([](auto& c) { closeWebSocket(c); });
}

ViewerStream::ViewerStream(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ViewerStream::~ViewerStream() {
  close();
}
ViewerStream::ViewerStream(ViewerStream&&) noexcept = default;
ViewerStream& ViewerStream::operator=(ViewerStream&&) noexcept = default;

ClientResult<ViewerStream> ViewerStream::open(const ServerUrl& url, const std::string& session,
                                              const std::string& query,
                                              std::chrono::milliseconds timeout,
                                              int receive_buffer_bytes) {
  ClientResult<ViewerStream> out;
  auto ws = AnyWebSocket::open(url, "/ws?session=" + session + query, 64u << 20, timeout,
                               receive_buffer_bytes);
  out.error = ws.error;
  if (!ws.ok()) return out;
  auto impl = std::make_unique<Impl>();
  impl->connection = std::move(ws.value->connection);
  out.value = std::unique_ptr<ViewerStream>(new ViewerStream(std::move(impl)));
  return out;
}

ClientError ViewerStream::receive(std::string& frame_bytes) {
  return impl_->visit([&](auto& c) { return readMessage(c, frame_bytes, "a frame"); });
}

ClientError ViewerStream::receiveFor(std::string& frame_bytes, std::chrono::milliseconds wait,
                                     bool& received) {
  return impl_->visit(
      [&](auto& c) { return waitForMessage(c, frame_bytes, wait, received, "a frame"); });
}

ClientError ViewerStream::sendText(const std::string& json) {
  return impl_->visit(
      [&](auto& c) { return writeMessage(c, json, false, "sending to the viewer stream"); });
}

void ViewerStream::close() {
  if (impl_) impl_->visit([](auto& c) { closeWebSocket(c); });
}

}  // namespace dextwin::cli
