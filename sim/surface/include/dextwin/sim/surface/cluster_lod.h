// cluster_lod: a level of detail across chunk seams, for views where whole chunks are far below a
// pixel.
//
// A chunk's own levels (mesh_simplify.h) keep every vertex of its seams, so that neighbours at
// any level meet; a chunk therefore never drops below about as many triangles as its seams have
// vertices. For the turning scene at h = 0.1 mm that floor is 461 k triangles in 2266 chunks at
// any error bound, and on llvmpipe every one of them costs both vertex work and a block of
// fragments. A cluster welds the full-resolution triangles of a block of k x k x k chunks and
// simplifies them as one mesh, locking only the block's outer border and its material borders:
// it stands in for all its members at once, and meets every neighbour (a chunk at any level, or
// another cluster) on the same full-resolution seam, so the surface stays closed.
//
// Vertices weld where two copies have the same dual-contouring cell and sheet (vertex_cells) and
// the same packed normal: seam copies merge, split vertices of a sharp edge stay apart. Copies
// that fail to weld only leave a locked border where they are. The cluster's mesh keeps welding
// keys local to its block, so mergeChunks treats it like a chunk.
#pragma once

#include "dextwin/sim/surface/chunk_mesh.h"
#include "dextwin/sim/surface/mesh_simplify.h"

#include <optional>
#include <span>
#include <vector>

namespace dextwin::sim {

struct ClusterMesh {
  glm::ivec3 cluster{0};            // block: chunks cluster * k ... cluster * k + k - 1 per axis
  int chunks_per_side = 0;          // k, its tier (set by the mesher)
  std::uint64_t version = 0;        // the mesher version that made it
  std::vector<glm::ivec3> members;  // the block's chunks with surface
  double error_mm = 0;              // the checked bound of mesh.indices against the members' union
  std::size_t full_triangles = 0;   // the members' full-resolution triangles
  // The simplified union: positions relative to mesh.origin_mm, only the vertices the levels use,
  // welding keys over the block (mesh.first_cell, mesh.cell_stride). mesh.indices and
  // mesh.groups are the finest level (error_mm); mesh.lods the coarser ones that held, by
  // increasing error.
  ChunkMesh mesh;
};

// The cluster of `members` (the non-empty chunks of one block) with a level within each of
// errors_mm (ascending) of their union, checked both ways (lodWithin) with the same halving
// retries as simplifyChunk. A level holds only with fewer triangles than the members' own
// levels at its error (members[k]->lods[i], made for the same errors; their full resolution
// where they have no such level): one with as many would save nothing over drawing them, and
// the halving, which only adds triangles, stops there.
// nullopt where the finest level did not hold (drawing it would save nothing over the members'
// own levels) or where there is no member; a coarser level that did not hold is left out.
std::optional<ClusterMesh> buildCluster(std::span<const ChunkMesh* const> members,
                                        const glm::ivec3& cluster,
                                        std::span<const double> errors_mm,
                                        const MaterialKey& material);

}  // namespace dextwin::sim
