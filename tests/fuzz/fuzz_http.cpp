// libFuzzer target: the whole HTTP side of a running dextwin-server — Beast's parser, the router,
// every REST handler and both WebSocket upgrades and their message handlers — fed one fuzzed
// connection per input. The server (in this process, on 127.0.0.1 at a port it picks, with a
// journal directory and a session "s" of a small block) must answer or close every connection
// and never crash or hang; after each input /healthz must still answer.
#include "dextwin/server/server.h"
#include "server_client.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

namespace {

using namespace std::chrono_literals;

constexpr const char* kSession = R"({"id": "s", "scene": {"name": "block",
  "stock": {"box": {"minMm": {"x": 0, "y": 0, "z": 0}, "maxMm": {"x": 20, "y": 20, "z": 10}}},
  "tools": [{"id": 1, "flatEndMill": {"radiusMm": 2, "lengthMm": 30}}],
  "settings": {"resolutionMm": 1}}})";

struct World {
  std::unique_ptr<dextwin::server::Server> server;
  dextwin::cli::ServerUrl url;
};

World& world() {
  // Made once and never destroyed: libFuzzer ends the process with exit().
  static World* w = [] {
    spdlog::set_level(spdlog::level::off);
    auto* made = new World;
    dextwin::server::ServerOptions options;
    options.http_port = 0;
    options.grpc = false;
    options.max_sessions = 8;
    options.data_dir = std::filesystem::temp_directory_path() /
                       ("dextwin-fuzz-http-" + std::to_string(::getpid()));
    std::filesystem::remove_all(options.data_dir);
    auto server = dextwin::server::Server::start(options);
    if (!server) {
      std::fprintf(stderr, "fuzz_http: %s\n", server.error().message.c_str());
      std::abort();
    }
    made->server = std::move(server).value();
    made->url.host = "127.0.0.1";
    made->url.port = std::to_string(made->server->httpPort());
    auto r = dextwin::cli::httpRequest(made->url, "POST", "/api/v1/sessions", kSession, 30s);
    if (!r.ok() || r.value->status != 201) std::abort();
    // A first snapshot: the renderer has loaded its GL driver before any input runs (a process
    // that ends while a thread is still loading it crashes in the driver's static destructors).
    auto png = dextwin::cli::httpRequest(
        made->url, "GET", "/api/v1/sessions/s/snapshot?width=16&height=16", "", 120s);
    if (!png.ok() || png.value->status != 200) std::abort();
    return made;
  }();
  return *w;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  World& w = world();
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(w.server->httpPort());
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) std::abort();
  timeval timeout{0, 200'000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  (void)::send(fd, data, size, MSG_NOSIGNAL);
  ::shutdown(fd, SHUT_WR);  // the request ends here: the server answers and closes, or closes
  // Until the server closes, or 2 s (a viewer's frames would go on for ever).
  char buffer[65536];
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < deadline && ::recv(fd, buffer, sizeof buffer, 0) > 0) {
  }
  ::close(fd);
  // Alive: it answers (a slow answer is not a crash; two minutes without one is a hang).
  auto alive = dextwin::cli::httpRequest(w.url, "GET", "/healthz", "", 120s);
  if (!alive.ok() || alive.value->status != 200) std::abort();
  return 0;
}
