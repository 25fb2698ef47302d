#include "dextwin/sim/grid_frame.h"

#include <sstream>

namespace dextwin::sim {

Result<GridFrame> GridFrame::fit(const Aabb& bounds, double h_mm, const Vec3& offset_cells,
                                 std::size_t max_dexels) {
  if (!(h_mm > 0.0) || !std::isfinite(h_mm)) {
    std::ostringstream m;
    m << "resolution_mm: " << h_mm << " is not a valid dexel spacing (must be > 0)";
    return Error{m.str()};
  }
  GridFrame f;
  f.h_mm = h_mm;
  f.origin_mm = bounds.lo - offset_cells * h_mm;
  for (int k = 0; k < 3; ++k) {
    const double n = (bounds.hi[k] - f.origin_mm[k]) / h_mm;
    if (!(n < 1 << 30)) {
      std::ostringstream m;
      m << "resolution_mm: " << h_mm << " gives " << n << " cells along "
        << "xyz"[k] << "; the most is 2^30";
      return Error{m.str()};
    }
    f.cells[k] = std::max(1, static_cast<int>(std::ceil(n - 1e-9 * std::max(1.0, n))));
    const double length = f.cells[k] * h_mm;
    f.quantum_mm[k] =
        std::ldexp(1.0, static_cast<int>(std::ceil(std::log2(length / 4294967295.0))));
  }
  if (f.dexels() > max_dexels) {
    std::ostringstream m;
    m << "resolution_mm: " << h_mm << " gives " << f.dexels() << " dexels over a " << f.cells.x
      << " x " << f.cells.y << " x " << f.cells.z << " lattice; the limit is " << max_dexels
      << " (coarser resolution or a smaller stock)";
    return Error{m.str()};
  }
  return f;
}

}  // namespace dextwin::sim
