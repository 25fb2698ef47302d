// HeightPatch: the micro-topography of one face as a height field of offsets from its nominal
// surface (µm, outward positive: more material), over a cylindrical (angle x axial position) or
// planar parametrisation.
//
// Offsets, never absolute radii: a 0.5 µm feature on a 50 mm radius keeps seven significant
// digits in float (heights are accumulated in double and stored as float offsets).
#pragma once

#include "dextwin/sim/math.h"

#include <string>
#include <vector>

namespace dextwin::sim {

enum class PatchParametrisation {
  kCylindrical,  // rows: angles row * 2 pi / rows about the axis (periodic); columns: axial u
  kPlanar,       // rows: v; columns: u
};

struct HeightPatch {
  std::string name;
  PatchParametrisation kind = PatchParametrisation::kCylindrical;
  int rows = 0, cols = 0;
  // Columns sample u0_mm ... u1_mm (both included); planar rows sample v0_mm ... v1_mm.
  double u0_mm = 0, u1_mm = 0;
  double v0_mm = 0, v1_mm = 0;
  // Cylindrical: the axis (a point and a unit direction) and the nominal radius.
  Vec3 axis_point_mm{0.0}, axis{0.0, 0.0, 1.0};
  double nominal_radius_mm = 0;
  std::vector<float> offsets_um;  // rows x cols, row-major

  float at(int row, int col) const {
    return offsets_um[static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
                      static_cast<std::size_t>(col)];
  }
  double colSpacingMm() const { return cols > 1 ? (u1_mm - u0_mm) / (cols - 1) : 0.0; }
};

}  // namespace dextwin::sim
