#include "dextwin/sim/topography/turning_topography.h"

#include "dextwin/sim/core/format.h"

#include "cubic_convolution.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace dextwin::sim {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

std::string badValue(const char* field, double v, const char* why) {
  return std::string(field) + ": " + formatNumber(v) + " " + why;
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
  if (!(nose_radius_mm >= 0) || !std::isfinite(nose_radius_mm)) {
    return badValue("nose_radius_mm", nose_radius_mm, "must be a finite number >= 0");
  }
  if (!(flat_width_mm >= 0) || !std::isfinite(flat_width_mm)) {
    return badValue("flat_width_mm", flat_width_mm, "must be a finite number >= 0");
  }
  if (nose_radius_mm == 0 && flat_width_mm == 0) {
    return badValue("nose_radius_mm", nose_radius_mm, "and flat_width_mm are both 0");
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

Result<TurningTopography> TurningTopography::create(const TurningCut& cut,
                                                    const Vibration& vibration, GritField grit) {
  auto t = create(cut, vibration);
  if (t && !grit.empty()) t->grit_ = std::move(grit);
  return t;
}

bool TurningTopography::sagUm(double dz_mm, double& sag_um) const {
  const double r = cut_.nose_radius_mm;
  const double d = std::abs(dz_mm) - 0.5 * cut_.flat_width_mm;
  if (d <= 0) {
    sag_um = 0;
    return true;
  }
  if (d >= r) return false;
  sag_um = 1e3 * (r - std::sqrt(r * r - d * d));
  return true;
}

TurningTopography::TurningTopography(const TurningCut& cut, const Vibration& vibration)
    : cut_(cut),
      vibration_(vibration),
      dir_(cut.z_end_mm > cut.z_start_mm ? 1.0 : -1.0),
      revolutions_(static_cast<int>(std::floor(cut.revolutions())) + 1) {}

Result<TurningTopography> TurningTopography::createFromSamples(const TurningCut& nominal,
                                                               std::vector<TurningSample> samples,
                                                               const Vec3& axis_point_mm,
                                                               const Vibration& vibration) {
  if (samples.size() < 4) {
    return Error{"samples: " + std::to_string(samples.size()) + " given; at least 4 are needed"};
  }
  const int ax = nominal.axial_axis, rad = nominal.radial_axis;
  if (ax < 0 || ax > 2 || rad < 0 || rad > 2 || ax == rad) {
    return Error{badValue("axial_axis", ax, "and radial_axis must be two different axes 0..2")};
  }
  // Angles are right-handed about the spindle axis, from the next lattice axis (revolved_cut.h).
  const int u_axis = (ax + 1) % 3, v_axis = (ax + 2) % 3;
  std::vector<double> revs, t, offset, axial;
  double prev_alpha = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const TurningSample& smp = samples[i];
    const std::string at = "samples[" + std::to_string(i) + "]";
    if (!std::isfinite(smp.t_s) || !std::isfinite(smp.spindle_angle_rad) ||
        !std::isfinite(smp.nose_mm.x) || !std::isfinite(smp.nose_mm.y) ||
        !std::isfinite(smp.nose_mm.z)) {
      return Error{at + ": a time, position or angle is not finite"};
    }
    if (i > 0 && !(smp.t_s > samples[i - 1].t_s)) {
      return Error{at + ".t_s: " + formatNumber(smp.t_s) + " does not follow " +
                   formatNumber(samples[i - 1].t_s)};
    }
    const Vec3 d = smp.nose_mm - axis_point_mm;
    // The tool's workpiece angle: its machine angle less the spindle angle, unwrapped against the
    // previous sample (the spindle turns less than half a revolution between samples).
    double alpha = std::atan2(d[v_axis], d[u_axis]) - smp.spindle_angle_rad;
    if (i > 0) alpha = prev_alpha + std::remainder(alpha - prev_alpha, kTwoPi);
    prev_alpha = alpha;
    revs.push_back(alpha);
    t.push_back(smp.t_s);
    const double rho = std::hypot(d[u_axis], d[v_axis]);
    offset.push_back(1e3 * (rho - nominal.nose_radius_mm - nominal.radius_mm));
    axial.push_back(smp.nose_mm[ax]);
  }
  const double sense = revs.back() < revs.front() ? 1.0 : -1.0;
  const double alpha0 = revs.front();
  for (double& r : revs) r = sense * (alpha0 - r) / kTwoPi;
  for (std::size_t i = 1; i < revs.size(); ++i) {
    if (!(revs[i] > revs[i - 1])) {
      return Error{"samples[" + std::to_string(i) +
                   "].spindle_angle_rad: the spindle stops or turns back (the tool's angle on "
                   "the workpiece must keep turning one way)"};
    }
  }
  if (revs.back() < 1.0) {
    return Error{"samples: they cover " + formatNumber(revs.back()) +
                 " revolutions; at least one is needed"};
  }
  TurningCut cut = nominal;
  cut.start_s = t.front();
  cut.start_angle_rad = alpha0;
  cut.spindle_rpm = 60.0 * revs.back() / (t.back() - t.front());
  cut.z_start_mm = axial.front();
  cut.z_end_mm = axial.back();
  cut.feed_mm_per_rev = std::abs(cut.z_end_mm - cut.z_start_mm) / revs.back();
  if (const std::string p = cut.problem(); !p.empty()) {
    return Error{"samples: their mean motion is not a turning pass: " + p};
  }
  TurningTopography topo(cut, vibration);
  topo.sample_revs_ = std::move(revs);
  topo.sample_t_ = std::move(t);
  topo.sample_offset_um_ = std::move(offset);
  topo.sample_axial_mm_ = std::move(axial);
  topo.sense_ = sense;
  return topo;
}

double TurningTopography::phaseOf(double theta_rad) const {
  const double p = sense_ * (cut_.start_angle_rad - theta_rad) / kTwoPi;
  return p - std::floor(p);
}

void TurningTopography::pass(double revs, double& centre_mm, double& offset_um) const {
  if (sample_revs_.empty()) {
    const double t = cut_.start_s + revs / cut_.revolutionsPerSecond();
    const Vec3 d = vibration_.displacementUm(t);
    centre_mm = cut_.z_start_mm + dir_ * cut_.feed_mm_per_rev * revs + 1e-3 * d[cut_.axial_axis];
    offset_um = d[cut_.radial_axis];
    return;
  }
  // The fractional sample index where the tool's angle has turned `revs` revolutions.
  const auto it = std::upper_bound(sample_revs_.begin(), sample_revs_.end(), revs);
  const auto hi = static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(
      it - sample_revs_.begin(), 1, static_cast<std::ptrdiff_t>(sample_revs_.size()) - 1));
  const double s = (revs - sample_revs_[hi - 1]) / (sample_revs_[hi] - sample_revs_[hi - 1]);
  const double x = static_cast<double>(hi - 1) + s;
  const double t = sample_t_[hi - 1] + s * (sample_t_[hi] - sample_t_[hi - 1]);
  const Vec3 d = vibration_.empty() ? Vec3(0.0) : vibration_.displacementUm(t);
  centre_mm =
      cubicConvolution(std::span<const double>(sample_axial_mm_), x) + 1e-3 * d[cut_.axial_axis];
  offset_um = cubicConvolution(std::span<const double>(sample_offset_um_), x) + d[cut_.radial_axis];
}

void TurningTopography::arcsAt(double theta_rad, std::vector<double>& centre_mm,
                               std::vector<double>& offset_um, double& min_offset_um) const {
  const double phase = phaseOf(theta_rad);
  const double total = cut_.revolutions();
  const int n = std::min(revolutions_, static_cast<int>(std::floor(total - phase)) + 1);
  centre_mm.resize(static_cast<std::size_t>(std::max(n, 0)));
  offset_um.resize(centre_mm.size());
  min_offset_um = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    pass(phase + k, centre_mm[i], offset_um[i]);
    min_offset_um = std::min(min_offset_um, offset_um[i]);
  }
}

double TurningTopography::envelopeUm(double z_mm, const std::vector<double>& centre_mm,
                                     const std::vector<double>& offset_um, double min_offset_um,
                                     double phase) const {
  double best = 1e3 * cut_.stock_allowance_mm;
  const auto n = static_cast<long>(centre_mm.size());
  if (n == 0) return best;
  // The nearest revolution by the nominal helix; arcs further away in either direction are
  // further from z (axial vibrations are far below a feed), so each direction stops at the first
  // arc that misses z or whose best case (the row's lowest offset) cannot beat the envelope.
  const double u = dir_ * (z_mm - cut_.z_start_mm) / cut_.feed_mm_per_rev - phase;
  long k0 = std::clamp(std::lround(u), 0L, n - 1);
  // Sampled motion strays from its mean feed: walk to the nearest centre.
  const auto gap = [&](long k) { return std::abs(z_mm - centre_mm[static_cast<std::size_t>(k)]); };
  while (k0 + 1 < n && gap(k0 + 1) < gap(k0)) ++k0;
  while (k0 > 0 && gap(k0 - 1) < gap(k0)) --k0;
  for (const long step : {1L, -1L}) {
    for (long k = step > 0 ? k0 : k0 - 1; k >= 0 && k < n; k += step) {
      double sag_um = 0;
      if (!sagUm(z_mm - centre_mm[static_cast<std::size_t>(k)], sag_um)) break;
      if (min_offset_um + sag_um >= best) break;
      best = std::min(best, offset_um[static_cast<std::size_t>(k)] + sag_um);
    }
  }
  return best;
}

double TurningTopography::heightUm(double theta_rad, double z_mm) const {
  // Only the revolutions whose profile can reach z: centres within its half width (and a feed).
  const double phase = phaseOf(theta_rad);
  const double u = dir_ * (z_mm - cut_.z_start_mm) / cut_.feed_mm_per_rev - phase;
  const double reach =
      (cut_.nose_radius_mm + 0.5 * cut_.flat_width_mm) / cut_.feed_mm_per_rev + 1.0;
  const double total = cut_.revolutions();
  const long last = static_cast<long>(std::floor(total - phase));
  const long k0 = std::max(0L, static_cast<long>(std::floor(u - reach)));
  const long k1 = std::min(last, static_cast<long>(std::ceil(u + reach)));
  std::vector<double> centre, offset;
  double min_offset = std::numeric_limits<double>::infinity();
  for (long k = k0; k <= k1; ++k) {
    double c = 0, o = 0;
    pass(phase + static_cast<double>(k), c, o);
    centre.push_back(c);
    offset.push_back(o);
    min_offset = std::min(min_offset, o);
  }
  // envelopeUm indexes from revolution 0: shift the phase by the first revolution kept.
  const double h = envelopeUm(z_mm, centre, offset, min_offset, phase + static_cast<double>(k0));
  return grit_ ? h + grit_->heightUm(theta_rad, z_mm) : h;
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
  if (grit_) grit_->addRowUm(theta_rad, z0_mm, spacing_mm, count, out.data());
  return out;
}

HeightPatch TurningTopography::patch(const std::string& name, int angles, int axial_points,
                                     double z0_mm, double z1_mm) const {
  HeightPatch p;
  p.name = name;
  p.kind = PatchParametrisation::Cylindrical;
  p.rows = std::max(angles, 1);
  p.cols = std::max(axial_points, 1);
  p.u0_mm = z0_mm;
  p.u1_mm = z1_mm;
  p.v0_mm = 0;
  p.v1_mm = 0;
  p.nominal_radius_mm = cut_.radius_mm;
  p.offsets_um.resize(static_cast<std::size_t>(p.rows) * static_cast<std::size_t>(p.cols));
  std::vector<double> centre, offset, row_um(static_cast<std::size_t>(p.cols));
  double min_offset = 0;
  const double dz = p.colSpacingMm();
  for (int row = 0; row < p.rows; ++row) {
    const double theta = kTwoPi * row / p.rows;
    arcsAt(theta, centre, offset, min_offset);
    const double phase = phaseOf(theta);
    for (int col = 0; col < p.cols; ++col) {
      row_um[static_cast<std::size_t>(col)] =
          envelopeUm(z0_mm + col * dz, centre, offset, min_offset, phase);
    }
    if (grit_) grit_->addRowUm(theta, z0_mm, dz, p.cols, row_um.data());
    float* out = p.offsets_um.data() + static_cast<std::size_t>(row) * p.cols;
    for (int col = 0; col < p.cols; ++col) {
      out[col] = static_cast<float>(row_um[static_cast<std::size_t>(col)]);
    }
  }
  return p;
}

PatchSampling TurningTopography::sampling(const HeightPatch& patch) const {
  PatchSampling s;
  const double spacing = patch.colSpacingMm();
  // The shortest mark: the feed's, or a grit imprint's axial correlation length.
  double mark = cut_.feed_mm_per_rev;
  if (grit_) mark = std::min(mark, grit_->axialCorrelationMm());
  s.samples_per_feed = spacing > 0 ? mark / spacing : 0.0;
  s.aliased = s.samples_per_feed < 2.0;
  s.fit_for_roughness = s.samples_per_feed >= 50.0;
  return s;
}

std::vector<double> TurningTopography::grooveBottomsUm(double first_rev, double revolutions,
                                                       int samples_per_rev) const {
  const auto n = static_cast<std::size_t>(std::max(0.0, revolutions * samples_per_rev));
  std::vector<double> out(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double revs = first_rev + static_cast<double>(j) / samples_per_rev;
    double z = 0, offset = 0;
    pass(revs, z, offset);
    const double theta = cut_.start_angle_rad - sense_ * kTwoPi * revs;
    out[j] = heightUm(theta, z);
    if (grit_) out[j] -= grit_->heightUm(theta, z);
  }
  return out;
}

}  // namespace dextwin::sim
