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
//
// A nose radius of 0 (a sharp-nosed tool, or a grinding wheel with sharp rims) sweeps a rectangle
// in the (axial, radial) half-plane: everything beyond the radius strictly between the travel's
// ends, closed by flat end faces across the axis (normals along the axis).
//
// A partial turn (live samples: a batch covering less than one revolution) revolves the profile
// only over the workpiece angles [angle0_rad, angle1_rad] about the spindle axis. Angles are
// measured about the spindle axis from the first other lattice axis towards the second, in the
// lattice's cyclic order (right-handed about the spindle axis):
//   spindle z: atan2(y - y_axis, x - x_axis)
//   spindle x: atan2(z - z_axis, y - y_axis)
//   spindle y: atan2(x - x_axis, z - z_axis)
// The removed region is the full turn's within the closed wedge of those angles; the wedge's flat
// side faces give their plane normals (pointing into the wedge) and the cut's tag. A ray along
// the axis is cut iff its angle lies in the wedge; a ray across it meets the wedge in at most two
// ranges, and those meet the region beyond the profile in at most three pieces. Spans
// angle1_rad - angle0_rad of 2 pi or more are the full turn (exactly its code path).
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/kernel/tri_dexel.h"

#include <cstdint>
#include <numbers>
#include <string>

namespace dextwin::sim {

inline constexpr double kFullTurnRad = 2.0 * std::numbers::pi;

struct RevolvedCut {
  int axis = 2;                     // the spindle axis' direction: lattice axis 0 (x), 1 (y), 2 (z)
  Vec3 axis_point_mm{0.0};          // a point of the spindle axis, workpiece frame
  double radius_mm = 0;             // finished radius (the nose's lowest point)
  double nose_radius_mm = 0;        // >= 0; 0: a sharp corner (rectangular profile)
  double start_mm = 0, end_mm = 0;  // the nose centre's travel along the axis (either order)
  // The workpiece angles revolved over, by the convention above: angle1_rad >= angle0_rad, the
  // pair shifted together by any multiple of 2 pi alike; equal angles remove nothing. The default
  // is the full turn.
  double angle0_rad = 0;
  double angle1_rad = kFullTurnRad;
  std::uint32_t tag = 0;  // of the surface it leaves

  bool fullTurn() const { return angle1_rad - angle0_rad >= kFullTurnRad; }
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
