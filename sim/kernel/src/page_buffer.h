// PageBuffer: an anonymous memory mapping of fixed size — zero-filled, backed by the system only
// where written (address space is reserved, not memory), advised into transparent huge pages when
// large (a fresh 4 KiB page costs about 10 us to fault in on the VMs we run on).
#pragma once

#include <cstddef>

namespace dextwin::sim {

class PageBuffer {
 public:
  PageBuffer() = default;
  // Maps at least `bytes` (rounded up to whole pages); throws std::bad_alloc when it cannot.
  explicit PageBuffer(std::size_t bytes);
  ~PageBuffer();
  PageBuffer(PageBuffer&& other) noexcept;
  PageBuffer& operator=(PageBuffer&& other) noexcept;
  PageBuffer(const PageBuffer&) = delete;
  PageBuffer& operator=(const PageBuffer&) = delete;

  void* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  void* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace dextwin::sim
