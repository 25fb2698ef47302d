// Cross-section queries on parts of revolution (Frustum, TorusDisk) in cylindrical coordinates:
// radius rho about the tool axis, height zeta along it.
//
// Profile normals are unit 2-vectors (radial component, axial component) of the part's outward
// surface normal.
#pragma once

#include "dextwin/sim/kernel/convex_part.h"

namespace dextwin::sim {

// The heights where the part reaches radius delta or more: [lo, hi] and the profile normals there.
struct AxialSpan {
  double lo = 0, hi = 0;
  Vec2 n_lo{0, -1}, n_hi{0, 1};
};

bool axialSpan(const Frustum& f, double delta, AxialSpan& out);
bool axialSpan(const TorusDisk& t, double delta, AxialSpan& out);

// The radius of the cross-section at height zeta and the profile normal of its rim.
bool radiusAt(const Frustum& f, double zeta, double& rho, Vec2& normal);
bool radiusAt(const TorusDisk& t, double zeta, double& rho, Vec2& normal);

// The largest cross-section radius over heights [za, zb] and a height where it is reached.
bool maxRadius(const Frustum& f, double za, double zb, double& rho, double& zeta);
bool maxRadius(const TorusDisk& t, double za, double zb, double& rho, double& zeta);

}  // namespace dextwin::sim
