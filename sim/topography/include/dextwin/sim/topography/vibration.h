// Vibration: the tool's displacement from its nominal path over time, per machine axis, in µm —
// from synthetic modes, measured displacement samples, or measured acceleration samples.
//
// Samples are interpolated by cubic convolution (Keys, a = -1/2, i.e. Catmull-Rom): C1, exact for
// polynomials up to degree 2, with an error for a sine of 20 samples per period below 0.2 % of
// its amplitude. Outside the sampled span the displacement is held at the first or last sample.
//
// Acceleration is integrated twice by the trapezoidal rule. The unknown initial velocity and
// position and a sensor bias that drifts linearly leave exactly a cubic in time in the result;
// it is removed by a least-squares cubic weighted by a Hann window, whose projection of a
// vibration of many periods is negligible (unlike an unweighted fit, which takes away about
// 6 / (2 pi n) of the amplitude of n periods at the record's ends). Drift that is not a cubic
// (integrated noise) stays; records of many vibration periods are assumed.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/core/math.h"

#include <cstdint>
#include <vector>

namespace dextwin::sim {

// One sinusoidal mode along machine axis `axis` (0 x, 1 y, 2 z):
// amplitude_um * sin(2 pi frequency_hz t + phase_rad).
struct VibrationMode {
  int axis = 0;
  double frequency_hz = 0;
  double amplitude_um = 0;
  double phase_rad = 0;
};

// The paper's synthetic generator (Fig. 14): `modes` modes on each listed axis with frequencies
// and amplitudes drawn uniformly from the ranges and phases uniform in [0, 2 pi), from `seed`
// (the same seed gives the same modes on every platform).
struct SyntheticVibration {
  std::uint64_t seed = 1;
  int modes = 1;
  std::vector<int> axes = {0};
  double min_frequency_hz = 50, max_frequency_hz = 500;
  double min_amplitude_um = 0.1, max_amplitude_um = 1.0;
};

class Vibration {
 public:
  Vibration() = default;  // none: zero displacement

  static Result<Vibration> fromModes(std::vector<VibrationMode> modes);
  static Result<Vibration> synthetic(const SyntheticVibration& params);
  // Displacement samples in µm at sample_rate_hz, the first at start_s.
  static Result<Vibration> fromDisplacement(std::vector<Vec3> samples_um, double sample_rate_hz,
                                            double start_s = 0.0);
  // Acceleration samples in m/s^2 at sample_rate_hz, the first at start_s (see above).
  static Result<Vibration> fromAcceleration(const std::vector<Vec3>& samples_m_s2,
                                            double sample_rate_hz, double start_s = 0.0);

  // The sum of two vibrations: a's and b's modes, and b's samples (or a's when b has none).
  static Vibration combined(const Vibration& a, const Vibration& b);

  // Displacement at time t_s, µm per machine axis.
  Vec3 displacementUm(double t_s) const;

  bool empty() const { return modes_.empty() && samples_.empty(); }
  bool hasSamples() const { return !samples_.empty(); }
  const std::vector<VibrationMode>& modes() const { return modes_; }

 private:
  std::vector<VibrationMode> modes_;
  std::vector<Vec3> samples_;  // µm
  double rate_hz_ = 0, start_s_ = 0;
};

}  // namespace dextwin::sim
