// Recording: a scene's processes as the timed samples a machine would stream — the tool's
// reference point every 1 / rate_hz seconds at the feed (a turning insert's or grinding wheel's
// with the spindle angle), its vibration as the displacement blocks an accelerometer's
// integrated signal gives, cut into batches — for replaying a scene into a session
// (`dextwin record`, the server's demo, tests and benchmarks).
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
  std::size_t batch_samples = 100;   // 50 ms at 2 kHz
  double vibration_rate_hz = 10000;  // the VibrationSeries' sample rate
  std::string producer_id = "recording";
  std::uint64_t first_sequence = 1;
  std::int64_t start_time_ns = 0;
};

// Every toolpath and revolving pass of the scene in scene order, one after the other in time.
// A toolpath: samples at feed_mm_per_min along its poses (the axis turning with the path), its
// last pose as its last sample. A turning or grinding pass: at its own spindle speed and feed per
// revolution, the nose centre (the wheel's edge-arc centre) at the finished radius plus the
// corner radius on the spindle axis' first other lattice axis, with the spindle angle, and one
// revolution of dwell at each end (entry and spark-out: the process description's cut reaches
// every angle at both ends, which a traverse of several mm a revolution otherwise would not); its
// vibration (the scene's modes or samples) as DISPLACEMENT_UM series per machine axis that moves,
// each batch carrying the block of its own time span at vibration_rate_hz (positions stay
// nominal: the vibration is the sensors', as on a machine). Batches are numbered from
// first_sequence. Errors: a rate or feed not finite and > 0, no samples a batch, a scene with
// neither toolpaths nor passes, or more than 1e8 samples.
Result<std::vector<SampleBatch>> recordScene(const Scene& scene, const RecordOptions& options);

}  // namespace dextwin::sim
