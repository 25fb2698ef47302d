#include "dextwin/sim/process/recording.h"

#include "dextwin/sim/core/format.h"
#include "dextwin/sim/process/revolving_pass.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

namespace dextwin::sim {
namespace {

constexpr double kMaxSamples = 1e8;

// A revolving pass's sampling: the spindle axis frame and the cut it describes.
struct PassSampling {
  const RevolvingPass* pass = nullptr;
  std::uint32_t tool_id = 0;
  TurningCut cut;
};

std::optional<PassSampling> passOf(const Process& p) {
  if (p.turning) {
    return PassSampling{&p.turning->pass, p.turning->tool_id,
                        turningCut(p.turning->pass, p.turning->profile())};
  }
  if (p.grinding) {
    return PassSampling{&p.grinding->pass, p.grinding->tool_id,
                        turningCut(p.grinding->pass, p.grinding->profile())};
  }
  return std::nullopt;
}

// The machine axes along which a vibration moves the tool (its modes', or every axis of samples).
std::vector<int> movingAxes(const Vibration& v) {
  std::vector<int> axes;
  for (int axis = 0; axis < 3; ++axis) {
    bool moves = v.hasSamples();
    for (const VibrationMode& m : v.modes())
      moves = moves || (m.axis == axis && m.amplitude_um != 0);
    if (moves) axes.push_back(axis);
  }
  return axes;
}

}  // namespace

Result<std::vector<SampleBatch>> recordScene(const Scene& scene, const RecordOptions& options) {
  if (!(std::isfinite(options.rate_hz) && options.rate_hz > 0)) {
    return Error{"rate_hz: " + formatNumber(options.rate_hz) + " must be a finite number > 0"};
  }
  if (!(std::isfinite(options.feed_mm_per_min) && options.feed_mm_per_min > 0)) {
    return Error{"feed_mm_per_min: " + formatNumber(options.feed_mm_per_min) +
                 " must be a finite number > 0"};
  }
  if (!(std::isfinite(options.vibration_rate_hz) && options.vibration_rate_hz > 0 &&
        options.vibration_rate_hz <= 1e7)) {
    return Error{"vibration_rate_hz: " + formatNumber(options.vibration_rate_hz) +
                 " must be a finite number in (0, 1e7]"};
  }
  if (options.batch_samples == 0) return Error{"batch_samples: 0; a batch needs a sample"};
  const double step_mm = options.feed_mm_per_min / 60.0 / options.rate_hz;  // between samples
  const double dt_ns = 1e9 / options.rate_hz;

  // The samples of every process, as (time, tool, position, axis, angle), and for each the pass
  // whose vibration goes with it (-1: none) and its time into that pass.
  std::vector<TrajectorySample> samples;
  std::vector<int> pass_of;
  std::vector<double> pass_time_s;
  std::vector<PassSampling> passes;
  double length_mm = 0;
  bool any = false;
  const auto tooMany = [&](double more) {
    return static_cast<double>(samples.size()) + more > kMaxSamples;
  };
  for (const Process& p : scene.processes) {
    if (const auto pass = passOf(p)) {
      any = true;
      const TurningCut& c = pass->cut;
      // One revolution at the start without feed, the feed, one revolution at the end without
      // it (an entry dwell and a spark-out): the process description's cut reaches every angle
      // at both ends of the pass, as dwells do; a traverse of several mm a revolution otherwise
      // leaves the entry and exit helices. The pass's own time (its vibration's) starts with the
      // feed.
      const double rev_s = 1.0 / c.revolutionsPerSecond();
      const double feed_s = c.cuttingTimeS();
      const double duration = rev_s + feed_s + rev_s;
      const double count = std::ceil(duration * options.rate_hz) + 1;
      if (tooMany(count)) {
        return Error{"process " + p.name + ": " + formatNumber(duration, 6) + " s of cutting at " +
                     formatNumber(options.rate_hz) + " Hz: more than 1e8 samples"};
      }
      const int axis = pass->pass->axis, u = (axis + 1) % 3;
      const double fs = c.revolutionsPerSecond();
      const double dir = c.z_end_mm > c.z_start_mm ? 1.0 : -1.0;
      const int index = static_cast<int>(passes.size());
      passes.push_back(*pass);
      for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i) {
        const double t = std::min(static_cast<double>(i) / options.rate_hz, duration);
        Vec3 nose = pass->pass->axis_point_mm;
        nose[u] += c.radius_mm + c.nose_radius_mm;
        nose[axis] =
            c.z_start_mm + dir * c.feed_mm_per_rev * fs * std::clamp(t - rev_s, 0.0, feed_s);
        samples.push_back({0, pass->tool_id, nose, std::nullopt,
                           2 * std::numbers::pi * fs * t - c.start_angle_rad});
        pass_of.push_back(index);
        pass_time_s.push_back(t - rev_s);
      }
      continue;
    }
    const Toolpath& path = p.toolpath;
    if (path.poses.empty()) continue;
    any = true;
    for (std::size_t i = 1; i < path.poses.size(); ++i) {
      length_mm += glm::length(path.poses[i].position_mm - path.poses[i - 1].position_mm);
    }
    if (tooMany(length_mm / step_mm)) {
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
    pass_of.resize(samples.size(), -1);
    pass_time_s.resize(samples.size(), 0.0);
  }
  if (!any) return Error{"the scene has no toolpath, turning or grinding pass to record"};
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
  // Each batch's vibration: for every pass in it, the block from its first sample's time to the
  // next sample's (the pass's last sample closes it).
  for (std::size_t b = 0, first = 0; b < batches.size();
       first += batches[b].trajectory.size(), ++b) {
    const std::size_t end = first + batches[b].trajectory.size();
    for (std::size_t i = first; i < end;) {
      const int pass = pass_of[i];
      std::size_t j = i;
      while (j < end && pass_of[j] == pass) ++j;
      if (pass >= 0) {
        const Vibration& vibration = passes[pass].pass->vibration;
        const double t0 = pass_time_s[i];
        const double t1 = j < samples.size() && pass_of[j] == pass
                              ? pass_time_s[j]
                              : pass_time_s[j - 1] + 1.0 / options.rate_hz;
        const auto values =
            static_cast<std::size_t>(std::ceil((t1 - t0) * options.vibration_rate_hz - 1e-9));
        for (const int axis : movingAxes(vibration)) {
          VibrationSeries series;
          series.sensor_id = static_cast<std::uint32_t>(pass);
          series.axis = axis;
          series.kind = VibrationQuantity::DisplacementUm;
          series.start_time_ns = samples[i].time_ns;
          series.rate_hz = options.vibration_rate_hz;
          series.values.reserve(values);
          for (std::size_t k = 0; k < values; ++k) {
            const double t = t0 + static_cast<double>(k) / options.vibration_rate_hz;
            series.values.push_back(vibration.displacementUm(passes[pass].cut.start_s + t)[axis]);
          }
          batches[b].vibration.push_back(std::move(series));
        }
      }
      i = j;
    }
  }
  return batches;
}

}  // namespace dextwin::sim
