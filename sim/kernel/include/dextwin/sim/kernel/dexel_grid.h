// DexelGrid: the rays of one dexel direction and their sorted solid intervals.
//
// Storage: an 8-byte slot per ray, and the intervals in one arena per grid (interval_arena.h)
// from which each block of kRowsPerPool rows of rays takes chunks and carves power-of-two blocks
// with intrusive free lists: nothing is allocated per interval and nothing is ever copied to
// grow. Slots start as zero pages: a ray the tools have not touched is "pristine", stores nothing
// and costs no set-up; its intervals are the stock's, computed when asked (for a box, once per
// grid). Rows of different pool blocks may be changed from different threads at once.
#pragma once

#include "dextwin/sim/kernel/dexel.h"
#include "dextwin/sim/kernel/grid_frame.h"
#include "dextwin/sim/kernel/stock.h"

#include <array>
#include <memory>
#include <span>
#include <vector>

namespace dextwin::sim {

class DexelGrid {
 public:
  // Room for the intervals of one pristine ray (a stock ray has at most two spans).
  using Scratch = std::array<DexelInterval, 2>;
  // Rows sharing one interval pool: work on rows in different blocks may run concurrently.
  static constexpr int kRowsPerPool = 8;

  DexelGrid(int axis, const GridFrame& frame, const Stock& local_stock);
  ~DexelGrid();
  DexelGrid(DexelGrid&&) noexcept;
  DexelGrid& operator=(DexelGrid&&) noexcept;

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

  // Where a subtraction changed a ray: every end it moved, removed or made lies in [lo, hi]
  // (quantized), the span of the material it removed.
  struct ChangedSpan {
    std::uint32_t lo = 0, hi = 0;
  };
  // Removes material strictly between q0 and q1 (q0 < q1) from ray (iu, iv). Material left
  // below ends at q0 with normal0, material left above starts at q1 with normal1; both get `tag`.
  // Returns whether anything changed, and then, when `changed` is given, where.
  bool subtract(int iu, int iv, std::uint32_t q0, std::uint32_t q1, std::uint32_t normal0,
                std::uint32_t normal1, std::uint32_t tag, ChangedSpan* changed = nullptr) {
    return subtract(iu, iv, DexelEnd{q0, normal0, tag}, DexelEnd{q1, normal1, tag}, changed);
  }
  // The same with the ends given whole (lo.pos < hi.pos), each with its own tag.
  bool subtract(int iu, int iv, const DexelEnd& lo, const DexelEnd& hi,
                ChangedSpan* changed = nullptr);

  // Memory in use: slots, pool intervals handed out (free-listed blocks included), bytes. Pools
  // reserve room for one interval per ray of their rows up front, as address space that the
  // system backs only once written, which this does not count.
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

  // The blocks of one pool block of rows: a chunk taken from the arena and filled front to back.
  struct Pool {
    std::uint32_t next = 0, end = 0;  // the current chunk's free part
    // Head of each class's free list; a free block's first interval holds the next offset.
    std::array<std::uint32_t, kClasses> free_head;

    Pool() { free_head.fill(kNone); }
    static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  };
  static constexpr std::uint32_t kChunkIntervals = 4096;

  std::uint32_t allocate(Pool& pool, int cls);
  void release(Pool& pool, std::uint32_t offset, int cls) {
    intervals_[offset].lo.pos = pool.free_head[cls];
    pool.free_head[cls] = offset;
  }

  Slot* slots() const { return slots_; }
  Slot& slot(int iu, int iv) { return slots()[static_cast<std::size_t>(iv) * nu_ + iu]; }
  const Slot& slot(int iu, int iv) const {
    return slots()[static_cast<std::size_t>(iv) * nu_ + iu];
  }
  int stockIntervals(int iu, int iv, Scratch& out) const;

  int axis_;
  GridFrame frame_;
  Stock stock_;
  int nu_, nv_;
  // The slots' zero-page mapping and the interval arena (src/page_buffer.h, interval_arena.h);
  // neither moves once made, so the pointers below stay valid when the grid is moved.
  struct Storage;
  std::unique_ptr<Storage> storage_;
  Slot* slots_ = nullptr;               // zero pages: all pristine
  DexelInterval* intervals_ = nullptr;  // the arena's base
  std::vector<Pool> pools_;             // one per kRowsPerPool rows
  // A box stock gives the same interval to every ray in [box_u0, box_u1] x [box_v0, box_v1].
  bool box_ = false;
  int box_u0_ = 0, box_u1_ = -1, box_v0_ = 0, box_v1_ = -1;
  DexelInterval box_interval_;
  // A cylinder along lattice axis j: across it (j != axis) a ray's stock intervals depend only on
  // its offset index along the third axis m, given that its j coordinate lies in the slab; along
  // it (j == axis) a ray inside the circle holds the same interval as every other.
  int cyl_j_ = -1;
  bool cyl_m_is_u_ = false;
  std::vector<std::uint8_t> cyl_slab_;   // per j index: in the slab
  std::vector<std::uint8_t> cyl_count_;  // per m index
  std::vector<Scratch> cyl_intervals_;   // per m index
  DexelInterval cyl_axial_{};
  bool cyl_axial_set_ = false;
};

}  // namespace dextwin::sim
