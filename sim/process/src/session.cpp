#include "dextwin/sim/process/session.h"

#include "dextwin/sim/core/format.h"
#include "dextwin/sim/core/stopwatch.h"
#include "dextwin/sim/kernel/revolved_cut.h"
#include "dextwin/sim/kernel/volume.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <utility>

namespace dextwin::sim {
namespace {

using Clock = std::chrono::steady_clock;

// How far outside the stock a tool position may lie before it is refused as garbage: the tool's
// reach plus this much, or the stock's diagonal where that is larger.
constexpr double kReachMarginMm = 100.0;
// The most values a vibration series may hold, and the highest rate (Hz).
constexpr std::size_t kMaxSeriesValues = 10'000'000;
constexpr double kMaxVibrationRateHz = 1e7;

bool revolving(ToolKind kind) {
  return kind == ToolKind::TurningInsert || kind == ToolKind::GrindingWheel;
}

std::string at(const char* list, std::size_t i) {
  return std::string(list) + "[" + std::to_string(i) + "]";
}

BatchOutcome refused(const SampleBatch& batch, std::int64_t index, std::string field,
                     std::string reason) {
  BatchOutcome o;
  o.sequence = batch.sequence;
  o.first_rejected_index = index;
  o.field = std::move(field);
  o.reason = std::move(reason);
  return o;
}

// A broaching stroke as the paper drives it: each tooth a tool of its own (the broach's parts of
// that tooth), moved along the stroke shifted by its offset, in the order the teeth pass.
CutStats cutBroaching(TriDexel& model, const Cutter& cutter, const Scene& scene,
                      const BroachingProcess& b, std::uint32_t process) {
  const Tool& broach = scene.tools[*scene.toolIndex(b.tool_id)];
  const BroachMotion& motion = b.motion;
  const Mat3 rotation = rotationFromZ(motion.start.axis);
  std::vector<std::size_t> order(b.teeth.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return b.teeth[x].offset_along_cut_mm > b.teeth[y].offset_along_cut_mm;
  });
  CutStats stats;
  for (const std::size_t i : order) {
    const std::uint32_t id = b.teeth[i].tooth_id;
    Tool tooth;
    tooth.id = broach.id;
    tooth.name = broach.name;
    tooth.kind = broach.kind;
    tooth.tooth_ids = {id};
    for (std::size_t slot = 0; slot < broach.tooth_ids.size(); ++slot) {
      if (broach.tooth_ids[slot] != id) continue;
      for (ConvexPart part : broach.parts) {
        if (part.tooth_slot != slot) continue;
        part.tooth_slot = 0;
        tooth.parts.push_back(std::move(part));
      }
    }
    const Vec2 o = 1e-3 * motion.tooth_offsets[i].offset_um;
    const Vec3 shift = rotation * Vec3(o.x, o.y, 0.0);
    PlacedMove move{&tooth, rotation, motion.start.position_mm + shift,
                    motion.start.position_mm + motion.stroke_mm * motion.start.axis + shift,
                    model.addCutRecord({broach.id, id, process, 0, 0})};
    stats += cutter.cut(model, std::span<const PlacedMove>(&move, 1));
  }
  return stats;
}

}  // namespace

Result<Session> Session::create(const Scene& scene, const SessionOptions& options) {
  TriDexelSettings settings;
  settings.resolution_mm = options.resolution_mm.value_or(scene.settings.resolution_mm);
  settings.grid_offset_cells = options.grid_offset_cells.value_or(scene.settings.grid_offset_cells);
  settings.chunk_cells = options.chunk_cells;
  const double h = settings.resolution_mm;
  MotionPlanOptions plan;
  const double merge = options.merge_tolerance_mm.value_or(scene.settings.merge_tolerance_mm);
  if (!std::isfinite(merge)) {
    return Error{"merge_tolerance_mm: " + formatNumber(merge) + " is not a finite number"};
  }

  auto t0 = Clock::now();
  auto model = TriDexel::create(scene.stock, settings);
  if (!model) return model.error();
  const double setup_ms = msSince(t0);
  t0 = Clock::now();
  const VolumeEstimate stock_volume = measureVolume(*model);
  const double measure_ms = msSince(t0);

  plan.merge_tolerance_mm = merge == 0.0 ? h / 20.0 : merge;
  plan.axis_tolerance_mm =
      scene.settings.axis_tolerance_mm > 0.0 ? scene.settings.axis_tolerance_mm : h / 20.0;
  Simulation run{std::move(model).value(),
                 h,
                 plan.merge_tolerance_mm,
                 plan.axis_tolerance_mm,
                 {},
                 {},
                 stock_volume,
                 {setup_ms, 0.0, 0.0, measure_ms}};
  run.plan.merge_tolerance_mm = plan.merge_tolerance_mm;
  return Session(scene, options, std::move(run), plan);
}

Session::Session(const Scene& scene, const SessionOptions& options, Simulation run,
                 MotionPlanOptions plan)
    : scene_(scene),
      options_(options),
      plan_options_(plan),
      run_(std::move(run)),
      cutter_(CutterOptions{.threads = options.threads}),
      next_live_process_(static_cast<std::uint32_t>(scene.processes.size())) {
  MesherSettings mesher = options.mesher;
  mesher.threads = options.threads;
  mesher_ = std::make_unique<SurfaceMesher>(mesher);
}

Session::Session(Session&&) noexcept = default;
Session& Session::operator=(Session&&) noexcept = default;
Session::~Session() = default;

std::uint32_t Session::recordMove(const ToolMove& m) {
  const Tool& tool = scene_.tools[m.tool_index];
  std::uint32_t first_tag = 0;
  for (std::size_t slot = 0; slot < tool.tooth_ids.size(); ++slot) {
    const std::uint32_t tag = run_.model.addCutRecord(
        {tool.id, tool.tooth_ids[slot], m.process, m.first_move, m.last_move});
    if (slot == 0) first_tag = tag;
  }
  return first_tag;
}

CutStats Session::cutMoves(const std::vector<ToolMove>& moves,
                           const std::vector<std::uint32_t>& first_tags) {
  std::vector<PlacedMove> placed;
  placed.reserve(moves.size());
  for (std::size_t i = 0; i < moves.size(); ++i) {
    const ToolMove& m = moves[i];
    const Tool& tool = scene_.tools[m.tool_index];
    placed.push_back({&tool, rotationFromZ(m.axis), m.from_mm, m.to_mm, first_tags[i]});
  }
  return cutter_.cut(run_.model, placed);
}

Result<CutStats> Session::runProcesses() {
  if (processes_run_) return Error{"runProcesses: the scene's processes ran already"};
  processes_run_ = true;
  auto t0 = Clock::now();
  MotionPlanStats plan;
  const std::vector<ToolMove> moves = planMoves(scene_, plan_options_, &plan);
  std::vector<PlacedMove> placed;
  placed.reserve(moves.size());
  TriDexel& model = run_.model;
  for (const ToolMove& m : moves) {
    placed.push_back(
        {&scene_.tools[m.tool_index], rotationFromZ(m.axis), m.from_mm, m.to_mm, recordMove(m)});
  }
  run_.timings.plan_ms += msSince(t0);

  t0 = Clock::now();
  CutStats cut;
  RevolvedCutStats revolved;
  // In scene order: each process's moves (planned moves keep their process's order), or its
  // revolved cut.
  std::size_t next = 0;
  const auto revolve = [&](const RevolvedCut& rc, std::size_t pi,
                           const char* kind) -> std::optional<Error> {
    auto r = cutRevolved(model, rc, options_.threads);
    if (!r)
      return Error{"processes[" + std::to_string(pi) + "]." + kind + ": " + r.error().message};
    revolved.ray_tests += r->ray_tests;
    revolved.interval_updates += r->interval_updates;
    return std::nullopt;
  };
  for (std::size_t pi = 0; pi < scene_.processes.size(); ++pi) {
    const Process& proc = scene_.processes[pi];
    const auto process = static_cast<std::uint32_t>(pi);
    if (proc.turning) {
      const TurningProcess& t = *proc.turning;
      // One cut record for the pass (it has no poses: first and last move 0).
      const RevolvedCut rc =
          revolvedCut(t.pass, t.profile(), model.addCutRecord({t.tool_id, 0, process, 0, 0}));
      if (auto e = revolve(rc, pi, "turning")) return *e;
      continue;
    }
    if (proc.grinding) {
      // The wheel's rim is the turning nose's profile with a flat between its edge arcs: the
      // same revolved cut, with the edge radius as the nose and the travel widened by the flat.
      const GrindingProcess& g = *proc.grinding;
      const RevolvedCut rc =
          revolvedCut(g.pass, g.profile(), model.addCutRecord({g.tool_id, 0, process, 0, 0}));
      if (auto e = revolve(rc, pi, "grinding")) return *e;
      continue;
    }
    if (proc.broaching) {
      cut += cutBroaching(model, cutter_, scene_, *proc.broaching, process);
      continue;
    }
    std::size_t end = next;
    while (end < moves.size() && moves[end].process == pi) ++end;
    cut += cutter_.cut(model, std::span<const PlacedMove>(placed.data() + next, end - next));
    next = end;
  }
  cut.ray_tests += revolved.ray_tests;
  cut.interval_updates += revolved.interval_updates;
  run_.timings.cut_ms += msSince(t0);
  run_.plan.source_moves += plan.source_moves;
  run_.plan.planned_moves += plan.planned_moves;
  run_.plan.merged_moves += plan.merged_moves;
  run_.plan.split_moves += plan.split_moves;
  run_.plan.axis_deviation_mm = std::max(run_.plan.axis_deviation_mm, plan.axis_deviation_mm);
  run_.cut += cut;
  ++version_;
  return cut;
}

Session::LivePath& Session::pathFor(std::uint32_t tool_id) {
  auto it = paths_.find(tool_id);
  if (it == paths_.end()) {
    const std::size_t index = *scene_.toolIndex(tool_id);
    const std::uint32_t process = next_live_process_++;
    it = paths_
             .emplace(tool_id, LivePath{PathPlanner(static_cast<std::uint32_t>(index), process,
                                                    scene_.tools[index].reachMm(), plan_options_),
                                        process})
             .first;
  }
  return it->second;
}

Result<Session::LiveSpindle*> Session::spindleFor(std::uint32_t tool_id, const std::string& where) {
  if (auto it = spindles_.find(tool_id); it != spindles_.end()) return &it->second;
  // The spindle axis comes from the scene's turning or grinding process for this tool.
  LiveTurningSetup setup;
  setup.tool_id = tool_id;
  bool found = false;
  for (std::size_t pi = 0; pi < scene_.processes.size() && !found; ++pi) {
    const Process& p = scene_.processes[pi];
    const RevolvingPass* pass = nullptr;
    if (p.turning && p.turning->tool_id == tool_id) {
      pass = &p.turning->pass;
      setup.nose_radius_mm = p.turning->nose_radius_mm;
    } else if (p.grinding && p.grinding->tool_id == tool_id) {
      pass = &p.grinding->pass;
      const RevolvingProfile profile = p.grinding->profile();
      setup.nose_radius_mm = profile.corner_radius_mm;
      setup.flat_width_mm = profile.flat_width_mm;
    }
    if (pass == nullptr) continue;
    setup.process = static_cast<std::uint32_t>(pi);
    setup.axis = pass->axis;
    setup.axis_point_mm = pass->axis_point_mm;
    found = true;
  }
  if (!found) {
    return Error{where + ".tool_id: " + std::to_string(tool_id) +
                 " turns with the spindle, but the scene has no turning or grinding process for "
                 "it (its spindle axis is unknown)"};
  }
  auto turning = LiveTurning::create(setup);
  if (!turning) return Error{where + ": " + turning.error().message};
  return &spindles_.emplace(tool_id, LiveSpindle{std::move(turning).value()}).first->second;
}

BatchOutcome Session::check(const SampleBatch& batch) {
  if (batch.trajectory.size() > kMaxBatchTrajectorySamples) {
    return refused(batch, -1, "trajectory",
                   std::to_string(batch.trajectory.size()) + " samples; a batch holds at most " +
                       std::to_string(kMaxBatchTrajectorySamples));
  }
  std::size_t values = 0;
  for (const VibrationSeries& v : batch.vibration) values += v.values.size();
  if (values > kMaxBatchVibrationValues) {
    return refused(batch, -1, "vibration",
                   std::to_string(values) + " values; a batch holds at most " +
                       std::to_string(kMaxBatchVibrationValues));
  }
  const Aabb stock = scene_.stock.bounds();
  const double diagonal = glm::length(stock.hi - stock.lo);
  std::map<std::uint32_t, std::int64_t> last_time;  // per tool, within the batch
  std::map<std::uint32_t, std::vector<TurningSample>> spindle_samples;
  std::map<std::uint32_t, std::vector<std::size_t>> spindle_index;
  for (std::size_t i = 0; i < batch.trajectory.size(); ++i) {
    const TrajectorySample& s = batch.trajectory[i];
    const std::string where = at("trajectory", i);
    const auto index = static_cast<std::int64_t>(i);
    const auto tool_index = scene_.toolIndex(s.tool_id);
    if (!tool_index) {
      return refused(batch, index, where + ".tool_id",
                     std::to_string(s.tool_id) + " names no tool of the scene");
    }
    const Tool& tool = scene_.tools[*tool_index];
    if (!isFinite(s.position_mm)) {
      return refused(batch, index, where + ".position_mm",
                     formatVector(s.position_mm) + " is not finite");
    }
    const double margin = tool.reachMm() + std::max(kReachMarginMm, diagonal);
    for (int k = 0; k < 3; ++k) {
      if (s.position_mm[k] < stock.lo[k] - margin || s.position_mm[k] > stock.hi[k] + margin) {
        return refused(batch, index, where + ".position_mm",
                       formatVector(s.position_mm) + " is beyond the stock's reach (" +
                           formatNumber(margin) + " mm around its bounds " +
                           formatVector(stock.lo) + " to " + formatVector(stock.hi) + ")");
      }
    }
    if (s.axis) {
      if (!isFinite(*s.axis) || std::abs(glm::length(*s.axis) - 1.0) > 1e-6) {
        return refused(batch, index, where + ".axis",
                       formatVector(*s.axis) + " is not a unit vector (within 1e-6)");
      }
    }
    // Time runs on per tool: not before the tool's previous sample.
    std::int64_t before = 0;
    bool has_before = false;
    if (auto it = last_time.find(s.tool_id); it != last_time.end()) {
      before = it->second;
      has_before = true;
    } else if (revolving(tool.kind)) {
      if (auto sp = spindles_.find(s.tool_id); sp != spindles_.end() && sp->second.has_time) {
        before = sp->second.last_time_ns;
        has_before = true;
      }
    } else if (auto p = paths_.find(s.tool_id); p != paths_.end() && p->second.has_time) {
      before = p->second.last_time_ns;
      has_before = true;
    }
    // A spindle tool's samples must also move on in time (its angle is interpolated in time).
    if (has_before && (s.time_ns < before || (revolving(tool.kind) && s.time_ns == before))) {
      return refused(batch, index, where + ".time_ns",
                     std::to_string(s.time_ns) + " is " +
                         (s.time_ns == before ? "the time of" : "before") +
                         " the previous sample of tool " + std::to_string(s.tool_id) + " (" +
                         std::to_string(before) + ")");
    }
    last_time[s.tool_id] = s.time_ns;
    if (revolving(tool.kind)) {
      if (!s.spindle_angle_rad || !std::isfinite(*s.spindle_angle_rad)) {
        return refused(batch, index, where + ".spindle_angle_rad",
                       s.spindle_angle_rad
                           ? formatNumber(*s.spindle_angle_rad) + " is not finite"
                           : std::string("missing: tool ") + std::to_string(s.tool_id) +
                                 " turns with the spindle");
      }
      auto spindle = spindleFor(s.tool_id, where);
      if (!spindle) return refused(batch, index, where + ".tool_id", spindle.error().message);
      spindle_samples[s.tool_id].push_back(
          {1e-9 * static_cast<double>(s.time_ns), s.position_mm, *s.spindle_angle_rad});
      spindle_index[s.tool_id].push_back(i);
    }
  }
  for (const auto& [tool_id, samples] : spindle_samples) {
    const LiveTurning& turning = spindles_.at(tool_id).turning;
    if (Status st = turning.check(samples, "trajectory", spindle_index.at(tool_id)); !st) {
      // The message names the sample; find its index again for the acknowledgement.
      const std::string& message = st.error().message;
      std::int64_t index = -1;
      for (std::size_t i : spindle_index.at(tool_id)) {
        if (message.rfind(at("trajectory", i), 0) == 0) index = static_cast<std::int64_t>(i);
      }
      const std::size_t colon = message.find(": ");
      std::string field = colon == std::string::npos ? "trajectory" : message.substr(0, colon);
      if (const std::size_t n = field.find(".nose_mm"); n != std::string::npos) {
        field.replace(n, 8, ".position_mm");  // the live cut's name for the sample's position
      }
      return refused(batch, index, field,
                     colon == std::string::npos ? message : message.substr(colon + 2));
    }
  }
  for (std::size_t j = 0; j < batch.vibration.size(); ++j) {
    const VibrationSeries& v = batch.vibration[j];
    const std::string where = at("vibration", j);
    if (v.axis < 0 || v.axis > 2) {
      return refused(batch, -1, where + ".axis",
                     std::to_string(v.axis) + " is not 0, 1 or 2 (x, y, z)");
    }
    if (!(std::isfinite(v.rate_hz) && v.rate_hz > 0 && v.rate_hz <= kMaxVibrationRateHz)) {
      return refused(batch, -1, where + ".rate_hz",
                     formatNumber(v.rate_hz) + " must be > 0 and at most 1e7");
    }
    if (v.values.empty()) return refused(batch, -1, where + ".values", "empty");
    if (v.values.size() > kMaxSeriesValues) {
      return refused(batch, -1, where + ".values",
                     std::to_string(v.values.size()) + " values; a series holds at most " +
                         std::to_string(kMaxSeriesValues));
    }
    for (std::size_t k = 0; k < v.values.size(); ++k) {
      if (!std::isfinite(v.values[k])) {
        return refused(batch, -1, where + ".values[" + std::to_string(k) + "]",
                       formatNumber(v.values[k]) + " is not finite");
      }
    }
  }
  BatchOutcome ok;
  ok.accepted = true;
  ok.sequence = batch.sequence;
  return ok;
}

BatchOutcome Session::apply(const SampleBatch& batch, const BeforeApply& before_apply) {
  const auto t0 = Clock::now();
  if (auto it = sequences_.find(batch.producer_id); it != sequences_.end()) {
    if (batch.sequence <= it->second) {
      BatchOutcome o;
      o.accepted = true;
      o.duplicate = true;
      o.sequence = batch.sequence;
      o.version = version_;
      return o;
    }
    if (batch.sequence != it->second + 1) {
      BatchOutcome o = refused(batch, -1, "sequence",
                               std::to_string(batch.sequence) + " leaves a gap: producer \"" +
                                   batch.producer_id + "\" is at " + std::to_string(it->second) +
                                   ", so " + std::to_string(it->second + 1) + " comes next");
      o.version = version_;
      return o;
    }
  }
  BatchOutcome outcome = check(batch);
  if (outcome.accepted && before_apply) {
    if (Status s = before_apply(batch); !s)
      outcome = refused(batch, -1, "batch", s.error().message);
  }
  if (!outcome.accepted) {
    outcome.version = version_;
    return outcome;
  }

  // Milling paths: the moves that became final, then the open chord from where the last batch
  // left it to the newest sample. The open chord keeps one cut record while it grows (its last
  // move extended), which its final move takes over.
  std::set<std::uint32_t> path_tools;
  std::vector<ToolMove> moves;
  std::vector<std::uint32_t> tags;
  std::map<std::uint32_t, std::vector<TurningSample>> spindle_samples;
  for (const TrajectorySample& s : batch.trajectory) {
    const Tool& tool = scene_.tools[*scene_.toolIndex(s.tool_id)];
    if (revolving(tool.kind)) {
      LiveSpindle& spindle = spindles_.at(s.tool_id);
      spindle_samples[s.tool_id].push_back(
          {1e-9 * static_cast<double>(s.time_ns), s.position_mm, *s.spindle_angle_rad});
      spindle.last_time_ns = s.time_ns;
      spindle.has_time = true;
      continue;
    }
    LivePath& path = pathFor(s.tool_id);
    if (s.axis) path.axis = glm::normalize(*s.axis);
    const std::size_t before = moves.size();
    path.planner.add({s.position_mm, path.axis}, moves);
    for (std::size_t i = before; i < moves.size(); ++i) tags.push_back(finalTag(path, moves[i]));
    path.last_time_ns = s.time_ns;
    path.has_time = true;
    path_tools.insert(s.tool_id);
  }
  for (std::uint32_t tool_id : path_tools) {
    LivePath& path = paths_.at(tool_id);
    const std::optional<ToolMove> pending = path.planner.pending();
    if (!pending) {
      path.open = false;
      continue;
    }
    ToolMove piece = *pending;
    if (path.open && pending->first_move == path.open_first_move) {
      // The same chord grown: cut on from where the last batch left it.
      piece.from_mm = path.open_end;
      extendRecord(pending->tool_index, path.open_tag, pending->last_move);
    } else {
      path.open = true;
      path.open_first_move = pending->first_move;
      path.open_tag = recordMove(*pending);
    }
    path.open_end = pending->to_mm;
    if (piece.from_mm == piece.to_mm && path.open_cut_once) continue;
    path.open_cut_once = true;
    moves.push_back(piece);
    tags.push_back(path.open_tag);
  }
  CutStats cut = cutMoves(moves, tags);
  for (auto& [tool_id, samples] : spindle_samples) {
    LiveTurning& turning = spindles_.at(tool_id).turning;
    const RevolvedCutStats before = turning.stats().revolved;
    // Checked above: append refuses nothing here; its cuts are revolved cuts of valid sectors.
    auto r = turning.append(run_.model, samples, options_.threads);
    if (r) {
      cut.ray_tests += r->revolved.ray_tests - before.ray_tests;
      cut.interval_updates += r->revolved.interval_updates - before.interval_updates;
    }
  }
  trajectory_samples_ += batch.trajectory.size();
  for (const VibrationSeries& v : batch.vibration) {
    vibration_values_ += v.values.size();
    vibration_.push_back(v);
  }
  sequences_[batch.producer_id] = batch.sequence;
  run_.cut += cut;
  if (!batch.trajectory.empty()) ++version_;
  outcome.version = version_;
  outcome.trajectory_samples = batch.trajectory.size();
  for (const VibrationSeries& v : batch.vibration) outcome.vibration_values += v.values.size();
  outcome.cut = cut;
  outcome.apply_ms = msSince(t0);
  return outcome;
}

void Session::finishPaths() {
  std::vector<ToolMove> finals;
  std::vector<std::uint32_t> tags;
  for (auto& [tool_id, path] : paths_) {
    const std::size_t before = finals.size();
    path.planner.finish(finals);
    for (std::size_t i = before; i < finals.size(); ++i) tags.push_back(finalTag(path, finals[i]));
    path.open = false;
  }
  if (finals.empty()) return;
  run_.cut += cutMoves(finals, tags);
  ++version_;
}

std::uint32_t Session::finalTag(LivePath& path, const ToolMove& move) {
  if (path.open && move.first_move == path.open_first_move) {
    // The open chord became final: it keeps its record, now to its last move.
    path.open = false;
    extendRecord(move.tool_index, path.open_tag, move.last_move);
    return path.open_tag;
  }
  return recordMove(move);
}

void Session::extendRecord(std::uint32_t tool_index, std::uint32_t first_tag,
                           std::uint32_t last_move) {
  const std::size_t teeth = scene_.tools[tool_index].tooth_ids.size();
  for (std::size_t slot = 0; slot < teeth; ++slot) {
    run_.model.extendCutRecord(first_tag + static_cast<std::uint32_t>(slot), last_move);
  }
}

MeshUpdateStats Session::updateMesh() {
  return mesher_->update(run_.model);
}

}  // namespace dextwin::sim
