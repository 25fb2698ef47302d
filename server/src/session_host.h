// SessionHost: one live session in the server — its sim::Session owned by one writer thread that
// applies queued batches in order, re-meshes what changed and publishes an immutable state for the
// renderer and the HTTP/gRPC handlers. Internal to dextwin_server.
//
// Backpressure, not loss: submit() refuses a batch when the queue is full (the caller stops
// reading from its producer and retries), and never drops one it accepted. With a journal a new
// batch's record is written before the batch is applied, and its `done` runs once the record is
// durable (journal.h); a duplicate's once everything before it is. Callbacks run on the writer or
// the journal's sync thread; callers post what they need back to their own executor.
//
// A recovered session first replays its journal's records on the writer (recovered() is false
// until then, and what is submitted meanwhile waits in the queue), cuts off a torn or corrupt
// tail (logged with its byte offset) and appends after the last whole record.
#pragma once

#include "journal.h"
#include "material_settings.h"
#include "metrics.h"

#include "dextwin/sim/process/analyses.h"
#include "dextwin/sim/process/figures.h"
#include "dextwin/sim/process/session.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace dextwin::server {

using Clock = std::chrono::steady_clock;

// What readers see of a session: replaced whole at each publish, never changed.
struct SessionState {
  std::uint64_t version = 0;  // the model's
  // The newest batch applied: its producer sequence and when it arrived (for sample-to-frame
  // latency); the highest sequence per producer.
  std::uint64_t last_sequence = 0;
  Clock::time_point last_batch_arrival{};
  std::shared_ptr<const sim::MeshSnapshot> snapshot;  // never null
  std::shared_ptr<const std::vector<sim::CutRecord>> records;
  std::uint64_t trajectory_samples = 0;
};

struct HostOptions {
  std::size_t queue_batches = 64;  // batches waiting at most (then submit() refuses: backpressure)
  // Re-mesh after a batch when this long has passed since the last re-mesh, or when the queue is
  // empty: a burst of batches is meshed once.
  std::chrono::milliseconds mesh_interval{40};
  Metrics* metrics = nullptr;  // re-mesh durations go here when set
  // Hears what a shader reload did to the parameters set (MaterialSettings); null: nobody.
  std::shared_ptr<spdlog::logger> logger;
  // The environment a new session starts with, and where names are looked up (the server's
  // --environment and --environment-dir).
  EnvironmentOptions environment;
};

// A session's journal: none, a new one (made by the registry), or one to recover.
struct HostJournal {
  std::unique_ptr<Journal> open;  // a new session's journal
  // A recovered session's: the journal's bytes (replayed first), its path and sync policy.
  std::shared_ptr<const std::string> recovered;
  std::filesystem::path path;
  SyncPolicy policy;
};

class SessionHost {
 public:
  using Done = std::function<void(const sim::BatchOutcome&)>;
  using Task = std::function<void(sim::Session&)>;

  // Starts the writer; it computes the scene's process analyses (for the renderer's patches),
  // meshes the stock and publishes the first state.
  SessionHost(std::string id, sim::Scene scene, sim::Session session, const HostOptions& options,
              HostJournal journal = {});
  ~SessionHost();  // stop()
  // Finishes what is queued and joins the writer; later submits are refused (stopped() tells
  // why). The registry calls it when the session is deleted, so that the last reference, which
  // a callback on the writer may hold, never has to join the writer from the writer itself.
  void stop();
  bool stopped() const;
  // stop(), then the journal closed and its file deleted (the session was deleted).
  sim::Status deleteJournal();
  // False while a recovered session still replays its journal.
  bool recovered() const { return recovered_.load(); }
  SessionHost(const SessionHost&) = delete;
  SessionHost& operator=(const SessionHost&) = delete;

  const std::string& id() const { return id_; }
  const sim::Scene& scene() const { return scene_; }

  // Queues a batch (moved from only when queued); `done` runs on the writer once it is applied or
  // refused. False: the queue is full (nothing queued, `batch` as it was; try again later), or
  // the session is stopped (stopped(): do not try again).
  bool submit(sim::SampleBatch&& batch, Clock::time_point arrival, const Done& done);
  // Runs `task` on the writer, after what is queued (figures, anything that reads the model).
  void post(Task task);
  // In a task: the session's figures, the keys of `dextwin simulate`'s report with the session's
  // id, version and sample counts (what REST and gRPC answer).
  boost::json::object figures(const sim::Session& session) const;
  std::size_t queued() const;

  std::shared_ptr<const SessionState> state() const;
  // The scene's process analyses (empty until the writer made them; never changes after).
  std::shared_ptr<const sim::ProcessAnalyses> analyses() const;
  // Waits until the published version is at least `version`; false on timeout.
  bool waitForVersion(std::uint64_t version, std::chrono::milliseconds timeout) const;
  // The shader parameters and the environment its viewers set (any thread; the renderer applies
  // them).
  const MaterialSettings& materials() const { return materials_; }
  MaterialSettings& materials() { return materials_; }
  // What /params answers: the published surfaces' materials with their parameters, and the
  // frame's, from the renderer's parameter list (RenderService::parameters(); any thread).
  // The frame's legend ranges, unless set, are the scene's patches' (what the frames show).
  boost::json::object params(const ShaderParameters& list) const;
  // PUT /params's body, all of it or nothing (MaterialSettings::update; any thread).
  std::optional<ServiceError> setParams(const boost::json::value& body,
                                        const ShaderParameters& list) {
    return materials_.update(body, list, scene_, *state()->records);
  }
  // Called on the writer after each publish (the renderer wakes up).
  void setPublishListener(std::function<void()> listener);

 private:
  struct Item {
    sim::SampleBatch batch;
    Clock::time_point arrival;
    Done done;
    Task task;  // set: a task, not a batch
  };
  void run();
  // A recovered journal's records applied in order; the journal reopened after the last whole one.
  void replayJournal();
  // What the writer does with a batch: applied (its record written first) and acknowledged (once
  // durable). True when it changed the model.
  bool applyBatch(Item& item);
  void publish(Clock::time_point last_arrival, std::uint64_t last_sequence);

  const std::string id_;
  const sim::Scene scene_;
  const HostOptions options_;
  sim::Session session_;                      // the writer's alone
  HostJournal journal_;                       // the writer's alone, then stop()'s
  std::optional<std::string> journal_error_;  // a recovered journal that cannot be reopened
  std::atomic<bool> recovered_{true};
  // The pristine lattice's chunk figures for the removed volume; figures() runs on the writer.
  mutable sim::PristineChunkCache pristine_chunks_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::deque<Item> queue_;
  std::size_t queued_batches_ = 0;
  bool stopping_ = false;
  std::shared_ptr<const SessionState> state_;
  std::shared_ptr<const sim::ProcessAnalyses> analyses_;
  std::function<void()> listener_;
  MaterialSettings materials_;
  std::thread writer_;
};

}  // namespace dextwin::server
