// ChunkBuffers: the GPU copy of a mesh snapshot's chunks and clusters — vertex and index buffers
// per chunk (or cluster), uploaded only when its version changed, kept across frames, with each
// one's bounds and levels of detail for culling and level selection.
//
// Vertex layout (one vertex array per chunk): attribute 0 position (vec3 float, mm relative to
// the chunk origin), attribute 1 normal (GL_INT_2_10_10_10_REV, normalised, as ChunkMesh packs
// it), and, for chunks with planar height patches, attribute 2 the patch coordinates (vec2, mm)
// and attribute 3 the patch's u tangent (packed like the normal). The element buffer holds the
// full-resolution indices followed by each level of detail's.
//
// Needs the context current; belongs to its thread.
#pragma once

#include "dextwin/render/gl_object.h"
#include "dextwin/render/lod_select.h"
#include "dextwin/sim/surface/chunk_mesh.h"
#include "dextwin/sim/surface/cluster_lod.h"

#include <glm/vec2.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <unordered_map>
#include <vector>

namespace dextwin::render {

// Planar patch coordinates of a vertex made by `tag` at `world_mm`: (u, v) in mm and the unit
// tangent of increasing u; nullopt where the tag has no planar patch.
struct PatchCoordinates {
  glm::vec2 uv_mm{0.0f};
  glm::vec3 tangent_u{1.0f, 0.0f, 0.0f};
};
using PatchCoordinatesFn =
    std::function<std::optional<PatchCoordinates>(std::uint32_t tag, const sim::Vec3& world_mm)>;

struct GpuChunk {
  glm::ivec3 chunk{0};
  std::uint64_t version = 0;
  sim::Vec3 origin_mm{0.0};
  sim::Aabb bounds_mm;  // of its vertices, world
  VertexArray vertex_array;
  Buffer vertices;  // positions, then normals, then (optional) patch coordinates and tangents
  Buffer indices;
  bool has_patch_coordinates = false;
  // Level 0 is full resolution; groups' first_index are offsets into the element buffer.
  struct Level {
    std::vector<sim::TagRange> groups;
  };
  std::vector<Level> levels;
  std::vector<LodLevel> lod_levels;  // the same levels for chooseLods
  std::size_t full_triangles = 0;    // at full resolution (a cluster: its members')
  // A cluster (sim/cluster_lod.h) has one level, whose error is its checked bound against its
  // members' full resolution, and stands in for all its members at once.
  bool is_cluster = false;
  std::vector<glm::ivec3> members;
};

struct ChunkSyncStats {
  std::size_t uploaded = 0;  // chunks new or changed
  std::size_t kept = 0;      // unchanged, already on the GPU
  std::size_t dropped = 0;   // no longer in the snapshot
  std::size_t bytes_uploaded = 0;
  double ms = 0;
};

class ChunkBuffers {
 public:
  // Brings the GPU copy to the snapshot: uploads chunks that are new or whose version changed,
  // drops chunks the snapshot no longer has. `patch_coordinates` (may be empty) is asked for every
  // vertex of an uploaded chunk.
  ChunkSyncStats sync(const sim::MeshSnapshot& snapshot,
                      const PatchCoordinatesFn& patch_coordinates = {});
  // The chunks of the last synced snapshot, in its order, and its clusters.
  const std::vector<const GpuChunk*>& chunks() const { return order_; }
  const std::vector<const GpuChunk*>& clusters() const { return cluster_order_; }
  std::uint64_t snapshotVersion() const { return snapshot_version_; }
  // A chunk's (or a cluster's) block coordinates as one key (21 bits per axis).
  static std::uint64_t key(const glm::ivec3& c);
  std::size_t residentBytes() const { return resident_bytes_; }

 private:
  GpuChunk upload(const sim::ChunkMesh& mesh, const PatchCoordinatesFn& patch_coordinates,
                  std::size_t& bytes) const;

  std::unordered_map<std::uint64_t, GpuChunk> resident_;
  std::unordered_map<std::uint64_t, std::size_t> bytes_;
  std::vector<const GpuChunk*> order_;
  std::vector<const GpuChunk*> cluster_order_;
  std::uint64_t snapshot_version_ = 0;
  std::size_t resident_bytes_ = 0;
};

}  // namespace dextwin::render
