// ChunkFlags: which chunks of the lattice a cut changed, for the mesher to revisit.
//
// Chunk c holds the lattice nodes c * chunk_cells ... (c + 1) * chunk_cells - 1 on each axis. It
// is marked when a dexel end on a lattice edge that starts at one of its nodes changes, or a node's
// inside/outside state changes. Marking is thread-safe.
#pragma once

#include "dextwin/sim/math.h"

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

  // Marks the chunks of nodes idx0..idx1 along axis k on the rays iu0..iu1 of row iv of that
  // axis's grid.
  void markRays(int k, int iu0, int iu1, int iv, int idx0, int idx1);
  bool dirty(const glm::ivec3& chunk) const;
  std::vector<glm::ivec3> dirtyChunks() const;
  std::size_t dirtyCount() const;
  void clear();

 private:
  std::size_t index(const glm::ivec3& c) const {
    return (static_cast<std::size_t>(c.z) * dims_.y + c.y) * dims_.x + c.x;
  }
  int chunk_cells_ = 32;
  glm::ivec3 dims_{0};
  std::vector<std::uint8_t> flags_;
};

}  // namespace dextwin::sim
