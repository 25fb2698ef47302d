// Durability benchmarks (--data, DESIGN.md "Durability"):
//
//  BM_Ingest/producers/sync/paced: a real dextwin-server on 127.0.0.1 with --data in a temporary
//    directory and --sync batch (1) or none (0); `producers` machines, each streaming the pocket
//    (h = 0.5 mm, recorded at 2 kHz, 100 samples a batch) into its own session over /ws/ingest,
//    paced = 0 with 8 batches in flight as fast as the server acknowledges (throughput; the
//    latency then includes waiting behind the batches in flight), paced = 1 the first 3 s at
//    machine speed (a batch every 50 ms, each acknowledged before the next: the latency a
//    machine sees). Counters: acknowledgement latency (send to ack, ms) p50 and p99, samples/s of
//    all producers together, journal bytes per sample, fdatasyncs per batch (group commit: below
//    1), and the removed volume's largest error against DESIGN.md's exact 48 655.23 mm³
//    (unpaced: every session got the whole pocket).
//  BM_Recovery/h_um: a 10-minute pocket journal (the pocket at 2 kHz with the feed slowed to 84
//    mm/min, 1.2 M samples) recovered by the server's own registry: the time until it is ready,
//    samples/s, how much faster than real time, and the recovered removed volume's error.
//
//   build/release/tests/bench/bench_journal [--benchmark_filter=...]
// Timings are this machine's disk and CPUs; compare runs on one machine only.
#include "data_directory.h"
#include "session_registry.h"

#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/scene/recording_file.h"
#include "dextwin/sim/scene/sample_load.h"
#include "dextwin/sim/scene/scene_load.h"
#include "exact_solid.h"
#include "scene_json.h"
#include "server_client.h"
#include "server_process.h"

#include <benchmark/benchmark.h>
#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace dextwin {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

std::string pocketJson(double h) {
  return test::standardSceneJson("pocket", h);
}

std::vector<sim::SampleBatch> recordPocket(double h, double feed_mm_per_min,
                                           const std::string& producer) {
  auto scene = sim::loadSceneJson(pocketJson(h));
  sim::RecordOptions options;
  options.feed_mm_per_min = feed_mm_per_min;
  options.producer_id = producer;
  auto batches = scene ? sim::recordScene(*scene, options)
                       : sim::Result<std::vector<sim::SampleBatch>>(scene.error());
  if (!batches) {
    std::fprintf(stderr, "%s\n", batches.error().message.c_str());
    std::exit(1);
  }
  return std::move(batches).value();
}

fs::path freshDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("dextwin-bench-journal-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), std::floor(p * static_cast<double>(v.size()))))];
}

double metric(const std::string& exposition, const std::string& name) {
  const std::size_t at = exposition.find("\n" + name + " ");
  return at == std::string::npos ? -1 : std::stod(exposition.substr(at + name.size() + 2));
}

void BM_Ingest(benchmark::State& state) {
  const int producers = static_cast<int>(state.range(0));
  const bool sync = state.range(1) != 0;
  const bool paced = state.range(2) != 0;
  constexpr double kH = 0.5;
  constexpr std::size_t kInFlight = 8;
  const fs::path dir = freshDir("ingest");
  test::ServerProcess server(
      DEXTWIN_SERVER,
      {"--no-demo", "--no-grpc", "--http", "127.0.0.1:0", "--log-level", "warn", "--data",
       (dir / "data").string(), "--sync", sync ? "batch" : "none", "--max-sessions", "64"},
      (dir / "server.log").string());
  cli::ServerUrl url;
  url.host = "127.0.0.1";
  url.port = std::to_string(server.httpPort());
  std::vector<std::vector<sim::SampleBatch>> batches;
  std::vector<double> latencies_ms;
  std::mutex latencies_mutex;
  std::uint64_t samples = 0;
  double error_mm3 = 0;
  for (auto _ : state) {
    batches.clear();
    for (int p = 0; p < producers; ++p) {
      const std::string id = "m" + std::to_string(p);
      auto r = cli::httpRequest(url, "POST", "/api/v1/sessions",
                                "{\"id\":\"" + id + "\",\"scene\":" + pocketJson(kH) + "}", 60s);
      if (!r.ok() || r.value->status != 201) {
        state.SkipWithError("the session was not made");
        return;
      }
      // Wait for the stock's first surface: timings start after.
      (void)cli::httpRequest(url, "GET", "/api/v1/sessions/" + id + "/snapshot?width=16&height=16",
                             "", 60s);
      batches.push_back(recordPocket(kH, 3000, "machine-" + std::to_string(p)));
      if (paced) batches.back().resize(60);  // 3 s
    }
    const auto t0 = Clock::now();
    std::vector<std::thread> threads;
    for (int p = 0; p < producers; ++p) {
      threads.emplace_back([&, p] {
        auto ingest = cli::IngestStream::open(url, "m" + std::to_string(p), 30s);
        if (!ingest.ok()) return;
        std::vector<Clock::time_point> sent;
        std::vector<double> mine;
        std::size_t acked = 0;
        const auto& mine_batches = batches[static_cast<std::size_t>(p)];
        for (std::size_t i = 0; i < mine_batches.size() || acked < sent.size();) {
          // Paced, each batch's ack is read before the next is due (this client waits on one
          // socket at a time).
          if (i < mine_batches.size() && sent.size() - acked < (paced ? 1 : kInFlight)) {
            if (paced) {
              std::this_thread::sleep_until(
                  t0 + std::chrono::nanoseconds(mine_batches[i].trajectory.back().time_ns));
            }
            sent.push_back(Clock::now());
            (void)ingest.value->send(sim::serializeSampleBatch(mine_batches[i++]));
            continue;
          }
          std::string ack;
          if (!ingest.value->receive(ack).message.empty()) return;
          mine.push_back(1e3 * std::chrono::duration<double>(Clock::now() - sent[acked++]).count());
        }
        std::lock_guard lock(latencies_mutex);
        latencies_ms.insert(latencies_ms.end(), mine.begin(), mine.end());
      });
    }
    for (auto& t : threads) t.join();
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    state.SetIterationTime(seconds);
    samples = 0;
    for (const auto& b : batches) {
      for (const auto& batch : b) samples += batch.trajectory.size();
    }
    state.counters["samples_per_s"] = static_cast<double>(samples) / seconds;
    error_mm3 = 0;
    for (int p = 0; p < producers; ++p) {
      auto f = cli::httpRequest(url, "GET", "/api/v1/sessions/m" + std::to_string(p) + "/figures",
                                "", 120s);
      if (!f.ok()) continue;
      const double removed =
          boost::json::parse(f.value->body).at("removed_volume_mm3").to_number<double>();
      if (!paced) error_mm3 = std::max(error_mm3, std::abs(removed - sim::kPocketRemovedMm3));
    }
  }
  const auto m = cli::httpRequest(url, "GET", "/metrics", "", 30s);
  const std::string exposition = m.ok() ? m.value->body : "";
  const double batches_total = static_cast<double>(latencies_ms.size());
  state.counters["ack_p50_ms"] = percentile(latencies_ms, 0.50);
  state.counters["ack_p99_ms"] = percentile(latencies_ms, 0.99);
  state.counters["syncs_per_batch"] =
      batches_total > 0 ? metric(exposition, "dextwin_journal_syncs_total") / batches_total : 0;
  std::uint64_t journal_bytes = 0;
  for (const auto& entry : fs::directory_iterator(dir / "data")) {
    if (entry.path().extension() == ".journal") journal_bytes += fs::file_size(entry.path());
  }
  state.counters["journal_bytes_per_sample"] =
      samples ? static_cast<double>(journal_bytes) / static_cast<double>(samples) : 0;
  state.counters["removed_error_mm3"] = error_mm3;
  server.stop();
  fs::remove_all(dir);
}
BENCHMARK(BM_Ingest)
    ->ArgNames({"producers", "sync", "paced"})
    ->ArgsProduct({{1, 8}, {1, 0}, {1, 0}})
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

void BM_Recovery(benchmark::State& state) {
  const double h = 1e-3 * static_cast<double>(state.range(0));
  // The pocket's 840 mm of path at 84 mm/min: 10 minutes at 2 kHz.
  const std::vector<sim::SampleBatch> batches = recordPocket(h, 84, "machine");
  std::uint64_t samples = 0;
  for (const auto& b : batches) samples += b.trajectory.size();
  const double machining_s = 1e-9 * static_cast<double>(batches.back().trajectory.back().time_ns);
  const fs::path dir = freshDir("recovery");
  const fs::path journal = dir / "pocket.journal";
  if (sim::Status s = sim::writeRecording(journal.string(), pocketJson(h), 0, batches); !s) {
    state.SkipWithError(s.error().message.c_str());
    return;
  }
  const double bytes = static_cast<double>(fs::file_size(journal));
  double removed = 0, seconds = 0;
  for (auto _ : state) {
    server::RegistryOptions options;
    server::SessionRegistry registry(options, {}, {});
    const auto t0 = Clock::now();
    auto data = server::DataDirectory::open(dir);
    if (!data) {
      state.SkipWithError(data.error().message.c_str());
      return;
    }
    registry.recover(std::move(data).value());
    while (registry.recovering()) std::this_thread::sleep_for(1ms);
    seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    state.SetIterationTime(seconds);
    const auto host = registry.find("pocket");
    std::promise<double> volume;
    host->post([&](sim::Session& session) {
      volume.set_value(host->figures(session).at("removed_volume_mm3").to_number<double>());
    });
    removed = volume.get_future().get();
    registry.clear();
  }
  state.counters["samples"] = static_cast<double>(samples);
  state.counters["machining_s"] = machining_s;
  state.counters["samples_per_s"] = static_cast<double>(samples) / seconds;
  state.counters["times_real_time"] = machining_s / seconds;
  state.counters["journal_bytes_per_sample"] = bytes / static_cast<double>(samples);
  state.counters["removed_error_mm3"] = std::abs(removed - sim::kPocketRemovedMm3);
  fs::remove_all(dir);
}
BENCHMARK(BM_Recovery)
    ->ArgName("h_um")
    ->Arg(500)
    ->Arg(250)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dextwin

BENCHMARK_MAIN();
