// Metrics: the server's counters, gauges and latency histograms, written in Prometheus's text
// format at /metrics (names dextwin_*, base units: seconds and bytes, counters end in _total).
// Updated from any thread (atomics); one Metrics per server, passed to who updates it.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace dextwin::sim {
struct BatchOutcome;
}

namespace dextwin::server {

// A histogram with fixed upper bounds (seconds), cumulative as Prometheus wants them.
class Histogram {
 public:
  explicit Histogram(std::vector<double> bounds);
  void observe(double value);
  // "name_bucket{le=...} n" lines, then _sum and _count; `labels` is "" or `key="value"`.
  void write(std::string& out, const std::string& name, const std::string& labels = "") const;

 private:
  std::vector<double> bounds_;
  std::vector<std::atomic<std::uint64_t>> counts_;  // per bound, then +Inf
  std::atomic<std::uint64_t> count_{0};
  std::atomic<double> sum_{0.0};
};

// Why a batch was refused, by the first part of its field path (trajectory, vibration, sequence,
// the message itself): the label of dextwin_batches_rejected_total.
enum class RejectReason { Malformed, Trajectory, Vibration, Sequence, Size, Other, Count };
const char* rejectReasonName(RejectReason reason);

struct Metrics {
  Metrics();

  std::atomic<std::uint64_t> batches_accepted{0};
  std::atomic<std::uint64_t> batches_duplicate{0};
  std::array<std::atomic<std::uint64_t>, static_cast<std::size_t>(RejectReason::Count)>
      batches_rejected{};
  std::atomic<std::uint64_t> samples_accepted{0};  // trajectory samples
  std::atomic<std::uint64_t> vibration_values{0};
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> frames_replaced{0};  // superseded before they were sent
  std::atomic<std::uint64_t> frames_still{0};     // the full-quality frame after a rest
  std::atomic<std::uint64_t> snapshots{0};
  std::atomic<std::uint64_t> http_requests{0};
  std::atomic<std::int64_t> viewers{0};
  std::atomic<std::int64_t> ingest_connections{0};
  Histogram remesh_seconds;
  Histogram render_seconds;
  Histogram encode_seconds;
  Histogram sample_to_frame_seconds;
  Histogram apply_seconds;
  // The journals (--data): bytes written, fdatasyncs and their durations, failed writes or syncs,
  // and from a batch's arrival to its acknowledgement once durable.
  std::atomic<std::uint64_t> journal_bytes{0};
  std::atomic<std::uint64_t> journal_syncs{0};
  std::atomic<std::uint64_t> journal_failures{0};
  Histogram journal_sync_seconds;
  Histogram ack_seconds;

  // Per session: its id, model version and queued batches, asked for at each scrape.
  struct SessionGauge {
    std::string id;
    std::uint64_t version = 0;
    std::size_t queued = 0;
  };
  std::function<std::vector<SessionGauge>()> sessions;

  // A batch the session applied, counted as a duplicate or refused (by the reason its field names).
  void count(const sim::BatchOutcome& outcome);
  void countRejected(RejectReason reason) {
    batches_rejected[static_cast<std::size_t>(reason)].fetch_add(1, std::memory_order_relaxed);
  }
  std::string exposition() const;
};

}  // namespace dextwin::server
