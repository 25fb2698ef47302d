#include "dextwin/sim/kernel/grid_frame.h"

#include "dextwin/sim/core/format.h"

#include <string>

namespace dextwin::sim {

std::string resolutionProblem(double h_mm) {
  if (h_mm >= kMinResolutionMm && h_mm <= kMaxResolutionMm) return {};
  return formatNumber(h_mm) + " is not a dexel spacing this kernel takes (from " +
         formatNumber(kMinResolutionMm) + " to " + formatNumber(kMaxResolutionMm) + " mm)";
}

Result<GridFrame> GridFrame::fit(const Aabb& bounds, double h_mm, const Vec3& offset_cells,
                                 std::size_t max_dexels) {
  if (const std::string problem = resolutionProblem(h_mm); !problem.empty()) {
    return Error{"resolution_mm: " + problem};
  }
  GridFrame f;
  f.h_mm = h_mm;
  f.origin_mm = bounds.lo - offset_cells * h_mm;
  for (int k = 0; k < 3; ++k) {
    const double n = (bounds.hi[k] - f.origin_mm[k]) / h_mm;
    if (!(n < 1 << 30)) {
      return Error{"resolution_mm: " + formatNumber(h_mm) + " gives " + formatNumber(n, 6) +
                   " cells along " + "xyz"[k] + "; the most is 2^30"};
    }
    f.cells[k] = std::max(1, static_cast<int>(std::ceil(n - 1e-9 * std::max(1.0, n))));
    const double length = f.cells[k] * h_mm;
    const int e = static_cast<int>(std::ceil(std::log2(length / 4294967295.0)));
    f.quantum_mm[k] = std::ldexp(1.0, e);
    f.inverse_quantum[k] = std::ldexp(1.0, -e);
  }
  if (f.dexels() > max_dexels) {
    return Error{"resolution_mm: " + formatNumber(h_mm) + " gives " + std::to_string(f.dexels()) +
                 " dexels over a " + std::to_string(f.cells.x) + " x " + std::to_string(f.cells.y) +
                 " x " + std::to_string(f.cells.z) + " lattice; the limit is " +
                 std::to_string(max_dexels) + " (coarser resolution or a smaller stock)"};
  }
  return f;
}

}  // namespace dextwin::sim
