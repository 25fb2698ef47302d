// Unit normals packed into 32 bits (octahedral mapping, 16 bits per coordinate).
//
// Worst-case angular error is 6.5e-5 rad (near the octahedron's face centres); the zero vector
// and non-finite vectors encode as +z.
#pragma once

#include "dextwin/sim/core/math.h"

#include <cstdint>

namespace dextwin::sim {

std::uint32_t encodeNormal(const Vec3& n);
Vec3 decodeNormal(std::uint32_t code);

}  // namespace dextwin::sim
