#include "watch_command.h"

#include "viewer_frame.h"

#include "dextwin/sim/core/format.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace dextwin::cli {
namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

int fail(int code, const std::string& message) {
  std::cerr << "dextwin watch: " << message << "\n";
  return code;
}

std::string ms(double value) {
  return sim::formatNumber(value, 3) + " ms";
}

std::string latencyText(const LatencyStats& s) {
  if (s.count == 0) return "latency -";
  return "latency p50 " + ms(s.p50_ms) + ", max " + ms(s.max_ms);
}

std::string frameName(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame-%06zu.jpg", index);
  return name;
}

}  // namespace

LatencyStats latencyStats(std::vector<double> latencies_ms) {
  LatencyStats s;
  s.count = latencies_ms.size();
  if (latencies_ms.empty()) return s;
  std::sort(latencies_ms.begin(), latencies_ms.end());
  s.p50_ms = latencies_ms[(latencies_ms.size() + 1) / 2 - 1];
  s.max_ms = latencies_ms.back();
  return s;
}

void addWatchCommand(CLI::App& app, WatchArgs& args, int& exit_code) {
  CLI::App* cmd = app.add_subcommand(
      "watch",
      "Watch a live session's frames (/ws): save them, or print their rate and latency a second");
  addServerOptions(*cmd, args.server,
                   "Seconds to wait for the server at most; with --frames, for each frame too");
  cmd->add_option("--session", args.session_id, "Session id")->required();
  CLI::Option* frames = cmd->add_option("--frames", args.frames, "Stop after this many frames")
                            ->check(CLI::Range(std::size_t{1}, std::size_t{100'000'000}));
  cmd->add_option("--seconds", args.seconds, "Stop after this many seconds")
      ->check(CLI::Range(0.01, 1e6))
      ->excludes(frames);
  cmd->add_option("--out-dir", args.out_dir,
                  "Save each frame's JPEG as DIR/frame-000001.jpg, ... (created if missing) "
                  "instead of printing a line a second");
  addViewOptions(*cmd, args.view);
  cmd->callback([&args, &exit_code] { exit_code = runWatch(args); });
}

int runWatch(const WatchArgs& args) {
  if (!args.frames && !args.seconds) {
    return fail(kExitRefused, "give --frames N or --seconds S: how long to watch");
  }
  auto query = viewQuery(args.view);
  if (!query) return fail(kExitRefused, query.error().message);
  auto url = sessionServerUrl(args.server, args.session_id);
  if (!url) return fail(kExitRefused, url.error().message);
  if (!args.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(args.out_dir, ec);
    if (ec || !fs::is_directory(args.out_dir)) {
      return fail(kExitFailed, "--out-dir " + args.out_dir + ": cannot make the directory" +
                                   (ec ? ": " + ec.message() : std::string()));
    }
  }
  const auto timeout = timeoutOf(args.server);
  auto stream = ViewerStream::open(*url, args.session_id, *query, timeout);
  if (!stream.ok()) return fail(exitCodeOf(stream.error), stream.error.message);

  const bool print_rates = args.out_dir.empty();
  const Clock::time_point start = Clock::now();
  const std::optional<Clock::time_point> deadline =
      args.seconds ? std::optional(start + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(*args.seconds)))
                   : std::nullopt;
  Clock::time_point next_line = start + std::chrono::seconds(1);
  Clock::time_point last_frame = start;
  std::size_t received = 0, second = 0, second_frames = 0;
  std::vector<double> all_latencies_ms, second_latencies_ms;
  ViewerFrame last{};
  const auto printSecond = [&] {
    ++second;
    std::cout << "dextwin watch: " << second << " s: " << second_frames << " frames/s, "
              << latencyText(latencyStats(second_latencies_ms)) << ", version "
              << last.scene_version << ", sequence " << last.last_sequence << "\n"
              << std::flush;
    second_frames = 0;
    second_latencies_ms.clear();
  };

  for (;;) {
    if (args.frames && received >= *args.frames) break;
    Clock::time_point now = Clock::now();
    if (deadline && now >= *deadline) break;
    Clock::time_point until = deadline ? *deadline : last_frame + timeout;
    if (print_rates) until = std::min(until, next_line);
    bool got = false;
    std::string bytes;
    const auto wait = std::max(std::chrono::duration_cast<std::chrono::milliseconds>(until - now),
                               std::chrono::milliseconds(1));
    if (ClientError e = stream.value->receiveFor(bytes, wait, got); !e.message.empty()) {
      return fail(exitCodeOf(e), e.message);
    }
    now = Clock::now();
    if (got && !bytes.starts_with("{")) {  // a text message answers a viewer's: none is sent
      const auto frame = readViewerFrame(bytes);
      if (!frame) return fail(kExitFailed, "a message on /ws that is not a frame");
      ++received;
      ++second_frames;
      last = *frame;
      last_frame = now;
      if (frame->latency_us > 0) {
        const double latency_ms = 1e-3 * static_cast<double>(frame->latency_us);
        all_latencies_ms.push_back(latency_ms);
        second_latencies_ms.push_back(latency_ms);
      }
      if (!args.out_dir.empty()) {
        const fs::path path = fs::path(args.out_dir) / frameName(received);
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(frame->image.data(), static_cast<std::streamsize>(frame->image.size()));
        out.close();
        if (!out) return fail(kExitFailed, path.string() + ": cannot write the frame");
      }
    }
    while (print_rates && now >= next_line) {
      printSecond();
      next_line += std::chrono::seconds(1);
    }
    if (!deadline && now - last_frame >= timeout) {
      return fail(kExitFailed, "no frame for " + sim::formatNumber(args.server.timeout_s) +
                                   " s after " + std::to_string(received) +
                                   " (a session sends one only when it changes)");
    }
  }
  stream.value->close();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const LatencyStats total = latencyStats(all_latencies_ms);
  std::cout << "dextwin watch: session " << args.session_id << ": " << received << " frames in "
            << sim::formatNumber(seconds, 3) << " s ("
            << sim::formatNumber(seconds > 0 ? static_cast<double>(received) / seconds : 0.0, 3)
            << " frames/s), " << latencyText(total) << " (" << total.count
            << " frames with a latency), last version " << last.scene_version << ", sequence "
            << last.last_sequence;
  if (received > 0) std::cout << ", " << last.width_px << "x" << last.height_px;
  if (!args.out_dir.empty()) std::cout << ", saved in " << args.out_dir;
  std::cout << "\n";
  return kExitOk;
}

}  // namespace dextwin::cli
