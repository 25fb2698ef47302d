#include "dextwin/server/server.h"

#include "assets.h"
#include "data_directory.h"
#include "demo.h"
#include "grpc_service.h"
#include "http_server.h"
#include "material_settings.h"
#include "metrics.h"
#include "render_service.h"
#include "session_registry.h"
#include "tls_files.h"

#include "dextwin/render/environment_source.h"

#include <spdlog/spdlog.h>

#include <fstream>
#include <span>

namespace dextwin::server {
namespace {

std::string environmentNames(std::span<const std::filesystem::path> directories) {
  std::string names;
  for (const render::EnvironmentSource& e : render::installedEnvironments(directories))
    names += (names.empty() ? "" : ", ") + e.name;
  return names;
}

// --environment resolved in --environment-dir's directories and the default ones: a name must be
// installed, a file must exist and be readable. Errors name the option.
sim::Result<EnvironmentOptions> checkEnvironment(const ServerOptions& options) {
  EnvironmentOptions out;
  out.directories = options.environment_dirs;
  for (const std::filesystem::path& d : render::defaultEnvironmentDirectories())
    out.directories.push_back(d);
  if (options.environment.empty()) {
    out.value = render::defaultEnvironment(out.directories).name;
    return out;
  }
  auto source = render::resolveEnvironment(options.environment, out.directories);
  if (!source) return sim::Error{"--environment: " + source.error().message};
  if (!source->procedural() && !std::ifstream(source->file, std::ios::binary).good()) {
    return sim::Error{"--environment " + options.environment + ": " + source->file.string() +
                      " cannot be read"};
  }
  out.value = source->name;
  return out;
}

}  // namespace

struct Server::Impl {
  ServerOptions options;
  std::shared_ptr<spdlog::logger> logger;
  AccessTokens tokens;  // open without --token-file
  Metrics metrics;
  std::unique_ptr<RenderService> render;
  std::unique_ptr<SessionRegistry> registry;
  std::unique_ptr<HttpServer> http;
  std::unique_ptr<GrpcServer> grpc;
  std::unique_ptr<Demo> demo;

  ~Impl() {
    // gRPC stops first: no new calls, the running ones cancelled after a bounded grace (frame
    // streams never end by themselves), every call done. Then the I/O threads (what they have
    // queued stays, unrun); then the demo's feed, the sessions' notifications, and the renderer,
    // whose viewers let go of the sessions (their writers finish and join); the connections go
    // last, with the I/O context.
    grpc.reset();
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
  auto tls = loadTlsFiles(options.tls_cert, options.tls_key);
  if (!tls) return tls.error();
  const bool local = options.http_address == "127.0.0.1" || options.http_address == "localhost" ||
                     options.http_address == "::1";
  if (!options.token_file.empty()) {
    auto tokens = AccessTokens::load(options.token_file.string());
    if (!tokens) return tokens.error();
    impl->tokens = std::move(tokens).value();
  }
  if (!local && options.token_file.empty()) {
    impl->logger->warn(
        "--http {}: reachable from other machines and no --token-file: anyone who can reach it "
        "may feed, delete and watch sessions",
        options.http_address);
  } else if (!local && !tls->enabled()) {
    impl->logger->warn(
        "--http {}: reachable from other machines without --tls-cert: tokens and frames travel "
        "in the clear",
        options.http_address);
  }
  auto environment = checkEnvironment(options);
  if (!environment) return environment.error();
  impl->logger->info("environment of new sessions: {}; installed: {}", environment->value,
                     environmentNames(environment->directories));
  RenderOptions render_options;
  render_options.device = options.device;
  render_options.shaders = options.shaders;
  impl->render = std::make_unique<RenderService>(render_options, impl->metrics, impl->logger);
  RenderService* render = impl->render.get();
  RegistryOptions registry_options;
  registry_options.max_sessions = options.max_sessions;
  registry_options.threads = options.session_threads;
  registry_options.lod_errors_mm = options.lod_errors_mm;
  registry_options.host.metrics = &impl->metrics;
  registry_options.host.logger = impl->logger;
  registry_options.host.queue_batches = options.session_queue;
  registry_options.host.environment = std::move(environment).value();
  auto sync = parseSyncPolicy(options.sync);
  if (!sync) return sync.error();
  registry_options.sync = *sync;
  impl->registry = std::make_unique<SessionRegistry>(
      registry_options, [render](const std::shared_ptr<SessionHost>&) { render->wake(); },
      [render](const std::shared_ptr<SessionHost>& host) { render->forget(host); });
  SessionRegistry* registry = impl->registry.get();
  if (!options.data_dir.empty()) {
    auto data = DataDirectory::open(options.data_dir);
    if (!data) return data.error();
    const std::size_t n = registry->recover(std::move(data).value());
    impl->logger->info("--data {}: {} sessions to recover; journals synced per --sync {}",
                       options.data_dir.string(), n, describe(*sync));
  } else {
    impl->logger->info(
        "no --data: sessions are not journaled (what they accepted lives in memory)");
  }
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
  http_options.tls = *tls;
  auto http = HttpServer::create(
      http_options, HttpServices{*impl->registry, *impl->render, impl->metrics, impl->logger,
                                 [registry] { return !registry->recovering(); }, &impl->tokens});
  if (!http) return http.error();
  impl->http = std::move(http).value();
  impl->http->start();
  if (options.grpc) {
    GrpcOptions grpc_options;
    grpc_options.address = options.grpc_address;
    grpc_options.port = options.grpc_port;
    grpc_options.max_viewers = options.max_viewers;
    grpc_options.snapshot_timeout = http_options.snapshot_timeout;
    grpc_options.tls = *tls;
    auto grpc = GrpcServer::start(
        grpc_options,
        GrpcServices{*impl->registry, *impl->render, impl->metrics, impl->logger, &impl->tokens});
    if (!grpc) return grpc.error();
    impl->grpc = std::move(grpc).value();
  }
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

std::uint16_t Server::grpcPort() const {
  return impl_->grpc ? impl_->grpc->port() : 0;
}

std::string Server::url() const {
  const bool tls = !impl_->options.tls_cert.empty();
  return (tls ? "https://" : "http://") + impl_->options.http_address + ":" +
         std::to_string(httpPort()) + "/";
}

}  // namespace dextwin::server
