#include "dextwin/sim/topography/grit_field.h"

#include "dextwin/sim/core/format.h"

#include <cmath>
#include <complex>
#include <numbers>
#include <random>

namespace dextwin::sim {
namespace {

// A uniform double in (0, 1) from the raw 64-bit output (53 bits, never 0).
double uniformOpen(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

// A standard normal draw by Box-Muller (one of the pair).
double normal(std::mt19937_64& rng) {
  const double u1 = uniformOpen(rng), u2 = uniformOpen(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}

std::string badValue(const char* field, double v, const char* why) {
  return std::string(field) + ": " + formatNumber(v) + " " + why;
}

}  // namespace

Result<GritField> GritField::create(const GritTopography& grit, double radius_mm) {
  if (!(grit.rms_um >= 0) || !(grit.rms_um <= 1e3)) {
    return Error{badValue("grit.rms_um", grit.rms_um, "must be in [0, 1000]")};
  }
  if (!(grit.axial_correlation_mm > 0) || !std::isfinite(grit.axial_correlation_mm)) {
    return Error{badValue("grit.axial_correlation_mm", grit.axial_correlation_mm,
                          "must be a finite number > 0")};
  }
  if (!(grit.circumferential_correlation_mm > 0) ||
      !std::isfinite(grit.circumferential_correlation_mm)) {
    return Error{badValue("grit.circumferential_correlation_mm",
                          grit.circumferential_correlation_mm, "must be a finite number > 0")};
  }
  if (!(radius_mm > 0) || !std::isfinite(radius_mm)) {
    return Error{badValue("radius_mm", radius_mm, "must be a finite number > 0")};
  }
  GritField f;
  f.rms_um_ = grit.rms_um;
  f.amplitude_um_ = grit.rms_um * std::sqrt(2.0 / kModes);
  f.axial_correlation_mm_ = grit.axial_correlation_mm;
  if (f.empty()) return f;
  std::mt19937_64 rng(grit.seed);
  const double sz = std::sqrt(2.0) / grit.axial_correlation_mm;
  const double ss = std::sqrt(2.0) / grit.circumferential_correlation_mm;
  f.modes_.reserve(kModes);
  for (int n = 0; n < kModes; ++n) {
    Mode m;
    m.k_z = sz * normal(rng);
    m.waves = static_cast<int>(std::lround(ss * normal(rng) * radius_mm));
    m.phase = 2 * std::numbers::pi * uniformOpen(rng);
    f.modes_.push_back(m);
  }
  return f;
}

double GritField::heightUm(double theta_rad, double z_mm) const {
  double sum = 0;
  for (const Mode& m : modes_) sum += std::cos(m.k_z * z_mm + m.waves * theta_rad + m.phase);
  return amplitude_um_ * sum;
}

void GritField::addRowUm(double theta_rad, double z0_mm, double spacing_mm, int count,
                         double* out) const {
  // Each mode as a phasor rotated by its step along the row, renormalised every 256 points so
  // the rounding of the rotations does not accumulate.
  for (const Mode& m : modes_) {
    const double a0 = m.k_z * z0_mm + m.waves * theta_rad + m.phase;
    const std::complex<double> step = std::polar(1.0, m.k_z * spacing_mm);
    std::complex<double> p = std::polar(amplitude_um_, a0);
    for (int i = 0; i < count; ++i) {
      if ((i & 255) == 255) p = std::polar(amplitude_um_, a0 + m.k_z * spacing_mm * i);
      out[i] += p.real();
      p *= step;
    }
  }
}

}  // namespace dextwin::sim
