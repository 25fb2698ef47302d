#include "dextwin/sim/process/simulation.h"

#include "dextwin/sim/core/format.h"
#include "dextwin/sim/core/stopwatch.h"
#include "dextwin/sim/kernel/revolved_cut.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

namespace dextwin::sim {
namespace {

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

Result<Simulation> simulate(const Scene& scene, const SimulationOptions& options) {
  using Clock = std::chrono::steady_clock;
  TriDexelSettings settings;
  settings.resolution_mm = options.resolution_mm.value_or(scene.settings.resolution_mm);
  settings.grid_offset_cells = options.grid_offset_cells.value_or(scene.settings.grid_offset_cells);
  settings.chunk_cells = options.chunk_cells;
  const double h = settings.resolution_mm;

  auto t0 = Clock::now();
  auto model = TriDexel::create(scene.stock, settings);
  if (!model) return model.error();
  const double setup_ms = msSince(t0);
  t0 = Clock::now();
  const VolumeEstimate stock_volume = measureVolume(*model);
  const double measure_ms = msSince(t0);

  t0 = Clock::now();
  MotionPlanOptions plan_options;
  const double merge = options.merge_tolerance_mm.value_or(scene.settings.merge_tolerance_mm);
  if (!std::isfinite(merge)) {
    return Error{"merge_tolerance_mm: " + formatNumber(merge) + " is not a finite number"};
  }
  plan_options.merge_tolerance_mm = merge == 0.0 ? h / 20.0 : merge;
  plan_options.axis_tolerance_mm =
      scene.settings.axis_tolerance_mm > 0.0 ? scene.settings.axis_tolerance_mm : h / 20.0;
  MotionPlanStats plan;
  const std::vector<ToolMove> moves = planMoves(scene, plan_options, &plan);

  std::vector<PlacedMove> placed;
  placed.reserve(moves.size());
  for (const ToolMove& m : moves) {
    const Tool& tool = scene.tools[m.tool_index];
    PlacedMove p{&tool, rotationFromZ(m.axis), m.from_mm, m.to_mm, 0};
    for (std::size_t slot = 0; slot < tool.tooth_ids.size(); ++slot) {
      const std::uint32_t tag = model->addCutRecord(
          {tool.id, tool.tooth_ids[slot], m.process, m.first_move, m.last_move});
      if (slot == 0) p.first_tag = tag;
    }
    placed.push_back(p);
  }
  const double plan_ms = msSince(t0);

  t0 = Clock::now();
  CutterOptions cut_options;
  cut_options.threads = options.threads;
  const Cutter cutter(cut_options);
  CutStats cut;
  RevolvedCutStats revolved;
  // In scene order: each process's moves (planned moves keep their process's order), or its
  // revolved cut.
  std::size_t next = 0;
  const auto revolve = [&](const RevolvedCut& rc, std::size_t pi,
                           const char* kind) -> std::optional<Error> {
    auto r = cutRevolved(*model, rc, options.threads);
    if (!r)
      return Error{"processes[" + std::to_string(pi) + "]." + kind + ": " + r.error().message};
    revolved.ray_tests += r->ray_tests;
    revolved.interval_updates += r->interval_updates;
    return std::nullopt;
  };
  for (std::size_t pi = 0; pi < scene.processes.size(); ++pi) {
    const Process& proc = scene.processes[pi];
    const auto process = static_cast<std::uint32_t>(pi);
    if (proc.turning) {
      const TurningProcess& t = *proc.turning;
      // One cut record for the pass (it has no poses: first and last move 0).
      const RevolvedCut rc =
          revolvedCut(t.pass, t.profile(), model->addCutRecord({t.tool_id, 0, process, 0, 0}));
      if (auto e = revolve(rc, pi, "turning")) return *e;
      continue;
    }
    if (proc.grinding) {
      // The wheel's rim is the turning nose's profile with a flat between its edge arcs: the
      // same revolved cut, with the edge radius as the nose and the travel widened by the flat.
      const GrindingProcess& g = *proc.grinding;
      const RevolvedCut rc =
          revolvedCut(g.pass, g.profile(), model->addCutRecord({g.tool_id, 0, process, 0, 0}));
      if (auto e = revolve(rc, pi, "grinding")) return *e;
      continue;
    }
    if (proc.broaching) {
      cut += cutBroaching(*model, cutter, scene, *proc.broaching, process);
      continue;
    }
    std::size_t end = next;
    while (end < moves.size() && moves[end].process == pi) ++end;
    cut += cutter.cut(*model, std::span<const PlacedMove>(placed.data() + next, end - next));
    next = end;
  }
  cut.ray_tests += revolved.ray_tests;
  cut.interval_updates += revolved.interval_updates;
  const double cut_ms = msSince(t0);

  return Simulation{std::move(model).value(),
                    h,
                    plan_options.merge_tolerance_mm,
                    plan_options.axis_tolerance_mm,
                    plan,
                    cut,
                    stock_volume,
                    {setup_ms, plan_ms, cut_ms, measure_ms}};
}

}  // namespace dextwin::sim
