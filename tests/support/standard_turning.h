// The standard `turning` scene's cut (DESIGN.md) and its exact answers, for tests and benchmarks.
#pragma once

#include "dextwin/sim/topography/turning_topography.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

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

// The cut as a machine would report it: the nose centre's machine position (the tool on +x,
// its lowest point on the nominal radius, the vibration added) and the spindle angle, at rate_hz
// over the whole pass.
inline std::vector<TurningSample> turningSamples(const TurningCut& c, const Vibration& vibration,
                                                 double rate_hz) {
  std::vector<TurningSample> out;
  const double fs = c.revolutionsPerSecond(), duration = c.cuttingTimeS();
  const double dir = c.z_end_mm > c.z_start_mm ? 1.0 : -1.0;
  // Every 1 / rate_hz from the start, the last one at the end of the pass.
  const auto n = static_cast<std::size_t>(std::ceil(duration * rate_hz)) + 1;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = std::min(static_cast<double>(i) / rate_hz, duration);
    const Vec3 d = 1e-3 * vibration.displacementUm(c.start_s + t);
    TurningSample s;
    s.t_s = c.start_s + t;
    s.nose_mm = Vec3(c.radius_mm + c.nose_radius_mm + d.x, d.y,
                     c.z_start_mm + dir * c.feed_mm_per_rev * fs * t + d.z);
    s.spindle_angle_rad = 2 * std::numbers::pi * fs * t - c.start_angle_rad;
    out.push_back(s);
  }
  return out;
}

}  // namespace dextwin::sim
