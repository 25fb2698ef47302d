#include "metrics.h"

#include "dextwin/sim/core/format.h"
#include "dextwin/sim/process/session.h"

namespace dextwin::server {
namespace {

RejectReason reasonOf(const std::string& field) {
  if (field.starts_with("trajectory")) return RejectReason::Trajectory;
  if (field.starts_with("vibration")) return RejectReason::Vibration;
  if (field.starts_with("sequence")) return RejectReason::Sequence;
  return RejectReason::Other;
}

}  // namespace

void Metrics::count(const sim::BatchOutcome& o) {
  if (!o.accepted) {
    countRejected(reasonOf(o.field));
    return;
  }
  if (o.duplicate) {
    batches_duplicate.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  batches_accepted.fetch_add(1, std::memory_order_relaxed);
  samples_accepted.fetch_add(o.trajectory_samples, std::memory_order_relaxed);
  vibration_values.fetch_add(o.vibration_values, std::memory_order_relaxed);
  apply_seconds.observe(1e-3 * o.apply_ms);
}

namespace {

std::vector<double> latencyBounds() {
  return {0.001, 0.002, 0.005, 0.01, 0.02, 0.04, 0.08, 0.15, 0.3, 0.6, 1.2, 2.5, 5, 10};
}

void line(std::string& out, const std::string& name, const std::string& labels, double value) {
  out += name;
  if (!labels.empty()) out += "{" + labels + "}";
  out += " " + sim::formatNumber(value) + "\n";
}

void help(std::string& out, const char* name, const char* type, const char* text) {
  out += std::string("# HELP ") + name + " " + text + "\n# TYPE " + name + " " + type + "\n";
}

// Label values escaped as the text format asks (backslash, quote, newline).
std::string escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

}  // namespace

Histogram::Histogram(std::vector<double> bounds)
    : bounds_(std::move(bounds)), counts_(bounds_.size() + 1) {}

void Histogram::observe(double value) {
  std::size_t i = 0;
  while (i < bounds_.size() && value > bounds_[i]) ++i;
  counts_[i].fetch_add(1, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
  double sum = sum_.load(std::memory_order_relaxed);
  while (!sum_.compare_exchange_weak(sum, sum + value, std::memory_order_relaxed)) {
  }
}

void Histogram::write(std::string& out, const std::string& name, const std::string& labels) const {
  const std::string sep = labels.empty() ? "" : labels + ",";
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i <= bounds_.size(); ++i) {
    cumulative += counts_[i].load(std::memory_order_relaxed);
    const std::string le = i < bounds_.size() ? sim::formatNumber(bounds_[i]) : "+Inf";
    line(out, name + "_bucket", sep + "le=\"" + le + "\"", static_cast<double>(cumulative));
  }
  line(out, name + "_sum", labels, sum_.load(std::memory_order_relaxed));
  line(out, name + "_count", labels, static_cast<double>(count_.load(std::memory_order_relaxed)));
}

const char* rejectReasonName(RejectReason reason) {
  switch (reason) {
    case RejectReason::Malformed:
      return "malformed";
    case RejectReason::Trajectory:
      return "trajectory";
    case RejectReason::Vibration:
      return "vibration";
    case RejectReason::Sequence:
      return "sequence";
    case RejectReason::Size:
      return "size";
    case RejectReason::Other:
    case RejectReason::Count:
      break;
  }
  return "other";
}

Metrics::Metrics()
    : remesh_seconds(latencyBounds()),
      render_seconds(latencyBounds()),
      encode_seconds(latencyBounds()),
      sample_to_frame_seconds(latencyBounds()),
      apply_seconds(latencyBounds()),
      journal_sync_seconds(latencyBounds()),
      ack_seconds(latencyBounds()) {}

std::string Metrics::exposition() const {
  std::string out;
  const auto counter = [&](const char* name, const char* text, std::uint64_t v) {
    help(out, name, "counter", text);
    line(out, name, "", static_cast<double>(v));
  };
  help(out, "dextwin_batches_total", "counter", "Sample batches acknowledged, by result.");
  line(out, "dextwin_batches_total", "result=\"accepted\"",
       static_cast<double>(batches_accepted.load()));
  line(out, "dextwin_batches_total", "result=\"duplicate\"",
       static_cast<double>(batches_duplicate.load()));
  help(out, "dextwin_batches_rejected_total", "counter", "Sample batches refused, by reason.");
  for (std::size_t i = 0; i < batches_rejected.size(); ++i) {
    line(out, "dextwin_batches_rejected_total",
         std::string("reason=\"") + rejectReasonName(static_cast<RejectReason>(i)) + "\"",
         static_cast<double>(batches_rejected[i].load()));
  }
  counter("dextwin_samples_total", "Trajectory samples accepted.", samples_accepted.load());
  counter("dextwin_vibration_values_total", "Vibration values accepted.", vibration_values.load());
  counter("dextwin_frames_sent_total", "Frames sent to viewers.", frames_sent.load());
  counter("dextwin_frames_replaced_total",
          "Frames replaced by a newer one before a slow viewer took them.", frames_replaced.load());
  counter("dextwin_still_frames_total", "Full-quality frames sent once a view came to rest.",
          frames_still.load());
  counter("dextwin_snapshots_total", "Snapshots rendered.", snapshots.load());
  counter("dextwin_http_requests_total", "HTTP requests served.", http_requests.load());
  counter("dextwin_journal_bytes_total", "Bytes written to the sessions' journals.",
          journal_bytes.load());
  counter("dextwin_journal_syncs_total", "fdatasyncs of the sessions' journals.",
          journal_syncs.load());
  counter("dextwin_journal_failures_total",
          "Journal writes or syncs that failed (each refused what it carried).",
          journal_failures.load());
  help(out, "dextwin_viewers", "gauge", "Viewers connected.");
  line(out, "dextwin_viewers", "", static_cast<double>(viewers.load()));
  help(out, "dextwin_ingest_connections", "gauge", "Ingest WebSocket connections.");
  line(out, "dextwin_ingest_connections", "", static_cast<double>(ingest_connections.load()));
  const std::vector<SessionGauge> gauges = sessions ? sessions() : std::vector<SessionGauge>{};
  help(out, "dextwin_sessions", "gauge", "Sessions open.");
  line(out, "dextwin_sessions", "", static_cast<double>(gauges.size()));
  help(out, "dextwin_model_version", "gauge", "A session's model version.");
  for (const SessionGauge& g : gauges)
    line(out, "dextwin_model_version", "session=\"" + escaped(g.id) + "\"",
         static_cast<double>(g.version));
  help(out, "dextwin_queue_batches", "gauge", "Batches queued for a session's writer.");
  for (const SessionGauge& g : gauges)
    line(out, "dextwin_queue_batches", "session=\"" + escaped(g.id) + "\"",
         static_cast<double>(g.queued));
  const auto histogram = [&](const char* name, const char* text, const Histogram& h) {
    help(out, name, "histogram", text);
    h.write(out, name);
  };
  histogram("dextwin_apply_seconds", "Time to validate and cut one batch.", apply_seconds);
  histogram("dextwin_remesh_seconds", "Time to re-mesh and publish a session's surface.",
            remesh_seconds);
  histogram("dextwin_journal_sync_seconds", "Time of one journal fdatasync.", journal_sync_seconds);
  histogram("dextwin_ack_seconds",
            "From a batch's arrival to its acknowledgement (durable under --sync).", ack_seconds);
  histogram("dextwin_render_seconds", "Time to draw and read back one frame.", render_seconds);
  histogram("dextwin_encode_seconds", "Time to encode one frame.", encode_seconds);
  histogram("dextwin_sample_to_frame_seconds",
            "From a batch's arrival to the first encoded frame that shows it.",
            sample_to_frame_seconds);
  return out;
}

}  // namespace dextwin::server
