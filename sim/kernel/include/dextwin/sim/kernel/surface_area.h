// Surface area of a TriDexel by tag, from its dexel ends and their normals.
//
// A surface element with unit normal n is crossed by |n_k| / h^2 rays of grid k per unit area;
// weighting each end of grid k by h^2 |n_k| makes the three grids together count every element
// once (sum over k of n_k^2 = 1), with no division by a grazing |n_k|.
#pragma once

#include "dextwin/sim/kernel/tri_dexel.h"

#include <cstdint>
#include <map>

namespace dextwin::sim {

// Area in mm^2 per tag (StockFace values and cut-record tags).
std::map<std::uint32_t, double> surfaceAreaByTag(const TriDexel& model);

}  // namespace dextwin::sim
