#include "dextwin/sim/process/patch_source.h"

namespace dextwin::sim {

PatchSource patchSource(std::size_t process, const TurningAnalysis& analysis) {
  return {process, &analysis.patch, &analysis.profile_traces,
          static_cast<float>(analysis.roughness.Ra_um), &analysis.ra_map};
}

PatchSource patchSource(std::size_t process, const BroachingAnalysis& analysis) {
  const float ra_um = analysis.roughness ? static_cast<float>(analysis.roughness->Ra_um) : 0.0f;
  return {process, &analysis.patch, &analysis.profile_traces, ra_um, nullptr};
}

}  // namespace dextwin::sim
