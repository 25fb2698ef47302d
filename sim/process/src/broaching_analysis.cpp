#include "dextwin/sim/process/broaching_analysis.h"

#include "dextwin/sim/core/format.h"
#include "dextwin/sim/core/stopwatch.h"
#include "dextwin/sim/process/turning_analysis.h"  // iso4288CutoffMm

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <unordered_map>

namespace dextwin::sim {
namespace {

std::vector<double> heightsUm(const std::vector<BroachHeight>& profile) {
  std::vector<double> out(profile.size());
  for (std::size_t k = 0; k < profile.size(); ++k) out[k] = profile[k].height_um;
  return out;
}

constexpr int kProfiles = 8;
constexpr int kMaxSpectrumSamples = 1 << 15;
constexpr double kSampledSpacingMm = 1e-3;
constexpr double kIsoCutoffsMm[] = {8.0, 2.5, 0.8, 0.25, 0.08};

}  // namespace

Result<BroachingAnalysis> analyzeBroaching(const BroachingProcess& process,
                                           const std::vector<BroachToothShape>& teeth,
                                           const Stock& stock) {
  using Clock = std::chrono::steady_clock;
  auto t0 = Clock::now();
  auto topo = BroachTopography::create(teeth, process.motion,
                                       broachStockSection(stock, process.motion.start));
  if (!topo) return topo.error();
  BroachingAnalysis a;
  a.setup_ms = msSince(t0);
  a.patch_name = process.patch_name;
  a.clipped = topo->clipped();
  a.contour_pieces = static_cast<int>(topo->contours().size());
  a.contour_length_mm = topo->contourLengthMm();
  a.stroke_inside_mm = topo->v1Mm() - topo->v0Mm();
  a.cutting_time_s = process.motion.stroke_mm / process.motion.speed_mm_per_s;

  t0 = Clock::now();
  auto patch = topo->patch(process.patch_name, process.patch_rows, process.patch_cols);
  if (!patch) return patch.error();
  a.patch_ms = msSince(t0);
  a.patch = std::move(patch->patch);
  a.patch_teeth = std::move(patch->tooth_ids);
  a.uncut_cells = patch->uncut_cells;
  std::unordered_map<std::uint32_t, std::size_t> share_of;
  for (const BroachToothShape& t : teeth) {
    share_of[t.tooth_id] = a.tooth_shares.size();
    a.tooth_shares.push_back({t.tooth_id, 0, 0.0});
  }
  for (std::uint32_t id : a.patch_teeth) {
    const auto it = share_of.find(id);
    if (it != share_of.end()) ++a.tooth_shares[it->second].cells;
  }
  for (ToothShare& s : a.tooth_shares) {
    s.share = static_cast<double>(s.cells) / static_cast<double>(a.patch_teeth.size());
  }
  for (float h : a.patch.offsets_um) {
    a.form_error_bound_um = std::max(a.form_error_bound_um, std::abs(static_cast<double>(h)));
  }

  t0 = Clock::now();
  const double speed = process.motion.speed_mm_per_s;
  for (const VibrationMode& m : process.motion.vibration.modes()) {
    if (m.frequency_hz > 0 && m.amplitude_um != 0) {
      const double wl = speed / m.frequency_hz;
      a.shortest_wavelength_mm =
          a.shortest_wavelength_mm == 0 ? wl : std::min(a.shortest_wavelength_mm, wl);
    }
  }
  const bool marks = a.shortest_wavelength_mm > 0 || topo->sampledVibration();
  const double v0 = topo->v0Mm(), extent = a.stroke_inside_mm;
  const double length = topo->contourLengthMm();
  a.profiles = kProfiles;

  // The dominant component along the stroke.
  if (marks) {
    double spacing = a.shortest_wavelength_mm > 0 ? a.shortest_wavelength_mm / 20 : 1.0;
    if (topo->sampledVibration()) spacing = std::min(spacing, kSampledSpacingMm);
    const double fit = std::floor(extent / spacing) + 1;
    const int n = static_cast<int>(std::min<double>(kMaxSpectrumSamples, fit));
    a.spectrum_spacing_mm = spacing;
    a.spectrum_samples = n;
    if (n >= 64) {
      const double start = v0 + 0.5 * (extent - (n - 1) * spacing);
      const double lo = 2.0 / ((n - 1) * spacing), hi = 0.45 / spacing;
      for (int k = 0; k < kProfiles; ++k) {
        const std::vector<double> h =
            heightsUm(topo->strokeProfile(length * (k + 0.5) / kProfiles, start, spacing, n));
        for (double x : h) a.form_error_bound_um = std::max(a.form_error_bound_um, std::abs(x));
        auto peak = dominantFrequency(h, 1.0 / spacing, lo, hi);
        if (peak && peak->amplitude > 1e-6 &&
            (!a.dominant || peak->amplitude > a.dominant->amplitude)) {
          a.dominant = *peak;
        }
      }
      if (a.dominant) {
        a.dominant_frequency_hz = a.dominant->frequency * speed;
        a.dominant_wavelength_mm = 1.0 / a.dominant->frequency;
      }
    }
  }

  // Profile roughness along the stroke.
  a.cutoff_mm = a.dominant ? iso4288CutoffMm(a.dominant_wavelength_mm) : 0.8;
  while (6 * a.cutoff_mm > extent && a.cutoff_mm > kIsoCutoffsMm[4]) {
    double next = a.cutoff_mm;
    for (double c : kIsoCutoffsMm) {
      if (c < a.cutoff_mm) {
        next = c;
        break;
      }
    }
    a.cutoff_mm = next;
  }
  if (6 * a.cutoff_mm > extent) {
    a.roughness_note = "the stroke inside the stock (" + formatNumber(extent, 6) +
                       " mm) is shorter than 6 cut-offs of " + formatNumber(a.cutoff_mm, 6) + " mm";
  } else {
    double spacing = a.spectrum_spacing_mm > 0 ? a.spectrum_spacing_mm : a.cutoff_mm / 500;
    spacing = std::clamp(spacing, a.cutoff_mm / 1000, a.cutoff_mm / 50);
    const int per_cutoff = static_cast<int>(std::lround(a.cutoff_mm / spacing));
    int n = 6 * per_cutoff;
    while (n > 1 && (n - 1) * spacing > extent) --n;  // rounding at the very edge
    a.profile_spacing_mm = spacing;
    RoughnessSettings settings;
    settings.cutoff_mm = a.cutoff_mm;
    const double start = v0 + 0.5 * (extent - (n - 1) * spacing);
    for (int k = 0; k < kProfiles; ++k) {
      const double u = length * (k + 0.5) / kProfiles;
      std::vector<double> h = heightsUm(topo->strokeProfile(u, start, spacing, n));
      std::vector<double> mm(h.size());
      for (std::size_t i = 0; i < h.size(); ++i) {
        a.form_error_bound_um = std::max(a.form_error_bound_um, std::abs(h[i]));
        mm[i] = 1e-3 * h[i];
      }
      auto r = profileRoughness(mm, spacing, settings);
      if (!r) {
        a.roughness_note = r.error().message;
        break;
      }
      a.profile_roughness.push_back(*r);
      // Along the stroke at contour position u (the trace's u0 is the stroke position).
      a.profile_traces.push_back(
          {"stroke_at_" + formatNumber(u, 6) + "_mm", 0.0, start, spacing, std::move(h)});
      if (k == kProfiles - 1) a.roughness = meanOverProfiles(a.profile_roughness);
    }
  }

  // Areal roughness on the display patch.
  const double row_spacing = a.patch.rowSpacingMm();
  if (a.shortest_wavelength_mm > 0 && row_spacing > 0) {
    a.patch_samples_per_mark = a.shortest_wavelength_mm / row_spacing;
  }
  if (a.shortest_wavelength_mm > 0 && a.patch_samples_per_mark < 10) {
    a.areal_note =
        "the patch's row spacing (" + formatNumber(row_spacing, 6) + " mm) gives " +
        formatNumber(a.patch_samples_per_mark, 6) + " samples per shortest vibration mark (" +
        formatNumber(a.shortest_wavelength_mm, 6) + " mm); areal roughness needs at least 10";
  } else {
    std::vector<double> field(a.patch.offsets_um.size());
    for (std::size_t i = 0; i < field.size(); ++i) field[i] = 1e-3 * a.patch.offsets_um[i];
    auto areal = arealRoughness(field, a.patch.rows, a.patch.cols, row_spacing,
                                a.patch.colSpacingMm(), false, a.cutoff_mm);
    if (areal) {
      a.areal = *areal;
    } else {
      a.areal_note = areal.error().message;
    }
    if (topo->sampledVibration() && a.areal) {
      a.areal_note = "a sampled vibration's wavelengths are not known; the patch is taken as is";
    }
  }
  a.roughness_ms = msSince(t0);
  return a;
}

}  // namespace dextwin::sim
