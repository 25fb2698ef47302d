// BroachingAnalysis: what one broaching stroke leaves, as figures — its display height field
// and the tooth that left each cell (the share of the surface each tooth finished), the
// roughness of fine profiles along the stroke (the vibration's marks), areal roughness on the
// display patch where it samples the marks finely enough, and the dominant frequency along the
// stroke.
//
// Sampling along the stroke: 20 samples per shortest wavelength the vibration's modes leave at
// the cutting speed (speed / frequency); for a sampled record, whose content is not known,
// 1 µm (20 samples a period up to speed / 20 µm); without vibration the profiles are flat.
// The dominant frequency is dominantFrequency's strongest component between two periods per
// profile and 0.45 / spacing, over the central (up to) 32768 samples of 8 profiles at arc
// lengths (k + 1/2) / 8 of the patch contour, the strongest of them; its spatial frequency times
// the speed gives Hz.
//
// Roughness: the cut-off is ISO 4288's for the dominant spacing (iso4288CutoffMm of its
// wavelength), 0.8 mm where there is none, stepped down along 8, 2.5, 0.8, 0.25, 0.08 mm until
// 6 cut-offs fit inside the stock's extent along the stroke (none fit: no roughness, a note
// says why). Each of the 8 profiles is 6 cut-offs long, centred in that extent, at the
// sampling above clamped to 50 ... 1000 samples a cut-off (the filter costs O(samples^2) a
// cut-off; a mode shorter than a fiftieth of the cut-off gets fewer than 20 samples a period);
// Ra, Rq, Rz, Rp, Rv are means over the profiles, Rt the largest.
//
// Areal roughness is taken on the display patch itself (rows along the stroke, columns along the
// developed contour) with the profile cut-off, when its row spacing gives at least 10 samples per
// shortest mode wavelength (no modes: always); otherwise, or where arealRoughness refuses the
// sampling, a note says why.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/kernel/stock.h"
#include "dextwin/sim/kernel/tool.h"
#include "dextwin/sim/process/scene.h"
#include "dextwin/sim/topography/broach_topography.h"
#include "dextwin/sim/topography/height_patch.h"
#include "dextwin/sim/topography/profile_trace.h"
#include "dextwin/sim/topography/roughness.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dextwin::sim {

// The cells of the display patch a tooth finished.
struct ToothShare {
  std::uint32_t tooth_id = 0;
  std::int64_t cells = 0;
  double share = 0;  // of all the patch's cells
};

struct BroachingAnalysis {
  std::string patch_name;
  HeightPatch patch;                       // the display patch (patch_rows x patch_cols)
  std::vector<std::uint32_t> patch_teeth;  // its cells' teeth, row-major (kNoTooth: none)
  std::int64_t uncut_cells = 0;
  std::vector<ToothShare> tooth_shares;  // in the broach's tooth order
  bool clipped = false;                  // the stock's cross-section was known (a box along a
                                         // lattice axis) and the contour clipped to it
  int contour_pieces = 0;                // the patch's is the longest
  double contour_length_mm = 0;
  double stroke_inside_mm = 0;  // the patch's extent along the stroke

  double shortest_wavelength_mm = 0;  // of the modes at the cutting speed; 0: none known
  double spectrum_spacing_mm = 0;
  int spectrum_samples = 0;
  int profiles = 0;
  double profile_spacing_mm = 0;
  double cutoff_mm = 0;
  std::optional<ProfileRoughness> roughness;  // Ra..Rv: mean over the profiles; Rt: the largest
  std::vector<ProfileRoughness> profile_roughness;  // each profile's figures
  std::vector<ProfileTrace> profile_traces;         // the profiles along the stroke
  std::string roughness_note;                       // why there is none
  double patch_samples_per_mark = 0;  // row spacing vs the shortest wavelength (0: none)
  std::optional<ArealRoughness> areal;
  std::string areal_note;
  // The strongest component along the stroke: frequency in cycles per mm, amplitude µm.
  std::optional<SpectralPeak> dominant;
  double dominant_frequency_hz = 0, dominant_wavelength_mm = 0;
  // The largest |height| on the display patch and the profiles, µm.
  double form_error_bound_um = 0;
  double cutting_time_s = 0;  // stroke / speed
  double setup_ms = 0, patch_ms = 0, roughness_ms = 0;
};

// Errors: BroachTopography::create's and patch's (field and value named).
Result<BroachingAnalysis> analyzeBroaching(const BroachingProcess& process,
                                           const std::vector<BroachToothShape>& teeth,
                                           const Stock& stock);

}  // namespace dextwin::sim
