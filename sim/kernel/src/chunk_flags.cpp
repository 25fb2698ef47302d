#include "dextwin/sim/kernel/chunk_flags.h"

#include "dextwin/sim/kernel/chunk_window.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace dextwin::sim {

ChunkFlags::ChunkFlags(const glm::ivec3& cells, int chunk_cells)
    : chunk_cells_(chunk_cells),
      dims_((cells + glm::ivec3(chunk_cells - 1)) / chunk_cells),
      flags_(static_cast<std::size_t>(dims_.x) * dims_.y * dims_.z, 0) {}

void ChunkFlags::markRays(int k, int iu0, int iu1, int iv, int idx0, int idx1) {
  const int u = axisU(k), v = axisV(k);
  // Every chunk whose mesh window (chunk_window.h) reaches the changed rays and nodes.
  const auto chunkRange = [&](int axis, int first, int last, int halo, int& c0, int& c1) {
    const long long top = static_cast<long long>(dims_[axis]) * chunk_cells_ - 1;
    c0 =
        static_cast<int>(std::clamp(static_cast<long long>(first) - halo, 0LL, top) / chunk_cells_);
    c1 = static_cast<int>(std::clamp(static_cast<long long>(last) + halo, 0LL, top) / chunk_cells_);
  };
  int u0, u1, v0, v1, k0, k1;
  chunkRange(u, iu0, iu1, kMeshHaloRays, u0, u1);
  chunkRange(v, iv, iv, kMeshHaloRays, v0, v1);
  chunkRange(k, idx0, idx1, kMeshHaloAlong, k0, k1);
  glm::ivec3 c;
  for (c[v] = v0; c[v] <= v1; ++c[v]) {
    for (c[u] = u0; c[u] <= u1; ++c[u]) {
      for (c[k] = k0; c[k] <= k1; ++c[k]) {
        std::atomic_ref<std::uint8_t>(flags_[index(c)])
            .store(kDirty | kChanged, std::memory_order_relaxed);
      }
    }
  }
}

void ChunkFlags::markSpan(int k, int iu0, int iu1, int iv, double t_lo_mm, double t_hi_mm,
                          double h_mm) {
  const int idx0 = static_cast<int>(std::floor(t_lo_mm / h_mm - 0.5));
  const int idx1 = static_cast<int>(std::floor(t_hi_mm / h_mm - 0.5)) + 1;
  markRays(k, iu0, iu1, iv, idx0, idx1);
}

bool ChunkFlags::dirty(const glm::ivec3& chunk) const {
  return (flags_[index(chunk)] & kDirty) != 0;
}

bool ChunkFlags::changed(const glm::ivec3& chunk) const {
  return (flags_[index(chunk)] & kChanged) != 0;
}

std::vector<glm::ivec3> ChunkFlags::chunksWith(std::uint8_t flag) const {
  std::vector<glm::ivec3> out;
  for (int z = 0; z < dims_.z; ++z) {
    for (int y = 0; y < dims_.y; ++y) {
      for (int x = 0; x < dims_.x; ++x) {
        if ((flags_[index({x, y, z})] & flag) != 0) out.emplace_back(x, y, z);
      }
    }
  }
  return out;
}

std::vector<glm::ivec3> ChunkFlags::dirtyChunks() const {
  return chunksWith(kDirty);
}

std::vector<glm::ivec3> ChunkFlags::changedChunks() const {
  return chunksWith(kChanged);
}

std::size_t ChunkFlags::dirtyCount() const {
  return static_cast<std::size_t>(std::count_if(flags_.begin(), flags_.end(),
                                                [](std::uint8_t f) { return (f & kDirty) != 0; }));
}

std::size_t ChunkFlags::changedCount() const {
  return static_cast<std::size_t>(std::count_if(
      flags_.begin(), flags_.end(), [](std::uint8_t f) { return (f & kChanged) != 0; }));
}

void ChunkFlags::clear() {
  for (std::uint8_t& f : flags_) f &= static_cast<std::uint8_t>(~kDirty);
}

}  // namespace dextwin::sim
