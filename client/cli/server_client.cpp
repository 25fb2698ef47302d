#include "server_client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <sys/socket.h>
#include <sys/time.h>

#include <cctype>

namespace dextwin::cli {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

// Every later blocking read or write on the socket fails after `timeout` instead of hanging.
void boundSocket(tcp::socket& socket, std::chrono::milliseconds timeout) {
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(timeout.count() / 1000);
  tv.tv_usec = static_cast<suseconds_t>((timeout.count() % 1000) * 1000);
  setsockopt(socket.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(socket.native_handle(), SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

ClientError connectTo(net::io_context& io, beast::tcp_stream& stream, const ServerUrl& url,
                      std::chrono::milliseconds timeout) {
  beast::error_code ec;
  tcp::resolver resolver(io);
  const auto endpoints = resolver.resolve(url.host, url.port, ec);
  if (ec) return {"cannot resolve " + url.host + ": " + ec.message(), true};
  stream.expires_after(timeout);
  stream.connect(endpoints, ec);
  if (ec) {
    return {"cannot reach dextwin-server at " + url.host + ":" + url.port + ": " + ec.message(),
            true};
  }
  stream.expires_never();
  boundSocket(stream.socket(), timeout);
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
  beast::error_code ec;
  http::write(stream, request, ec);
  // A server may answer before it has read the whole body (413: too large) and close: the
  // write then fails, and the answer is still there to read.
  const beast::error_code write_error = ec;
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(1u << 30);
  http::read(stream, buffer, parser, ec);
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
};

// Connects and upgrades; the refusal's HTTP status and body when the server answers one.
ClientError openWebSocket(WebSocketConnection& c, const ServerUrl& url, const std::string& target,
                          std::size_t max_message, std::chrono::milliseconds timeout) {
  if (ClientError e = connectTo(c.io, beast::get_lowest_layer(c.ws), url, timeout);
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
  c.ws.handshake(response, url.host + ":" + url.port, target, ec);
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
  beast::error_code ec;
  c.buffer.clear();
  c.ws.read(c.buffer, ec);
  if (ec) return {std::string("waiting for ") + what + ": " + ec.message(), true};
  bytes = beast::buffers_to_string(c.buffer.data());
  return {};
}

void closeWebSocket(WebSocketConnection& c) {
  if (!c.ws.is_open()) return;
  beast::error_code ec;
  c.ws.close(websocket::close_code::normal, ec);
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
  beast::error_code ec;
  impl_->ws.write(net::buffer(batch_bytes), ec);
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
                                              std::chrono::milliseconds timeout) {
  auto impl = std::make_unique<Impl>();
  ClientResult<ViewerStream> out;
  out.error = openWebSocket(*impl, url, "/ws?session=" + session + query, 64u << 20, timeout);
  if (!out.error.message.empty()) return out;
  out.value = std::unique_ptr<ViewerStream>(new ViewerStream(std::move(impl)));
  return out;
}

ClientError ViewerStream::receive(std::string& frame_bytes) {
  return readMessage(*impl_, frame_bytes, "a frame");
}

ClientError ViewerStream::sendText(const std::string& json) {
  beast::error_code ec;
  impl_->ws.text(true);
  impl_->ws.write(net::buffer(json), ec);
  if (ec) return {"sending to the viewer stream: " + ec.message(), true};
  return {};
}

void ViewerStream::close() {
  if (impl_) closeWebSocket(*impl_);
}

}  // namespace dextwin::cli
