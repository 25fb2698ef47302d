// TurningAnalysis: what one turning (or cylindrical grinding) process leaves, as figures — its
// display height field, the roughness of fine axial profiles (the cut-off chosen from the feed as
// ISO 4288 does), areal roughness on a fine patch, the dominant chatter along the tool's path, and
// the bound on how far the true surface lies from the dexels' revolved cut.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/process/scene.h"
#include "dextwin/sim/topography/height_patch.h"
#include "dextwin/sim/topography/local_roughness.h"
#include "dextwin/sim/topography/profile_trace.h"
#include "dextwin/sim/topography/roughness.h"
#include "dextwin/sim/topography/turning_topography.h"

#include <optional>
#include <string>
#include <vector>

namespace dextwin::sim {

// ISO 4288's cut-off for a periodic profile of mean spacing rsm_mm: 0.08, 0.25, 0.8, 2.5 or 8 mm.
double iso4288CutoffMm(double rsm_mm);

struct TurningAnalysis {
  std::string patch_name;
  HeightPatch patch;       // the display patch (the process's angles x axial points)
  PatchSampling sampling;  // of the display patch: aliased when it cannot show the feed marks
  double cutoff_mm = 0;
  int profiles = 0;               // axial profiles evaluated, at equally spaced angles
  double profile_spacing_mm = 0;  // 1/500 of the feed
  ProfileRoughness roughness;     // Ra, Rq, Rz: mean over the profiles; Rt: the largest
  ArealRoughness areal;           // a patch of 6 cut-offs square at mid pass
  // The profiles themselves (µm from the nominal radius), labelled axial_0, axial_1, ...
  std::vector<ProfileTrace> profile_traces;
  std::vector<ProfileRoughness> profile_roughness;  // each trace's figures
  // Where on the face it is rough: the local Ra (one cut-off around each point) over the
  // display patch's axial range, 16 angles, a column every quarter cut-off (at most 2048), from
  // axial profiles sampled every 20 profile spacings (25 samples a feed mark in turning) or 50
  // samples a cut-off, whichever is finer.
  RoughnessMap ra_map;
  // Along the tool's path (the groove bottoms): the strongest component between 1 Hz and the
  // Nyquist frequency of 359 samples a revolution; the wavelength it leaves along the surface.
  std::optional<SpectralPeak> chatter;
  double chatter_wavelength_mm = 0;
  // The revolved cut puts the dexel surface on the nominal groove bottoms; the true surface lies
  // within this of it: the largest offset from the nominal radius found on the display patch and
  // the fine profiles (sampled, so a peak between samples can add up to about the slope there
  // times half a sample spacing), µm.
  double form_error_bound_um = 0;
  double revolutions = 0, cutting_time_s = 0;
  double patch_ms = 0, roughness_ms = 0;
};

Result<TurningAnalysis> analyzeTurning(const TurningProcess& turning);
// The same figures for a cylindrical grinding traverse: the wheel's profile, plus its grit.
Result<TurningAnalysis> analyzeGrinding(const GrindingProcess& grinding);

}  // namespace dextwin::sim
