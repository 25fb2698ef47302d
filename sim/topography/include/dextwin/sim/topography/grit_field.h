// GritField: the imprint a grinding wheel's grits leave on a cylinder — a Gaussian random field
// of heights (µm) over (angle, axial position) with the wheel's own seed and statistics.
//
// Spectral synthesis (random phases): h = rms sqrt(2 / N) sum_n cos(k_n . x + phi_n) over N
// modes whose wave vectors are drawn from the spectrum of the Gaussian autocorrelation
// exp(-(dz / l_z)^2 - (ds / l_s)^2) (dz axial, ds along the circumference; each component is
// normal with standard deviation sqrt(2) / l), so the field has that autocorrelation and
// variance rms^2 in expectation, and is close to Gaussian (a sum of N = 128 independent terms).
// Circumferential wave numbers are rounded to whole waves per turn, so the field is periodic in
// angle. Draws come from mt19937_64's raw output (portable bit for bit), not std:: distributions.
//
// The imprint is added to the kinematic envelope of the wheel profile; a model of single grit
// paths (their own lower envelope) is not attempted.
#pragma once

#include "dextwin/sim/core/error.h"

#include <cstdint>
#include <vector>

namespace dextwin::sim {

// The random topography a grinding wheel's grits leave (a wheel's own statistics): a Gaussian
// field of rms_um with Gaussian autocorrelation lengths along the axis and around it.
struct GritTopography {
  std::uint64_t seed = 1;
  double rms_um = 0;
  double axial_correlation_mm = 0.05;
  double circumferential_correlation_mm = 0.5;
};

class GritField {
 public:
  static constexpr int kModes = 128;

  // A field on a cylinder of radius_mm (the nominal radius the wheel leaves).
  static Result<GritField> create(const GritTopography& grit, double radius_mm);

  bool empty() const { return rms_um_ == 0.0; }
  double rmsUm() const { return rms_um_; }
  double axialCorrelationMm() const { return axial_correlation_mm_; }

  double heightUm(double theta_rad, double z_mm) const;
  // Adds the field along an axial row at angle theta_rad: `count` points from z0_mm every
  // spacing_mm (one complex rotation per mode and point instead of a cosine).
  void addRowUm(double theta_rad, double z0_mm, double spacing_mm, int count, double* out) const;

 private:
  GritField() = default;
  struct Mode {
    double k_z = 0;  // rad/mm
    int waves = 0;   // whole waves around the circumference
    double phase = 0;
  };
  std::vector<Mode> modes_;
  double rms_um_ = 0, amplitude_um_ = 0, axial_correlation_mm_ = 0;
};

}  // namespace dextwin::sim
