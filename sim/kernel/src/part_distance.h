// A convex distance function for each convex part: negative inside, zero on the surface,
// positive outside, with its gradient (the outward surface normal on the surface).
//
// Frustum and Prism use the largest signed distance to their face planes (exact inside and
// opposite a face, an underestimate near edges outside); TorusDisk uses the exact Euclidean
// distance. All are convex, which the general ray/sweep method relies on.
#pragma once

#include "dextwin/sim/kernel/convex_part.h"

namespace dextwin::sim {

// x and the gradient in the tool frame.
double partDistance(const ConvexPart& part, const Vec3& x, Vec3& gradient);

}  // namespace dextwin::sim
