// ChunkMesh: the surface of one chunk of the lattice as an immutable, versioned render mesh, and
// MeshSnapshot, the set of chunk meshes a renderer draws at one scene version.
//
// Positions are floats relative to the chunk's own origin (a few mm at most), so their precision
// is that of the lattice wherever the part sits. Triangles are sorted by tag: each TagRange is a
// run of triangles made from dexel ends of one tag (stock face or cut record), so a renderer can
// draw them grouped by material. Vertices split where a cell's normals fall into different
// clusters (sharp edges, see dual_contouring.h); vertex_cells names the dual-contouring cell and
// sheet each vertex belongs to, so split vertices and the copies of seam vertices in neighbouring
// chunks weld back into one.
#pragma once

#include "dextwin/sim/core/math.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace dextwin::sim {

// A run of triangles (indices first_index ... first_index + index_count - 1) of one tag.
struct TagRange {
  std::uint32_t tag = 0;
  std::uint32_t first_index = 0;
  std::uint32_t index_count = 0;

  friend bool operator==(const TagRange&, const TagRange&) = default;
};

// Simplifications tried per level before a chunk keeps its full-resolution triangles.
inline constexpr int kLodAttempts = 4;

// A simplified level of detail: triangles over the chunk's own vertices (a subset of them).
struct MeshLod {
  double target_error_mm = 0;     // the bound asked for, checked (mesh_deviation.h lodWithin)
  double estimated_error_mm = 0;  // the simplifier's own estimate of the error it reached
  int attempts = 0;  // simplifications tried; more than kLodAttempts: full resolution kept
  std::vector<std::uint32_t> indices;
  std::vector<TagRange> groups;

  std::size_t triangleCount() const { return indices.size() / 3; }
};

// A unit normal packed as signed normalised 10:10:10:2 with x in the low bits — the layout of
// GL_INT_2_10_10_10_REV, so a renderer uploads it as it is. At most about 0.1 degrees off.
inline std::uint32_t packNormal(const glm::vec3& n) {
  const auto q = [](float c) {
    const int v = static_cast<int>(std::lround(std::clamp(c, -1.0f, 1.0f) * 511.0f));
    return static_cast<std::uint32_t>(v) & 0x3FFu;
  };
  return q(n.x) | (q(n.y) << 10) | (q(n.z) << 20);
}
inline glm::vec3 unpackNormal(std::uint32_t p) {
  const auto c = [p](int shift) {
    int v = static_cast<int>((p >> shift) & 0x3FFu);
    if (v >= 512) v -= 1024;
    return std::max(static_cast<float>(v) / 511.0f, -1.0f);
  };
  return {c(0), c(10), c(20)};
}

struct ChunkMesh {
  glm::ivec3 chunk{0};
  std::uint64_t version = 0;  // the mesher version that made it
  Vec3 origin_mm{0.0};        // world position the vertex positions are relative to
  std::vector<glm::vec3> positions;
  std::vector<std::uint32_t> normals;  // unit, per vertex, packNormal'd
  // Welding key of each vertex: its dual-contouring cell, local to the chunk, times
  // kMaxCellComponents plus its sheet in the cell (see globalVertexKey).
  std::vector<std::uint32_t> vertex_cells;
  glm::ivec3 first_cell{0};  // global cell (lattice cell index, -1 ... cells - 1) of local cell 0
  int cell_stride = 0;       // local cells per axis in the keys
  std::vector<std::uint32_t> indices;  // 3 per triangle, counter-clockwise seen from outside
  std::vector<TagRange> groups;        // the triangles by tag, ascending
  std::vector<MeshLod> lods;           // coarser levels, by increasing error
  // How far the quads are from the true surface, as volume (mm^3, positive: the mesh holds
  // material the solid does not), summed over the quads: `gap` at the exact dexel end each quad
  // was made from (the quad's area seen along its edge times its distance from the end), `sag`
  // from the surface's curvature across the quad (its vertex normals). Subtracting both from the
  // mesh's volume leaves an error of higher order in h; abs sums their magnitudes per quad
  // (removed_volume.h).
  double volume_gap_mm3 = 0;
  double volume_sag_mm3 = 0;
  double volume_terms_abs_mm3 = 0;

  std::size_t triangleCount() const { return indices.size() / 3; }
  std::size_t vertexCount() const { return positions.size(); }
  bool empty() const { return indices.empty(); }
  Vec3 worldPosition(std::uint32_t vertex) const { return origin_mm + Vec3(positions[vertex]); }
  glm::vec3 normal(std::uint32_t vertex) const { return unpackNormal(normals[vertex]); }
  // A key of the vertex's cell and sheet that is the same in every chunk that holds a copy of it
  // (`cells`: the lattice's cells per axis).
  std::uint64_t globalVertexKey(std::uint32_t vertex, const glm::ivec3& cells) const {
    const std::uint32_t k = vertex_cells[vertex], sheet = k % 4, local = k / 4;
    const auto n = static_cast<std::uint32_t>(cell_stride);
    const glm::ivec3 g = first_cell + glm::ivec3(local % n, (local / n) % n, local / (n * n)) +
                         glm::ivec3(1);  // >= 0
    return (((static_cast<std::uint64_t>(g.z) * (cells.y + 1) + g.y) * (cells.x + 1) + g.x) << 2) |
           sheet;
  }
  // Geometry and tags equal (versions and levels of detail aside).
  bool sameSurface(const ChunkMesh& o) const {
    return chunk == o.chunk && origin_mm == o.origin_mm && positions == o.positions &&
           normals == o.normals && vertex_cells == o.vertex_cells && first_cell == o.first_cell &&
           cell_stride == o.cell_stride && indices == o.indices && groups == o.groups;
  }
};

struct ClusterMesh;  // cluster_lod.h

// The surface at one mesher version: the non-empty chunks, in chunk index order (x fastest),
// and, where the mesher makes them, the clusters that can stand in for blocks of chunks.
struct MeshSnapshot {
  std::uint64_t version = 0;
  double h_mm = 0;
  glm::ivec3 cells{0};  // the lattice's cells per axis
  int chunk_cells = 0;
  glm::ivec3 chunk_dims{0};
  std::vector<std::shared_ptr<const ChunkMesh>> chunks;
  std::vector<int> cluster_chunks;  // chunks per cluster side, per tier (empty: no clusters)
  // Tier by tier (ascending), each in cluster index order.
  std::vector<std::shared_ptr<const ClusterMesh>> clusters;

  std::size_t triangleCount() const;
  std::size_t vertexCount() const;
};

}  // namespace dextwin::sim
