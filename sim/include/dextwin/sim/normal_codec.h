// Unit normals packed into 32 bits (octahedral mapping, 16 bits per coordinate).
//
// Worst-case angular error is about 4e-5 rad; the zero vector encodes as +z.
#pragma once

#include "dextwin/sim/math.h"

#include <cstdint>

namespace dextwin::sim {

std::uint32_t encodeNormal(const Vec3& n);
Vec3 decodeNormal(std::uint32_t code);

}  // namespace dextwin::sim
