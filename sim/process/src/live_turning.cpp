#include "dextwin/sim/process/live_turning.h"

#include "dextwin/sim/core/format.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

namespace dextwin::sim {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

}  // namespace

Result<LiveTurning> LiveTurning::create(const LiveTurningSetup& setup) {
  if (setup.axis < 0 || setup.axis > 2) {
    return Error{"axis: " + std::to_string(setup.axis) + " is not 0, 1 or 2 (x, y, z)"};
  }
  if (!(setup.nose_radius_mm >= 0) || !std::isfinite(setup.nose_radius_mm)) {
    return Error{"nose_radius_mm: " + formatNumber(setup.nose_radius_mm) +
                 " must be a finite number >= 0"};
  }
  if (!(setup.flat_width_mm >= 0) || !std::isfinite(setup.flat_width_mm)) {
    return Error{"flat_width_mm: " + formatNumber(setup.flat_width_mm) +
                 " must be a finite number >= 0"};
  }
  if (!(setup.radial_tolerance_mm > 0) || !std::isfinite(setup.radial_tolerance_mm)) {
    return Error{"radial_tolerance_mm: " + formatNumber(setup.radial_tolerance_mm) +
                 " must be a finite number > 0"};
  }
  return LiveTurning(setup);
}

void LiveTurning::place(const TurningSample& s, double previous, double& angle, double& radius,
                        double& axial) const {
  const int u = (setup_.axis + 1) % 3, v = (setup_.axis + 2) % 3;
  const Vec3 d = s.nose_mm - setup_.axis_point_mm;
  angle = std::atan2(d[v], d[u]) - s.spindle_angle_rad;
  angle = previous + std::remainder(angle - previous, kTwoPi);
  radius = std::hypot(d[u], d[v]) - setup_.nose_radius_mm;
  axial = s.nose_mm[setup_.axis];
}

double LiveTurning::axialOneTurnBefore(double angle, double fallback_mm) const {
  if (angles_.size() < 2 || sense_ == 0) return fallback_mm;
  // Angles run one way (by sense_); search in "turned so far" units, which increase.
  const double target = sense_ * (angle - angles_.front()) - kTwoPi;
  if (target <= 0) return fallback_mm;
  const auto turned = [&](std::size_t i) { return sense_ * (angles_[i] - angles_.front()); };
  std::size_t lo = 0, hi = angles_.size() - 1;
  if (turned(hi) < target) return axial_mm_.back();
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (turned(mid) < target ? lo : hi) = mid;
  }
  const double s = (target - turned(lo)) / (turned(hi) - turned(lo));
  return axial_mm_[lo] + s * (axial_mm_[hi] - axial_mm_[lo]);
}

Result<RevolvedCutStats> LiveTurning::cut(TriDexel& model, double a0, double a1, double z0,
                                          double z1, double radius, int threads) {
  RevolvedCut rc;
  rc.axis = setup_.axis;
  rc.axis_point_mm = setup_.axis_point_mm;
  rc.radius_mm = radius;
  rc.nose_radius_mm = setup_.nose_radius_mm;
  // From one revolution back (between the passes everything down to the groove bottoms goes),
  // widened to the batch's own span.
  const double back = axialOneTurnBefore(a0, z0);  // a0: where the cut starts in time
  const double lo = std::min({z0, z1, back}), hi = std::max({z0, z1, back});
  const double half_flat = 0.5 * setup_.flat_width_mm;
  rc.start_mm = lo - half_flat;
  rc.end_mm = (hi == lo ? lo + 1e-9 : hi) + half_flat;  // a batch without feed still sweeps
  rc.angle0_rad = std::min(a0, a1);
  rc.angle1_rad = std::max(a0, a1);
  rc.tag = tag_;
  return cutRevolved(model, rc, threads);
}

Result<LiveTurning::Placed> LiveTurning::validate(std::span<const TurningSample> batch,
                                                  std::string_view what,
                                                  std::span<const std::size_t> index) const {
  Placed p;
  p.angle.resize(batch.size());
  p.radius.resize(batch.size());
  p.axial.resize(batch.size());
  double previous = last_angle_;
  p.sense = sense_;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const TurningSample& s = batch[i];
    const std::size_t n = index.empty() ? samples_.size() + i : index[i];
    const std::string at = std::string(what) + "[" + std::to_string(n) + "]";
    if (!std::isfinite(s.t_s) || !std::isfinite(s.spindle_angle_rad) ||
        !std::isfinite(s.nose_mm.x) || !std::isfinite(s.nose_mm.y) || !std::isfinite(s.nose_mm.z)) {
      return Error{at + ": a time, position or angle is not finite"};
    }
    const TurningSample* before = i > 0              ? &batch[i - 1]
                                  : samples_.empty() ? nullptr
                                                     : &samples_.back();
    if (before && !(s.t_s > before->t_s)) {
      return Error{at + ".t_s: " + formatNumber(s.t_s) + " does not follow " +
                   formatNumber(before->t_s)};
    }
    if (!before) {
      // The first sample: its angle, unwrapped against 0.
      previous = 0;
    }
    place(s, previous, p.angle[i], p.radius[i], p.axial[i]);
    if (!(p.radius[i] > 0)) {
      return Error{at + ".nose_mm: the nose is on or inside the spindle axis (radius " +
                   formatNumber(p.radius[i]) + " mm)"};
    }
    if (before) {
      const double step = p.angle[i] - previous;
      if (step == 0 || (p.sense != 0 && step * p.sense < 0)) {
        return Error{at +
                     ".spindle_angle_rad: the spindle stops or turns back (the tool's angle "
                     "on the workpiece must keep turning one way)"};
      }
      if (p.sense == 0) p.sense = step > 0 ? 1 : -1;
    }
    previous = p.angle[i];
  }
  return p;
}

Status LiveTurning::check(std::span<const TurningSample> batch, std::string_view what,
                          std::span<const std::size_t> index) const {
  auto placed = validate(batch, what, index);
  if (!placed) return placed.error();
  return {};
}

Result<LiveTurningStats> LiveTurning::append(TriDexel& model, std::span<const TurningSample> batch,
                                             int threads) {
  if (batch.empty()) return stats_;
  // Validate the whole batch first: a refused batch changes nothing.
  auto placed = validate(batch, "samples", {});
  if (!placed) return placed.error();
  const std::vector<double>& angle = placed->angle;
  const std::vector<double>& radius = placed->radius;
  const std::vector<double>& axial = placed->axial;
  if (tag_ == 0) tag_ = model.addCutRecord({setup_.tool_id, 0, setup_.process, 0, 0});
  sense_ = placed->sense;

  // Cut from the last accepted sample (or the batch's first) on, splitting where the radius
  // strays beyond the tolerance from the cut's deepest point.
  std::size_t first = 0;
  double a0 = last_angle_, z0 = 0, r_lo = 0, r_hi = 0;
  if (!samples_.empty()) {
    double r = 0;
    place(samples_.back(), last_angle_, a0, r, z0);
    r_lo = r_hi = r;
  } else {
    a0 = angle[0];
    z0 = axial[0];
    r_lo = r_hi = radius[0];
    first = 1;
  }
  double a_prev = a0, z_prev = z0, r_prev = r_lo;
  const auto flush = [&](double a1, double z1) -> std::optional<Error> {
    if (a1 == a0) return std::nullopt;
    auto r = cut(model, a0, a1, z0, z1, r_lo, threads);
    if (!r) return r.error();
    stats_.revolved.ray_tests += r->ray_tests;
    stats_.revolved.interval_updates += r->interval_updates;
    stats_.radial_spread_mm = std::max(stats_.radial_spread_mm, r_hi - r_lo);
    stats_.axial_travel_mm = std::max(stats_.axial_travel_mm, std::abs(z1 - z0));
    ++stats_.cuts;
    return std::nullopt;
  };
  for (std::size_t i = first; i < batch.size(); ++i) {
    const double lo = std::min(r_lo, radius[i]), hi = std::max(r_hi, radius[i]);
    if (hi - lo > setup_.radial_tolerance_mm) {
      // Close the cut at the previous sample and start a new one there.
      if (auto e = flush(a_prev, z_prev)) return *e;
      a0 = a_prev;
      z0 = z_prev;
      r_lo = std::min(radius[i], r_prev);
      r_hi = std::max(radius[i], r_prev);
    } else {
      r_lo = lo;
      r_hi = hi;
    }
    a_prev = angle[i];
    z_prev = axial[i];
    r_prev = radius[i];
  }
  if (auto e = flush(a_prev, z_prev)) return *e;
  samples_.insert(samples_.end(), batch.begin(), batch.end());
  angles_.insert(angles_.end(), angle.begin(), angle.end());
  axial_mm_.insert(axial_mm_.end(), axial.begin(), axial.end());
  last_angle_ = angle.back();
  stats_.samples = samples_.size();
  return stats_;
}

Result<TurningTopography> LiveTurning::topography(const TurningCut& nominal,
                                                  const Vibration& vibration) const {
  TurningCut cut = nominal;
  cut.axial_axis = setup_.axis;
  cut.nose_radius_mm = setup_.nose_radius_mm;
  return TurningTopography::createFromSamples(cut, samples_, setup_.axis_point_mm, vibration);
}

}  // namespace dextwin::sim
