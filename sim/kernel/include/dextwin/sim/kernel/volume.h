// Volume of a TriDexel as each of its three grids measures it, and their mean.
#pragma once

#include "dextwin/sim/kernel/tri_dexel.h"

#include <array>

namespace dextwin::sim {

struct VolumeEstimate {
  // Each grid's measure: h^2 times the summed lengths of its intervals (the midpoint rule across
  // the rays, exact along them), mm^3.
  std::array<double, 3> grid_mm3{0, 0, 0};
  double mean_mm3 = 0;
  std::size_t intervals = 0;  // all intervals, pristine rays' stock intervals included
};

VolumeEstimate measureVolume(const TriDexel& model);

}  // namespace dextwin::sim
