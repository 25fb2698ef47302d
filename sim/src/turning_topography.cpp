#include "dextwin/sim/turning_topography.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace dextwin::sim {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

std::string badValue(const char* field, double v, const char* why) {
  std::ostringstream s;
  s << field << ": " << v << " " << why;
  return s.str();
}

}  // namespace

std::string TurningCut::problem() const {
  const auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(spindle_rpm) || spindle_rpm > 1e6) {
    return badValue("spindle_rpm", spindle_rpm, "must be > 0 and at most 1e6");
  }
  if (!positive(feed_mm_per_rev)) {
    return badValue("feed_mm_per_rev", feed_mm_per_rev, "must be a finite number > 0");
  }
  if (!positive(nose_radius_mm)) {
    return badValue("nose_radius_mm", nose_radius_mm, "must be a finite number > 0");
  }
  if (!positive(radius_mm)) return badValue("radius_mm", radius_mm, "must be a finite number > 0");
  if (!std::isfinite(z_start_mm)) return badValue("z_start_mm", z_start_mm, "is not finite");
  if (!std::isfinite(z_end_mm) || z_end_mm == z_start_mm) {
    return badValue("z_end_mm", z_end_mm, "must be finite and differ from z_start_mm");
  }
  if (!(revolutions() <= 1e7)) {
    return badValue("feed_mm_per_rev", feed_mm_per_rev,
                    "makes more than 1e7 revolutions over the pass");
  }
  if (!std::isfinite(start_s)) return badValue("start_s", start_s, "is not finite");
  if (!std::isfinite(start_angle_rad)) {
    return badValue("start_angle_rad", start_angle_rad, "is not finite");
  }
  if (!(stock_allowance_mm >= 0) || !std::isfinite(stock_allowance_mm)) {
    return badValue("stock_allowance_mm", stock_allowance_mm, "must be a finite number >= 0");
  }
  if (radial_axis < 0 || radial_axis > 2) {
    return badValue("radial_axis", radial_axis, "is not 0, 1 or 2 (x, y, z)");
  }
  if (axial_axis < 0 || axial_axis > 2 || axial_axis == radial_axis) {
    return badValue("axial_axis", axial_axis, "is not 0, 1 or 2, or equals radial_axis");
  }
  return {};
}

Result<TurningTopography> TurningTopography::create(const TurningCut& cut,
                                                    const Vibration& vibration) {
  if (const std::string p = cut.problem(); !p.empty()) return Error{p};
  return TurningTopography(cut, vibration);
}

TurningTopography::TurningTopography(const TurningCut& cut, const Vibration& vibration)
    : cut_(cut),
      vibration_(vibration),
      dir_(cut.z_end_mm > cut.z_start_mm ? 1.0 : -1.0),
      revolutions_(static_cast<int>(std::floor(cut.revolutions())) + 1) {}

double TurningTopography::phaseOf(double theta_rad) const {
  const double p = (theta_rad - cut_.start_angle_rad) / kTwoPi;
  return p - std::floor(p);
}

void TurningTopography::arcsAt(double theta_rad, std::vector<double>& centre_mm,
                               std::vector<double>& offset_um, double& min_offset_um) const {
  const double phase = phaseOf(theta_rad);
  const double total = cut_.revolutions();
  const int n = std::min(revolutions_, static_cast<int>(std::floor(total - phase)) + 1);
  centre_mm.resize(static_cast<std::size_t>(std::max(n, 0)));
  offset_um.resize(centre_mm.size());
  min_offset_um = std::numeric_limits<double>::infinity();
  const double fs = cut_.revolutionsPerSecond();
  for (int k = 0; k < n; ++k) {
    const double revs = phase + k;
    const Vec3 d = vibration_.displacementUm(cut_.start_s + revs / fs);
    centre_mm[static_cast<std::size_t>(k)] =
        cut_.z_start_mm + dir_ * cut_.feed_mm_per_rev * revs + 1e-3 * d[cut_.axial_axis];
    offset_um[static_cast<std::size_t>(k)] = d[cut_.radial_axis];
    min_offset_um = std::min(min_offset_um, d[cut_.radial_axis]);
  }
}

double TurningTopography::envelopeUm(double z_mm, const std::vector<double>& centre_mm,
                                     const std::vector<double>& offset_um, double min_offset_um,
                                     double phase) const {
  const double r = cut_.nose_radius_mm;
  double best = 1e3 * cut_.stock_allowance_mm;
  const auto n = static_cast<long>(centre_mm.size());
  if (n == 0) return best;
  // The nearest revolution by the nominal helix; arcs further away in either direction are
  // further from z (axial vibrations are far below a feed), so each direction stops at the first
  // arc that misses z or whose best case (the row's lowest offset) cannot beat the envelope.
  const double u = dir_ * (z_mm - cut_.z_start_mm) / cut_.feed_mm_per_rev - phase;
  const long k0 = std::clamp(std::lround(u), 0L, n - 1);
  for (const long step : {1L, -1L}) {
    for (long k = step > 0 ? k0 : k0 - 1; k >= 0 && k < n; k += step) {
      const double dz = z_mm - centre_mm[static_cast<std::size_t>(k)];
      if (std::abs(dz) >= r) break;
      const double sag_um = 1e3 * (r - std::sqrt(r * r - dz * dz));
      if (min_offset_um + sag_um >= best) break;
      best = std::min(best, offset_um[static_cast<std::size_t>(k)] + sag_um);
    }
  }
  return best;
}

double TurningTopography::heightUm(double theta_rad, double z_mm) const {
  // Only the revolutions whose nose can reach z: centres within a nose radius (and a feed).
  const double phase = phaseOf(theta_rad);
  const double u = dir_ * (z_mm - cut_.z_start_mm) / cut_.feed_mm_per_rev - phase;
  const double reach = cut_.nose_radius_mm / cut_.feed_mm_per_rev + 1.0;
  const double total = cut_.revolutions();
  const long last = static_cast<long>(std::floor(total - phase));
  const long k0 = std::max(0L, static_cast<long>(std::floor(u - reach)));
  const long k1 = std::min(last, static_cast<long>(std::ceil(u + reach)));
  std::vector<double> centre, offset;
  double min_offset = std::numeric_limits<double>::infinity();
  const double fs = cut_.revolutionsPerSecond();
  for (long k = k0; k <= k1; ++k) {
    const double revs = phase + static_cast<double>(k);
    const Vec3 d = vibration_.displacementUm(cut_.start_s + revs / fs);
    centre.push_back(cut_.z_start_mm + dir_ * cut_.feed_mm_per_rev * revs +
                     1e-3 * d[cut_.axial_axis]);
    offset.push_back(d[cut_.radial_axis]);
    min_offset = std::min(min_offset, d[cut_.radial_axis]);
  }
  // envelopeUm indexes from revolution 0: shift the phase by the first revolution kept.
  return envelopeUm(z_mm, centre, offset, min_offset, phase + static_cast<double>(k0));
}

std::vector<double> TurningTopography::axialProfileUm(double theta_rad, double z0_mm,
                                                      double spacing_mm, int count) const {
  std::vector<double> centre, offset, out(static_cast<std::size_t>(std::max(count, 0)));
  double min_offset = 0;
  arcsAt(theta_rad, centre, offset, min_offset);
  const double phase = phaseOf(theta_rad);
  for (int i = 0; i < count; ++i) {
    out[static_cast<std::size_t>(i)] =
        envelopeUm(z0_mm + i * spacing_mm, centre, offset, min_offset, phase);
  }
  return out;
}

HeightPatch TurningTopography::patch(const std::string& name, int angles, int axial_points,
                                     double z0_mm, double z1_mm) const {
  HeightPatch p;
  p.name = name;
  p.kind = PatchParametrisation::kCylindrical;
  p.rows = std::max(angles, 1);
  p.cols = std::max(axial_points, 1);
  p.u0_mm = z0_mm;
  p.u1_mm = z1_mm;
  p.v0_mm = 0;
  p.v1_mm = 0;
  p.nominal_radius_mm = cut_.radius_mm;
  p.offsets_um.resize(static_cast<std::size_t>(p.rows) * static_cast<std::size_t>(p.cols));
  std::vector<double> centre, offset;
  double min_offset = 0;
  const double dz = p.colSpacingMm();
  for (int row = 0; row < p.rows; ++row) {
    const double theta = kTwoPi * row / p.rows;
    arcsAt(theta, centre, offset, min_offset);
    const double phase = phaseOf(theta);
    float* out = p.offsets_um.data() + static_cast<std::size_t>(row) * p.cols;
    for (int col = 0; col < p.cols; ++col) {
      out[col] =
          static_cast<float>(envelopeUm(z0_mm + col * dz, centre, offset, min_offset, phase));
    }
  }
  return p;
}

PatchSampling TurningTopography::sampling(const HeightPatch& patch) const {
  PatchSampling s;
  const double spacing = patch.colSpacingMm();
  s.samples_per_feed = spacing > 0 ? cut_.feed_mm_per_rev / spacing : 0.0;
  s.aliased = s.samples_per_feed < 2.0;
  s.fit_for_roughness = s.samples_per_feed >= 50.0;
  return s;
}

std::vector<double> TurningTopography::grooveBottomsUm(double first_rev, double revolutions,
                                                       int samples_per_rev) const {
  const auto n = static_cast<std::size_t>(std::max(0.0, revolutions * samples_per_rev));
  std::vector<double> out(n);
  const double fs = cut_.revolutionsPerSecond();
  for (std::size_t j = 0; j < n; ++j) {
    const double revs = first_rev + static_cast<double>(j) / samples_per_rev;
    const Vec3 d = vibration_.displacementUm(cut_.start_s + revs / fs);
    const double theta = cut_.start_angle_rad + kTwoPi * revs;
    const double z =
        cut_.z_start_mm + dir_ * cut_.feed_mm_per_rev * revs + 1e-3 * d[cut_.axial_axis];
    out[j] = heightUm(theta, z);
  }
  return out;
}

}  // namespace dextwin::sim
