// RenderService: the one thread that owns the EGL context, and everything drawn in it, for every
// session of the server; and a small pool that encodes its frames off that thread.
//
// Viewers register with a session and a view. Whenever a session publishes a new state, or a
// viewer's view changes, the service draws each distinct (session, view) once for all viewers
// that share it, reads it back and hands it to the encoders, which pass the encoded frame to each
// viewer's sink. Nothing is drawn for a session without viewers or without a change. While a view
// changes (the camera moving, or the part being cut) frames are interactive (JPEG quality 60);
// once it has rested for 150 ms one still at quality 90 follows. A sink keeps only the newest
// frame (the HTTP layer's job), so a slow viewer never slows the others.
//
// Snapshots (PNG, JPEG or EXR at full quality) are drawn on request, once the session reaches a
// version.
//
// Shaders: the render thread checks the shader files every `shader_poll` (and on every wake);
// a change rebuilds the programs that read it and redraws every viewer, and a change of the
// annotated uniforms publishes a new parameter list (parameters(), its revision one higher).
//
// Environments: a session's (MaterialSettings::environment) is made before its next draw when
// it asked for another one; where it cannot be made the session keeps the one it had.
// Internal to dextwin_server.
#pragma once

#include "frame_header.h"
#include "metrics.h"
#include "session_host.h"
#include "view.h"

#include "dextwin/render/frame_encode.h"
#include "dextwin/render/shader_library.h"
#include "dextwin/sim/core/error.h"

#include <spdlog/logger.h>

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace dextwin::server {

// A frame as a viewer receives it: the DXTF header (its own) followed by the JPEG (shared by the
// viewers of one view).
struct EncodedFrame {
  std::array<std::uint8_t, kFrameHeaderBytes> header_bytes{};
  FrameHeader header;
  std::shared_ptr<const std::vector<std::uint8_t>> jpeg;
  bool still = false;
};

class Viewer {
 public:
  using Sink = std::function<void(std::shared_ptr<const EncodedFrame>)>;
  Viewer(std::shared_ptr<SessionHost> host, ViewSettings view, Sink sink)
      : host_(std::move(host)), view_(view), sink_(std::move(sink)) {}

  const std::shared_ptr<SessionHost>& host() const { return host_; }
  ViewSettings view() const;
  // Changes the view (from the viewer's messages); the service draws it anew.
  void setView(const ViewSettings& view);
  // Its connection holds a frame it could not send yet: the service draws nothing new for it
  // until that has gone (a slow viewer costs no renders; it gets the newest state when it is
  // ready). Returns whether it was busy before; wake() the service when it stops being busy.
  bool setBusy(bool busy) { return busy_.exchange(busy, std::memory_order_acq_rel); }
  bool busy() const { return busy_.load(std::memory_order_acquire); }

 private:
  friend class RenderService;
  std::shared_ptr<SessionHost> host_;
  mutable std::mutex mutex_;
  ViewSettings view_;
  bool view_changed_ = true;
  std::atomic<bool> busy_{false};
  Sink sink_;
  // The render thread's own: what was last drawn for this viewer, and when.
  std::uint64_t drawn_version_ = 0;
  std::uint64_t drawn_params_ = 0;   // the session's MaterialSettings generation
  std::uint64_t drawn_shaders_ = 0;  // the service's shader generation
  bool drawn_any_ = false;
  bool still_sent_ = false;
  Clock::time_point last_change_{};
  // The encoders': the newest render delivered (older ones finishing later are dropped) and the
  // frames numbered so far.
  std::uint64_t delivered_render_ = 0;
  std::uint64_t frames_ = 0;
  std::uint64_t latency_version_ = 0;  // the newest version whose latency was measured
};

struct SnapshotRequest {
  std::shared_ptr<SessionHost> host;
  ViewSettings view;
  render::ImageFormat format = render::ImageFormat::Png8;
  std::uint64_t min_version = 0;
  Clock::time_point deadline;
};

struct SnapshotImage {
  std::vector<std::uint8_t> bytes;
  std::uint64_t version = 0;
  std::uint64_t last_sequence = 0;
};

struct RenderOptions {
  std::string device;             // EGL device ("": automatic)
  std::filesystem::path shaders;  // "": the source tree's, else the built-in copies
  int encode_threads = 2;
  int interactive_quality = 60;
  int still_quality = 90;
  std::chrono::milliseconds rest{150};  // a view this long unchanged gets its still frame
  // How often the shader files are checked for changes (also at every wake).
  std::chrono::milliseconds shader_poll{250};
};

class RenderService {
 public:
  RenderService(const RenderOptions& options, Metrics& metrics,
                std::shared_ptr<spdlog::logger> logger);
  ~RenderService();  // stops the threads; pending snapshots get an error
  RenderService(const RenderService&) = delete;
  RenderService& operator=(const RenderService&) = delete;

  // Empty while the context is being made or when it works; else why frames cannot be drawn.
  std::string unavailable() const;

  void add(const std::shared_ptr<Viewer>& viewer);
  void remove(const std::shared_ptr<Viewer>& viewer);
  // The viewers watching `host` now.
  std::size_t viewersOf(const SessionHost& host) const;
  // `done` runs on an encoder thread (or at once with the error).
  void snapshot(SnapshotRequest request, std::function<void(sim::Result<SnapshotImage>)> done);
  // A session published a new state, or a viewer's view changed.
  void wake();
  // A session is gone: its viewers get a null frame, its GL resources are freed.
  void forget(const std::shared_ptr<SessionHost>& host);
  // The shader parameters frames are drawn with now (any thread): read from the shader files at
  // construction, replaced when a reload changed them. Never null.
  std::shared_ptr<const ShaderParameters> parameters() const;

 private:
  struct Graphics;  // a session's GL resources, on the render thread only
  struct Pending {
    SnapshotRequest request;
    std::function<void(sim::Result<SnapshotImage>)> done;
  };
  struct EncodeJob {
    std::uint64_t render_number = 0;  // rising with every draw
    render::Frame frame;
    FrameHeader header;
    bool still = false;
    std::vector<std::shared_ptr<Viewer>> viewers;
    Clock::time_point batch_arrival{};
    // A snapshot instead of viewer frames: its format and callback.
    std::optional<render::ImageFormat> snapshot_format;
    std::function<void(sim::Result<SnapshotImage>)> snapshot_done;
    std::uint64_t version = 0, last_sequence = 0;
  };

  void renderLoop();
  void encodeLoop();
  void frameViewers(Clock::time_point now, Clock::time_point& next_wake);
  void serveSnapshots(Clock::time_point now, Clock::time_point& next_wake);
  // Draws `view` of the session into an RGBA8 frame; the render time in `render_us`.
  sim::Result<render::Frame> draw(SessionHost& host, const SessionState& state,
                                  const ViewSettings& view, std::uint32_t& render_us);
  // Makes the session's environment when it asked for another one since the last draw; where it
  // cannot be made, the one there stays (the error logged and handed to its MaterialSettings).
  void applyEnvironment(SessionHost& host, Graphics& graphics);
  void queueEncode(EncodeJob job);
  // The render thread, after a reload that changed the annotated uniforms: a new list.
  void republishParameters();

  RenderOptions options_;
  Metrics& metrics_;
  // The render thread's own.
  struct GlState;
  std::unique_ptr<GlState> gl_;
  // Made before the render thread starts (the first parameter list needs no GL), then its own;
  // destroyed on it while the context is current.
  std::unique_ptr<render::ShaderLibrary> shaders_;
  std::uint64_t shader_generation_ = 0;  // rises when a reload rebuilt programs
  std::map<const SessionHost*, std::unique_ptr<Graphics>> graphics_;
  std::uint64_t renders_ = 0;
  std::shared_ptr<spdlog::logger> logger_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  bool woken_ = false;
  std::string unavailable_;
  std::vector<std::shared_ptr<Viewer>> viewers_;
  std::vector<std::shared_ptr<SessionHost>> forgotten_;
  std::deque<Pending> snapshots_;
  std::shared_ptr<const ShaderParameters> parameters_;  // under mutex_

  std::mutex encode_mutex_;
  std::condition_variable encode_wake_;
  std::deque<EncodeJob> encode_jobs_;

  std::thread render_thread_;
  std::vector<std::thread> encoders_;
};

}  // namespace dextwin::server
