// Session: one live twin of a part — the scene's stock as a tri-dexel model, cut by the scene's own
// processes and by the samples a machine streams, its surface re-meshed where it changed, and a
// version that rises with every change. The CLI's offline run, the server and replay all drive
// this one class.
//
// Samples (samples.h) are validated whole before anything is applied, so a refused batch changes
// nothing. A milling (or broaching) tool's positions become moves through the same planner and
// merge tolerance as an offline toolpath (motion_plan.h's PathPlanner): each merged chord is cut
// once it is final, and the chord still open is cut as far as the newest sample so that the model
// keeps up with the tool (what it adds beyond the final chord lies within the merge tolerance of
// the path). A turning insert's or grinding wheel's positions with spindle angles drive the live
// revolved cut (live_turning.h) on the spindle axis of the scene's turning or grinding process for
// that tool. Vibration series are kept for the micro-topography.
//
// One writer: a session is not thread-safe; readers of its surface take snapshot()s, which never
// change.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/kernel/cutter.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/process/live_turning.h"
#include "dextwin/sim/process/motion_plan.h"
#include "dextwin/sim/process/samples.h"
#include "dextwin/sim/process/scene.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/surface/surface_mesher.h"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dextwin::sim {

struct SessionOptions {
  std::optional<double> resolution_mm;       // default: the scene's
  std::optional<Vec3> grid_offset_cells;     // default: the scene's
  std::optional<double> merge_tolerance_mm;  // default: the scene's, or h / 20
  int chunk_cells = 48;                      // lattice cells per mesh chunk edge (4 ... 62)
  int threads = 1;
  MesherSettings mesher;  // its threads are `threads`
};

// Limits on what one batch may hold (a bigger batch is refused whole, naming the limit).
inline constexpr std::size_t kMaxBatchTrajectorySamples = 1'000'000;
inline constexpr std::size_t kMaxBatchVibrationValues = 10'000'000;

// What became of a batch: applied, acknowledged again as a duplicate, or refused (the first sample
// at fault, the field and the reason: what a BatchAck carries).
struct BatchOutcome {
  bool accepted = false;
  bool duplicate = false;  // its sequence was applied before: acknowledged, not applied again
  std::uint64_t sequence = 0;
  // Refused: the index of the first trajectory sample at fault (-1: not a trajectory sample),
  // the field path ("trajectory[12].position_mm", "vibration[0].rate_hz", "sequence") and why.
  std::int64_t first_rejected_index = -1;
  std::string field;
  std::string reason;
  std::uint64_t version = 0;  // the session's after the batch
  std::size_t trajectory_samples = 0, vibration_values = 0;
  CutStats cut;  // what this batch's cuts did
  double apply_ms = 0;
};

class Session {
 public:
  // The stock as a lattice (errors name the field: resolution_mm, chunk_cells, merge tolerance).
  static Result<Session> create(const Scene& scene, const SessionOptions& options = {});

  Session(Session&&) noexcept;
  Session& operator=(Session&&) noexcept;
  ~Session();

  // The scene's own processes, in scene order: toolpaths (planned and merged), turning and
  // grinding passes (revolved cuts), broaching strokes. What `dextwin simulate` runs; once.
  Result<CutStats> runProcesses();

  // A batch of live samples (see the file comment). `before_apply`, when set, runs once the batch
  // is known to be new and valid and before anything changes (a journal writes it there); its
  // error refuses the batch (field "batch") and nothing is applied.
  using BeforeApply = std::function<Status(const SampleBatch&)>;
  BatchOutcome apply(const SampleBatch& batch, const BeforeApply& before_apply = {});
  // Every live path's open chord becomes final and is cut as planned (the end of a stream).
  void finishPaths();

  // Rises with every change of the model.
  std::uint64_t version() const { return version_; }
  const Scene& scene() const { return scene_; }
  const TriDexel& model() const { return run_.model; }
  // The model and what was measured on the way: the lattice, plan and cut statistics, the
  // stock's volume before the first cut.
  const Simulation& simulation() const { return run_; }
  Simulation takeSimulation() && { return std::move(run_); }
  // Every trajectory sample and vibration value accepted so far.
  std::uint64_t trajectorySamples() const { return trajectory_samples_; }
  std::uint64_t vibrationValues() const { return vibration_values_; }
  const std::vector<VibrationSeries>& vibration() const { return vibration_; }
  // The last sequence applied per producer.
  const std::map<std::string, std::uint64_t>& producerSequences() const { return sequences_; }

  // Re-meshes the chunks changed since the last call (all of them the first time) and publishes
  // the snapshot.
  MeshUpdateStats updateMesh();
  // The newest published surface (empty before the first updateMesh()).
  std::shared_ptr<const MeshSnapshot> snapshot() const { return mesher_->snapshot(); }
  const MesherSettings& mesherSettings() const { return mesher_->settings(); }

 private:
  // A milling tool's live path.
  struct LivePath {
    PathPlanner planner;
    std::uint32_t process = 0;
    Vec3 axis{0, 0, 1};
    std::int64_t last_time_ns = 0;
    bool has_time = false;
    // The open chord as cut so far: its first move, where its cut ends, its record's first tag.
    bool open = false;
    bool open_cut_once = false;
    std::uint32_t open_first_move = 0;
    Vec3 open_end{0.0};
    std::uint32_t open_tag = 0;
  };
  // A turning insert's or grinding wheel's live revolved cut.
  struct LiveSpindle {
    LiveTurning turning;
    std::int64_t last_time_ns = 0;
    bool has_time = false;
  };

  Session(const Scene& scene, const SessionOptions& options, Simulation run,
          MotionPlanOptions plan);

  // The whole batch checked against the session (nothing changes); empty when it may be applied.
  BatchOutcome check(const SampleBatch& batch);
  // The cut records of a move, one per tooth; returns the first tag.
  std::uint32_t recordMove(const ToolMove& move);
  void extendRecord(std::uint32_t tool_index, std::uint32_t first_tag, std::uint32_t last_move);
  // The record a final move of `path` cuts with: the open chord's when it is that chord.
  std::uint32_t finalTag(LivePath& path, const ToolMove& move);
  CutStats cutMoves(const std::vector<ToolMove>& moves, const std::vector<std::uint32_t>& tags);
  // The session's live state for a tool, made on its first sample.
  Result<LiveSpindle*> spindleFor(std::uint32_t tool_id, const std::string& at);
  LivePath& pathFor(std::uint32_t tool_id);

  Scene scene_;
  SessionOptions options_;
  MotionPlanOptions plan_options_;
  Simulation run_;
  Cutter cutter_;
  std::unique_ptr<SurfaceMesher> mesher_;
  std::uint64_t version_ = 0;
  bool processes_run_ = false;
  std::map<std::string, std::uint64_t> sequences_;
  std::map<std::uint32_t, LivePath> paths_;
  std::map<std::uint32_t, LiveSpindle> spindles_;
  std::uint32_t next_live_process_ = 0;  // live paths' process indices follow the scene's
  std::vector<VibrationSeries> vibration_;
  std::uint64_t trajectory_samples_ = 0, vibration_values_ = 0;
};

}  // namespace dextwin::sim
