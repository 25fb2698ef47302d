// The standard `turning` scene's cut (DESIGN.md) and its exact answers, for tests and benchmarks.
#pragma once

#include "dextwin/sim/turning_topography.h"

#include <cmath>

namespace dextwin::sim {

// Ø100 x 100 mm at 1400 rpm, 0.14 mm/rev, nose radius 0.8 mm.
inline TurningCut standardTurningCut() {
  TurningCut c;
  c.spindle_rpm = 1400;
  c.feed_mm_per_rev = 0.14;
  c.nose_radius_mm = 0.8;
  c.radius_mm = 50;
  c.z_start_mm = 0;
  c.z_end_mm = 100;
  return c;
}

// Without vibration: Rt = r - sqrt(r^2 - f^2 / 4) = 3.068 µm, Ra = 0.787 µm (DESIGN.md).
inline const double kTurningRt0Um = 1e3 * (0.8 - std::sqrt(0.8 * 0.8 - 0.14 * 0.14 / 4));
inline constexpr double kTurningRaUm = 0.787;

}  // namespace dextwin::sim
