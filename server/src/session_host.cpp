#include "session_host.h"

#include "dextwin/render/legend_ranges.h"

#include "dextwin/sim/scene/recording_file.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <utility>

namespace dextwin::server {

namespace {

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

SessionHost::SessionHost(std::string id, sim::Scene scene, sim::Session session,
                         const HostOptions& options, HostJournal journal)
    : id_(std::move(id)),
      scene_(std::move(scene)),
      options_(options),
      session_(std::move(session)),
      journal_(std::move(journal)),
      recovered_(journal_.recovered == nullptr),
      state_(std::make_shared<const SessionState>(
          SessionState{0,
                       0,
                       {},
                       std::make_shared<const sim::MeshSnapshot>(),
                       std::make_shared<const std::vector<sim::CutRecord>>(),
                       0})),
      analyses_(std::make_shared<const sim::ProcessAnalyses>()),
      materials_(options.logger, id_, options.environment) {
  writer_ = std::thread([this] { run(); });
}

SessionHost::~SessionHost() {
  stop();
  // Only when the last reference went on the writer itself without stop() from elsewhere (the
  // registry always stops a session it lets go): the writer cannot join itself.
  if (writer_.joinable()) writer_.detach();
}

void SessionHost::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (writer_.joinable() && writer_.get_id() != std::this_thread::get_id()) {
    writer_.join();
    if (journal_.open) journal_.open->close();  // the acks it still owes go out
  }
}

sim::Status SessionHost::deleteJournal() {
  stop();
  if (journal_.open) return journal_.open->remove();
  if (!journal_.path.empty()) {  // recovered, but not reopened
    std::error_code ec;
    std::filesystem::remove(journal_.path, ec);
    if (ec) return sim::Error{journal_.path.string() + ": cannot delete: " + ec.message()};
  }
  return {};
}

bool SessionHost::stopped() const {
  std::lock_guard lock(mutex_);
  return stopping_;
}

bool SessionHost::submit(sim::SampleBatch&& batch, Clock::time_point arrival, const Done& done) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || queued_batches_ >= options_.queue_batches) return false;
    queue_.push_back({std::move(batch), arrival, done, {}});
    ++queued_batches_;
  }
  changed_.notify_all();
  return true;
}

void SessionHost::post(Task task) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back({{}, {}, {}, std::move(task)});
  }
  changed_.notify_all();
}

boost::json::object SessionHost::figures(const sim::Session& session) const {
  // The published surface is the model's own when no chunk is dirty since: the removed volume
  // then contours only the pristine side.
  const std::shared_ptr<const sim::MeshSnapshot> surface =
      session.model().chunks().dirtyCount() == 0 ? session.snapshot() : nullptr;
  boost::json::object f = sim::figures(scene_, session.simulation(), nullptr, *analyses(), 1,
                                       sim::FigureTimings{}, surface.get(), &pristine_chunks_);
  f["session"] = id_;
  f["version"] = session.version();
  f["trajectory_samples"] = session.trajectorySamples();
  f["vibration_values"] = session.vibrationValues();
  return f;
}

std::size_t SessionHost::queued() const {
  std::lock_guard lock(mutex_);
  return queued_batches_;
}

std::shared_ptr<const SessionState> SessionHost::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

boost::json::object SessionHost::params(const ShaderParameters& list) const {
  render::FrameSettings frame;
  const render::LegendRanges legends = render::legendRanges(sim::patchSources(*analyses()));
  frame.height_range_um = legends.height_um;
  frame.ra_range_um = legends.ra_um;
  return materials_.list(list, scene_, *state()->records, frame);
}

std::shared_ptr<const sim::ProcessAnalyses> SessionHost::analyses() const {
  std::lock_guard lock(mutex_);
  return analyses_;
}

bool SessionHost::waitForVersion(std::uint64_t version, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] {
    return state_->version >= version || stopping_;
  }) && state_->version >= version;
}

void SessionHost::setPublishListener(std::function<void()> listener) {
  std::lock_guard lock(mutex_);
  listener_ = std::move(listener);
}

void SessionHost::publish(Clock::time_point last_arrival, std::uint64_t last_sequence) {
  const sim::MeshUpdateStats mesh = session_.updateMesh();
  if (options_.metrics) options_.metrics->remesh_seconds.observe(1e-3 * mesh.wall_ms);
  if (mesh.version == 1) {
    spdlog::info(
        "session {}: first surface in {:.0f} ms ({} chunks, {:.0f} ms simplifying, {:.0f} "
        "ms clustering)",
        id_, mesh.wall_ms, mesh.chunks_visited, mesh.lod_ms, mesh.cluster_ms);
  }
  auto next = std::make_shared<SessionState>();
  next->version = session_.version();
  next->last_sequence = last_sequence;
  next->last_batch_arrival = last_arrival;
  next->snapshot = session_.snapshot();
  next->records =
      std::make_shared<const std::vector<sim::CutRecord>>(session_.model().cutRecords());
  next->trajectory_samples = session_.trajectorySamples();
  std::function<void()> listener;
  {
    std::lock_guard lock(mutex_);
    state_ = std::move(next);
    listener = listener_;
  }
  changed_.notify_all();
  if (listener) listener();
}

bool SessionHost::applyBatch(Item& item) {
  Journal* journal = journal_.open.get();
  sim::BatchOutcome outcome;
  if (journal_error_) {
    outcome.sequence = item.batch.sequence;
    outcome.field = "batch";
    outcome.reason = *journal_error_;
    outcome.version = session_.version();
  } else if (journal) {
    outcome = session_.apply(item.batch, [journal](const sim::SampleBatch& batch) {
      return journal->append(sim::encodeBatchRecord(batch));
    });
  } else {
    outcome = session_.apply(item.batch);
  }
  Metrics* metrics = options_.metrics;
  if (metrics) metrics->count(outcome);
  const bool applied = outcome.accepted && !outcome.duplicate;
  if (journal && outcome.accepted) {
    // A duplicate waits too: the record it repeats may still be on its way to the disk.
    journal->whenDurable([done = std::move(item.done), outcome, metrics,
                          arrival = item.arrival](const sim::Status& durable) {
      sim::BatchOutcome o = outcome;
      if (!durable) {
        o.accepted = false;
        o.duplicate = false;
        o.field = "batch";
        o.reason = "not durable: " + durable.error().message;
      }
      if (metrics) metrics->ack_seconds.observe(secondsSince(arrival));
      if (done) done(o);
    });
  } else {
    if (metrics) metrics->ack_seconds.observe(secondsSince(item.arrival));
    if (item.done) item.done(outcome);
  }
  return applied;
}

void SessionHost::replayJournal() {
  const auto t0 = Clock::now();
  const std::string& path = journal_.path.string();
  // The registry opened the header before it made this host.
  auto reader = sim::RecordingReader::open(*journal_.recovered);
  if (!reader) {
    journal_error_ = path + ": " + reader.error().message + ": the session takes no batches";
    spdlog::error("session {}: {}", id_, *journal_error_);
    journal_.recovered.reset();
    return;
  }
  std::uint64_t samples = 0;
  std::size_t refused = 0;
  while (auto batch = reader->next()) {
    if (stopped()) return;
    const sim::BatchOutcome o = session_.apply(*batch);
    samples += batch->trajectory.size();
    // A journal holds only batches its session accepted, and the model is a function of them:
    // a refusal here means the journal is not this build's or the engine changed.
    if (!o.accepted && refused++ == 0) {
      spdlog::error("session {}: {}: record {} is refused on replay ({}: {}); skipped", id_, path,
                    reader->batchesRead(), o.field, o.reason);
    }
  }
  if (!reader->droppedTail().empty()) {
    spdlog::warn("session {}: {}: {}", id_, path, reader->droppedTail());
  }
  auto reopened =
      Journal::reopen(journal_.path, reader->validBytes(), journal_.policy, options_.metrics);
  if (reopened) {
    journal_.open = std::move(reopened).value();
  } else {
    journal_error_ = reopened.error().message + ": the session takes no batches";
    spdlog::error("session {}: {}", id_, *journal_error_);
  }
  const double seconds = secondsSince(t0);
  spdlog::info(
      "session {}: recovered {} batches ({} samples, {} bytes) from {} in {:.3f} s ({:.0f} "
      "samples/s){}",
      id_, reader->batchesRead(), samples, reader->validBytes(), path, seconds,
      seconds > 0 ? static_cast<double>(samples) / seconds : 0.0,
      refused ? ", " + std::to_string(refused) + " refused" : std::string());
  journal_.recovered.reset();
}

void SessionHost::run() {
  // What the renderer needs before the first frame: the patches of the scene's processes.
  if (auto analyses = sim::analyzeProcesses(scene_); analyses) {
    std::lock_guard lock(mutex_);
    analyses_ = std::make_shared<const sim::ProcessAnalyses>(std::move(analyses).value());
  } else {
    spdlog::warn("session {}: no micro-topography: {}", id_, analyses.error().message);
  }
  std::uint64_t last_sequence = 0;
  if (journal_.recovered) {
    replayJournal();
    if (journal_.recovered) return;  // stopped meanwhile
    for (const auto& [producer, sequence] : session_.producerSequences()) {
      last_sequence = std::max(last_sequence, sequence);
    }
  }
  publish({}, last_sequence);
  recovered_ = true;  // (after the publish: what /readyz promises is what readers see)
  Clock::time_point last_mesh = Clock::now();
  Clock::time_point last_arrival{};
  bool unpublished = false;
  for (;;) {
    Item item;
    {
      std::unique_lock lock(mutex_);
      if (queue_.empty() && unpublished) {
        lock.unlock();
        publish(last_arrival, last_sequence);
        last_mesh = Clock::now();
        unpublished = false;
        continue;
      }
      changed_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and everything done
      item = std::move(queue_.front());
      queue_.pop_front();
      if (!item.task) --queued_batches_;
    }
    if (item.task) {
      if (unpublished) {  // a task reads the model as the batches before it left it
        publish(last_arrival, last_sequence);
        last_mesh = Clock::now();
        unpublished = false;
      }
      item.task(session_);
      continue;
    }
    if (applyBatch(item)) {
      last_arrival = item.arrival;
      last_sequence = item.batch.sequence;
      unpublished = true;
    }
    if (unpublished && Clock::now() - last_mesh >= options_.mesh_interval) {
      publish(last_arrival, last_sequence);
      last_mesh = Clock::now();
      unpublished = false;
    }
  }
}

}  // namespace dextwin::server
