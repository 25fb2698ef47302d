// ProfileTrace: one sampled roughness profile of a surface — heights in µm at equally spaced
// positions u along a line of the face (an axial line at a workpiece angle for turning).
#pragma once

#include <string>
#include <vector>

namespace dextwin::sim {

struct ProfileTrace {
  std::string label;     // names the profile among its patch's (unique within one export)
  double angle_rad = 0;  // where it lies around the axis (0 where that means nothing)
  double u0_mm = 0;      // heights_um[i] is at u0_mm + i * spacing_mm
  double spacing_mm = 0;
  std::vector<double> heights_um;  // offsets from the nominal surface, outward positive
};

}  // namespace dextwin::sim
