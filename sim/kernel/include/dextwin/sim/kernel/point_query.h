// Point membership: whether a workpiece-frame point lies inside the TriDexel's material.
#pragma once

#include "dextwin/sim/kernel/tri_dexel.h"

namespace dextwin::sim {

// Each grid answers from the ray nearest the point (is the point's coordinate along that ray
// inside one of its intervals); the majority of the three answers wins. Points outside the
// lattice are outside.
bool containsPoint(const TriDexel& model, const Vec3& p_mm);

}  // namespace dextwin::sim
