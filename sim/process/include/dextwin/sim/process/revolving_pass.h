// RevolvingPass: what turning and cylindrical grinding share — the workpiece turning about a
// lattice axis while a tool profile travels along it — and the two cuts it becomes: the dexels'
// revolved cut (revolved_cut.h) and the micro-topography's (turning_topography.h).
#pragma once

#include "dextwin/sim/core/math.h"
#include "dextwin/sim/kernel/revolved_cut.h"
#include "dextwin/sim/topography/turning_topography.h"
#include "dextwin/sim/topography/vibration.h"

#include <cstdint>
#include <string>

namespace dextwin::sim {

// The workpiece turns about the spindle axis (lattice axis `axis` through axis_point_mm) at
// spindle_rpm while the tool travels along it from start_mm to end_mm by feed_mm_per_rev per
// revolution (grinding's traverse), from time start_s on, its lowest point on
// finished_radius_mm; the vibration it carries, and the display patch of the face it leaves
// (patch_angles x patch_axial_points).
struct RevolvingPass {
  int axis = 2;  // the spindle axis' lattice axis
  Vec3 axis_point_mm{0.0};
  double spindle_rpm = 0;
  double feed_mm_per_rev = 0;
  double finished_radius_mm = 0;
  double start_mm = 0, end_mm = 0;
  double start_s = 0;
  Vibration vibration;
  std::string patch_name;
  int patch_angles = 359;
  int patch_axial_points = 1000;
};

// The tool's profile in the (axial, radial) half-plane: corner arcs of corner_radius_mm with a
// flat of flat_width_mm between them (a turning insert's nose: no flat; a grinding wheel's rim:
// its width less its two edge radii).
struct RevolvingProfile {
  double corner_radius_mm = 0;
  double flat_width_mm = 0;
};

// The dexels' cheap form of the pass over the full turn: the corner arcs revolved, the travel
// widened by half the flat at each end; its surface gets `tag`.
RevolvedCut revolvedCut(const RevolvingPass& pass, const RevolvingProfile& profile,
                        std::uint32_t tag);

// The micro-topography's description of the pass (the tool's displacement: radial along the
// first other lattice axis, x for a z spindle, y for x, x for y; axial along the spindle).
TurningCut turningCut(const RevolvingPass& pass, const RevolvingProfile& profile);

}  // namespace dextwin::sim
