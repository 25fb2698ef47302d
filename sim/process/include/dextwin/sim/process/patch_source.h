// PatchSource: one analysed surface of a scene — the process that made it, its display height
// patch, its roughness profiles, its Ra and, on a revolved face, its local Ra map — what the
// renderer's textures, the patch files and the report read. It points into the analysis it was
// made from, which must outlive it.
#pragma once

#include "dextwin/sim/process/broaching_analysis.h"
#include "dextwin/sim/process/turning_analysis.h"
#include "dextwin/sim/topography/height_patch.h"
#include "dextwin/sim/topography/local_roughness.h"
#include "dextwin/sim/topography/profile_trace.h"

#include <cstddef>
#include <vector>

namespace dextwin::sim {

struct PatchSource {
  std::size_t process = 0;  // the process's index in the scene
  const HeightPatch* patch = nullptr;
  const std::vector<ProfileTrace>* profiles = nullptr;  // null or empty: none
  float ra_um = 0;                                      // 0: not measured
  const RoughnessMap* ra_map = nullptr;                 // null: none
};

// A turning or grinding process's surface: its Ra and local Ra map.
PatchSource patchSource(std::size_t process, const TurningAnalysis& analysis);
// A broaching process's surface: its Ra where the sampling supports one (else 0).
PatchSource patchSource(std::size_t process, const BroachingAnalysis& analysis);

}  // namespace dextwin::sim
