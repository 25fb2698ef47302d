#include "dextwin/sim/kernel/point_query.h"

#include <cmath>

namespace dextwin::sim {

bool containsPoint(const TriDexel& model, const Vec3& p_mm) {
  const GridFrame& frame = model.frame();
  const Vec3 p = model.toLocal(p_mm);
  for (int k = 0; k < 3; ++k) {
    if (!(p[k] >= 0.0 && p[k] <= frame.rayLength(k))) return false;
  }
  int votes = 0;
  for (int k = 0; k < 3; ++k) {
    const int u = axisU(k), v = axisV(k);
    const int iu =
        std::clamp(static_cast<int>(std::floor(p[u] / frame.h_mm)), 0, frame.cells[u] - 1);
    const int iv =
        std::clamp(static_cast<int>(std::floor(p[v] / frame.h_mm)), 0, frame.cells[v] - 1);
    const double t = p[k];
    DexelGrid::Scratch scratch;
    for (const DexelInterval& d : model.grid(k).ray(iu, iv, scratch)) {
      if (t >= frame.position(k, d.lo.pos) && t <= frame.position(k, d.hi.pos)) {
        ++votes;
        break;
      }
    }
  }
  return votes >= 2;
}

}  // namespace dextwin::sim
