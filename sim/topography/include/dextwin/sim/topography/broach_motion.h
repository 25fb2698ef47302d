// BroachMotion: how a broach moves through the stock — its stroke, speed and start, each tooth's
// constant path offset, and the vibration it carries (what the broach topography is made from).
#pragma once

#include "dextwin/sim/core/math.h"
#include "dextwin/sim/kernel/pose.h"
#include "dextwin/sim/topography/vibration.h"

#include <cstdint>
#include <vector>

namespace dextwin::sim {

// A tooth's constant path offset in the broach's profile plane (tool x, y), µm.
struct ToothOffset {
  std::uint32_t tooth_id = 0;
  Vec2 offset_um{0.0};
};

// The broach's reference point moves from start.position_mm by stroke_mm along start.axis (its
// tool +z, the cut direction) at speed_mm_per_s, from time start_s on, so the teeth pass a point
// in order of decreasing offset_along_cut_mm. Each tooth is shifted by its offset (a tooth
// without one has none); the vibration moves every tooth as it passes.
struct BroachMotion {
  Pose start;
  double stroke_mm = 0;
  double speed_mm_per_s = 0;
  double start_s = 0;
  std::vector<ToothOffset> tooth_offsets;  // by tooth id, at most one each
  Vibration vibration;
};

}  // namespace dextwin::sim
