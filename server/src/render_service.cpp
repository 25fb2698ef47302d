#include "render_service.h"

#include "dextwin/render/driver_pin.h"
#include "dextwin/render/egl_context.h"
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/offscreen_target.h"
#include "dextwin/render/scene_resources.h"
#include "dextwin/render/shader_library.h"
#include "dextwin/sim/core/stopwatch.h"

#include <algorithm>
#include <set>
#include <tuple>

namespace dextwin::server {
namespace {

std::uint32_t microseconds(Clock::duration d) {
  return static_cast<std::uint32_t>(
      std::clamp<std::int64_t>(std::chrono::duration_cast<std::chrono::microseconds>(d).count(), 0,
                               std::numeric_limits<std::uint32_t>::max()));
}

std::filesystem::path shaderDirectory(const std::filesystem::path& configured) {
  if (!configured.empty()) return configured;
  const auto tree = render::ShaderLibrary::sourceTreeDirectory();
  std::error_code ec;
  return std::filesystem::is_directory(tree, ec) ? tree : std::filesystem::path{};
}

}  // namespace

ViewSettings Viewer::view() const {
  std::lock_guard lock(mutex_);
  return view_;
}

void Viewer::setView(const ViewSettings& view) {
  std::lock_guard lock(mutex_);
  if (view == view_) return;
  view_ = view;
  view_changed_ = true;
}

struct RenderService::GlState {
  render::EglContext context;
};

struct RenderService::Graphics {
  std::shared_ptr<const sim::ProcessAnalyses> analyses;  // the patches' source, kept alive
  render::SceneResources resources;
  render::FrameRenderer renderer;
  // The materials as made, before any setting: each draw starts from them, so that a value a
  // reload dropped goes back to the made one.
  std::vector<render::Material> made;
  std::map<std::pair<int, int>, render::OffscreenTarget> targets;  // by size
  // The session's environment request (MaterialSettings::environment) last acted on; none yet.
  std::optional<std::uint64_t> environment_request;
};

RenderService::RenderService(const RenderOptions& options, Metrics& metrics,
                             std::shared_ptr<spdlog::logger> logger)
    : options_(options), metrics_(metrics), logger_(std::move(logger)) {
  shaders_ = std::make_unique<render::ShaderLibrary>(
      render::ShaderLibraryOptions{shaderDirectory(options_.shaders)}, logger_);
  auto first = std::make_shared<ShaderParameters>();
  if (auto schema = render::FrameRenderer::parameterSchema(*shaders_)) {
    first->schema = std::move(schema).value();
  } else {
    logger_->error("shader parameters not read: {} (none settable until a reload reads them)",
                   schema.error().message);
  }
  logger_->info("shader parameters: {} (revision 1)", first->schema.params().size());
  parameters_ = std::move(first);
  render_thread_ = std::thread([this] { renderLoop(); });
  for (int i = 0; i < std::max(1, options_.encode_threads); ++i) {
    encoders_.emplace_back([this] { encodeLoop(); });
  }
}

RenderService::~RenderService() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  render_thread_.join();
  {
    std::lock_guard lock(encode_mutex_);
    for (std::size_t i = 0; i < encoders_.size(); ++i) encode_jobs_.push_back({});  // stop jobs
  }
  encode_wake_.notify_all();
  for (std::thread& t : encoders_) t.join();
}

std::string RenderService::unavailable() const {
  std::lock_guard lock(mutex_);
  return unavailable_;
}

void RenderService::add(const std::shared_ptr<Viewer>& viewer) {
  {
    std::lock_guard lock(mutex_);
    viewers_.push_back(viewer);
    woken_ = true;
  }
  wake_.notify_all();
}

std::size_t RenderService::viewersOf(const SessionHost& host) const {
  std::lock_guard lock(mutex_);
  return static_cast<std::size_t>(std::count_if(
      viewers_.begin(), viewers_.end(), [&](const auto& v) { return v->host().get() == &host; }));
}

void RenderService::remove(const std::shared_ptr<Viewer>& viewer) {
  std::lock_guard lock(mutex_);
  std::erase(viewers_, viewer);
}

void RenderService::snapshot(SnapshotRequest request,
                             std::function<void(sim::Result<SnapshotImage>)> done) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) {
      done(sim::Error{"the server is stopping"});
      return;
    }
    snapshots_.push_back({std::move(request), std::move(done)});
    woken_ = true;
  }
  wake_.notify_all();
}

void RenderService::wake() {
  {
    std::lock_guard lock(mutex_);
    woken_ = true;
  }
  wake_.notify_all();
}

void RenderService::forget(const std::shared_ptr<SessionHost>& host) {
  std::vector<std::shared_ptr<Viewer>> gone;
  {
    std::lock_guard lock(mutex_);
    for (const auto& v : viewers_)
      if (v->host() == host) gone.push_back(v);
    std::erase_if(viewers_, [&](const auto& v) { return v->host() == host; });
    forgotten_.push_back(host);
    woken_ = true;
  }
  wake_.notify_all();
  for (const auto& v : gone) v->sink_(nullptr);
}

std::shared_ptr<const ShaderParameters> RenderService::parameters() const {
  std::lock_guard lock(mutex_);
  return parameters_;
}

void RenderService::republishParameters() {
  const std::shared_ptr<const ShaderParameters> current = parameters();
  auto schema = render::FrameRenderer::parameterSchema(*shaders_);
  if (!schema) {
    logger_->error("shader parameters not re-read: {} (the list of revision {} stays)",
                   schema.error().message, current->revision);
    return;
  }
  if (*schema == current->schema) return;
  std::string added, removed;
  const auto listed = [](const render::ParameterSchema& in, const render::ParamInfo& p) {
    const render::ParamInfo* same = in.find(p.scope, p.name);
    return same && *same == p;
  };
  for (const render::ParamInfo& p : schema->params())
    if (!listed(current->schema, p)) added += (added.empty() ? "" : ", ") + p.name;
  for (const render::ParamInfo& p : current->schema.params())
    if (!listed(*schema, p)) removed += (removed.empty() ? "" : ", ") + p.name;
  auto next = std::make_shared<ShaderParameters>(
      ShaderParameters{std::move(schema).value(), current->revision + 1});
  logger_->info("shader parameters: revision {}: new or changed: {}; gone or changed: {}",
                next->revision, added.empty() ? "none" : added, removed.empty() ? "none" : removed);
  std::lock_guard lock(mutex_);
  parameters_ = std::move(next);
}

void RenderService::renderLoop() {
  render::ContextOptions context_options;
  context_options.device = options_.device;
  auto context = render::EglContext::create(context_options, logger_);
  if (!context) {
    std::lock_guard lock(mutex_);
    unavailable_ = "no OpenGL context: " + context.error().message;
    logger_->error("{}", unavailable_);
  } else {
    render::keepGlDriversLoaded();
    logger_->info("rendering with {} ({})", context->gl().renderer, context->gl().version);
    gl_ = std::make_unique<GlState>(GlState{std::move(context).value()});
  }
  const bool poll_shaders = !shaderDirectory(options_.shaders).empty();
  Clock::time_point next_wake =
      poll_shaders ? Clock::now() + options_.shader_poll : Clock::time_point::max();
  for (;;) {
    std::vector<std::shared_ptr<SessionHost>> forgotten;
    {
      std::unique_lock lock(mutex_);
      const auto ready = [&] { return stopping_ || woken_; };
      if (next_wake == Clock::time_point::max()) {
        wake_.wait(lock, ready);
      } else {
        wake_.wait_until(lock, next_wake, ready);
      }
      if (stopping_) break;
      woken_ = false;
      forgotten.swap(forgotten_);
    }
    for (const auto& host : forgotten) graphics_.erase(host.get());
    const Clock::time_point now = Clock::now();
    next_wake = Clock::time_point::max();
    const render::ReloadReport reload = shaders_->reloadChanged();
    if (reload.programs_rebuilt > 0) {
      for (auto& [host, graphics] : graphics_) graphics->renderer.shadersReloaded();
    }
    if (!reload.parameters_changed.empty()) republishParameters();
    if (reload.programs_rebuilt > 0 || !reload.parameters_changed.empty()) ++shader_generation_;
    if (poll_shaders) next_wake = now + options_.shader_poll;
    frameViewers(now, next_wake);
    serveSnapshots(now, next_wake);
  }
  // Stopping: the snapshots still waiting get an error; GL goes with this thread's context.
  std::deque<Pending> left;
  {
    std::lock_guard lock(mutex_);
    left.swap(snapshots_);
  }
  for (Pending& p : left) p.done(sim::Error{"the server is stopping"});
  graphics_.clear();
  shaders_.reset();  // its programs, while the context is current
  gl_.reset();
}

sim::Result<render::Frame> RenderService::draw(SessionHost& host, const SessionState& state,
                                               const ViewSettings& view, std::uint32_t& render_us) {
  if (!gl_) return sim::Error{unavailable()};
  const auto t0 = Clock::now();
  auto& graphics = graphics_[&host];
  if (!graphics) {
    std::shared_ptr<const sim::ProcessAnalyses> analyses = host.analyses();
    const std::vector<sim::PatchSource> patches = sim::patchSources(*analyses);
    // The environment follows (applyEnvironment), so that a session whose choice cannot be made
    // still draws.
    render::SceneResourcesOptions resource_options;
    resource_options.environment = false;
    resource_options.environment_directories = host.materials().environmentDirectories();
    auto resources =
        render::SceneResources::create(host.scene(), *state.records, patches, resource_options);
    if (!resources) return sim::Error{"session " + host.id() + ": " + resources.error().message};
    graphics = std::make_unique<Graphics>(Graphics{std::move(analyses),
                                                   std::move(resources).value(),
                                                   render::FrameRenderer(*shaders_),
                                                   {},
                                                   {},
                                                   std::nullopt});
  }
  applyEnvironment(host, *graphics);
  graphics->resources.addCutRecords(host.scene(), *state.records);
  render::MaterialTable& table = graphics->resources.materials();
  for (std::size_t i = graphics->made.size(); i < table.materials().size(); ++i)
    graphics->made.push_back(table.material(static_cast<std::uint32_t>(i)));
  for (std::size_t i = 0; i < graphics->made.size(); ++i)
    table.material(static_cast<std::uint32_t>(i)) = graphics->made[i];
  auto target_it = graphics->targets.find({view.width_px, view.height_px});
  if (target_it == graphics->targets.end()) {
    render::TargetSettings ts;
    ts.width_px = view.width_px;
    ts.height_px = view.height_px;
    ts.samples = 1;
    auto target = render::OffscreenTarget::create(ts);
    if (!target) return target.error();
    target_it =
        graphics->targets.emplace(std::make_pair(view.width_px, view.height_px), std::move(*target))
            .first;
  }
  render::FrameSettings settings;
  settings.mode = view.mode;
  graphics->resources.applyLegends(settings);
  host.materials().apply(*parameters(), table, settings);
  const render::Camera camera =
      cameraFor(view, host.scene().stock.bounds(), spindleAxis(host.scene()));
  auto stats =
      graphics->renderer.render(*state.snapshot, graphics->resources.look(), camera, settings,
                                target_it->second, graphics->resources.patchCoordinates());
  if (!stats) return stats.error();
  render::Frame frame;
  frame.width_px = view.width_px;
  frame.height_px = view.height_px;
  frame.type = render::PixelType::Rgba8;
  target_it->second.readRgba8(frame.rgba8);
  const Clock::duration took = Clock::now() - t0;
  render_us = microseconds(took);
  metrics_.render_seconds.observe(std::chrono::duration<double>(took).count());
  return frame;
}

void RenderService::applyEnvironment(SessionHost& host, Graphics& graphics) {
  MaterialSettings& settings = host.materials();
  const EnvironmentRequest wanted = settings.environment();
  if (graphics.environment_request == wanted.request) return;
  graphics.environment_request = wanted.request;
  render::SceneResources& resources = graphics.resources;
  if (resources.environment() && resources.environmentSource().name == wanted.value) {
    settings.environmentOutcome(wanted.request, wanted.value, "");
    return;
  }
  const render::Status made = resources.setEnvironment(wanted.value);
  if (made) {
    logger_->info("session {}: environment {} ({:.0f} ms)", host.id(), wanted.value,
                  resources.environmentMs());
    settings.environmentOutcome(wanted.request, wanted.value, "");
    return;
  }
  std::string error = made.error().message;
  if (!resources.environment()) {  // nothing to keep (its first): the built-in studio
    if (const render::Status studio = resources.setEnvironment(render::kProceduralEnvironment);
        !studio) {
      error += "; and the procedural one: " + studio.error().message;
    }
  }
  const std::string shown = resources.environment() ? resources.environmentSource().name : "";
  logger_->error("session {}: {} (it keeps environment {})", host.id(), error,
                 shown.empty() ? "none" : shown);
  settings.environmentOutcome(wanted.request, shown, error);
}

void RenderService::frameViewers(Clock::time_point now, Clock::time_point& next_wake) {
  std::vector<std::shared_ptr<Viewer>> viewers;
  {
    std::lock_guard lock(mutex_);
    viewers = viewers_;
  }
  // The views to draw: (session, view, still) -> the viewers that get it.
  struct Group {
    std::shared_ptr<SessionHost> host;
    std::shared_ptr<const SessionState> state;
    ViewSettings view;
    bool still = false;
    std::vector<std::shared_ptr<Viewer>> viewers;
  };
  std::vector<Group> groups;
  for (const auto& v : viewers) {
    if (v->busy()) continue;  // its last frame has not gone out: it wakes us when it has
    const std::shared_ptr<const SessionState> state = v->host()->state();
    if (state->snapshot->chunks.empty()) continue;  // the first surface is not published yet
    ViewSettings view;
    bool changed = false;
    {
      std::lock_guard lock(v->mutex_);
      view = v->view_;
      changed = v->view_changed_;
      v->view_changed_ = false;
    }
    bool still = false;
    const std::uint64_t params = v->host()->materials().generation();
    if (params != v->drawn_params_ || shader_generation_ != v->drawn_shaders_) {
      v->drawn_params_ = params;
      v->drawn_shaders_ = shader_generation_;
      changed = true;
    }
    if (changed || !v->drawn_any_ || v->drawn_version_ != state->version) {
      v->last_change_ = now;
      v->still_sent_ = false;
    } else if (!v->still_sent_ && now - v->last_change_ >= options_.rest) {
      still = true;
    } else {
      if (!v->still_sent_) next_wake = std::min(next_wake, v->last_change_ + options_.rest);
      continue;
    }
    v->drawn_version_ = state->version;
    v->drawn_any_ = true;
    if (still) v->still_sent_ = true;
    if (!still) next_wake = std::min(next_wake, now + options_.rest);
    auto g = std::find_if(groups.begin(), groups.end(), [&](const Group& x) {
      return x.host == v->host() && x.view == view && x.still == still &&
             x.state->version == state->version;
    });
    if (g == groups.end()) {
      groups.push_back({v->host(), state, view, still, {}});
      g = std::prev(groups.end());
    }
    g->viewers.push_back(v);
  }
  for (Group& g : groups) {
    std::uint32_t render_us = 0;
    auto frame = draw(*g.host, *g.state, g.view, render_us);
    if (!frame) {
      logger_->warn("session {}: frame not drawn: {}", g.host->id(), frame.error().message);
      continue;
    }
    EncodeJob job;
    job.render_number = ++renders_;
    job.frame = std::move(frame).value();
    job.header.scene_version = g.state->version;
    job.header.last_sequence = g.state->last_sequence;
    job.header.width = static_cast<std::uint16_t>(g.view.width_px);
    job.header.height = static_cast<std::uint16_t>(g.view.height_px);
    job.header.quality =
        static_cast<std::uint8_t>(g.still ? options_.still_quality : options_.interactive_quality);
    job.header.render_us = render_us;
    job.still = g.still;
    job.viewers = std::move(g.viewers);
    job.batch_arrival = g.state->last_batch_arrival;
    queueEncode(std::move(job));
  }
}

void RenderService::serveSnapshots(Clock::time_point now, Clock::time_point& next_wake) {
  std::deque<Pending> pending;
  {
    std::lock_guard lock(mutex_);
    pending.swap(snapshots_);
  }
  std::deque<Pending> waiting;
  for (Pending& p : pending) {
    const std::shared_ptr<const SessionState> state = p.request.host->state();
    const bool ready = state->version >= p.request.min_version && !state->snapshot->chunks.empty();
    if (!ready) {
      if (now >= p.request.deadline) {
        p.done(sim::Error{"timed out waiting for version " + std::to_string(p.request.min_version) +
                          " (the session is at " + std::to_string(state->version) + ")"});
      } else {
        next_wake = std::min(next_wake, p.request.deadline);
        waiting.push_back(std::move(p));
      }
      continue;
    }
    std::uint32_t render_us = 0;
    auto frame = draw(*p.request.host, *state, p.request.view, render_us);
    if (!frame) {
      p.done(frame.error());
      continue;
    }
    EncodeJob job;
    job.render_number = ++renders_;
    job.frame = std::move(frame).value();
    job.snapshot_format = p.request.format;
    job.snapshot_done = std::move(p.done);
    job.version = state->version;
    job.last_sequence = state->last_sequence;
    queueEncode(std::move(job));
  }
  if (!waiting.empty()) {
    std::lock_guard lock(mutex_);
    for (Pending& p : waiting) snapshots_.push_front(std::move(p));
  }
}

void RenderService::queueEncode(EncodeJob job) {
  {
    std::lock_guard lock(encode_mutex_);
    encode_jobs_.push_back(std::move(job));
  }
  encode_wake_.notify_one();
}

void RenderService::encodeLoop() {
  std::vector<std::uint8_t> scratch;
  for (;;) {
    EncodeJob job;
    {
      std::unique_lock lock(encode_mutex_);
      encode_wake_.wait(lock, [&] { return !encode_jobs_.empty(); });
      job = std::move(encode_jobs_.front());
      encode_jobs_.pop_front();
    }
    if (job.render_number == 0) return;  // the stop job
    const auto t0 = Clock::now();
    if (job.snapshot_format) {
      render::EncodeOptions encode;
      encode.format = *job.snapshot_format;
      encode.jpeg_quality = options_.still_quality;
      encode.png_compression = 6;
      auto bytes = render::encodeImage(job.frame, encode);
      metrics_.encode_seconds.observe(std::chrono::duration<double>(Clock::now() - t0).count());
      if (!bytes) {
        job.snapshot_done(bytes.error());
        continue;
      }
      metrics_.snapshots.fetch_add(1, std::memory_order_relaxed);
      job.snapshot_done(SnapshotImage{std::move(bytes).value(), job.version, job.last_sequence});
      continue;
    }
    render::EncodeOptions encode;
    encode.format = render::ImageFormat::Jpeg;
    encode.jpeg_quality = job.header.quality;
    if (auto s = render::encodeImage(job.frame, encode, scratch); !s) {
      logger_->warn("frame not encoded: {}", s.error().message);
      continue;
    }
    const Clock::time_point done = Clock::now();
    metrics_.encode_seconds.observe(std::chrono::duration<double>(done - t0).count());
    job.header.encode_us = microseconds(done - t0);
    if (job.batch_arrival != Clock::time_point{}) {
      job.header.latency_us =
          std::chrono::duration_cast<std::chrono::microseconds>(done - job.batch_arrival).count();
    }
    auto jpeg = std::make_shared<const std::vector<std::uint8_t>>(scratch);
    for (const auto& viewer : job.viewers) {
      auto frame = std::make_shared<EncodedFrame>();
      {
        std::lock_guard lock(viewer->mutex_);
        if (job.render_number <= viewer->delivered_render_) continue;  // a newer one went out
        // The first frame of a viewer showing a version: the sample-to-frame latency.
        if (job.header.latency_us > 0 && job.header.scene_version > viewer->latency_version_) {
          viewer->latency_version_ = job.header.scene_version;
          metrics_.sample_to_frame_seconds.observe(1e-6 *
                                                   static_cast<double>(job.header.latency_us));
        }
        viewer->delivered_render_ = job.render_number;
        frame->header = job.header;
        frame->header.frame_number = ++viewer->frames_;
      }
      writeFrameHeader(frame->header, frame->header_bytes);
      frame->jpeg = jpeg;
      frame->still = job.still;
      viewer->sink_(std::move(frame));
    }
  }
}

}  // namespace dextwin::server
