// GridFrame: where the dexel lattice sits and how ray positions are stored (fixed point).
//
// Lattice nodes sit at origin + (i + 0.5) h for i in [0, cells); the rays along each axis run
// through the nodes, so the three dexel directions are the edges of one cubic grid. Coordinates
// inside the kernel are local: workpiece position minus origin_mm, in double. Positions along a ray
// are stored as 32-bit fixed point from the ray's start with a power-of-two step (quantum), so
// their resolution depends on the part's size, never on where it sits.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/core/math.h"

#include <cmath>
#include <cstdint>
#include <string>

namespace dextwin::sim {

// Dexel spacings accepted, mm.
inline constexpr double kMinResolutionMm = 1e-4;
inline constexpr double kMaxResolutionMm = 1e4;

// Empty when h_mm is an accepted dexel spacing; else what is wrong with it.
std::string resolutionProblem(double h_mm);

struct GridFrame {
  Vec3 origin_mm{0.0};
  double h_mm = 0.1;
  glm::ivec3 cells{0};
  Vec3 quantum_mm{0.0};  // fixed-point step along rays of each axis (a power of two)
  Vec3 inverse_quantum{0.0};

  // A lattice over `bounds` with spacing h, shifted by offset_cells (each in [0, 1)) below the
  // bounds' lower corner; fails when the three grids would hold more than max_dexels rays.
  static Result<GridFrame> fit(const Aabb& bounds, double h_mm, const Vec3& offset_cells,
                               std::size_t max_dexels);

  double node(int i) const { return (i + 0.5) * h_mm; }
  double rayLength(int k) const { return cells[k] * h_mm; }
  std::size_t rays(int k) const {
    return static_cast<std::size_t>(cells[axisU(k)]) * static_cast<std::size_t>(cells[axisV(k)]);
  }
  std::size_t dexels() const { return rays(0) + rays(1) + rays(2); }

  // Fixed point along axis k, rounded to nearest, clamped to the ray.
  std::uint32_t quantize(int k, double t_local) const {
    // The quantum is a power of two: multiplying by its inverse is exact.
    const double q = t_local * inverse_quantum[k] + 0.5;  // truncation below rounds to nearest
    if (!(q > 0.0)) return 0;
    if (q >= 4294967295.0) return 4294967295u;
    return static_cast<std::uint32_t>(q);
  }
  double position(int k, std::uint32_t q) const { return q * quantum_mm[k]; }

  // Index range [lo, hi] of nodes whose coordinate lies in [a, b] along axis k (lo > hi: none).
  void nodeRange(int k, double a, double b, int& lo, int& hi) const {
    lo = std::max(0, static_cast<int>(std::ceil(a / h_mm - 0.5)));
    hi = std::min(cells[k] - 1, static_cast<int>(std::floor(b / h_mm - 0.5)));
  }
};

}  // namespace dextwin::sim
