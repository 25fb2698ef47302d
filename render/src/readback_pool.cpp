#include "dextwin/render/readback_pool.h"

#include "gl_object.h"
#include "pixel_store.h"

#include <algorithm>
#include <cstring>
#include <deque>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace dextwin::render {
namespace {

std::size_t bytesPerPixel(PixelType type) {
  return type == PixelType::Rgba8 ? 4 : 4 * sizeof(float);
}

std::string ticketName(std::uint64_t id) {
  return "readback ticket " + std::to_string(id);
}

// Released frames, for reuse. Shared with the deleters of the frames handed out, which may run on
// any thread (and after the pool is gone: they hold it weakly), hence the lock.
class FreeList {
 public:
  explicit FreeList(std::size_t keep) : keep_(keep) {}

  // A frame of the given shape: a released one whose storage is large enough when there is one,
  // else a new one.
  Frame acquire(int width_px, int height_px, PixelType type) {
    Frame frame;
    const std::size_t values =
        static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px) * 4;
    {
      const std::lock_guard lock(mutex_);
      const auto fits = [&](const Frame& f) {
        return f.type == type &&
               (type == PixelType::Rgba8 ? f.rgba8.capacity() : f.rgba_float.capacity()) >= values;
      };
      const auto it = std::find_if(free_.begin(), free_.end(), fits);
      if (it != free_.end()) {
        frame = std::move(*it);
        free_.erase(it);
      } else {
        ++allocated_;
      }
    }
    frame.width_px = width_px;
    frame.height_px = height_px;
    frame.type = type;
    // Within capacity resize keeps the storage; the copy-out overwrites every value.
    if (type == PixelType::Rgba8) {
      frame.rgba8.resize(values);
    } else {
      frame.rgba_float.resize(values);
    }
    return frame;
  }

  void recycle(Frame&& frame) {
    Frame dropped;  // freed outside the lock
    const std::lock_guard lock(mutex_);
    if (free_.size() < keep_) {
      free_.push_back(std::move(frame));
    } else {
      dropped = std::move(frame);
    }
  }

  std::size_t allocated() const {
    const std::lock_guard lock(mutex_);
    return allocated_;
  }
  std::size_t free() const {
    const std::lock_guard lock(mutex_);
    return free_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::size_t keep_;
  std::vector<Frame> free_;
  std::size_t allocated_ = 0;
};

// A frame's deleter: hands its storage to the FreeList.
struct Recycle {
  std::weak_ptr<FreeList> free_list;  // weak: a frame may outlive its pool
  void operator()(Frame* frame) const {
    std::unique_ptr<Frame> owned(frame);
    if (const std::shared_ptr<FreeList> list = free_list.lock()) list->recycle(std::move(*owned));
  }
};

}  // namespace

struct ReadbackPool::Impl {
  struct Slot {
    Buffer pbo;
    std::size_t capacity_bytes = 0;
    Sync fence;
    std::uint64_t ticket = 0;  // 0: free
  };
  struct Pending {
    std::uint64_t ticket = 0;
    int slot = -1;  // -1: already copied out into `frame`
    int width_px = 0;
    int height_px = 0;
    PixelType type = PixelType::Rgba8;
    PooledFrame frame;
  };

  explicit Impl(const ReadbackSettings& settings);
  Result<ReadbackTicket> begin(const OffscreenTarget& target, PixelType type);
  Result<std::optional<PooledFrame>> tryFinish(ReadbackTicket ticket);
  Result<PooledFrame> finish(ReadbackTicket ticket);
  std::deque<Pending>::iterator find(std::uint64_t ticket);
  // Waits (up to timeout_ns; 0 polls) for the slot's fence: true when it signalled.
  Result<bool> waitFence(Slot& slot, std::uint64_t timeout_ns);
  // Maps the slot's PBO, copies it into a pooled frame flipping rows, unmaps and frees the slot.
  Status copyOut(Pending& pending);

  ReadbackSettings settings_;
  std::vector<Slot> slots_;
  std::deque<Pending> pending_;  // in begin() order
  std::uint64_t next_ticket_ = 1;
  std::shared_ptr<FreeList> free_;
};

Result<ReadbackPool> ReadbackPool::create(const ReadbackSettings& settings) {
  if (settings.buffers < 1 || settings.buffers > 16) {
    return Error{"readback buffers " + std::to_string(settings.buffers) + " is outside 1..16"};
  }
  if (settings.free_frames < 0 || settings.free_frames > 64) {
    return Error{"readback free_frames " + std::to_string(settings.free_frames) +
                 " is outside 0..64"};
  }
  if (settings.wait_timeout_ms < 1 || settings.wait_timeout_ms > 60000) {
    return Error{"readback wait_timeout_ms " + std::to_string(settings.wait_timeout_ms) +
                 " is outside 1..60000"};
  }
  return ReadbackPool(settings);
}

ReadbackPool::ReadbackPool(const ReadbackSettings& settings)
    : impl_(std::make_unique<Impl>(settings)) {}

ReadbackPool::Impl::Impl(const ReadbackSettings& settings)
    : settings_(settings),
      slots_(static_cast<std::size_t>(settings.buffers)),
      free_(std::make_shared<FreeList>(static_cast<std::size_t>(settings.free_frames))) {}

ReadbackPool::ReadbackPool(ReadbackPool&&) noexcept = default;
ReadbackPool& ReadbackPool::operator=(ReadbackPool&&) noexcept = default;
ReadbackPool::~ReadbackPool() = default;

std::size_t ReadbackPool::pending() const {
  return impl_->pending_.size();
}
std::size_t ReadbackPool::inFlight() const {
  return static_cast<std::size_t>(std::count_if(impl_->slots_.begin(), impl_->slots_.end(),
                                                [](const Impl::Slot& s) { return s.ticket != 0; }));
}
int ReadbackPool::bufferCount() const {
  return impl_->settings_.buffers;
}
std::size_t ReadbackPool::framesAllocated() const {
  return impl_->free_->allocated();
}
std::size_t ReadbackPool::framesFree() const {
  return impl_->free_->free();
}

Result<ReadbackTicket> ReadbackPool::begin(const OffscreenTarget& target, PixelType type) {
  return impl_->begin(target, type);
}
Result<std::optional<PooledFrame>> ReadbackPool::tryFinish(ReadbackTicket ticket) {
  return impl_->tryFinish(ticket);
}
Result<PooledFrame> ReadbackPool::finish(ReadbackTicket ticket) {
  return impl_->finish(ticket);
}

std::deque<ReadbackPool::Impl::Pending>::iterator ReadbackPool::Impl::find(std::uint64_t ticket) {
  return std::find_if(pending_.begin(), pending_.end(),
                      [&](const Pending& p) { return p.ticket == ticket; });
}

Result<bool> ReadbackPool::Impl::waitFence(Slot& slot, std::uint64_t timeout_ns) {
  // The flush bit makes sure the fence reaches the GPU, so that a wait can end.
  const GLenum r = glClientWaitSync(slot.fence.get(), GL_SYNC_FLUSH_COMMANDS_BIT, timeout_ns);
  if (r == GL_ALREADY_SIGNALED || r == GL_CONDITION_SATISFIED) return true;
  if (r == GL_TIMEOUT_EXPIRED) return false;
  return Error{ticketName(slot.ticket) + ": glClientWaitSync failed (GL_WAIT_FAILED)"};
}

Status ReadbackPool::Impl::copyOut(Pending& pending) {
  Slot& slot = slots_[static_cast<std::size_t>(pending.slot)];
  const std::size_t w = static_cast<std::size_t>(pending.width_px);
  const std::size_t h = static_cast<std::size_t>(pending.height_px);
  const std::size_t row_bytes = w * bytesPerPixel(pending.type);
  const std::size_t bytes = row_bytes * h;
  const void* mapped =
      glMapNamedBufferRange(slot.pbo.get(), 0, static_cast<GLsizeiptr>(bytes), GL_MAP_READ_BIT);
  if (mapped == nullptr) {
    return Error{ticketName(pending.ticket) + ": glMapNamedBufferRange of " +
                 std::to_string(bytes) + " bytes failed"};
  }
  Frame frame = free_->acquire(pending.width_px, pending.height_px, pending.type);
  auto* dst = pending.type == PixelType::Rgba8
                  ? frame.rgba8.data()
                  : reinterpret_cast<std::uint8_t*>(frame.rgba_float.data());
  const auto* src = static_cast<const std::uint8_t*>(mapped);
  // GL's rows run bottom-up; frames run top-down: flip while copying.
  for (std::size_t row = 0; row < h; ++row) {
    std::memcpy(dst + row * row_bytes, src + (h - 1 - row) * row_bytes, row_bytes);
  }
  glUnmapNamedBuffer(slot.pbo.get());
  slot.fence.reset();
  slot.ticket = 0;
  pending.slot = -1;
  pending.frame = std::shared_ptr<Frame>(new Frame(std::move(frame)), Recycle{free_});
  return {};
}

Result<ReadbackTicket> ReadbackPool::Impl::begin(const OffscreenTarget& target, PixelType type) {
  auto free_slot =
      std::find_if(slots_.begin(), slots_.end(), [](const Slot& s) { return s.ticket == 0; });
  if (free_slot == slots_.end()) {
    const auto oldest = std::find_if(pending_.begin(), pending_.end(),
                                     [](const Pending& p) { return p.slot >= 0; });
    if (settings_.when_full == ReadbackSettings::FullPolicy::Refuse || oldest == pending_.end()) {
      return Error{"readback: all " + std::to_string(settings_.buffers) +
                   " pixel buffers are in flight (FullPolicy::Refuse); take a frame first"};
    }
    Slot& slot = slots_[static_cast<std::size_t>(oldest->slot)];
    Result<bool> done =
        waitFence(slot, static_cast<std::uint64_t>(settings_.wait_timeout_ms) * 1'000'000u);
    if (!done) return done.error();
    if (!*done) {
      return Error{"readback: all " + std::to_string(settings_.buffers) +
                   " pixel buffers are in flight and the oldest, " + ticketName(oldest->ticket) +
                   ", did not complete within wait_timeout_ms " +
                   std::to_string(settings_.wait_timeout_ms)};
    }
    const std::size_t index = static_cast<std::size_t>(oldest->slot);
    if (Status s = copyOut(*oldest); !s) return s.error();
    free_slot = slots_.begin() + static_cast<std::ptrdiff_t>(index);
  }
  Slot& slot = *free_slot;

  const int w = target.width();
  const int h = target.height();
  const std::size_t bytes =
      static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * bytesPerPixel(type);
  if (slot.capacity_bytes < bytes) {
    // Immutable storage cannot grow: a larger frame gets a new buffer.
    slot.pbo = Buffer::create();
    slot.capacity_bytes = 0;
    glNamedBufferStorage(slot.pbo.get(), static_cast<GLsizeiptr>(bytes), nullptr,
                         GL_MAP_READ_BIT | GL_CLIENT_STORAGE_BIT);
    if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
      slot.pbo.reset();
      return Error{"readback: glNamedBufferStorage of " + std::to_string(bytes) + " bytes for a " +
                   std::to_string(w) + "x" + std::to_string(h) + " " + pixelTypeName(type) +
                   " frame failed with GL error " + std::to_string(error)};
    }
    slot.capacity_bytes = bytes;
  }

  target.resolve();
  {
    const PackState pack(target.resolvedFramebuffer(), slot.pbo.get());
    glReadPixels(0, 0, w, h, GL_RGBA, type == PixelType::Rgba8 ? GL_UNSIGNED_BYTE : GL_FLOAT,
                 nullptr);  // offset 0 into the bound pack buffer
  }
  slot.fence = Sync::create();
  glFlush();  // start the copy now rather than at the next wait

  Pending pending;
  pending.ticket = next_ticket_++;
  pending.slot = static_cast<int>(free_slot - slots_.begin());
  pending.width_px = w;
  pending.height_px = h;
  pending.type = type;
  slot.ticket = pending.ticket;
  pending_.push_back(std::move(pending));
  return ReadbackTicket{slot.ticket};
}

Result<std::optional<PooledFrame>> ReadbackPool::Impl::tryFinish(ReadbackTicket ticket) {
  const auto it = find(ticket.id);
  if (it == pending_.end()) {
    return Error{ticketName(ticket.id) +
                 " is not pending: never issued by this pool, or its frame was already taken"};
  }
  if (it->slot >= 0) {
    Result<bool> done = waitFence(slots_[static_cast<std::size_t>(it->slot)], 0);
    if (!done) return done.error();
    if (!*done) return std::optional<PooledFrame>{};
    if (Status s = copyOut(*it); !s) return s.error();
  }
  PooledFrame frame = std::move(it->frame);
  pending_.erase(it);
  return std::optional<PooledFrame>{std::move(frame)};
}

Result<PooledFrame> ReadbackPool::Impl::finish(ReadbackTicket ticket) {
  const auto it = find(ticket.id);
  if (it == pending_.end()) {
    return Error{ticketName(ticket.id) +
                 " is not pending: never issued by this pool, or its frame was already taken"};
  }
  if (it->slot >= 0) {
    Result<bool> done =
        waitFence(slots_[static_cast<std::size_t>(it->slot)],
                  static_cast<std::uint64_t>(settings_.wait_timeout_ms) * 1'000'000u);
    if (!done) return done.error();
    if (!*done) {
      return Error{ticketName(ticket.id) + " did not complete within wait_timeout_ms " +
                   std::to_string(settings_.wait_timeout_ms)};
    }
    if (Status s = copyOut(*it); !s) return s.error();
  }
  PooledFrame frame = std::move(it->frame);
  pending_.erase(it);
  return frame;
}

}  // namespace dextwin::render
