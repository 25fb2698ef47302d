#include "dextwin/sim/chunk_flags.h"

#include <atomic>

namespace dextwin::sim {

ChunkFlags::ChunkFlags(const glm::ivec3& cells, int chunk_cells)
    : chunk_cells_(chunk_cells),
      dims_((cells + glm::ivec3(chunk_cells - 1)) / chunk_cells),
      flags_(static_cast<std::size_t>(dims_.x) * dims_.y * dims_.z, 0) {}

void ChunkFlags::markRays(int k, int iu0, int iu1, int iv, int idx0, int idx1) {
  glm::ivec3 c;
  c[axisV(k)] = iv / chunk_cells_;
  const int c0 = std::max(0, idx0) / chunk_cells_;
  const int c1 = std::min(idx1, dims_[k] * chunk_cells_ - 1) / chunk_cells_;
  for (int cu = iu0 / chunk_cells_; cu <= iu1 / chunk_cells_; ++cu) {
    c[axisU(k)] = cu;
    for (int ck = c0; ck <= c1; ++ck) {
      c[k] = ck;
      std::atomic_ref<std::uint8_t>(flags_[index(c)]).store(1, std::memory_order_relaxed);
    }
  }
}

bool ChunkFlags::dirty(const glm::ivec3& chunk) const {
  return flags_[index(chunk)] != 0;
}

std::vector<glm::ivec3> ChunkFlags::dirtyChunks() const {
  std::vector<glm::ivec3> out;
  for (int z = 0; z < dims_.z; ++z) {
    for (int y = 0; y < dims_.y; ++y) {
      for (int x = 0; x < dims_.x; ++x) {
        if (flags_[index({x, y, z})] != 0) out.emplace_back(x, y, z);
      }
    }
  }
  return out;
}

std::size_t ChunkFlags::dirtyCount() const {
  std::size_t n = 0;
  for (std::uint8_t f : flags_) n += f != 0;
  return n;
}

void ChunkFlags::clear() {
  std::fill(flags_.begin(), flags_.end(), 0);
}

}  // namespace dextwin::sim
