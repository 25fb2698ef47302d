// SurfaceMesher: keeps the surface of a TriDexel as chunk meshes, re-meshing only the chunks a cut
// touched, in parallel, and publishes each state as an immutable snapshot.
//
// One writer (the simulation thread) calls rebuild() or update(); any number of readers call
// snapshot() and keep what they got for as long as they draw it: a snapshot and its chunk meshes
// never change. Unchanged chunks are shared between consecutive snapshots, and each chunk mesh
// carries the version that made it, so a renderer uploads only what changed.
#pragma once

#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/surface/chunk_mesh.h"
#include "dextwin/sim/surface/dual_contouring.h"
#include "dextwin/sim/surface/mesh_simplify.h"

#include <atomic>
#include <memory>
#include <vector>

namespace dextwin::sim {

struct MesherSettings {
  ContourSettings contour;
  // Levels of detail made for every chunk, by increasing error bound (mm); none by default.
  std::vector<double> lod_errors_mm;
  // With levels of detail: tiers of clusters (cluster_lod.h), one per entry, of k^3 chunks each,
  // simplified as one at each LOD error and rebuilt where a member changed; empty: none.
  // Ascending, each at most 32 (a renderer takes the largest cluster that fits its pixel error).
  std::vector<int> cluster_chunks;
  int threads = 1;
};

struct MeshUpdateStats {
  std::uint64_t version = 0;         // of the snapshot published
  std::uint64_t chunks_visited = 0;  // chunks contoured
  std::uint64_t chunks_changed = 0;  // whose surface differs from before
  ContourStats contour;
  double wall_ms = 0;                // the whole update
  double contour_ms = 0;             // contouring, summed over the chunks (work time, all threads)
  double lod_ms = 0;                 // simplification, summed over the chunks
  std::uint64_t clusters_built = 0;  // clusters made again because a member changed
  double cluster_ms = 0;             // their welding and simplification (wall)
};

// The material key of a tag in `model`: the stock face, or the (tool, tooth) of the cut record.
MaterialKey materialKeyOf(const TriDexel& model);

class SurfaceMesher {
 public:
  explicit SurfaceMesher(const MesherSettings& settings = {});

  // Meshes every chunk from scratch and clears the model's chunk flags.
  MeshUpdateStats rebuild(TriDexel& model);
  // Re-meshes the chunks the model's flags mark (all of them on the first call) and clears them.
  MeshUpdateStats update(TriDexel& model);

  // The newest published snapshot (never null; empty before the first update): one atomic
  // shared_ptr load, which never waits for the mesher's work (libstdc++ guards the pointer swap
  // with a short internal spin lock, not a mutex).
  std::shared_ptr<const MeshSnapshot> snapshot() const { return published_.load(); }
  const MesherSettings& settings() const { return settings_; }

 private:
  MeshUpdateStats remesh(TriDexel& model, const std::vector<glm::ivec3>& chunks);
  // Rebuilds the clusters of `tier` that hold a changed chunk (all of them the first time);
  // returns how many. Runs inside the mesher's task arena.
  std::uint64_t recluster(std::size_t tier, const std::vector<glm::ivec3>& changed,
                          const MaterialKey& material, std::uint64_t version);

  MesherSettings settings_;
  std::uint64_t version_ = 0;
  glm::ivec3 dims_{0};
  std::vector<std::shared_ptr<const ChunkMesh>> chunks_;  // per chunk index; null: no surface
  // Per tier, per cluster index; null: none.
  std::vector<std::vector<std::shared_ptr<const ClusterMesh>>> clusters_;
  std::atomic<std::shared_ptr<const MeshSnapshot>> published_;
};

// Chunks whose window (chunk_window.h) holds a dexel end: all chunks that can have surface.
std::vector<glm::ivec3> chunksWithEnds(const TriDexel& model);

}  // namespace dextwin::sim
