#include "interval_arena.h"

#include <new>
#include <stdexcept>
#include <utility>

namespace dextwin::sim {

IntervalArena::IntervalArena() {
  for (int bits = 32; bits >= 24; --bits) {
    const std::size_t n = (std::size_t{1} << bits) - (bits == 32 ? 1 : 0);
    try {
      memory_ = PageBuffer(n * sizeof(DexelInterval));
      capacity_ = n;
      return;
    } catch (const std::bad_alloc&) {
      // Try a smaller reservation.
    }
  }
  throw std::bad_alloc();
}

IntervalArena::IntervalArena(IntervalArena&& other) noexcept
    : memory_(std::move(other.memory_)),
      capacity_(other.capacity_),
      next_(other.next_.load(std::memory_order_relaxed)) {
  other.capacity_ = 0;
  other.next_.store(0, std::memory_order_relaxed);
}

IntervalArena& IntervalArena::operator=(IntervalArena&& other) noexcept {
  memory_ = std::move(other.memory_);
  capacity_ = std::exchange(other.capacity_, 0);
  next_.store(other.next_.exchange(0, std::memory_order_relaxed), std::memory_order_relaxed);
  return *this;
}

std::uint32_t IntervalArena::take(std::uint32_t n) {
  const std::uint64_t off = next_.fetch_add(n, std::memory_order_relaxed);
  if (off + n > capacity_) {
    throw std::length_error("dexel interval arena exhausted (over 2^32 intervals in one grid)");
  }
  return static_cast<std::uint32_t>(off);
}

}  // namespace dextwin::sim
