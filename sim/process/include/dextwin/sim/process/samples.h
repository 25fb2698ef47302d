// Samples: what a machine streams into a session — timed tool positions (with the tool's axis
// and, for turning and grinding, the spindle angle) and uniformly sampled blocks of vibration —
// as the engine takes them. The wire's dextwin.v1.SampleBatch maps onto these one to one.
#pragma once

#include "dextwin/sim/core/math.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dextwin::sim {

// One measured instant of a tool. Milling (and broaching) tools: the reference point and axis in
// the workpiece frame. Turning inserts and grinding wheels: the nose (wheel) centre in the machine
// frame and the spindle angle, unwrapped (it keeps counting past 2 pi); the workpiece frame is
// the machine frame turned by minus the angle about the spindle axis.
struct TrajectorySample {
  std::int64_t time_ns = 0;
  std::uint32_t tool_id = 0;
  Vec3 position_mm{0.0};
  std::optional<Vec3> axis;                 // unit; none: the last one given (first: +z)
  std::optional<double> spindle_angle_rad;  // required for turning inserts and grinding wheels
};

enum class VibrationQuantity { DisplacementUm, AccelerationMS2 };

// A uniformly sampled block of one sensor axis (like MTConnect's TIME_SERIES): values[i] at
// start_time_ns + i / rate_hz seconds.
struct VibrationSeries {
  std::uint32_t sensor_id = 0;
  int axis = 0;  // machine axis 0, 1, 2 (x, y, z)
  VibrationQuantity kind = VibrationQuantity::DisplacementUm;
  std::int64_t start_time_ns = 0;
  double rate_hz = 0;
  std::vector<double> values;  // µm or m/s^2 by kind
};

// What one producer sends at once. `sequence` rises by one per batch of a producer: a batch seen
// already is acknowledged again and not applied twice; a gap is refused.
struct SampleBatch {
  std::string producer_id;
  std::uint64_t sequence = 0;
  std::vector<TrajectorySample> trajectory;
  std::vector<VibrationSeries> vibration;
};

}  // namespace dextwin::sim
