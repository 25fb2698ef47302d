#include "dextwin/sim/process/turning_analysis.h"

#include "dextwin/sim/core/format.h"
#include "dextwin/sim/core/stopwatch.h"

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

namespace {

// What to compute: the display patch, and the spacings of the roughness profiles and the areal
// patch with the cut-off they are filtered by.
struct PatchRequest {
  std::string name;
  int angles = 359, axial_points = 1000;
  double cutoff_mm = 0.8;
  double profile_spacing_mm = 0;
  double areal_spacing_mm = 0;  // axial
};

// Turning: the feed marks set the cut-off (ISO 4288 from their spacing) and the sampling, 500
// samples a mark on profiles and 50 on the areal patch.
PatchRequest turningRequest(const TurningProcess& t) {
  const RevolvingPass& p = t.pass;
  const double f = p.feed_mm_per_rev;
  return {p.patch_name, p.patch_angles, p.patch_axial_points, iso4288CutoffMm(f), f / 500, f / 50};
}

// Grinding: a flat wheel leaves no periodic feed marks, so the cut-off is ISO 4288's for a
// non-periodic profile by its expected Ra (the grit imprint's, about 0.8 rms for a Gaussian
// field), and the sampling resolves the grit's axial correlation length (10 and 5 samples over
// it) as well as the traverse marks.
PatchRequest grindingRequest(const GrindingProcess& g) {
  const double ra = 0.8 * g.grit.rms_um;
  const double cutoff = ra <= 0.02 ? 0.08 : ra <= 0.1 ? 0.25 : ra <= 2 ? 0.8 : ra <= 10 ? 2.5 : 8;
  const double f = g.pass.feed_mm_per_rev, l = g.grit.axial_correlation_mm;
  return {g.pass.patch_name,         g.pass.patch_angles,    g.pass.patch_axial_points, cutoff,
          std::min(f / 500, l / 10), std::min(f / 50, l / 5)};
}

Result<TurningAnalysis> analyzeRevolvedPass(const TurningCut& cut, const TurningTopography& topo,
                                            const PatchRequest& request) {
  using Clock = std::chrono::steady_clock;
  // Work bounds: every revolution is evaluated per row of the patch, and a roughness profile
  // takes its samples over 6 cut-offs.
  constexpr double kMaxRevolutions = 2e5;
  const double feed = cut.feed_mm_per_rev;
  if (cut.revolutions() > kMaxRevolutions) {
    return Error{"feed_mm_per_rev: " + formatNumber(feed) + " makes " +
                 formatNumber(cut.revolutions()) +
                 " revolutions; the micro-topography takes at most 200000"};
  }
  if (request.cutoff_mm / request.profile_spacing_mm > 2e5) {
    return Error{"feed_mm_per_rev: " + formatNumber(feed) +
                 " is too fine for a roughness profile sampled every " +
                 formatNumber(request.profile_spacing_mm) + " mm over its cut-off of " +
                 formatNumber(request.cutoff_mm) + " mm (at most 200000 samples a cut-off)"};
  }
  TurningAnalysis a;
  a.patch_name = request.name;
  a.revolutions = cut.revolutions();
  a.cutting_time_s = cut.cuttingTimeS();
  // The span the profile's lowest point passes at every angle: the nose centre's travel, or for
  // a wheel the travel widened by its flat less the feed the first and last revolutions take to
  // come round.
  const double widen = std::max(0.0, 0.5 * cut.flat_width_mm - feed);
  const double z0 = std::min(cut.z_start_mm, cut.z_end_mm) - widen;
  const double z1 = std::max(cut.z_start_mm, cut.z_end_mm) + widen;
  auto t0 = Clock::now();
  a.patch = topo.patch(request.name, request.angles, request.axial_points, z0, z1);
  a.sampling = topo.sampling(a.patch);
  a.patch_ms = msSince(t0);
  float lo = 0, hi = 0;
  for (float h : a.patch.offsets_um) lo = std::min(lo, h), hi = std::max(hi, h);
  a.form_error_bound_um = std::max(std::abs(lo), std::abs(hi));

  t0 = Clock::now();
  a.cutoff_mm = request.cutoff_mm;
  a.profile_spacing_mm = request.profile_spacing_mm;
  const int n = 6 * static_cast<int>(std::lround(a.cutoff_mm / a.profile_spacing_mm));
  const double length = n * a.profile_spacing_mm;
  if (z1 - z0 < length + 2 * cut.nose_radius_mm) {
    return Error{"the pass (" + formatNumber(z1 - z0) +
                 " mm) is shorter than a roughness profile of 6 cut-offs (" + formatNumber(length) +
                 " mm) plus the tool profile at both ends"};
  }
  const double pz0 = 0.5 * (z0 + z1) - 0.5 * length;
  RoughnessSettings settings;
  settings.cutoff_mm = a.cutoff_mm;
  a.profiles = 8;
  for (int i = 0; i < a.profiles; ++i) {
    const double theta = 2 * std::numbers::pi * i / a.profiles;
    const std::vector<double> heights = topo.axialProfileUm(theta, pz0, a.profile_spacing_mm, n);
    for (double h : heights) a.form_error_bound_um = std::max(a.form_error_bound_um, std::abs(h));
    auto r = profileRoughness(toMm(heights), a.profile_spacing_mm, settings);
    if (!r) return r.error();
    a.profile_traces.push_back(
        {"axial_" + std::to_string(i), theta, pz0, a.profile_spacing_mm, heights});
    a.profile_roughness.push_back(*r);
  }
  a.roughness = meanOverProfiles(a.profile_roughness);
  {
    RoughnessMap& m = a.ra_map;
    m.rows = 16;
    m.u0_mm = a.patch.u0_mm;
    m.u1_mm = a.patch.u1_mm;
    m.cutoff_mm = a.cutoff_mm;
    const double span = m.u1_mm - m.u0_mm;
    m.cols = std::clamp(static_cast<int>(std::ceil(span / (0.25 * a.cutoff_mm))) + 1, 2, 2048);
    const double spacing = std::min(20 * a.profile_spacing_mm, a.cutoff_mm / 50);
    const int samples = static_cast<int>(std::floor(span / spacing)) + 1;
    std::vector<double> at(static_cast<std::size_t>(m.cols));
    for (int c = 0; c < m.cols; ++c)
      at[static_cast<std::size_t>(c)] = m.u0_mm + span * c / (m.cols - 1);
    m.ra_um.reserve(static_cast<std::size_t>(m.rows) * static_cast<std::size_t>(m.cols));
    for (int r = 0; r < m.rows; ++r) {
      const double theta = 2 * std::numbers::pi * r / m.rows;
      const std::vector<double> heights = topo.axialProfileUm(theta, m.u0_mm, spacing, samples);
      auto ra = localRa(heights, m.u0_mm, spacing, a.cutoff_mm, at);
      if (!ra)
        return Error{"the roughness map at angle " + formatNumber(theta) +
                     " rad: " + ra.error().message};
      for (double v : *ra) m.ra_um.push_back(static_cast<float>(v));
    }
  }
  // Areal: a patch as long as the profiles, as wide along the circumference, 1/50 of the feed
  // axially (peaks within 0.3 % of the scallop) and a fifth of a cut-off around.
  {
    const double arc_spacing = a.cutoff_mm / 25;
    const int rows = static_cast<int>(std::ceil(length / arc_spacing));
    const double col_spacing = request.areal_spacing_mm;
    const int cols = static_cast<int>(std::ceil(length / col_spacing));
    std::vector<double> field(static_cast<std::size_t>(rows) * cols);
    for (int r = 0; r < rows; ++r) {
      const double theta = r * arc_spacing / cut.radius_mm;
      const std::vector<double> row = topo.axialProfileUm(theta, pz0, col_spacing, cols);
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
    const std::vector<double> bottoms = topo.grooveBottomsUm(0.25 * a.revolutions, revs, per_rev);
    const double rate = per_rev * cut.revolutionsPerSecond();
    if (bottoms.size() > 64) {
      auto peak = dominantFrequency(bottoms, rate, 1.0, 0.45 * rate);
      if (peak && peak->amplitude > 1e-6) {
        a.chatter = *peak;
        a.chatter_wavelength_mm =
            2 * std::numbers::pi * cut.radius_mm * cut.revolutionsPerSecond() / peak->frequency;
      }
    }
  }
  a.roughness_ms = msSince(t0);
  return a;
}

// The patch's cylinder: the spindle axis (a lattice axis through axis_point_mm).
void placePatch(HeightPatch& patch, int axis, const Vec3& axis_point_mm) {
  patch.axis_point_mm = axis_point_mm;
  patch.axis = Vec3(0.0);
  patch.axis[axis] = 1.0;
}

}  // namespace

Result<TurningAnalysis> analyzeTurning(const TurningProcess& t) {
  const TurningCut cut = turningCut(t.pass, t.profile());
  auto topo = TurningTopography::create(cut, t.pass.vibration);
  if (!topo) return topo.error();
  auto a = analyzeRevolvedPass(cut, *topo, turningRequest(t));
  if (a) placePatch(a->patch, t.pass.axis, t.pass.axis_point_mm);
  return a;
}

Result<TurningAnalysis> analyzeGrinding(const GrindingProcess& g) {
  const TurningCut cut = turningCut(g.pass, g.profile());
  auto grit = GritField::create(g.grit, g.pass.finished_radius_mm);
  if (!grit) return grit.error();
  auto topo = TurningTopography::create(cut, g.pass.vibration, std::move(grit).value());
  if (!topo) return topo.error();
  auto a = analyzeRevolvedPass(cut, *topo, grindingRequest(g));
  if (a) placePatch(a->patch, g.pass.axis, g.pass.axis_point_mm);
  return a;
}

}  // namespace dextwin::sim
