// ReadbackPool: asynchronous frame readback through a ring of pixel buffer objects, into pooled
// CPU frames, so that drawing the next frame never waits for the last one to be copied or encoded.
//
//   begin(target)   resolves the target, issues glReadPixels into a free PBO (GL_PIXEL_PACK_BUFFER,
//                   immutable storage) and a fence after it; returns a ticket at once.
//   tryFinish(t)    if the fence has signalled: maps the PBO (glMapNamedBufferRange), copies the
//                   rows out top-first into a pooled Frame and frees the PBO; else nullopt. Never
//                   waits.
//   finish(t)       the same, waiting for the fence first (up to wait_timeout_ms).
//
// When every PBO is in flight, begin() does not block indefinitely: with FullPolicy::WaitOldest
// (the default) it waits for the oldest ticket's fence (up to wait_timeout_ms), copies that frame
// out and keeps it for its own tryFinish/finish, then reuses its PBO; with FullPolicy::Refuse it
// returns an Error at once, so a live stream can drop the frame instead.
//
// Frames come back as std::shared_ptr<const Frame>: immutable, so they may be handed to an
// encoding thread. Releasing the last reference (on any thread) returns the pixel storage to the
// pool's free list, and the next frame of the same or a smaller size reuses it (no allocation):
// the same data() pointer comes back. Frames may outlive the pool; their storage is then freed.
//
// Threading: a ReadbackPool, its PBOs and fences belong to the thread that has the GL context
// current (egl_context.h); call every member there, and destroy the pool there, with the context
// current. Only the release of frames may happen on other threads (the free list has a lock).
#pragma once

#include "dextwin/render/error.h"
#include "dextwin/render/frame_encode.h"
#include "dextwin/render/offscreen_target.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>

namespace dextwin::render {

struct ReadbackSettings {
  int buffers = 3;  // pixel buffer objects in the ring, 1..16
  enum class FullPolicy { WaitOldest, Refuse } when_full = FullPolicy::WaitOldest;
  int free_frames = 4;         // released CPU frames kept for reuse, 0..64
  int wait_timeout_ms = 5000;  // longest finish() / begin() waits for a fence, 1..60000
};

// Names one readback issued by begin(); valid until its frame is taken (tryFinish or finish).
struct ReadbackTicket {
  std::uint64_t id = 0;
  friend bool operator==(ReadbackTicket, ReadbackTicket) = default;
};

using PooledFrame = std::shared_ptr<const Frame>;

class ReadbackPool {
 public:
  // Checks the settings (Errors name the field and value); makes no GL object until begin().
  static Result<ReadbackPool> create(const ReadbackSettings& settings = {});

  ReadbackPool(ReadbackPool&&) noexcept;
  ReadbackPool& operator=(ReadbackPool&&) noexcept;
  ~ReadbackPool();

  // Resolves `target` and starts reading it as `type` (RGBA8 from a float target clamps to [0, 1]
  // and rounds, as glReadPixels does). A PBO is made or grown to fit when needed. Leaves the read
  // framebuffer, pixel pack buffer and pack state as they were. Errors: every PBO in flight under
  // FullPolicy::Refuse, a fence that did not signal within wait_timeout_ms, GL errors.
  Result<ReadbackTicket> begin(const OffscreenTarget& target, PixelType type = PixelType::Rgba8);

  // The frame if its readback has completed, else nullopt, without waiting. An Error for a ticket
  // that is not pending (never issued, or its frame already taken) or a failed map.
  Result<std::optional<PooledFrame>> tryFinish(ReadbackTicket ticket);
  // The frame, waiting for its readback up to wait_timeout_ms (then an Error; the ticket stays
  // pending and may be tried again).
  Result<PooledFrame> finish(ReadbackTicket ticket);

  // Readbacks issued and not yet taken (in a PBO or copied out and held).
  std::size_t pending() const;
  // Readbacks holding a PBO now.
  std::size_t inFlight() const;
  int bufferCount() const;
  // CPU frames allocated so far (not reused): stays flat once the pool has warmed up.
  std::size_t framesAllocated() const;
  // Released frames waiting on the free list.
  std::size_t framesFree() const;

 private:
  struct Impl;  // readback_pool.cpp: the PBOs and fences, the pending readbacks, the free list

  explicit ReadbackPool(const ReadbackSettings& settings);

  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::render
