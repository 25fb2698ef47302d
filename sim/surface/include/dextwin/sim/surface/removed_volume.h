// RemovedVolume: the volume a TriDexel lost to its cuts, measured on its dual-contouring mesh
// (divergence theorem) over the chunks a cut changed, and only those.
//
// A chunk's mesh is a function of the dexels in its window (chunk_window.h), so outside the
// changed chunks (ChunkFlags::changed) the model's mesh is the stock's. The stock's mesh volume
// minus the model's is then the sum over the changed chunks of each chunk's signed volume
// (triangles against one reference point) on the pristine lattice minus on the model; the stock's
// faces and everything the cuts left alone cancel exactly.
//
// Why the mesh and not the dexel lengths: each grid's h^2 * (summed lengths) is the midpoint rule
// across its rays, off by about h/2 times the area of every face that runs parallel to its rays
// between two ray rows (an O(h) bias that depends on where the part sits in the lattice). The mesh
// puts each vertex at the QEF minimiser of the exact ends and normals around it, so a flat face
// sits where it is whatever its offset, sharp edges stay sharp, and curved faces are off by
// O(h^2). Each quad then says how far it is from the true surface (ChunkMesh::volume_gap_mm3 and
// volume_sag_mm3: its distance from the exact end it was made from, and the surface's curvature
// across it); both are subtracted. error_bound_mm3 is the sum of their magnitudes over every quad
// of the changed chunks on both lattices: the uncorrected mesh's error to leading order, which
// the corrected figure is well inside.
//
// What the bound does not cover: features thinner than h (a wall or a sliver between two ray
// rows), which the mesh can close over or drop; there the figure is the mesh's, not the bound's.
#pragma once

#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/surface/chunk_mesh.h"
#include "dextwin/sim/surface/dual_contouring.h"

#include <cstddef>
#include <cstdint>
#include <map>
#include <unordered_map>

namespace dextwin::sim {

inline constexpr const char* kRemovedVolumeEstimator =
    "dual-contouring mesh of the changed chunks, stock minus model (divergence theorem)";

struct RemovedVolume {
  double removed_mm3 = 0;       // corrected by the quads' gap and sag terms
  double error_bound_mm3 = 0;   // see above
  double mesh_removed_mm3 = 0;  // the meshes' volumes alone, uncorrected
  double stock_mesh_mm3 = 0;    // the changed chunks' signed volume on the pristine lattice
  double model_mesh_mm3 = 0;    // and on the model
  // Per tag (stock face or cut record): the model's mesh area minus the pristine one's over the
  // changed chunks, mm^2. The stock's exact face areas plus these are the part's surface areas,
  // as second order as the volume (flat faces exact wherever they sit).
  std::map<std::uint32_t, double> area_change_mm2;
  std::size_t chunks = 0;         // changed chunks measured
  std::size_t reused_chunks = 0;  // the model's side taken from `current`
  std::size_t cached_chunks = 0;  // the pristine side taken from `cache`
  double ms = 0;                  // wall time
};

// What one chunk measures on the pristine lattice: it never changes, so a live session keeps it.
struct PristineChunk {
  double volume_mm3 = 0;     // signed, about the lattice's centre
  double terms_mm3 = 0;      // its quads' gap + sag
  double terms_abs_mm3 = 0;  // their magnitudes
  std::map<std::uint32_t, double> area_mm2;
};

// The pristine chunks measured so far on one lattice, by chunk index; measureRemovedVolume
// empties it when the lattice is another.
struct PristineChunkCache {
  GridFrame frame;
  int chunk_cells = 0;
  std::unordered_map<std::size_t, PristineChunk> chunks;
};

// `threads` workers contour the changed chunks, each twice (pristine and model). `current`, when
// given, must be the model's mesh as it is now, contoured with `contour` (a mesher's snapshot
// with no chunk dirty since): its chunks stand in for the model's side, with the same figures.
// `cache`, when given, holds the pristine side across calls (contoured with `contour`).
RemovedVolume measureRemovedVolume(const TriDexel& model, const ContourSettings& contour = {},
                                   int threads = 1, const MeshSnapshot* current = nullptr,
                                   PristineChunkCache* cache = nullptr);

// Triangle area per tag of a chunk mesh, added into `out`, mm^2, times `sign`.
void addChunkAreas(const ChunkMesh& mesh, double sign, std::map<std::uint32_t, double>& out);

// The signed volume of a chunk mesh's triangles about reference_mm (world), mm^3: over chunks
// that together close a surface, the volume it encloses whatever the reference.
double chunkVolume(const ChunkMesh& mesh, const Vec3& reference_mm);

}  // namespace dextwin::sim
