// formatNumber: how dextwin writes a number into a message a person reads — the shortest text
// that reads back as the same double (so an error shows the exact value refused), or a derived
// quantity to a number of significant digits; "inf", "-inf" and "nan" as such; vectors as
// "(x, y, z)".
#pragma once

#include "dextwin/sim/core/math.h"

#include <string>

namespace dextwin::sim {

std::string formatNumber(double value);
// A float's shortest form as a float (0.1f reads "0.1").
std::string formatNumber(float value);
// To `significant_digits` (1 ... 17), as printf's %g: for figures computed from the input, whose
// last digits are rounding.
std::string formatNumber(double value, int significant_digits);
std::string formatVector(const Vec2& v);
std::string formatVector(const Vec3& v);

}  // namespace dextwin::sim
