// Sliver flipping: the clean-up after the levels of detail's simplification (mesh_simplify.h)
// that replaces slivers between collinear locked vertices by flips that keep every border.
#pragma once

#include "dextwin/sim/core/math.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dextwin::sim {

// Flips away, in tris[first ... first + count), every sliver that can be: a triangle
// (a, b, c) whose vertex b lies on its longest edge a-c (its angles at a and c both under
// about 6 degrees, so the one at b is near 180) is flipped with the triangle across a-c,
// (a, b, c) + (a, c, d) -> (a, b, d) + (b, c, d), which keeps every outer edge and so every
// border. A flip is made only where both new triangles face the way the neighbour does and the
// largest angle of the pair shrinks; that makes the triangulation's angles, sorted from the
// largest, decrease at every flip, so no triangulation comes back and the flipping ends.
// Returns the flips made.
std::size_t flipSlivers(std::vector<std::uint32_t>& tris, std::size_t first, std::size_t count,
                        const std::vector<glm::vec3>& positions);

}  // namespace dextwin::sim
