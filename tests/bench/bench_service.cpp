// Service benchmarks: a real dextwin-server (started here on 127.0.0.1, ports it picks) measured
// from outside, as producers and viewers see it. Prints one table per question:
//
//  1. Ingest: trajectory samples per second into one session, over /ws/ingest and gRPC Ingest,
//     for batches of 1, 100 and 10 000 samples: "air" samples (the tool above the stock: the
//     service's own cost — parsing, validation, planning, acknowledging) and the pocket cut at
//     h = 0.25 mm (cutting and re-meshing too). The cut runs report the removed volume against
//     DESIGN.md's exact 48 655.23 mm³ when the whole pocket went in.
//  2. Sample-to-frame latency: the pocket streamed at machine speed (2 kHz, batches of 20 =
//     10 ms) while 1 or 10 viewers watch at 1280×720: the latency each frame header reports (a
//     batch's arrival to its frame encoded), median and p99, and each viewer's frames per second.
//  3. Frames per second per viewer with 1, 10 and 50 viewers of a session being cut, and the
//     server's resident memory before and after.
//
//   build/release/tests/bench/bench_service [--quick]
// Timings are this machine's (llvmpipe when there is no GPU); compare runs on one machine only.
#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/scene/sample_load.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/v1/twin.grpc.pb.h"
#include "exact_solid.h"
#include "frame_header.h"
#include "scene_json.h"
#include "server_client.h"
#include "server_process.h"

#include <grpcpp/grpcpp.h>
#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace dextwin {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace pb = dextwin::v1;

std::string pocketJson(double h) {
  return test::standardSceneJson("pocket", h);
}

std::vector<sim::SampleBatch> record(const std::string& scene_json, std::size_t batch_samples,
                                     double lift_mm) {
  auto scene = sim::loadSceneJson(scene_json);
  if (!scene) {
    std::fprintf(stderr, "%s\n", scene.error().message.c_str());
    std::exit(1);
  }
  sim::RecordOptions options;
  options.batch_samples = batch_samples;
  options.producer_id = "bench";
  auto batches = sim::recordScene(*scene, options);
  if (!batches) {
    std::fprintf(stderr, "%s\n", batches.error().message.c_str());
    std::exit(1);
  }
  for (auto& b : *batches) {
    for (auto& s : b.trajectory) s.position_mm.z += lift_mm;
  }
  return std::move(batches).value();
}

struct Server {
  std::unique_ptr<test::ServerProcess> process;
  cli::ServerUrl url;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<pb::Twin::Stub> stub;

  Server() {
    process = std::make_unique<test::ServerProcess>(
        DEXTWIN_SERVER,
        std::vector<std::string>{"--no-demo", "--http", "127.0.0.1:0", "--grpc", "127.0.0.1:0",
                                 "--max-viewers", "256", "--log-level", "warn"},
        "/tmp/bench_service_server.log", true);
    url.host = "127.0.0.1";
    url.port = std::to_string(process->httpPort());
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(64 << 20);
    channel = grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(process->grpcPort()),
                                        grpc::InsecureChannelCredentials(), args);
    stub = pb::Twin::NewStub(channel);
  }
  void create(const std::string& id, const std::string& scene_json) {
    auto r = cli::httpRequest(url, "POST", "/api/v1/sessions",
                              "{\"id\":\"" + id + "\",\"scene\":" + scene_json + "}", 120s);
    if (!r.ok() || r.value->status != 201) {
      std::fprintf(stderr, "create %s failed\n", id.c_str());
      std::exit(1);
    }
    // A snapshot waits for the session's first surface (the stock meshed): timings start after.
    (void)cli::httpRequest(
        url, "GET", "/api/v1/sessions/" + id + "/snapshot?width=16&height=16&format=jpg", "", 120s);
  }
  void remove(const std::string& id) {
    (void)cli::httpRequest(url, "DELETE", "/api/v1/sessions/" + id, "", 60s);
  }
  double removedMm3(const std::string& id) {
    auto r = cli::httpRequest(url, "GET", "/api/v1/sessions/" + id + "/figures", "", 300s);
    if (!r.ok()) return -1;
    return boost::json::parse(r.value->body).at("removed_volume_mm3").to_number<double>();
  }
};

// Streams `batches` over /ws/ingest with `window` in flight; seconds until the last ack.
double ingestWs(Server& server, const std::string& session,
                const std::vector<sim::SampleBatch>& batches, std::size_t window = 32) {
  auto stream = cli::IngestStream::open(server.url, session, 120s);
  if (!stream.ok()) {
    std::fprintf(stderr, "%s\n", stream.error.message.c_str());
    std::exit(1);
  }
  std::vector<std::string> wire;
  wire.reserve(batches.size());
  for (const auto& b : batches) wire.push_back(sim::serializeSampleBatch(b));
  const Clock::time_point t0 = Clock::now();
  std::size_t sent = 0, acked = 0;
  while (acked < wire.size()) {
    if (sent < wire.size() && sent - acked < window) {
      (void)stream.value->send(wire[sent++]);
      continue;
    }
    std::string ack;
    if (!stream.value->receive(ack).message.empty()) break;
    auto a = sim::parseBatchAck(ack);
    if (!a || !a->outcome.accepted) {
      std::fprintf(stderr, "refused: %s\n", a ? a->outcome.reason.c_str() : "unreadable");
      std::exit(1);
    }
    ++acked;
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  stream.value->close();
  return s;
}

double ingestGrpc(Server& server, const std::string& session,
                  const std::vector<sim::SampleBatch>& batches) {
  std::vector<pb::IngestRequest> wire(batches.size());
  for (std::size_t i = 0; i < batches.size(); ++i) {
    wire[i].set_session_id(session);
    wire[i].mutable_batch()->ParseFromString(sim::serializeSampleBatch(batches[i]));
  }
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 600s);
  const Clock::time_point t0 = Clock::now();
  auto stream = server.stub->Ingest(&context);
  std::thread writer([&] {
    for (const auto& r : wire) {
      if (!stream->Write(r)) break;
    }
    stream->WritesDone();
  });
  pb::BatchAck ack;
  std::size_t acked = 0;
  while (stream->Read(&ack)) {
    if (!ack.accepted()) {
      std::fprintf(stderr, "refused: %s\n", ack.reason().c_str());
      std::exit(1);
    }
    ++acked;
  }
  writer.join();
  (void)stream->Finish();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void ingestTable(bool quick) {
  std::printf("\n1. Ingest into one session (samples/s; batches acknowledged in order)\n");
  std::printf("%-6s %-6s %10s %9s %12s %11s %14s\n", "via", "kind", "batch", "batches", "seconds",
              "samples/s", "removed_err");
  Server server;
  int n = 0;
  for (const char* via : {"ws", "grpc"}) {
    for (const std::size_t batch : {std::size_t{1}, std::size_t{100}, std::size_t{10000}}) {
      for (const bool cut : {false, true}) {
        const std::string scene = pocketJson(0.25);
        std::vector<sim::SampleBatch> batches = record(scene, batch, cut ? 0.0 : 20.0);
        // Batches of one sample: a bounded prefix (the per-batch cost is the point).
        const std::size_t limit = batch == 1 ? (quick ? 2000 : 10000) : batches.size();
        if (batches.size() > limit) batches.resize(limit);
        const std::string id = "ingest" + std::to_string(n++);
        server.create(id, scene);
        const double s = std::string(via) == "ws" ? ingestWs(server, id, batches)
                                                  : ingestGrpc(server, id, batches);
        std::size_t samples = 0;
        for (const auto& b : batches) samples += b.trajectory.size();
        std::string err = "-";
        if (cut && batches.size() == record(scene, batch, 0.0).size()) {
          const double removed = server.removedMm3(id);
          char text[32];
          std::snprintf(text, sizeof text, "%.2e",
                        std::abs(removed - sim::kPocketRemovedMm3) / sim::kPocketRemovedMm3);
          err = text;
        }
        std::printf("%-6s %-6s %10zu %9zu %12.3f %11.0f %14s\n", via, cut ? "cut" : "air", batch,
                    batches.size(), s, static_cast<double>(samples) / s, err.c_str());
        server.remove(id);
      }
    }
  }
}

struct ViewerStats {
  std::vector<double> latency_ms, render_ms, encode_ms;
  std::size_t frames = 0;
  double seconds = 0;
};

// `viewers` viewers of `session` (1280×720 metal) for the time `feed` runs; their frames.
std::vector<ViewerStats> watch(Server& server, const std::string& session, int viewers,
                               bool shared_camera, const std::function<void()>& feed) {
  std::vector<ViewerStats> stats(static_cast<std::size_t>(viewers));
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  std::atomic<int> connected{0};
  for (int i = 0; i < viewers; ++i) {
    threads.emplace_back([&, i] {
      // Each its own camera angle: no shared renders between them.
      auto v = cli::ViewerStream::open(
          server.url, session,
          "&width=1280&height=720&azimuth_rad=" + std::to_string(shared_camera ? 0.0 : 0.01 * i),
          5s);  // each read waits 5 s at most: the loop sees `stop`
      ++connected;
      if (!v.ok()) return;
      ViewerStats& s = stats[static_cast<std::size_t>(i)];
      const Clock::time_point t0 = Clock::now();
      while (!stop) {
        std::string bytes;
        if (!v.value->receive(bytes).message.empty()) break;
        auto h = server::readFrameHeader(
            std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
        if (!h) break;
        ++s.frames;
        if (h->latency_us > 0) s.latency_ms.push_back(1e-3 * static_cast<double>(h->latency_us));
        s.render_ms.push_back(1e-3 * h->render_us);
        s.encode_ms.push_back(1e-3 * h->encode_us);
      }
      s.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      v.value->close();
    });
  }
  while (connected < viewers) std::this_thread::sleep_for(10ms);
  std::this_thread::sleep_for(500ms);
  feed();
  stop = true;
  for (auto& t : threads) t.join();
  return stats;
}

// The pocket at machine speed over /ws/ingest for `seconds`.
void feedAtMachineSpeed(Server& server, const std::string& session, double seconds) {
  const std::vector<sim::SampleBatch> batches = record(pocketJson(0.25), 20, 0.0);
  auto stream = cli::IngestStream::open(server.url, session, 60s);
  if (!stream.ok()) std::exit(1);
  const Clock::time_point t0 = Clock::now();
  const std::int64_t first = batches.front().trajectory.front().time_ns;
  std::string ack;
  for (const auto& b : batches) {  // each ack comes within a millisecond or two: read it at once
    const auto due = t0 + std::chrono::nanoseconds(b.trajectory.back().time_ns - first);
    if (due - t0 > std::chrono::duration<double>(seconds)) break;
    std::this_thread::sleep_until(due);
    if (!stream.value->send(sim::serializeSampleBatch(b)).message.empty()) break;
    if (!stream.value->receive(ack).message.empty()) break;
  }
  stream.value->close();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

void latencyAndFpsTables(bool quick) {
  const double seconds = quick ? 4 : 10;
  std::printf(
      "\n2./3. Viewers of the pocket being cut at machine speed (2 kHz, 10 ms batches), "
      "1280x720 metal, %g s each\n",
      seconds);
  std::printf("%8s %9s %10s %12s %12s %14s %14s %12s %12s %10s %10s\n", "viewers", "camera",
              "frames", "lat_med_ms", "lat_p99_ms", "fps_min", "fps_mean", "rss_MiB_0", "rss_MiB_1",
              "render_ms", "encode_ms");
  Server server;
  int n = 0;
  struct Case {
    int viewers;
    bool shared;
  };
  for (const Case c : {Case{1, true}, Case{10, true}, Case{10, false}, Case{50, false}}) {
    const int viewers = c.viewers;
    const std::string id = "watch" + std::to_string(n++);
    server.create(id, pocketJson(0.25));
    const long rss0 = server.process->rssKiB();
    const auto stats =
        watch(server, id, viewers, c.shared, [&] { feedAtMachineSpeed(server, id, seconds); });
    const long rss1 = server.process->rssKiB();
    std::vector<double> latency, render, encode;
    std::size_t frames = 0;
    double fps_min = 1e30, fps_sum = 0;
    for (const auto& s : stats) {
      latency.insert(latency.end(), s.latency_ms.begin(), s.latency_ms.end());
      render.insert(render.end(), s.render_ms.begin(), s.render_ms.end());
      encode.insert(encode.end(), s.encode_ms.begin(), s.encode_ms.end());
      frames += s.frames;
      const double fps = s.seconds > 0 ? static_cast<double>(s.frames) / s.seconds : 0;
      fps_min = std::min(fps_min, fps);
      fps_sum += fps;
    }
    std::printf("%8d %9s %10zu %12.1f %12.1f %14.2f %14.2f %12.1f %12.1f %10.1f %10.1f\n", viewers,
                c.shared ? "one" : "each own", frames, percentile(latency, 0.5),
                percentile(latency, 0.99), fps_min, fps_sum / viewers,
                static_cast<double>(rss0) / 1024.0, static_cast<double>(rss1) / 1024.0,
                percentile(render, 0.5), percentile(encode, 0.5));
    server.remove(id);
  }
}

}  // namespace
}  // namespace dextwin

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  dextwin::ingestTable(quick);
  dextwin::latencyAndFpsTables(quick);
  return 0;
}
