// Mesh deviation: how far a chunk's level of detail lies from its full-resolution mesh, measured
// both ways on sample points (a sampled Hausdorff distance).
#pragma once

#include "dextwin/sim/surface/chunk_mesh.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dextwin::sim {

struct MeshDeviation {
  double full_to_lod_max_mm = 0;  // from the full mesh's vertices to the level's triangles
  double lod_to_full_max_mm = 0;  // from points of the level's triangles to the full mesh
  double rms_mm = 0;              // over all samples of both directions
  std::size_t samples = 0;

  double maxMm() const { return std::max(full_to_lod_max_mm, lod_to_full_max_mm); }
};

// Samples: every vertex the full mesh uses; on the level's triangles, their corners, edge
// midpoints and centroids. Distances are to the nearest triangle of the other mesh of the same
// chunk, so a point near a seam may be credited a little too much (its nearest surface can lie in
// the next chunk): an upper bound.
MeshDeviation lodDeviation(const ChunkMesh& mesh, std::size_t lod);

// Whether `lod_indices` (triangles over the chunk's vertices) lie within bound_mm of the chunk's
// full-resolution mesh both ways, on the samples lodDeviation uses: a check fast enough to run on
// every level the mesher makes (binned triangles, early exits).
bool lodWithin(const ChunkMesh& mesh, const std::vector<std::uint32_t>& lod_indices,
               double bound_mm);

// Distance from p to triangle (a, b, c).
double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace dextwin::sim
