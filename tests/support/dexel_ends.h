// Visiting every material end of a TriDexel in tests: its point in the workpiece frame, the end
// itself (tag, normal) and the lattice axis of its ray.
#pragma once

#include "dextwin/sim/kernel/tri_dexel.h"

namespace dextwin::sim {

template <class Visit>
void forEachEnd(const TriDexel& model, Visit&& visit) {
  const GridFrame& f = model.frame();
  DexelGrid::Scratch scratch;
  for (int k = 0; k < 3; ++k) {
    const DexelGrid& g = model.grid(k);
    for (int iv = 0; iv < g.countV(); ++iv) {
      for (int iu = 0; iu < g.countU(); ++iu) {
        const Vec3 base = f.origin_mm + g.rayPoint(iu, iv);
        for (const DexelInterval& s : g.ray(iu, iv, scratch)) {
          for (const DexelEnd& e : {s.lo, s.hi}) {
            Vec3 p = base;
            p[k] = f.origin_mm[k] + f.position(k, e.pos);
            visit(p, e, k);
          }
        }
      }
    }
  }
}

}  // namespace dextwin::sim
