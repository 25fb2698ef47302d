// RevolvedCut: what a turning pass removes from a TriDexel when the tool's deviations from its
// nominal path stay below the dexel spacing — the exact cheap form of the helical sweep.
//
// The workpiece turns many times per axial step of the tool, so the helix of the nose sweeps the
// nose profile revolved about the spindle axis and moved along the feed: everything beyond the
// finished radius over the pass, closed at both ends by the nose arc revolved (a quarter torus)
// and, beyond the nose centre's radius, by the flanks of a round insert of the nose's width. What
// the dexels cannot hold — the feed scallop of height r - sqrt(r^2 - f^2 / 4) (3.1 µm for the
// standard scene) and vibrations below h — is the micro-topography's (turning_topography.h); the
// dexel surface lies on the groove bottoms, so that scallop bounds its deviation. Rays along the
// spindle axis and across it are intersected in closed form; the spindle axis must lie along a
// lattice axis.
#pragma once

#include "dextwin/sim/error.h"
#include "dextwin/sim/tri_dexel.h"

#include <cstdint>

namespace dextwin::sim {

struct RevolvedCut {
  int axis = 2;             // the spindle axis' direction: lattice axis 0 (x), 1 (y), 2 (z)
  Vec3 axis_point_mm{0.0};  // a point of the spindle axis, workpiece frame
  double radius_mm = 0;     // finished radius (the nose's lowest point)
  double nose_radius_mm = 0;
  double start_mm = 0, end_mm = 0;  // the nose centre's travel along the axis (either order)
  std::uint32_t tag = 0;            // of the surface it leaves

  // Empty when valid; else what is wrong (field and value).
  std::string problem() const;
};

struct RevolvedCutStats {
  std::uint64_t ray_tests = 0;
  std::uint64_t interval_updates = 0;  // rays whose intervals changed
};

// Cuts in parallel over blocks of rows on `threads` threads; the dexels are the same bit for bit
// whatever the thread count (each ray is cut once, independently).
Result<RevolvedCutStats> cutRevolved(TriDexel& model, const RevolvedCut& cut, int threads = 1);

}  // namespace dextwin::sim
