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
// Needs the context current; belongs to its thread. Internal to dextwin_render (FrameRenderer's).
#pragma once

#include "dextwin/render/frame_plan.h"
#include "dextwin/render/frame_renderer.h"
#include "dextwin/sim/surface/chunk_mesh.h"
#include "dextwin/sim/surface/cluster_lod.h"
#include "gl_object.h"

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace dextwin::render {

// What ChunkBuffers keeps of one chunk (or cluster): what the planner reads (ChunkGeometry) and
// its vertex and index buffers.
struct GpuChunk : ChunkGeometry {
  VertexArray vertex_array;
  Buffer vertices;  // positions, then normals, then (optional) patch coordinates and tangents
  Buffer indices;
  bool has_patch_coordinates = false;
};

class ChunkBuffers {
 public:
  // Brings the GPU copy to the snapshot: uploads chunks that are new or whose version changed,
  // drops chunks the snapshot no longer has. `patch_coordinates` (may be empty) is asked for every
  // vertex of an uploaded chunk.
  ChunkSyncStats sync(const sim::MeshSnapshot& snapshot,
                      const PatchCoordinatesFn& patch_coordinates = {});
  // The chunks of the last synced snapshot, in its order, and its clusters; and the same as the
  // planner reads them (planFrame's chunks and clusters: index i of one is index i of the other).
  const std::vector<const GpuChunk*>& chunks() const { return order_; }
  const std::vector<const GpuChunk*>& clusters() const { return cluster_order_; }
  const std::vector<const ChunkGeometry*>& chunkGeometry() const { return geometry_order_; }
  const std::vector<const ChunkGeometry*>& clusterGeometry() const {
    return cluster_geometry_order_;
  }
  std::uint64_t snapshotVersion() const { return snapshot_version_; }
  // A chunk's (or a cluster's) block coordinates as one key (21 bits per axis): chunkKey.
  static std::uint64_t key(const glm::ivec3& c) { return chunkKey(c); }
  std::size_t residentBytes() const { return resident_bytes_; }

 private:
  GpuChunk upload(const sim::ChunkMesh& mesh, const PatchCoordinatesFn& patch_coordinates,
                  std::size_t& bytes) const;

  std::unordered_map<std::uint64_t, GpuChunk> resident_;
  std::unordered_map<std::uint64_t, std::size_t> bytes_;
  std::vector<const GpuChunk*> order_;
  std::vector<const GpuChunk*> cluster_order_;
  std::vector<const ChunkGeometry*> geometry_order_;
  std::vector<const ChunkGeometry*> cluster_geometry_order_;
  std::uint64_t snapshot_version_ = 0;
  std::size_t resident_bytes_ = 0;
};

}  // namespace dextwin::render
