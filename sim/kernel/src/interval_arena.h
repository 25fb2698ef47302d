// IntervalArena: the address space one dexel grid keeps its intervals in — reserved once, never
// moved, handed out in chunks to the row pools (thread-safe), backed only where written.
#pragma once

#include "dextwin/sim/kernel/dexel.h"
#include "page_buffer.h"

#include <atomic>
#include <cstdint>

namespace dextwin::sim {

class IntervalArena {
 public:
  // Reserves room for as many intervals as 32-bit offsets reach, or less where the system will
  // not map that much address space (down to 2^24 intervals).
  IntervalArena();
  IntervalArena(IntervalArena&& other) noexcept;
  IntervalArena& operator=(IntervalArena&& other) noexcept;

  DexelInterval* base() const { return static_cast<DexelInterval*>(memory_.data()); }
  // The offset of n fresh consecutive intervals; throws std::length_error when the reservation
  // is used up.
  std::uint32_t take(std::uint32_t n);
  // Intervals handed out so far.
  std::size_t used() const { return next_.load(std::memory_order_relaxed); }
  std::size_t capacity() const { return capacity_; }

 private:
  PageBuffer memory_;
  std::size_t capacity_ = 0;
  std::atomic<std::uint64_t> next_{0};
};

}  // namespace dextwin::sim
