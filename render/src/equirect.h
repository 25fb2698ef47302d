// equirect: the texels of an equirectangular map (rows top-first) as directions and solid angles,
// in environment.glsl's mapping (u = 0.5 - phi / 2 pi, v = theta / pi; world z up), and their
// luminance: what the CPU-side readers of a map (its SH projection, its lights and sources)
// share. Internal to dextwin_render.
#pragma once

#include <glm/vec3.hpp>

#include <cmath>

namespace dextwin::render::equirect {

inline constexpr double kPi = 3.14159265358979323846;

// Rec. 709 luminance of a linear RGB triple.
inline double luminance(const float* rgb) {
  return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

// The solid angle of one texel of `row` (exact: the band between its rows' polar angles).
inline double texelSolidAngle(int row, int width, int height) {
  return (2.0 * kPi / width) * (std::cos(kPi * row / height) - std::cos(kPi * (row + 1) / height));
}

// The unit direction through the centre of texel (col, row).
inline glm::dvec3 texelDirection(int col, int row, int width, int height) {
  const double theta = kPi * (row + 0.5) / height;
  const double phi = (0.5 - (col + 0.5) / width) * 2.0 * kPi;
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

}  // namespace dextwin::render::equirect
