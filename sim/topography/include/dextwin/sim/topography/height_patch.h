// HeightPatch: the micro-topography of one face as a height field of offsets from its nominal
// surface (µm, outward positive: more material), over a cylindrical (angle x axial position) or
// planar parametrisation.
//
// Offsets, never absolute radii: a 0.5 µm feature on a 50 mm radius keeps seven significant
// digits in float (heights are accumulated in double and stored as float offsets).
#pragma once

#include "dextwin/sim/core/math.h"

#include <string>
#include <vector>

namespace dextwin::sim {

enum class PatchParametrisation {
  Cylindrical,  // rows: angles row * 2 pi / rows about the axis (periodic); columns: axial u
  // Planar parameters over a face swept along a straight line (broached, milled): columns are
  // arc length u along `contour_mm`, a polyline in the plane through origin_mm spanned by
  // profile_x and profile_y; rows are positions v along sweep_dir. A flat face has a two-point
  // contour.
  Planar,
};

struct HeightPatch {
  std::string name;
  PatchParametrisation kind = PatchParametrisation::Cylindrical;
  int rows = 0, cols = 0;
  // Columns sample u0_mm ... u1_mm (both included); planar rows sample v0_mm ... v1_mm.
  double u0_mm = 0, u1_mm = 0;
  double v0_mm = 0, v1_mm = 0;
  // Cylindrical: the axis (a point and a unit direction) and the nominal radius.
  Vec3 axis_point_mm{0.0}, axis{0.0, 0.0, 1.0};
  double nominal_radius_mm = 0;
  // Planar: the contour (profile-plane coordinates, mm) and the frame, workpiece frame.
  std::vector<Vec2> contour_mm;
  Vec3 origin_mm{0.0}, profile_x{1.0, 0.0, 0.0}, profile_y{0.0, 1.0, 0.0}, sweep_dir{0.0, 0.0, 1.0};
  std::vector<float> offsets_um;  // rows x cols, row-major

  float at(int row, int col) const {
    return offsets_um[static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
                      static_cast<std::size_t>(col)];
  }
  double colSpacingMm() const { return cols > 1 ? (u1_mm - u0_mm) / (cols - 1) : 0.0; }
  double rowSpacingMm() const { return rows > 1 ? (v1_mm - v0_mm) / (rows - 1) : 0.0; }
};

}  // namespace dextwin::sim
