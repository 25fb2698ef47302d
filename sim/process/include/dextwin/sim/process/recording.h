// Recording: a scene's toolpaths as the timed samples a machine would stream — the tool's
// reference point every 1 / rate_hz seconds at the feed, cut into batches — for replaying a scene
// into a session (`dextwin record`, the server's demo, tests and benchmarks).
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/process/samples.h"
#include "dextwin/sim/process/scene.h"

#include <cstdint>
#include <string>
#include <vector>

namespace dextwin::sim {

struct RecordOptions {
  double rate_hz = 2000;
  double feed_mm_per_min = 3000;
  std::size_t batch_samples = 100;  // 50 ms at 2 kHz
  std::string producer_id = "recording";
  std::uint64_t first_sequence = 1;
  std::int64_t start_time_ns = 0;
};

// Every toolpath of the scene in scene order, one after the other in time: samples at the feed
// along each path's poses (the axis turning with the path), the path's last pose as its last
// sample. Batches are numbered from first_sequence. Errors: a rate or feed not finite and > 0, no
// samples a batch, a scene without toolpaths, or more than 1e8 samples.
Result<std::vector<SampleBatch>> recordToolpaths(const Scene& scene, const RecordOptions& options);

}  // namespace dextwin::sim
