// TriangleMesh: one indexed triangle mesh of the whole surface in world coordinates (double),
// welded across chunk seams and sharp-edge splits — the form for export and measurement.
#pragma once

#include "dextwin/sim/core/math.h"
#include "dextwin/sim/surface/chunk_mesh.h"

#include <cstdint>
#include <vector>

namespace dextwin::sim {

struct TriangleMesh {
  std::vector<Vec3> positions_mm;      // world
  std::vector<glm::vec3> normals;      // unit, per vertex
  std::vector<std::uint32_t> indices;  // 3 per triangle, counter-clockwise seen from outside
  std::vector<std::uint32_t> triangle_tags;

  std::size_t triangleCount() const { return indices.size() / 3; }
  std::size_t vertexCount() const { return positions_mm.size(); }
};

// Which triangles of a snapshot to merge: the full-resolution mesh, or level of detail `lod` of
// every chunk (a chunk without that level contributes its full-resolution triangles).
struct MergeOptions {
  int lod = -1;  // -1: full resolution
};

// Merges a snapshot into one mesh: vertices of one dual-contouring cell and sheet become one vertex
// (its normal the normalised sum of its split copies' normals), in cell order, so the result does
// not depend on how the surface was chunked.
TriangleMesh mergeChunks(const MeshSnapshot& snapshot, const MergeOptions& options = {});

}  // namespace dextwin::sim
