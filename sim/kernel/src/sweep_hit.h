// SweepHit: where a dexel ray runs inside a swept volume — the span and the volume's outward unit
// normals at its ends (what every ray/sweep method returns).
#pragma once

#include "dextwin/sim/core/math.h"

namespace dextwin::sim {

struct SweepHit {
  double t0 = 0, t1 = 0;
  Vec3 n0{0}, n1{0};
};

}  // namespace dextwin::sim
