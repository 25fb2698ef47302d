// localRa: where along a profile it is rough. The Ra of the roughness profile (the heights minus
// their ISO 16610-21 Gaussian mean line, gaussianMeanLine in roughness.h) within one cut-off
// around each of a set of positions: a running Ra, so that chatter or a worn tooth on part of a
// face shows as a rougher region rather than being averaged into the face's one figure.
//
// Heights in um, positions and lengths in mm.
#pragma once

#include "dextwin/sim/core/error.h"

#include <span>
#include <vector>

namespace dextwin::sim {

// Local Ra over a revolved face: rows at equally spaced angles (row r at r * 2 pi / rows about
// the axis, as HeightPatch's cylindrical rows), columns at equally spaced axial positions
// u0_mm ... u1_mm (both included), each the localRa of the axial profile at that angle.
struct RoughnessMap {
  int rows = 0, cols = 0;
  double u0_mm = 0, u1_mm = 0;
  double cutoff_mm = 0;      // of the Gaussian filter and the window
  std::vector<float> ra_um;  // rows x cols, row-major

  float at(int row, int col) const {
    return ra_um[static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
                 static_cast<std::size_t>(col)];
  }
};

// The local Ra (um) of a profile sampled every spacing_mm from u0_mm, at each of `at_mm`: the
// mean of |r| weighted by a Gaussian of sigma a quarter cut-off around it (to 3 sigma, cut short
// by the profile's ends; a position outside the profile takes its nearer end), where r is the
// heights minus their Gaussian mean line of cut-off cutoff_mm. So a running Ra over about one
// cut-off: a box window of one cut-off would ripple by a few per cent with the phase of feed
// marks whose spacing does not divide it (0.8 mm over 0.14 mm marks: +-3 %), the Gaussian by
// far less. On a uniform texture it is the profile's Ra (profileRoughness in roughness.h) within
// about 1 %, and within about 3 % in the first and last half cut-off, where the mean line is a
// regression.
//
// Errors (field and value named): spacing_mm or cutoff_mm not finite and > 0, a cut-off of fewer
// than kMinSamplesPerCutoff samples, fewer than 2 heights, a non-finite height or position.
Result<std::vector<double>> localRa(std::span<const double> heights_um, double u0_mm,
                                    double spacing_mm, double cutoff_mm,
                                    std::span<const double> at_mm);

}  // namespace dextwin::sim
