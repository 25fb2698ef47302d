#include "dextwin/sim/topography/vibration.h"

#include "dextwin/sim/core/format.h"

#include "cubic_convolution.h"

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

namespace dextwin::sim {
namespace {

constexpr double kPi = std::numbers::pi;

Error invalid(const std::string& field, double value, const std::string& why) {
  return Error{field + ": " + formatNumber(value) + " " + why};
}

Result<double> checkRate(double sample_rate_hz, std::size_t samples, const char* what) {
  if (!(sample_rate_hz > 0) || !std::isfinite(sample_rate_hz)) {
    return invalid("sample_rate_hz", sample_rate_hz, "must be a finite number > 0");
  }
  if (samples < 2) {
    return Error{std::string(what) + ": " + std::to_string(samples) +
                 " samples; at least 2 are needed"};
  }
  return sample_rate_hz;
}

}  // namespace

Result<Vibration> Vibration::fromModes(std::vector<VibrationMode> modes) {
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const VibrationMode& m = modes[i];
    const std::string at = "modes[" + std::to_string(i) + "].";
    if (m.axis < 0 || m.axis > 2) return invalid(at + "axis", m.axis, "is not 0, 1 or 2 (x, y, z)");
    if (!(m.frequency_hz >= 0) || !std::isfinite(m.frequency_hz)) {
      return invalid(at + "frequency_hz", m.frequency_hz, "must be a finite number >= 0");
    }
    if (!std::isfinite(m.amplitude_um) || std::abs(m.amplitude_um) > 1e6) {
      return invalid(at + "amplitude_um", m.amplitude_um, "must be finite and at most 1e6 µm");
    }
    if (!std::isfinite(m.phase_rad)) return invalid(at + "phase_rad", m.phase_rad, "is not finite");
  }
  Vibration v;
  v.modes_ = std::move(modes);
  return v;
}

Result<Vibration> Vibration::synthetic(const SyntheticVibration& p) {
  if (p.modes < 0 || p.modes > 1000) return invalid("modes", p.modes, "is outside 0 ... 1000");
  if (!(p.min_frequency_hz >= 0 && p.max_frequency_hz >= p.min_frequency_hz)) {
    return invalid(
        "max_frequency_hz", p.max_frequency_hz,
        "must be at least min_frequency_hz (" + formatNumber(p.min_frequency_hz) + ") >= 0");
  }
  if (!(p.min_amplitude_um >= 0 && p.max_amplitude_um >= p.min_amplitude_um)) {
    return invalid(
        "max_amplitude_um", p.max_amplitude_um,
        "must be at least min_amplitude_um (" + formatNumber(p.min_amplitude_um) + ") >= 0");
  }
  // mt19937_64 is specified bit for bit; the uniform doubles are made here from its raw output
  // (std::uniform_real_distribution is not portable across standard libraries).
  std::mt19937_64 rng(p.seed);
  const auto unit = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<VibrationMode> modes;
  for (int axis : p.axes) {
    for (int i = 0; i < p.modes; ++i) {
      VibrationMode m;
      m.axis = axis;
      m.frequency_hz = p.min_frequency_hz + (p.max_frequency_hz - p.min_frequency_hz) * unit();
      m.amplitude_um = p.min_amplitude_um + (p.max_amplitude_um - p.min_amplitude_um) * unit();
      m.phase_rad = 2 * std::numbers::pi * unit();
      modes.push_back(m);
    }
  }
  return fromModes(std::move(modes));
}

Result<Vibration> Vibration::fromDisplacement(std::vector<Vec3> samples_um, double sample_rate_hz,
                                              double start_s) {
  if (auto r = checkRate(sample_rate_hz, samples_um.size(), "samples_um"); !r) return r.error();
  for (std::size_t i = 0; i < samples_um.size(); ++i) {
    if (!isFinite(samples_um[i])) {
      return Error{"samples_um[" + std::to_string(i) + "]: (" + formatNumber(samples_um[i].x) +
                   ", " + formatNumber(samples_um[i].y) + ", " + formatNumber(samples_um[i].z) +
                   ") is not finite"};
    }
  }
  if (!std::isfinite(start_s)) return invalid("start_s", start_s, "is not finite");
  Vibration v;
  v.samples_ = std::move(samples_um);
  v.rate_hz_ = sample_rate_hz;
  v.start_s_ = start_s;
  return v;
}

Result<Vibration> Vibration::fromAcceleration(const std::vector<Vec3>& samples_m_s2,
                                              double sample_rate_hz, double start_s) {
  if (auto r = checkRate(sample_rate_hz, samples_m_s2.size(), "samples_m_s2"); !r) {
    return r.error();
  }
  if (samples_m_s2.size() < 8) {
    return Error{"samples_m_s2: " + std::to_string(samples_m_s2.size()) +
                 " samples; integrating acceleration needs at least 8"};
  }
  for (std::size_t i = 0; i < samples_m_s2.size(); ++i) {
    if (!isFinite(samples_m_s2[i])) {
      return Error{"samples_m_s2[" + std::to_string(i) + "] is not finite"};
    }
  }
  const std::size_t n = samples_m_s2.size();
  const double dt = 1.0 / sample_rate_hz;
  // Hann weights and the record's time mapped to [-1, 1] for a well-conditioned cubic fit.
  std::vector<double> weight(n), x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / static_cast<double>(n - 1);
    weight[i] = std::sin(kPi * s) * std::sin(kPi * s);
    x[i] = 2 * s - 1;
  }
  std::vector<Vec3> displacement(n);
  std::vector<double> vel(n), pos(n);
  for (int a = 0; a < 3; ++a) {
    vel[0] = pos[0] = 0;
    for (std::size_t i = 1; i < n; ++i) {
      vel[i] = vel[i - 1] + 0.5 * dt * (samples_m_s2[i - 1][a] + samples_m_s2[i][a]);
      pos[i] = pos[i - 1] + 0.5 * dt * (vel[i - 1] + vel[i]);
    }
    // The unknown initial position and velocity and a bias drifting linearly leave exactly a
    // cubic in time: remove the Hann-weighted least-squares cubic (normal equations in x).
    double m[4][5] = {};
    for (std::size_t i = 0; i < n; ++i) {
      const double p[4] = {1.0, x[i], x[i] * x[i], x[i] * x[i] * x[i]};
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) m[r][c] += weight[i] * p[r] * p[c];
        m[r][4] += weight[i] * p[r] * pos[i];
      }
    }
    for (int col = 0; col < 4; ++col) {  // Gauss-Jordan with partial pivoting
      int piv = col;
      for (int r = col + 1; r < 4; ++r) {
        if (std::abs(m[r][col]) > std::abs(m[piv][col])) piv = r;
      }
      for (int c = 0; c < 5; ++c) std::swap(m[col][c], m[piv][c]);
      for (int r = 0; r < 4; ++r) {
        if (r == col) continue;
        const double f = m[r][col] / m[col][col];
        for (int c = col; c < 5; ++c) m[r][c] -= f * m[col][c];
      }
    }
    const double c0 = m[0][4] / m[0][0], c1 = m[1][4] / m[1][1], c2 = m[2][4] / m[2][2],
                 c3 = m[3][4] / m[3][3];
    for (std::size_t i = 0; i < n; ++i) {
      const double trend = c0 + x[i] * (c1 + x[i] * (c2 + x[i] * c3));
      displacement[i][a] = (pos[i] - trend) * 1e6;  // m -> µm
    }
  }
  return fromDisplacement(std::move(displacement), sample_rate_hz, start_s);
}

Vibration Vibration::combined(const Vibration& a, const Vibration& b) {
  Vibration v = b.samples_.empty() ? a : b;
  v.modes_ = a.modes_;
  v.modes_.insert(v.modes_.end(), b.modes_.begin(), b.modes_.end());
  return v;
}

Vec3 Vibration::displacementUm(double t_s) const {
  Vec3 d(0.0);
  for (const VibrationMode& m : modes_) {
    d[m.axis] +=
        m.amplitude_um * std::sin(2 * std::numbers::pi * m.frequency_hz * t_s + m.phase_rad);
  }
  if (samples_.empty()) return d;
  return d + cubicConvolution(std::span<const Vec3>(samples_), (t_s - start_s_) * rate_hz_);
}

}  // namespace dextwin::sim
