// `dextwin watch`: a viewer of a live session on a dextwin-server's /ws for a number of frames or
// seconds — each frame's JPEG saved into a directory, or a line a second with the frame rate and
// the sample-to-frame latency (p50 and max of the frames' headers) — and a summary at the end.
#pragma once

#include "server_args.h"
#include "view_args.h"

#include <CLI/CLI.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace dextwin::cli {

struct WatchArgs {
  ServerArgs server;  // --timeout: the longest wait for the stream and, with --frames, a frame
  std::string session_id;
  std::optional<std::size_t> frames;  // stop after this many frames
  std::optional<double> seconds;      // stop after this many seconds
  std::string out_dir;                // "": print the rates; else DIR/frame-000001.jpg, ...
  ViewArgs view;
};

void addWatchCommand(CLI::App& app, WatchArgs& args, int& exit_code);

// The latencies of a set of frames, milliseconds: p50 (nearest rank) and max of those given.
struct LatencyStats {
  std::size_t count = 0;
  double p50_ms = 0, max_ms = 0;
};
LatencyStats latencyStats(std::vector<double> latencies_ms);

// 0: the frames or seconds asked for were watched; 1: a refusal (an unknown session), a file that
// cannot be written, or with --frames no frame within --timeout; 2: a bad option; 3: the server
// cannot be reached or the stream broke.
int runWatch(const WatchArgs& args);

}  // namespace dextwin::cli
