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

#include "dextwin/sim/math.h"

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

struct ChunkMesh {
  glm::ivec3 chunk{0};
  std::uint64_t version = 0;  // the mesher version that made it
  Vec3 origin_mm{0.0};        // world position the vertex positions are relative to
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // unit, per vertex
  // Welding key of each vertex: its global dual-contouring cell times kMaxCellComponents plus
  // its sheet (component) in the cell.
  std::vector<std::uint64_t> vertex_cells;
  std::vector<std::uint32_t> indices;  // 3 per triangle, counter-clockwise seen from outside
  std::vector<TagRange> groups;        // the triangles by tag, ascending
  std::vector<MeshLod> lods;           // coarser levels, by increasing error

  std::size_t triangleCount() const { return indices.size() / 3; }
  std::size_t vertexCount() const { return positions.size(); }
  bool empty() const { return indices.empty(); }
  Vec3 worldPosition(std::uint32_t vertex) const { return origin_mm + Vec3(positions[vertex]); }
  // Geometry and tags equal (versions and levels of detail aside).
  bool sameSurface(const ChunkMesh& o) const {
    return chunk == o.chunk && origin_mm == o.origin_mm && positions == o.positions &&
           normals == o.normals && vertex_cells == o.vertex_cells && indices == o.indices &&
           groups == o.groups;
  }
};

// The surface at one mesher version: the non-empty chunks, in chunk index order (x fastest).
struct MeshSnapshot {
  std::uint64_t version = 0;
  double h_mm = 0;
  int chunk_cells = 0;
  glm::ivec3 chunk_dims{0};
  std::vector<std::shared_ptr<const ChunkMesh>> chunks;

  std::size_t triangleCount() const;
  std::size_t vertexCount() const;
};

}  // namespace dextwin::sim
