// Pose: where a tool is — its reference point (the tool frame's origin, tool.h) and its axis, in
// the workpiece frame.
#pragma once

#include "dextwin/sim/core/math.h"

namespace dextwin::sim {

struct Pose {
  Vec3 position_mm{0.0};
  Vec3 axis{0, 0, 1};  // unit
};

}  // namespace dextwin::sim
