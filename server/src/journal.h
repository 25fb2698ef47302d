// Journal: one session's append-only journal on disk, in the recording format
// (sim/scene/recording_file.h: the magic, a header record with the scene, then one CRC32C-checked
// record per accepted SampleBatch). A batch's record is written before the batch is applied, and
// the batch is acknowledged once the record is durable under the sync policy: with `batch` one
// fdatasync on the journal's own thread covers every record written while the previous one ran
// (group commit), so durability costs latency, not throughput. Internal to dextwin_server.
//
// A failed write cuts the file back to its last whole record and refuses that batch only (a full
// disk may free up); a failed sync, or a cut that fails, leaves what the disk holds unknown, so
// the journal then refuses every later record until the server restarts and recovers it.
#pragma once

#include "metrics.h"

#include "dextwin/sim/core/error.h"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

namespace dextwin::server {

// When a written record counts as durable, and what a crash can take.
//  batch:       after its fdatasync (the default): nothing acknowledged is lost, on process death
//               or power loss.
//  interval:MS: when written; an fdatasync every MS: a process death loses nothing, a power loss
//               up to the last MS of acknowledged batches.
//  none:        when written; the kernel writes back when it likes: a process death loses
//               nothing, a power loss what the kernel had not written (Linux: up to ~30 s).
struct SyncPolicy {
  enum class Mode { Batch, Interval, None };
  Mode mode = Mode::Batch;
  std::chrono::milliseconds interval{0};  // Interval's period
};
// "batch", "interval:MS" (MS 1 ... 60000) or "none"; errors name --sync and the value.
sim::Result<SyncPolicy> parseSyncPolicy(std::string_view text);
std::string describe(const SyncPolicy& policy);

// The file name of session `id`'s journal in the data directory, and the suffix that marks one.
inline constexpr std::string_view kJournalSuffix = ".journal";
std::filesystem::path journalPath(const std::filesystem::path& data_dir, std::string_view id);

class Journal {
 public:
  using Durable = std::function<void(const sim::Status&)>;

  // A new journal at `path` holding `start` (the magic and header record): written to a
  // temporary file, synced, renamed into place and the directory synced, so that a crash leaves
  // either no journal or a whole one. Errors name the path and the system's reason; an existing
  // journal at `path` is one ("exists").
  static sim::Result<std::unique_ptr<Journal>> create(const std::filesystem::path& path,
                                                      std::string_view start,
                                                      const SyncPolicy& policy, Metrics* metrics);
  // An existing journal, appended to after its first `valid_bytes` (the recovered records); what
  // follows them (a torn or corrupt tail) is cut off and the cut synced.
  static sim::Result<std::unique_ptr<Journal>> reopen(const std::filesystem::path& path,
                                                      std::uint64_t valid_bytes,
                                                      const SyncPolicy& policy, Metrics* metrics);
  ~Journal();  // close()
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // Writes one framed record after the last (one writer at a time). Error: nothing of it stays,
  // or the journal has failed (see the file comment); the message says which and why.
  sim::Status append(std::string_view record);
  // `done` runs once every record appended before the call is durable under the policy, with the
  // error when that can no longer happen; on the sync thread, or here when it already is.
  void whenDurable(Durable done);
  // The last sync of what was written, its waiters told, the sync thread joined, the file closed;
  // later appends are refused. Not on the sync thread (a `done` must not close its journal).
  void close();
  // close(), then the file deleted (the session was deleted) and the directory synced.
  sim::Status remove();

  const std::filesystem::path& path() const { return path_; }
  std::uint64_t bytes() const;  // the file's length: its whole records
  const SyncPolicy& policy() const { return policy_; }

 private:
  Journal(std::filesystem::path path, int fd, std::uint64_t bytes, const SyncPolicy& policy,
          Metrics* metrics);
  void syncLoop();

  const std::filesystem::path path_;
  const SyncPolicy policy_;
  Metrics* const metrics_;
  int fd_ = -1;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::uint64_t bytes_ = 0;            // written (whole records)
  std::uint64_t records_written_ = 0;  // appended since open
  std::uint64_t records_synced_ = 0;
  std::optional<std::string> failed_;  // why the journal takes no more records
  struct Waiter {
    std::uint64_t records;  // durable once records_synced_ reaches it
    Durable done;
  };
  std::deque<Waiter> waiters_;
  bool stopping_ = false;
  std::thread syncer_;
};

}  // namespace dextwin::server
