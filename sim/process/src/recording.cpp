#include "dextwin/sim/process/recording.h"

#include "dextwin/sim/core/format.h"

#include <cmath>

namespace dextwin::sim {
namespace {

constexpr double kMaxSamples = 1e8;

}  // namespace

Result<std::vector<SampleBatch>> recordToolpaths(const Scene& scene, const RecordOptions& options) {
  if (!(std::isfinite(options.rate_hz) && options.rate_hz > 0)) {
    return Error{"rate_hz: " + formatNumber(options.rate_hz) + " must be a finite number > 0"};
  }
  if (!(std::isfinite(options.feed_mm_per_min) && options.feed_mm_per_min > 0)) {
    return Error{"feed_mm_per_min: " + formatNumber(options.feed_mm_per_min) +
                 " must be a finite number > 0"};
  }
  if (options.batch_samples == 0) return Error{"batch_samples: 0; a batch needs a sample"};
  const double step_mm = options.feed_mm_per_min / 60.0 / options.rate_hz;  // between samples
  const double dt_ns = 1e9 / options.rate_hz;

  // The samples of every path, as (time, tool, position, axis).
  std::vector<TrajectorySample> samples;
  double length_mm = 0;
  bool any = false;
  for (const Process& p : scene.processes) {
    const Toolpath& path = p.toolpath;
    if (path.poses.empty()) continue;
    any = true;
    for (std::size_t i = 1; i < path.poses.size(); ++i) {
      length_mm += glm::length(path.poses[i].position_mm - path.poses[i - 1].position_mm);
    }
    if (length_mm / step_mm > kMaxSamples) {
      return Error{"the toolpaths are " + formatNumber(length_mm, 6) + " mm long: at " +
                   formatNumber(options.rate_hz) + " Hz and " +
                   formatNumber(options.feed_mm_per_min) + " mm/min more than 1e8 samples"};
    }
    // Walk the path at the feed: a sample every step_mm of arc length, and the last pose.
    double carry = 0;  // arc length into the current segment of the next sample
    for (std::size_t i = 0; i + 1 < path.poses.size(); ++i) {
      const Pose& a = path.poses[i];
      const Pose& b = path.poses[i + 1];
      const double len = glm::length(b.position_mm - a.position_mm);
      std::size_t k = 0;
      for (;; ++k) {
        const double s = carry + static_cast<double>(k) * step_mm;
        if (!(s < len)) break;
        const double f = s / len;
        const Vec3 axis = glm::normalize(glm::mix(a.axis, b.axis, f));
        samples.push_back({0, path.tool_id, glm::mix(a.position_mm, b.position_mm, f), axis, {}});
      }
      // The next segment's first sample lies as far into it as this one's overshoot.
      carry = carry + static_cast<double>(k) * step_mm - len;
    }
    samples.push_back({0, path.tool_id, path.poses.back().position_mm, path.poses.back().axis, {}});
  }
  if (!any) return Error{"the scene has no toolpath to record"};
  std::vector<SampleBatch> batches;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples[i].time_ns = options.start_time_ns + std::llround(static_cast<double>(i) * dt_ns);
    if (i % options.batch_samples == 0) {
      SampleBatch b;
      b.producer_id = options.producer_id;
      b.sequence = options.first_sequence + batches.size();
      batches.push_back(std::move(b));
    }
    batches.back().trajectory.push_back(samples[i]);
  }
  return batches;
}

}  // namespace dextwin::sim
