#include "dextwin/server/server.h"

#include "assets.h"
#include "demo.h"
#include "http_server.h"
#include "metrics.h"
#include "render_service.h"
#include "session_registry.h"

#include <spdlog/spdlog.h>

namespace dextwin::server {

struct Server::Impl {
  ServerOptions options;
  std::shared_ptr<spdlog::logger> logger;
  Metrics metrics;
  std::unique_ptr<RenderService> render;
  std::unique_ptr<SessionRegistry> registry;
  std::unique_ptr<HttpServer> http;
  std::unique_ptr<Demo> demo;

  ~Impl() {
    // The I/O threads stop first (what they have queued stays, unrun); then the demo's feed, the
    // sessions' notifications, and the renderer, whose viewers let go of the sessions (their
    // writers finish and join); the connections go last, with the I/O context.
    if (http) http->stop();
    demo.reset();
    if (registry) registry->clear();
    registry.reset();
    render.reset();
    http.reset();
  }
};

sim::Result<std::unique_ptr<Server>> Server::start(const ServerOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->logger = options.logger ? options.logger : spdlog::default_logger();
  RenderOptions render_options;
  render_options.device = options.device;
  render_options.shaders = options.shaders;
  impl->render = std::make_unique<RenderService>(render_options, impl->metrics, impl->logger);
  RenderService* render = impl->render.get();
  RegistryOptions registry_options;
  registry_options.max_sessions = options.max_sessions;
  registry_options.threads = options.session_threads;
  registry_options.host.metrics = &impl->metrics;
  impl->registry = std::make_unique<SessionRegistry>(
      registry_options, [render](const std::shared_ptr<SessionHost>&) { render->wake(); },
      [render](const std::shared_ptr<SessionHost>& host) { render->forget(host); });
  SessionRegistry* registry = impl->registry.get();
  impl->metrics.sessions = [registry] {
    std::vector<Metrics::SessionGauge> out;
    for (const auto& host : registry->list()) {
      out.push_back({host->id(), host->state()->version, host->queued()});
    }
    return out;
  };
  HttpOptions http_options;
  http_options.address = options.http_address;
  http_options.port = options.http_port;
  http_options.threads = options.http_threads;
  http_options.max_viewers = options.max_viewers;
  auto http = HttpServer::create(
      http_options, HttpServices{*impl->registry, *impl->render, impl->metrics, impl->logger,
                                 std::string(indexHtml()), [] { return true; }});
  if (!http) return http.error();
  impl->http = std::move(http).value();
  impl->http->start();
  if (options.demo) {
    auto demo = Demo::start(*impl->registry, impl->logger);
    if (!demo) return demo.error();
    impl->demo = std::move(demo).value();
  }
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Server::~Server() = default;

std::uint16_t Server::httpPort() const {
  return impl_->http->port();
}

std::string Server::url() const {
  return "http://" + impl_->options.http_address + ":" + std::to_string(httpPort()) + "/";
}

}  // namespace dextwin::server
