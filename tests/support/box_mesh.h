// A box as a TriangleMesh for tests: 8 corners, two outward triangles per face.
#pragma once

#include "dextwin/sim/surface/triangle_mesh.h"

#include <array>
#include <cstdint>

namespace dextwin::sim {

// The corner quads of a box, counter-clockwise seen from outside, with corner i at
// (i & 1, (i >> 1) & 1, (i >> 2) & 1): faces -z, +z, -y, +y, -x, +x.
inline constexpr std::array<std::array<std::uint32_t, 4>, 6> kBoxQuads = {{
    {0, 2, 3, 1},
    {4, 5, 7, 6},
    {0, 1, 5, 4},
    {2, 6, 7, 3},
    {0, 4, 6, 2},
    {1, 3, 7, 5},
}};

// The box [origin, origin + size]; face f's two triangles get tag face_tags[f] (no normals).
inline TriangleMesh boxMesh(const Vec3& origin_mm, const Vec3& size_mm,
                            const std::array<std::uint32_t, 6>& face_tags) {
  TriangleMesh mesh;
  for (std::uint32_t i = 0; i < 8; ++i) {
    mesh.positions_mm.push_back(origin_mm + size_mm * Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  }
  for (std::uint32_t f = 0; f < 6; ++f) {
    const auto& q = kBoxQuads[f];
    mesh.indices.insert(mesh.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
    mesh.triangle_tags.insert(mesh.triangle_tags.end(), {face_tags[f], face_tags[f]});
  }
  return mesh;
}

}  // namespace dextwin::sim
