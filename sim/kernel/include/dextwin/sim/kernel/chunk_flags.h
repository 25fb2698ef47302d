// ChunkFlags: which chunks of the lattice a cut changed, for the mesher to revisit.
//
// Chunk c holds the lattice nodes c * chunk_cells ... (c + 1) * chunk_cells - 1 on each axis. A
// change to the dexels on some rays between some nodes marks every chunk whose mesh window
// (chunk_window.h) reaches them, so re-meshing the marked chunks gives the same surface as
// meshing everything. Marking is thread-safe.
//
// A second flag per chunk remembers every chunk ever marked (clear() leaves it): outside those
// chunks the dexels, and so the mesh, are still the stock's (removed_volume.h measures only them).
#pragma once

#include "dextwin/sim/core/math.h"

#include <cstdint>
#include <vector>

namespace dextwin::sim {

class ChunkFlags {
 public:
  ChunkFlags() = default;
  ChunkFlags(const glm::ivec3& cells, int chunk_cells);

  int chunkCells() const { return chunk_cells_; }
  const glm::ivec3& dims() const { return dims_; }
  std::size_t size() const { return flags_.size(); }

  // Marks the chunks that read nodes idx0..idx1 along axis k of the rays iu0..iu1 in row iv of
  // that axis's grid.
  void markRays(int k, int iu0, int iu1, int iv, int idx0, int idx1);
  // The same for a changed span [t_lo_mm, t_hi_mm] along those rays (lattice-local, within the
  // ray): the nodes on either side of it, on a lattice of spacing h_mm.
  void markSpan(int k, int iu0, int iu1, int iv, double t_lo_mm, double t_hi_mm, double h_mm);
  bool dirty(const glm::ivec3& chunk) const;
  std::vector<glm::ivec3> dirtyChunks() const;
  std::size_t dirtyCount() const;
  // Marks no chunk dirty; the chunks changed since the stock stay so.
  void clear();

  // Marked at least once since the stock.
  bool changed(const glm::ivec3& chunk) const;
  std::vector<glm::ivec3> changedChunks() const;
  std::size_t changedCount() const;

 private:
  static constexpr std::uint8_t kDirty = 1, kChanged = 2;

  std::vector<glm::ivec3> chunksWith(std::uint8_t flag) const;
  std::size_t index(const glm::ivec3& c) const {
    return (static_cast<std::size_t>(c.z) * dims_.y + c.y) * dims_.x + c.x;
  }
  int chunk_cells_ = 32;
  glm::ivec3 dims_{0};
  std::vector<std::uint8_t> flags_;
};

}  // namespace dextwin::sim
