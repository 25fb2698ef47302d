#include "server_client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <cctype>

namespace dextwin::cli {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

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
  io.run_for(timeout);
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
  return {};
}

}  // namespace

sim::Result<ServerUrl> parseServerUrl(const std::string& url) {
  const std::string scheme = "http://";
  if (!url.starts_with(scheme)) {
    return sim::Error{"--server " + url + ": expected http://HOST:PORT"};
  }
  std::string rest = url.substr(scheme.size());
  if (const std::size_t slash = rest.find('/'); slash != std::string::npos) {
    if (rest.substr(slash) != "/") {
      return sim::Error{"--server " + url + ": expected http://HOST:PORT with no path"};
    }
    rest.resize(slash);
  }
  const std::size_t colon = rest.rfind(':');
  ServerUrl out;
  out.host = colon == std::string::npos ? rest : rest.substr(0, colon);
  out.port = colon == std::string::npos ? "8080" : rest.substr(colon + 1);
  if (out.host.empty() || out.port.empty() ||
      out.port.find_first_not_of("0123456789") != std::string::npos) {
    return sim::Error{"--server " + url + ": expected http://HOST:PORT"};
  }
  return out;
}

ClientResult<HttpReply> httpRequest(const ServerUrl& url, const std::string& method,
                                    const std::string& target, const std::string& body,
                                    std::chrono::milliseconds timeout) {
  net::io_context io;
  beast::tcp_stream stream(io);
  ClientResult<HttpReply> out;
  if (ClientError e = connectTo(io, stream, url, timeout); !e.message.empty()) {
    out.error = e;
    return out;
  }
  http::request<http::string_body> request(http::string_to_verb(method), target, 11);
  request.set(http::field::host, url.host);
  request.set(http::field::user_agent, "dextwin-cli");
  if (!url.token.empty()) request.set(http::field::authorization, "Bearer " + url.token);
  if (!body.empty()) {
    request.set(http::field::content_type, "application/json");
    request.body() = body;
  }
  request.prepare_payload();
  beast::error_code ec = bounded(io, stream.socket(), timeout, [&](auto handler) {
    http::async_write(stream, request, handler);
  });
  // A server may answer before it has read the whole body (413: too large) and close: the
  // write then fails, and the answer is still there to read.
  const beast::error_code write_error = ec;
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(1u << 30);
  ec = bounded(io, stream.socket(), timeout,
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
  stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  return out;
}

struct WebSocketConnection {
  net::io_context io;
  websocket::stream<beast::tcp_stream> ws{io};
  beast::flat_buffer buffer;
  std::chrono::milliseconds timeout{30000};
  tcp::socket& socket() { return beast::get_lowest_layer(ws).socket(); }
};

// Connects and upgrades; the refusal's HTTP status and body when the server answers one.
ClientError openWebSocket(WebSocketConnection& c, const ServerUrl& url, const std::string& target,
                          std::size_t max_message, std::chrono::milliseconds timeout,
                          int receive_buffer_bytes = 0) {
  if (ClientError e =
          connectTo(c.io, beast::get_lowest_layer(c.ws), url, timeout, receive_buffer_bytes);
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
    std::string why = ec.message();
    if (response.result_int() != 0) {
      why = "HTTP " + std::to_string(response.result_int()) + " " + response.body();
    }
    return {target + ": " + why, false};
  }
  return {};
}

ClientError readMessage(WebSocketConnection& c, std::string& bytes, const char* what) {
  c.buffer.clear();
  const beast::error_code ec = bounded(c.io, c.socket(), c.timeout,
                                       [&](auto handler) { c.ws.async_read(c.buffer, handler); });
  if (ec) return {std::string("waiting for ") + what + ": " + ec.message(), true};
  bytes = beast::buffers_to_string(c.buffer.data());
  return {};
}

void closeWebSocket(WebSocketConnection& c) {
  if (!c.ws.is_open()) return;
  (void)bounded(c.io, c.socket(), c.timeout, [&](auto handler) {
    c.ws.async_close(websocket::close_code::normal,
                     [handler](beast::error_code e) { handler(e, 0); });
  });
}

struct IngestStream::Impl : WebSocketConnection {};
struct ViewerStream::Impl : WebSocketConnection {};

IngestStream::IngestStream(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
IngestStream::~IngestStream() {
  close();
}
IngestStream::IngestStream(IngestStream&&) noexcept = default;
IngestStream& IngestStream::operator=(IngestStream&&) noexcept = default;

ClientResult<IngestStream> IngestStream::open(const ServerUrl& url, const std::string& session,
                                              std::chrono::milliseconds timeout) {
  auto impl = std::make_unique<Impl>();
  ClientResult<IngestStream> out;
  out.error = openWebSocket(*impl, url, "/ws/ingest?session=" + session, 1u << 20, timeout);
  if (!out.error.message.empty()) return out;
  impl->ws.binary(true);
  out.value = std::unique_ptr<IngestStream>(new IngestStream(std::move(impl)));
  return out;
}

ClientError IngestStream::send(const std::string& batch_bytes) {
  const beast::error_code ec =
      bounded(impl_->io, impl_->socket(), impl_->timeout,
              [&](auto handler) { impl_->ws.async_write(net::buffer(batch_bytes), handler); });
  if (ec) return {"sending a batch: " + ec.message(), true};
  return {};
}

ClientError IngestStream::receive(std::string& ack_bytes) {
  return readMessage(*impl_, ack_bytes, "an acknowledgement");
}

void IngestStream::close() {
  if (impl_) closeWebSocket(*impl_);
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
  auto impl = std::make_unique<Impl>();
  ClientResult<ViewerStream> out;
  out.error = openWebSocket(*impl, url, "/ws?session=" + session + query, 64u << 20, timeout,
                            receive_buffer_bytes);
  if (!out.error.message.empty()) return out;
  out.value = std::unique_ptr<ViewerStream>(new ViewerStream(std::move(impl)));
  return out;
}

ClientError ViewerStream::receive(std::string& frame_bytes) {
  return readMessage(*impl_, frame_bytes, "a frame");
}

ClientError ViewerStream::sendText(const std::string& json) {
  impl_->ws.text(true);
  const beast::error_code ec =
      bounded(impl_->io, impl_->socket(), impl_->timeout,
              [&](auto handler) { impl_->ws.async_write(net::buffer(json), handler); });
  if (ec) return {"sending to the viewer stream: " + ec.message(), true};
  return {};
}

void ViewerStream::close() {
  if (impl_) closeWebSocket(*impl_);
}

}  // namespace dextwin::cli
