#include "dextwin/sim/kernel/surface_area.h"

#include "dextwin/sim/kernel/normal_codec.h"

#include <cmath>

namespace dextwin::sim {

std::map<std::uint32_t, double> surfaceAreaByTag(const TriDexel& model) {
  std::map<std::uint32_t, double> area;
  const double cell_area = model.frame().h_mm * model.frame().h_mm;
  for (int k = 0; k < 3; ++k) {
    const DexelGrid& g = model.grid(k);
    DexelGrid::Scratch scratch;
    for (int iv = 0; iv < g.countV(); ++iv) {
      for (int iu = 0; iu < g.countU(); ++iu) {
        for (const DexelInterval& d : g.ray(iu, iv, scratch)) {
          area[d.lo.tag] += cell_area * std::abs(decodeNormal(d.lo.normal)[k]);
          area[d.hi.tag] += cell_area * std::abs(decodeNormal(d.hi.normal)[k]);
        }
      }
    }
  }
  return area;
}

}  // namespace dextwin::sim
