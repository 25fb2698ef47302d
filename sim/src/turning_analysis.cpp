#include "dextwin/sim/turning_analysis.h"

#include "dextwin/sim/stopwatch.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace dextwin::sim {
namespace {

std::vector<double> toMm(const std::vector<double>& um) {
  std::vector<double> mm(um.size());
  for (std::size_t i = 0; i < um.size(); ++i) mm[i] = 1e-3 * um[i];
  return mm;
}

}  // namespace

double iso4288CutoffMm(double rsm_mm) {
  if (rsm_mm <= 0.04) return 0.08;
  if (rsm_mm <= 0.13) return 0.25;
  if (rsm_mm <= 0.4) return 0.8;
  if (rsm_mm <= 1.3) return 2.5;
  return 8.0;
}

Result<TurningAnalysis> analyzeTurning(const TurningProcess& t) {
  using Clock = std::chrono::steady_clock;
  TurningCut cut;
  cut.spindle_rpm = t.spindle_rpm;
  cut.feed_mm_per_rev = t.feed_mm_per_rev;
  cut.nose_radius_mm = t.nose_radius_mm;
  cut.radius_mm = t.finished_radius_mm;
  cut.z_start_mm = t.start_mm;
  cut.z_end_mm = t.end_mm;
  cut.start_s = t.start_s;
  // The machine axes of the tool's radial and axial displacement: the spindle axis is axial;
  // the tool sits on the first other axis (x for a z spindle, y for x, x for y).
  cut.axial_axis = t.axis;
  cut.radial_axis = t.axis == 0 ? 1 : 0;
  auto topo = TurningTopography::create(cut, t.vibration);
  if (!topo) return topo.error();

  // Work bounds: every revolution is evaluated per row of the patch, and roughness profiles
  // take 500 samples a feed mark.
  constexpr double kMaxRevolutions = 2e5;
  if (cut.revolutions() > kMaxRevolutions) {
    return Error{"feed_mm_per_rev: " + std::to_string(t.feed_mm_per_rev) + " makes " +
                 std::to_string(cut.revolutions()) +
                 " revolutions; the micro-topography takes at most 200000"};
  }
  if (iso4288CutoffMm(t.feed_mm_per_rev) / (t.feed_mm_per_rev / 500) > 2e5) {
    return Error{"feed_mm_per_rev: " + std::to_string(t.feed_mm_per_rev) +
                 " is too fine for a roughness profile of 500 samples a feed mark over its "
                 "cut-off (at most 200000 samples a cut-off)"};
  }
  TurningAnalysis a;
  a.patch_name = t.patch_name;
  a.revolutions = cut.revolutions();
  a.cutting_time_s = cut.cuttingTimeS();
  const double z0 = std::min(t.start_mm, t.end_mm), z1 = std::max(t.start_mm, t.end_mm);
  auto t0 = Clock::now();
  a.patch = topo->patch(t.patch_name, t.patch_angles, t.patch_axial_points, z0, z1);
  a.sampling = topo->sampling(a.patch);
  a.patch_ms = msSince(t0);
  float lo = 0, hi = 0;
  for (float h : a.patch.offsets_um) lo = std::min(lo, h), hi = std::max(hi, h);
  a.form_error_bound_um = std::max(std::abs(lo), std::abs(hi));

  t0 = Clock::now();
  a.cutoff_mm = iso4288CutoffMm(t.feed_mm_per_rev);
  a.profile_spacing_mm = t.feed_mm_per_rev / 500;
  const int n = 6 * static_cast<int>(std::lround(a.cutoff_mm / a.profile_spacing_mm));
  const double length = n * a.profile_spacing_mm;
  if (z1 - z0 < length + 2 * t.nose_radius_mm) {
    return Error{"turning: the pass (" + std::to_string(z1 - z0) +
                 " mm) is shorter than a roughness profile of 6 cut-offs (" +
                 std::to_string(length) + " mm) plus the nose at both ends"};
  }
  const double pz0 = 0.5 * (z0 + z1) - 0.5 * length;
  RoughnessSettings settings;
  settings.cutoff_mm = a.cutoff_mm;
  a.profiles = 8;
  for (int i = 0; i < a.profiles; ++i) {
    const double theta = 2 * std::numbers::pi * i / a.profiles;
    const std::vector<double> heights = topo->axialProfileUm(theta, pz0, a.profile_spacing_mm, n);
    for (double h : heights) a.form_error_bound_um = std::max(a.form_error_bound_um, std::abs(h));
    auto r = profileRoughness(toMm(heights), a.profile_spacing_mm, settings);
    if (!r) return r.error();
    a.roughness.Ra_um += r->Ra_um / a.profiles;
    a.roughness.Rq_um += r->Rq_um / a.profiles;
    a.roughness.Rz_um += r->Rz_um / a.profiles;
    a.roughness.Rp_um += r->Rp_um / a.profiles;
    a.roughness.Rv_um += r->Rv_um / a.profiles;
    a.roughness.Rt_um = std::max(a.roughness.Rt_um, r->Rt_um);
    a.roughness.cutoff_mm = r->cutoff_mm;
    a.roughness.evaluation_length_mm = r->evaluation_length_mm;
    a.roughness.sampling_lengths = r->sampling_lengths;
  }
  // Areal: a patch as long as the profiles, as wide along the circumference, 1/50 of the feed
  // axially (peaks within 0.3 % of the scallop) and a fifth of a cut-off around.
  {
    const double arc_spacing = a.cutoff_mm / 25;
    const int rows = static_cast<int>(std::ceil(length / arc_spacing));
    const double col_spacing = t.feed_mm_per_rev / 50;
    const int cols = static_cast<int>(std::ceil(length / col_spacing));
    std::vector<double> field(static_cast<std::size_t>(rows) * cols);
    for (int r = 0; r < rows; ++r) {
      const double theta = r * arc_spacing / t.finished_radius_mm;
      const std::vector<double> row = topo->axialProfileUm(theta, pz0, col_spacing, cols);
      for (int c = 0; c < cols; ++c) {
        field[static_cast<std::size_t>(r) * cols + c] = 1e-3 * row[static_cast<std::size_t>(c)];
      }
    }
    auto areal = arealRoughness(field, rows, cols, arc_spacing, col_spacing, false, a.cutoff_mm);
    if (!areal) return areal.error();
    a.areal = *areal;
  }
  // Chatter along the tool's path over (up to) 64 revolutions from mid pass.
  {
    const int per_rev = 359;
    const double revs = std::min(64.0, 0.5 * a.revolutions);
    const std::vector<double> bottoms = topo->grooveBottomsUm(0.25 * a.revolutions, revs, per_rev);
    const double rate = per_rev * cut.revolutionsPerSecond();
    if (bottoms.size() > 64) {
      auto peak = dominantFrequency(bottoms, rate, 1.0, 0.45 * rate);
      if (peak && peak->amplitude > 1e-6) {
        a.chatter = *peak;
        a.chatter_wavelength_mm = 2 * std::numbers::pi * t.finished_radius_mm *
                                  cut.revolutionsPerSecond() / peak->frequency;
      }
    }
  }
  a.roughness_ms = msSince(t0);
  return a;
}

}  // namespace dextwin::sim
