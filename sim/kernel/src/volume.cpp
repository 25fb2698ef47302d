#include "dextwin/sim/kernel/volume.h"

#include <cstdint>

namespace dextwin::sim {

VolumeEstimate measureVolume(const TriDexel& model) {
  VolumeEstimate est;
  const GridFrame& frame = model.frame();
  const double cell_area = frame.h_mm * frame.h_mm;
  for (int k = 0; k < 3; ++k) {
    const DexelGrid& g = model.grid(k);
    DexelGrid::Scratch scratch;
    // Integer sums of fixed-point lengths: exact, and the same whatever the order.
    std::uint64_t total = 0;  // at most rays * 2^32 < 2^64
    for (int iv = 0; iv < g.countV(); ++iv) {
      for (int iu = 0; iu < g.countU(); ++iu) {
        for (const DexelInterval& iv_ : g.ray(iu, iv, scratch)) {
          total += iv_.hi.pos - iv_.lo.pos;
          ++est.intervals;
        }
      }
    }
    est.grid_mm3[k] = static_cast<double>(total) * frame.quantum_mm[k] * cell_area;
  }
  est.mean_mm3 = (est.grid_mm3[0] + est.grid_mm3[1] + est.grid_mm3[2]) / 3.0;
  return est;
}

}  // namespace dextwin::sim
