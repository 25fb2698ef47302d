#include "grpc_service.h"

#include "dextwin/sim/process/figures.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/v1/twin.grpc.pb.h"

#include <google/protobuf/util/json_util.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server.h>
#include <grpcpp/server_builder.h>
#include <grpcpp/server_context.h>
#include <grpcpp/support/server_callback.h>
#include <grpcpp/support/status.h>
#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

namespace dextwin::server {
namespace {

namespace pb = dextwin::v1;

constexpr std::chrono::milliseconds kRetryInterval{2};  // a full session queue is tried again
constexpr std::chrono::seconds kQueueWait{60};  // how long a full queue may hold a batch back
constexpr std::uint32_t kMaxTimeoutMs = 600000;

// A small timer thread: runs functions at (or after) their time, in time order. The ingest
// streams' retries and acknowledgements run here (never on a session's writer, whose last
// reference must not go there). stop() drops what is left.
class Scheduler {
 public:
  Scheduler() : thread_([this] { run(); }) {}
  ~Scheduler() { stop(); }
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  void at(Clock::time_point when, std::function<void()> task) {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      tasks_.emplace(when, std::move(task));
    }
    wake_.notify_one();
  }
  void post(std::function<void()> task) { at(Clock::now(), std::move(task)); }

  void stop() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_one();
    if (!thread_.joinable()) return;
    if (thread_.get_id() == std::this_thread::get_id()) {
      thread_.detach();  // (the last reference went on this thread: run() returns by itself)
    } else {
      thread_.join();
    }
    std::multimap<Clock::time_point, std::function<void()>> left;
    {
      std::lock_guard lock(mutex_);
      left.swap(tasks_);
    }
  }

 private:
  void run() {
    std::unique_lock lock(mutex_);
    while (!stopping_) {
      if (tasks_.empty()) {
        wake_.wait(lock);
        continue;
      }
      const auto first = tasks_.begin();
      if (first->first > Clock::now()) {
        wake_.wait_until(lock, first->first);
        continue;
      }
      std::function<void()> task = std::move(first->second);
      tasks_.erase(first);
      lock.unlock();
      task();
      task = nullptr;  // (what it held goes here, without the lock)
      lock.lock();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::multimap<Clock::time_point, std::function<void()>> tasks_;
  bool stopping_ = false;
  std::thread thread_;
};

// What the calls share: the options, the server's services and the timer thread.
struct Backend {
  GrpcOptions options;
  GrpcServices services;
  std::shared_ptr<Scheduler> scheduler;
};

// Printable ASCII only: what gRPC metadata values may hold.
std::string metadataValue(const std::string& text) {
  std::string out;
  for (const char c : text) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return out;
}

// The status of a refusal; its code and field also go in the trailing metadata
// (dextwin-error-code, dextwin-error-field), as the HTTP error body names them.
grpc::Status refusal(grpc::ServerContextBase* context, const ServiceError& e) {
  if (context) {
    context->AddTrailingMetadata("dextwin-error-code", metadataValue(e.code));
    if (!e.field.empty()) {
      context->AddTrailingMetadata("dextwin-error-field", metadataValue(e.field));
    }
  }
  return grpc::Status(static_cast<grpc::StatusCode>(grpcCode(e.status)), e.message);
}

// With a token file: the call's "authorization: Bearer TOKEN" metadata allows `need`, or the
// refusal.
std::optional<ServiceError> authorize(const Backend& backend,
                                      const grpc::CallbackServerContext* context, Access need) {
  const AccessTokens* tokens = backend.services.tokens;
  if (!tokens || tokens->open()) return std::nullopt;
  std::string_view presented;
  const auto& metadata = context->client_metadata();
  if (const auto it = metadata.find("authorization"); it != metadata.end()) {
    presented = AccessTokens::fromHeader(std::string_view(it->second.data(), it->second.size()));
  }
  return tokens->check(presented, need);
}

ServiceError noSession(const std::string& id, const std::string& field) {
  return {404, "no_session", "no session \"" + id + "\"", field};
}

// A refusal before the batch reached the session (it could not be read), as HTTP's.
sim::BatchOutcome unreadable(std::uint64_t sequence, const std::string& message) {
  sim::BatchOutcome o;
  o.sequence = sequence;
  o.field = "batch";
  o.reason = message;
  return o;
}

// Until no journal exists, the durable sequence is the one the session applied (as HTTP's).
std::uint64_t durableOf(const sim::BatchOutcome& o) {
  return o.accepted ? o.sequence : 0;
}

pb::BatchAck ackOf(const sim::BatchOutcome& outcome) {
  pb::BatchAck ack;  // (through the bytes: their text is made valid UTF-8 there)
  if (!ack.ParseFromString(sim::serializeBatchAck(outcome, durableOf(outcome)))) ack.Clear();
  return ack;
}

pb::SessionInfo sessionInfo(const SessionHost& host, const RenderService& render) {
  const auto state = host.state();
  pb::SessionInfo info;
  info.set_viewers(render.viewersOf(host));
  info.set_id(host.id());
  info.set_version(state->version);
  info.set_scene_name(host.scene().name);
  info.set_trajectory_samples(state->trajectory_samples);
  return info;
}

std::string numberText(double v) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

// The view of a request: the fields set (proto3: not zero, not empty) applied as the query keys
// of the REST snapshot and /ws, with their checks and texts ("width: 5 is outside 16 ... 4096").
std::optional<ServiceError> applyView(const pb::ViewSettings& v, ViewSettings& view) {
  std::map<std::string, std::string> query;
  if (!v.view().empty()) query["view"] = v.view();
  if (!v.mode().empty()) query["mode"] = v.mode();
  if (v.width() != 0) query["width"] = std::to_string(v.width());
  if (v.height() != 0) query["height"] = std::to_string(v.height());
  if (v.zoom() != 0.0) query["zoom"] = numberText(v.zoom());
  if (v.azimuth_rad() != 0.0) query["azimuth_rad"] = numberText(v.azimuth_rad());
  if (v.elevation_rad() != 0.0) query["elevation_rad"] = numberText(v.elevation_rad());
  if (auto s = applyQuery(query, view); !s) {
    const std::string& m = s.error().message;
    return ServiceError{400, "bad_view", m, "view." + m.substr(0, m.find(':'))};
  }
  return std::nullopt;
}

// A unary call answered later, from another thread (a snapshot, the figures), that ends at once
// when the client goes or the server shuts down: whoever claims `once` first finishes it.
class LaterUnary final : public grpc::ServerUnaryReactor {
 public:
  explicit LaterUnary(grpc::CallbackServerContext* context)
      : context_(context), once_(std::make_shared<std::atomic<bool>>(false)) {}

  const std::shared_ptr<std::atomic<bool>>& once() const { return once_; }
  grpc::CallbackServerContext* context() const { return context_; }
  // Finishes unless finished already.
  void finishOnce(const grpc::Status& status) {
    if (!once_->exchange(true)) Finish(status);
  }

  void OnCancel() override { finishOnce(grpc::Status::CANCELLED); }
  void OnDone() override { delete this; }

 private:
  grpc::CallbackServerContext* context_;
  std::shared_ptr<std::atomic<bool>> once_;
};

// Ingest: IngestRequests in, BatchAcks out in the order the batches came, one read and one write
// in flight. Owned by itself from open() to OnDone(); acknowledgements and retries reach it
// through weak references on the timer thread.
class IngestStream final : public grpc::ServerBidiReactor<pb::IngestRequest, pb::BatchAck>,
                           public std::enable_shared_from_this<IngestStream> {
 public:
  IngestStream(Backend& backend, grpc::CallbackServerContext* context)
      : backend_(backend), context_(context) {}

  static IngestStream* open(Backend& backend, grpc::CallbackServerContext* context) {
    auto stream = std::make_shared<IngestStream>(backend, context);
    stream->self_ = stream;
    std::unique_lock lock(stream->mutex_);
    if (auto refused = authorize(backend, context, Access::Control)) {
      stream->fail(lock, *refused);  // ends the call before any read
      return stream.get();
    }
    stream->pump(lock);  // the first read
    return stream.get();
  }

  void OnReadDone(bool ok) override {
    std::unique_lock lock(mutex_);
    reading_ = false;
    if (!ok) {  // the producer closed its side (or the call broke: OnCancel says so)
      read_ended_ = true;
      pump(lock);
      return;
    }
    if (finished_ || broken_) {  // (cancelled meanwhile: the message goes unread)
      pump(lock);
      return;
    }
    const Clock::time_point arrival = Clock::now();
    const std::string& id = request_.session_id();
    if (!host_) {
      if (id.empty()) {
        return fail(lock, {400, "missing_session",
                           "session_id: the first message of an ingest stream names its session",
                           "session_id"});
      }
      host_ = backend_.services.registry.find(id);
      if (!host_) return fail(lock, noSession(id, "session_id"));
      backend_.services.metrics.ingest_connections.fetch_add(1, std::memory_order_relaxed);
      counted_ = true;
    } else if (!id.empty() && id != host_->id()) {
      return fail(
          lock, {400, "other_session",
                 "session_id: \"" + id + "\" is not this stream's session \"" + host_->id() + "\"",
                 "session_id"});
    }
    if (request_.has_batch()) {
      const std::uint64_t index = received_++;
      const pb::SampleBatch& message = request_.batch();
      const std::size_t bytes = message.ByteSizeLong();
      Metrics& metrics = backend_.services.metrics;
      if (bytes > sim::kMaxSampleBatchBytes) {
        metrics.countRejected(RejectReason::Malformed);
        ready_[index] = ackOf(unreadable(message.sequence(),
                                         "SampleBatch: " + std::to_string(bytes) +
                                             " bytes is over the limit of " +
                                             std::to_string(sim::kMaxSampleBatchBytes) + " bytes"));
      } else if (auto batch = sim::samplesFromProto(message); !batch) {
        metrics.countRejected(RejectReason::Malformed);
        ready_[index] = ackOf(unreadable(message.sequence(), batch.error().message));
      } else {
        waiting_ = std::move(batch).value();
        waiting_index_ = index;
        waiting_arrival_ = arrival;
        if (!submitWaiting()) {
          backend_.services.logger->debug(
              "session {}: queue full; gRPC ingest waits with batch {} (no reads meanwhile)",
              host_->id(), message.sequence());
          retryLater();
        }
      }
    }
    pump(lock);
  }

  void OnWriteDone(bool ok) override {
    std::unique_lock lock(mutex_);
    writing_ = false;
    if (ok) {
      ++written_;
    } else {
      broken_ = true;
    }
    pump(lock);
  }

  void OnCancel() override {
    std::unique_lock lock(mutex_);
    broken_ = true;
    pump(lock);
  }

  void OnDone() override {
    if (counted_) {
      backend_.services.metrics.ingest_connections.fetch_sub(1, std::memory_order_relaxed);
    }
    const std::shared_ptr<IngestStream> last = std::move(self_);  // may be the last reference
  }

 private:
  // Under the lock: starts what may start now — the next ack's write, the next read, or the end
  // of the call once nothing is in flight — then does it without the lock (gRPC may run a
  // reaction inline).
  void pump(std::unique_lock<std::mutex>& lock) {
    bool read = false, write = false;
    std::optional<grpc::Status> finish;
    if (!finished_) {
      if (!writing_ && !broken_) {
        if (const auto it = ready_.find(next_ack_); it != ready_.end()) {
          out_ = std::move(it->second);
          ready_.erase(it);
          ++next_ack_;
          writing_ = write = true;
        }
      }
      const bool idle = !reading_ && !writing_;
      if (broken_) {
        if (idle) finish = grpc::Status::CANCELLED;
      } else if (read_ended_) {
        if (idle && !waiting_ && next_ack_ == received_) {
          finish = error_ ? *error_ : grpc::Status::OK;
        }
      } else if (!reading_ && !waiting_ &&
                 received_ - written_ <
                     std::max<std::size_t>(1, backend_.options.ingest_in_flight)) {
        reading_ = read = true;
      }
      if (finish) finished_ = true;
    }
    lock.unlock();
    if (write) StartWrite(&out_);
    if (read) StartRead(&request_);
    if (finish) Finish(*finish);
  }

  // The stream is refused (its session): no more reads; the acks owed go out first.
  void fail(std::unique_lock<std::mutex>& lock, const ServiceError& e) {
    error_ = refusal(context_, e);
    read_ended_ = true;
    pump(lock);
  }

  // Under the lock: hands the waiting batch to the session; false while its queue is full. After
  // kQueueWait the batch is refused instead, saying so (as HTTP's).
  bool submitWaiting() {
    const std::uint64_t index = waiting_index_;
    std::weak_ptr<IngestStream> weak = shared_from_this();
    std::weak_ptr<Scheduler> scheduler = backend_.scheduler;
    const auto done = [weak, scheduler, index](const sim::BatchOutcome& outcome) {
      // On the session's writer: the ack goes on on the timer thread.
      if (auto s = scheduler.lock()) {
        s->post([weak, index, outcome] {
          if (auto self = weak.lock()) self->acked(index, outcome);
        });
      }
    };
    if (host_->submit(std::move(*waiting_), waiting_arrival_, done)) {
      waiting_.reset();
      return true;
    }
    if (host_->stopped() || Clock::now() - waiting_arrival_ > kQueueWait) {
      sim::BatchOutcome o;
      o.sequence = waiting_->sequence;
      o.field = "batch";
      o.reason =
          host_->stopped() ? "the session was deleted" : "the session's queue stayed full for 60 s";
      ready_[index] = ackOf(o);
      waiting_.reset();
      return true;
    }
    return false;
  }

  void retryLater() {
    std::weak_ptr<IngestStream> weak = shared_from_this();
    backend_.scheduler->at(Clock::now() + kRetryInterval, [weak] {
      if (auto self = weak.lock()) self->retry();
    });
  }

  void retry() {
    std::unique_lock lock(mutex_);
    if (finished_ || broken_ || !waiting_) return;
    if (!submitWaiting()) {
      retryLater();
      return;
    }
    backend_.services.logger->debug(
        "session {}: gRPC ingest goes on after {:.1f} ms", host_->id(),
        std::chrono::duration<double, std::milli>(Clock::now() - waiting_arrival_).count());
    pump(lock);
  }

  void acked(std::uint64_t index, const sim::BatchOutcome& outcome) {
    std::unique_lock lock(mutex_);
    if (finished_) return;
    ready_[index] = ackOf(outcome);
    pump(lock);
  }

  Backend& backend_;
  grpc::CallbackServerContext* context_;
  std::shared_ptr<IngestStream> self_;  // from open() to OnDone()

  std::mutex mutex_;
  std::shared_ptr<SessionHost> host_;  // named by the first message
  pb::IngestRequest request_;          // the read's (touched only between reads)
  pb::BatchAck out_;                   // the write's (touched only between writes)
  // Batches numbered as they came: received_ so far, next_ack_ the next to write, written_ done.
  std::uint64_t received_ = 0, next_ack_ = 0, written_ = 0;
  std::map<std::uint64_t, pb::BatchAck> ready_;  // acks waiting for those before them
  // The batch the session's queue had no room for (no read meanwhile).
  std::optional<sim::SampleBatch> waiting_;
  std::uint64_t waiting_index_ = 0;
  Clock::time_point waiting_arrival_{};
  std::optional<grpc::Status> error_;  // the stream's refusal, sent once the acks owed are out
  bool reading_ = false, writing_ = false, read_ended_ = false, broken_ = false;
  bool finished_ = false, counted_ = false;
};

// Frames: one viewer of the renderer; frames written one at a time, only the newest kept while
// one is being written.
class FramesStream final : public grpc::ServerWriteReactor<pb::Frame>,
                           public std::enable_shared_from_this<FramesStream> {
 public:
  explicit FramesStream(Backend& backend) : backend_(backend) {}

  static FramesStream* open(Backend& backend, grpc::CallbackServerContext* context,
                            const pb::FramesRequest& request) {
    auto stream = std::make_shared<FramesStream>(backend);
    stream->self_ = stream;
    const auto refuse = [&](const ServiceError& e) {
      stream->finished_ = true;
      stream->Finish(refusal(context, e));
      return stream.get();
    };
    if (auto refused = authorize(backend, context, Access::View)) return refuse(*refused);
    GrpcServices& services = backend.services;
    std::shared_ptr<SessionHost> host = services.registry.find(request.session_id());
    if (!host) return refuse(noSession(request.session_id(), "session_id"));
    if (static_cast<std::size_t>(services.metrics.viewers.load()) >= backend.options.max_viewers) {
      return refuse({429, "too_many_viewers",
                     "the server has " + std::to_string(backend.options.max_viewers) +
                         " viewers, the most it takes (--max-viewers)",
                     ""});
    }
    ViewSettings view;
    if (auto e = applyView(request.view(), view)) return refuse(*e);
    if (const std::string why = services.render.unavailable(); !why.empty()) {
      return refuse({503, "no_renderer", why, ""});
    }
    stream->session_ = host->id();
    std::weak_ptr<FramesStream> weak = stream;
    stream->viewer_ = std::make_shared<Viewer>(std::move(host), view,
                                               [weak](std::shared_ptr<const EncodedFrame> frame) {
                                                 if (auto self = weak.lock())
                                                   self->deliver(std::move(frame));
                                               });
    services.metrics.viewers.fetch_add(1, std::memory_order_relaxed);
    services.render.add(stream->viewer_);
    return stream.get();
  }

  void OnWriteDone(bool ok) override {
    std::unique_lock lock(mutex_);
    writing_ = false;
    if (ok) {
      Metrics& metrics = backend_.services.metrics;
      metrics.frames_sent.fetch_add(1, std::memory_order_relaxed);
      if (writing_still_) metrics.frames_still.fetch_add(1, std::memory_order_relaxed);
    } else {
      broken_ = true;
    }
    pump(lock);
  }

  void OnCancel() override {
    std::unique_lock lock(mutex_);
    broken_ = true;
    pump(lock);
  }

  void OnDone() override {
    if (viewer_) {
      backend_.services.render.remove(viewer_);
      backend_.services.metrics.viewers.fetch_sub(1, std::memory_order_relaxed);
    }
    const std::shared_ptr<FramesStream> last = std::move(self_);  // may be the last reference
  }

 private:
  // From an encoder (a frame) or from the registry (null: the session was deleted).
  void deliver(std::shared_ptr<const EncodedFrame> frame) {
    std::unique_lock lock(mutex_);
    if (finished_) return;
    if (!frame) {
      gone_ = true;
    } else {
      if (pending_) {
        backend_.services.metrics.frames_replaced.fetch_add(1, std::memory_order_relaxed);
      }
      pending_ = std::move(frame);
    }
    pump(lock);
  }

  // Busy while a frame waits behind the one being written (the renderer skips this viewer);
  // under the lock.
  void updateBusy() {
    if (!viewer_) return;
    const bool busy = pending_ != nullptr && !finished_;
    if (viewer_->setBusy(busy) && !busy) backend_.services.render.wake();
  }

  // Under the lock: the pending frame's write, or the end once no write is in flight.
  void pump(std::unique_lock<std::mutex>& lock) {
    std::shared_ptr<const EncodedFrame> frame;
    std::optional<grpc::Status> finish;
    if (!finished_ && !writing_) {
      if (broken_) {
        finish = grpc::Status::CANCELLED;
      } else if (gone_) {
        finish =
            grpc::Status(grpc::StatusCode::NOT_FOUND, "session \"" + session_ + "\" was deleted");
      } else if (pending_) {
        frame = std::move(pending_);
        pending_.reset();
        writing_ = true;
        writing_still_ = frame->still;
      }
      if (finish) finished_ = true;
    }
    updateBusy();
    lock.unlock();
    if (frame) {  // out_ is this write's alone until OnWriteDone
      const FrameHeader& h = frame->header;
      out_.set_frame_number(h.frame_number);
      out_.set_scene_version(h.scene_version);
      out_.set_last_sequence(h.last_sequence);
      out_.set_width(h.width);
      out_.set_height(h.height);
      out_.set_codec(h.codec == kCodecJpeg ? "jpeg" : "unknown");
      out_.set_quality(h.quality);
      out_.set_render_us(h.render_us);
      out_.set_encode_us(h.encode_us);
      out_.set_data(frame->jpeg->data(), frame->jpeg->size());
      StartWrite(&out_);
    }
    if (finish) Finish(*finish);
  }

  Backend& backend_;
  std::shared_ptr<FramesStream> self_;  // from open() to OnDone()
  std::shared_ptr<Viewer> viewer_;      // set in open(), then unchanged
  std::string session_;

  std::mutex mutex_;
  std::shared_ptr<const EncodedFrame> pending_;  // the newest frame not yet written
  pb::Frame out_;
  bool writing_ = false, writing_still_ = false, broken_ = false, gone_ = false;
  bool finished_ = false;
};

std::string hostPort(const std::string& address, std::uint16_t port) {
  const bool v6 = address.find(':') != std::string::npos && !address.starts_with("[");
  return (v6 ? "[" + address + "]" : address) + ":" + std::to_string(port);
}

}  // namespace

int grpcCode(int http_status) {
  switch (http_status) {
    case 200:
    case 201:
    case 204:
      return grpc::StatusCode::OK;
    case 400:
    case 422:
      return grpc::StatusCode::INVALID_ARGUMENT;
    case 401:
      return grpc::StatusCode::UNAUTHENTICATED;
    case 403:
      return grpc::StatusCode::PERMISSION_DENIED;
    case 404:
      return grpc::StatusCode::NOT_FOUND;
    case 409:
      return grpc::StatusCode::ALREADY_EXISTS;
    case 413:
    case 429:
      return grpc::StatusCode::RESOURCE_EXHAUSTED;
    case 405:
    case 501:
      return grpc::StatusCode::UNIMPLEMENTED;
    case 503:
      return grpc::StatusCode::UNAVAILABLE;
    case 504:
      return grpc::StatusCode::DEADLINE_EXCEEDED;
    case 500:
      return grpc::StatusCode::INTERNAL;
    default:
      return grpc::StatusCode::UNKNOWN;
  }
}

struct GrpcServer::Impl final : public pb::Twin::CallbackService {
  explicit Impl(Backend b) : backend(std::move(b)) {}

  // (The generated base declares each method twice: its synchronous form stays, disabled.)
  using pb::Twin::CallbackService::CreateSession;
  using pb::Twin::CallbackService::DeleteSession;
  using pb::Twin::CallbackService::Figures;
  using pb::Twin::CallbackService::Frames;
  using pb::Twin::CallbackService::GetSession;
  using pb::Twin::CallbackService::Ingest;
  using pb::Twin::CallbackService::ListSessions;
  using pb::Twin::CallbackService::Params;
  using pb::Twin::CallbackService::SetParams;
  using pb::Twin::CallbackService::Snapshot;

  Backend backend;
  std::unique_ptr<grpc::Server> server;
  int port = 0;
  bool stopped = false;

  grpc::ServerUnaryReactor* CreateSession(grpc::CallbackServerContext* context,
                                          const pb::CreateSessionRequest* request,
                                          pb::SessionInfo* response) override {
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    if (auto refused = authorize(backend, context, Access::View)) {
      reactor->Finish(refusal(context, *refused));
      return reactor;
    }
    if (auto refused = authorize(backend, context, Access::Control)) {
      reactor->Finish(refusal(context, *refused));
      return reactor;
    }
    reactor->Finish(createSession(context, *request, *response));
    return reactor;
  }

  grpc::Status createSession(grpc::CallbackServerContext* context,
                             const pb::CreateSessionRequest& request, pb::SessionInfo& response) {
    if (!request.has_scene()) {
      return refusal(
          context, {400, "missing_scene", "scene: a dextwin.v1.Scene object is required", "scene"});
    }
    auto scene = sim::sceneFromProto(request.scene());
    if (!scene) {
      const std::string& m = scene.error().message;
      return refusal(context,
                     {400, "bad_scene", "scene." + m, "scene." + m.substr(0, m.find(':'))});
    }
    std::string scene_json;  // what the journal keeps (the message was valid: it converts)
    google::protobuf::util::JsonPrintOptions print;
    print.preserve_proto_field_names = true;
    (void)google::protobuf::util::MessageToJsonString(request.scene(), &scene_json, print);
    auto made = backend.services.registry.create(request.id(), *scene, scene_json);
    if (auto* e = std::get_if<ServiceError>(&made)) return refusal(context, *e);
    response = sessionInfo(*std::get<std::shared_ptr<SessionHost>>(made), backend.services.render);
    return grpc::Status::OK;
  }

  grpc::ServerUnaryReactor* GetSession(grpc::CallbackServerContext* context,
                                       const pb::GetSessionRequest* request,
                                       pb::SessionInfo* response) override {
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    if (auto refused = authorize(backend, context, Access::View)) {
      reactor->Finish(refusal(context, *refused));
      return reactor;
    }
    if (auto host = backend.services.registry.find(request->id())) {
      *response = sessionInfo(*host, backend.services.render);
      reactor->Finish(grpc::Status::OK);
    } else {
      reactor->Finish(refusal(context, noSession(request->id(), "id")));
    }
    return reactor;
  }

  grpc::ServerUnaryReactor* Params(grpc::CallbackServerContext* context,
                                   const pb::ParamsRequest* request,
                                   pb::ParamsResponse* response) override {
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    if (auto refused = authorize(backend, context, Access::View)) {
      reactor->Finish(refusal(context, *refused));
      return reactor;
    }
    if (auto host = backend.services.registry.find(request->session_id())) {
      response->set_json(
          boost::json::serialize(host->params(*backend.services.render.parameters())));
      reactor->Finish(grpc::Status::OK);
    } else {
      reactor->Finish(refusal(context, noSession(request->session_id(), "session_id")));
    }
    return reactor;
  }

  grpc::ServerUnaryReactor* SetParams(grpc::CallbackServerContext* context,
                                      const pb::SetParamsRequest* request,
                                      pb::ParamsResponse* response) override {
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    if (auto refused = authorize(backend, context, Access::Control)) {
      reactor->Finish(refusal(context, *refused));
      return reactor;
    }
    auto host = backend.services.registry.find(request->session_id());
    if (!host) {
      reactor->Finish(refusal(context, noSession(request->session_id(), "session_id")));
      return reactor;
    }
    boost::system::error_code ec;
    const boost::json::value body = boost::json::parse(request->json(), ec);
    if (ec) {
      reactor->Finish(
          refusal(context, {400, "bad_json", "json: not JSON: " + ec.message(), "json"}));
      return reactor;
    }
    if (auto refused = host->setParams(body, *backend.services.render.parameters())) {
      reactor->Finish(refusal(context, *refused));
      return reactor;
    }
    backend.services.render.wake();
    response->set_json(boost::json::serialize(host->params(*backend.services.render.parameters())));
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }

  grpc::ServerUnaryReactor* ListSessions(grpc::CallbackServerContext* context,
                                         const pb::ListSessionsRequest*,
                                         pb::ListSessionsResponse* response) override {
    if (auto refused = authorize(backend, context, Access::View)) {
      grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
      reactor->Finish(refusal(context, *refused));
      return reactor;
    }
    for (const auto& host : backend.services.registry.list()) {
      *response->add_sessions() = sessionInfo(*host, backend.services.render);
    }
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }

  grpc::ServerUnaryReactor* DeleteSession(grpc::CallbackServerContext* context,
                                          const pb::DeleteSessionRequest* request,
                                          pb::DeleteSessionResponse*) override {
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    if (auto refused = authorize(backend, context, Access::Control)) {
      reactor->Finish(refusal(context, *refused));
      return reactor;
    }
    reactor->Finish(backend.services.registry.remove(request->id())
                        ? grpc::Status::OK
                        : refusal(context, noSession(request->id(), "id")));
    return reactor;
  }

  grpc::ServerBidiReactor<pb::IngestRequest, pb::BatchAck>* Ingest(
      grpc::CallbackServerContext* context) override {
    return IngestStream::open(backend, context);
  }

  grpc::ServerWriteReactor<pb::Frame>* Frames(grpc::CallbackServerContext* context,
                                              const pb::FramesRequest* request) override {
    return FramesStream::open(backend, context, *request);
  }

  grpc::ServerUnaryReactor* Snapshot(grpc::CallbackServerContext* context,
                                     const pb::SnapshotRequest* request,
                                     pb::Image* response) override {
    auto* call = new LaterUnary(context);
    const auto refuse = [&](const ServiceError& e) {
      call->finishOnce(refusal(context, e));
      return call;
    };
    if (auto refused = authorize(backend, context, Access::View)) return refuse(*refused);
    SnapshotRequest snapshot;
    snapshot.host = backend.services.registry.find(request->session_id());
    if (!snapshot.host) return refuse(noSession(request->session_id(), "session_id"));
    if (auto e = applyView(request->view(), snapshot.view)) return refuse(*e);
    std::string format = request->format().empty() ? "png" : request->format();
    if (format == "png") {
      snapshot.format = render::ImageFormat::Png8;
    } else if (format == "jpg" || format == "jpeg") {
      snapshot.format = render::ImageFormat::Jpeg;
      format = "jpg";
    } else if (format == "exr") {
      snapshot.format = render::ImageFormat::Exr;
    } else {
      return refuse(
          {400, "bad_format", "format: \"" + format + "\" is not png, jpg or exr", "format"});
    }
    snapshot.min_version = request->min_version();
    std::chrono::milliseconds timeout = backend.options.snapshot_timeout;  // 0: the default
    if (request->timeout_ms() > kMaxTimeoutMs) {
      return refuse({400, "bad_timeout",
                     "timeout_ms: \"" + std::to_string(request->timeout_ms()) + "\" is not 0 ... " +
                         std::to_string(kMaxTimeoutMs),
                     "timeout_ms"});
    }
    if (request->timeout_ms() != 0) timeout = std::chrono::milliseconds(request->timeout_ms());
    if (const std::string why = backend.services.render.unavailable(); !why.empty()) {
      return refuse({503, "no_renderer", why, ""});
    }
    // Waiting ends with the client's deadline too (it would not see the image after it).
    const auto client_left = context->deadline() - std::chrono::system_clock::now();
    if (client_left < timeout) {
      timeout = std::max(std::chrono::milliseconds(0),
                         std::chrono::duration_cast<std::chrono::milliseconds>(client_left));
    }
    snapshot.deadline = Clock::now() + timeout;
    std::shared_ptr<std::atomic<bool>> once = call->once();
    backend.services.render.snapshot(
        std::move(snapshot), [call, once, response, format](sim::Result<SnapshotImage> image) {
          if (once->exchange(true)) return;  // cancelled meanwhile: the call is gone
          if (!image) {
            const std::string& m = image.error().message;
            const bool timed_out = m.starts_with("timed out");
            call->Finish(refusal(call->context(),
                                 {timed_out ? 504 : 500, timed_out ? "timeout" : "render_failed", m,
                                  timed_out ? "min_version" : ""}));
            return;
          }
          response->set_format(format);
          response->set_scene_version(image->version);
          response->set_last_sequence(image->last_sequence);
          response->set_data(image->bytes.data(), image->bytes.size());
          call->Finish(grpc::Status::OK);
        });
    return call;
  }

  grpc::ServerUnaryReactor* Figures(grpc::CallbackServerContext* context,
                                    const pb::FiguresRequest* request,
                                    pb::FiguresResponse* response) override {
    auto* call = new LaterUnary(context);
    if (auto refused = authorize(backend, context, Access::View)) {
      call->finishOnce(refusal(context, *refused));
      return call;
    }
    std::shared_ptr<SessionHost> host = backend.services.registry.find(request->session_id());
    if (!host) {
      call->finishOnce(refusal(context, noSession(request->session_id(), "session_id")));
      return call;
    }
    SessionHost* raw = host.get();  // the task runs on its writer: the host outlives it
    std::shared_ptr<std::atomic<bool>> once = call->once();
    host->post([raw, call, once, response](sim::Session& session) {
      if (once->load()) return;  // cancelled: nobody waits for them
      const boost::json::object f = raw->figures(session);
      if (once->exchange(true)) return;
      response->set_json(boost::json::serialize(f));
      call->Finish(grpc::Status::OK);
    });
    return call;
  }
};

sim::Result<std::unique_ptr<GrpcServer>> GrpcServer::start(const GrpcOptions& options,
                                                           GrpcServices services) {
  auto impl =
      std::make_unique<Impl>(Backend{options, std::move(services), std::make_shared<Scheduler>()});
  const std::string where = hostPort(options.address, options.port);
  grpc::ServerBuilder builder;
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  if (options.tls.enabled()) {
    grpc::SslServerCredentialsOptions tls;
    tls.pem_key_cert_pairs.push_back({options.tls.key_pem, options.tls.cert_pem});
    credentials = grpc::SslServerCredentials(tls);
  }
  builder.AddListeningPort(where, credentials, &impl->port);
  // The same limit as HTTP ingest: a batch of up to sim::kMaxSampleBatchBytes in its envelope.
  builder.SetMaxReceiveMessageSize(static_cast<int>(kGrpcMaxReceiveBytes));
  // A port in use is an error, not shared (gRPC sets SO_REUSEPORT by default).
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.RegisterService(impl.get());
  impl->server = builder.BuildAndStart();
  if (!impl->server || impl->port == 0) {
    impl->backend.scheduler->stop();
    return sim::Error{"--grpc " + where +
                      ": cannot listen (the address is in use, or not this machine's)"};
  }
  return std::unique_ptr<GrpcServer>(new GrpcServer(std::move(impl)));
}

GrpcServer::GrpcServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

GrpcServer::~GrpcServer() {
  stop();
}

std::uint16_t GrpcServer::port() const {
  return static_cast<std::uint16_t>(impl_->port);
}

void GrpcServer::stop() {
  if (impl_->stopped) return;
  impl_->stopped = true;
  // Running calls get the grace, then are cancelled (their OnCancel finishes them); Shutdown
  // returns once every call is done.
  impl_->server->Shutdown(std::chrono::system_clock::now() + impl_->backend.options.shutdown_grace);
  impl_->server->Wait();
  impl_->backend.scheduler->stop();
}

}  // namespace dextwin::server
