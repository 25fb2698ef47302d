// DexelGrid: the rays of one dexel direction and their sorted solid intervals.
//
// Storage: an 8-byte slot per ray and, per row of rays (fixed v index), one pool of intervals
// carved into power-of-two blocks with intrusive free lists, so nothing is allocated per interval.
// Slots start as zero pages from the operating system: a ray the tools have not touched is
// "pristine", stores nothing and costs no set-up; its intervals are the stock's, computed when
// asked (for a box, once per grid). Different rows may be changed from different threads at once.
#pragma once

#include "dextwin/sim/dexel.h"
#include "dextwin/sim/grid_frame.h"
#include "dextwin/sim/stock.h"

#include <array>
#include <cstdlib>
#include <memory>
#include <span>
#include <vector>

namespace dextwin::sim {

class DexelGrid {
 public:
  // Room for the intervals of one pristine ray (a stock ray has at most two spans).
  using Scratch = std::array<DexelInterval, 2>;

  DexelGrid(int axis, const GridFrame& frame, const Stock& local_stock);

  int axis() const { return axis_; }
  int countU() const { return nu_; }
  int countV() const { return nv_; }
  std::size_t rayCount() const { return static_cast<std::size_t>(nu_) * nv_; }
  const GridFrame& frame() const { return frame_; }

  bool pristine(int iu, int iv) const { return slot(iu, iv).state == kPristine; }
  // The intervals of ray (iu, iv), sorted; a pristine ray's are written to `scratch`.
  std::span<const DexelInterval> ray(int iu, int iv, Scratch& scratch) const;
  // The local position of ray (iu, iv) (its own axis coordinate 0).
  Vec3 rayPoint(int iu, int iv) const;

  // Removes material strictly between q0 and q1 (q0 < q1) from ray (iu, iv). Material left
  // below ends at q0 with normal0, material left above starts at q1 with normal1; both get `tag`.
  // Returns whether anything changed.
  bool subtract(int iu, int iv, std::uint32_t q0, std::uint32_t q1, std::uint32_t normal0,
                std::uint32_t normal1, std::uint32_t tag);

  // Memory held by slots and pools, bytes.
  std::size_t bytes() const;
  // Intervals held by materialised rays (pristine rays hold none).
  std::size_t storedIntervals() const;

 private:
  static constexpr std::uint8_t kPristine = 0;
  static constexpr std::uint8_t kStored = 1;
  static constexpr std::uint8_t kNoBlock = 0xFF;  // cap_log2 of a stored ray without a block
  static constexpr int kClasses = 17;             // block capacities 1, 2, ..., 65536 intervals

  struct Slot {
    std::uint32_t offset = 0;
    std::uint16_t count = 0;
    std::uint8_t cap_log2 = 0;
    std::uint8_t state = kPristine;
  };
  static_assert(sizeof(Slot) == 8);

  struct Pool {
    std::vector<DexelInterval> data;
    // Head of each class's free list; a free block's first interval holds the next offset.
    std::array<std::uint32_t, kClasses> free_head;

    Pool() { free_head.fill(kNone); }
    std::uint32_t allocate(int cls);
    void release(std::uint32_t offset, int cls) {
      data[offset].lo.pos = free_head[cls];
      free_head[cls] = offset;
    }
    static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  };
  struct FreeDeleter {
    void operator()(void* p) const { std::free(p); }
  };

  Slot& slot(int iu, int iv) { return slots_.get()[static_cast<std::size_t>(iv) * nu_ + iu]; }
  const Slot& slot(int iu, int iv) const {
    return slots_.get()[static_cast<std::size_t>(iv) * nu_ + iu];
  }
  int stockIntervals(int iu, int iv, Scratch& out) const;

  int axis_;
  GridFrame frame_;
  Stock stock_;
  int nu_, nv_;
  std::unique_ptr<Slot, FreeDeleter> slots_;  // calloc'ed: all pristine
  std::vector<Pool> pools_;                   // one per row iv
  // A box stock gives the same interval to every ray in [box_u0, box_u1] x [box_v0, box_v1].
  bool box_ = false;
  int box_u0_ = 0, box_u1_ = -1, box_v0_ = 0, box_v1_ = -1;
  DexelInterval box_interval_;
};

}  // namespace dextwin::sim
