#include "dextwin/sim/simulation.h"

#include "dextwin/sim/stopwatch.h"

#include "dextwin/sim/revolved_cut.h"

#include <chrono>
#include <cmath>
#include <string>

namespace dextwin::sim {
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
    return Error{"merge_tolerance_mm: " + std::to_string(merge) + " is not a finite number"};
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
  for (std::size_t pi = 0; pi < scene.processes.size(); ++pi) {
    const Process& proc = scene.processes[pi];
    if (proc.turning) {
      const TurningProcess& t = *proc.turning;
      RevolvedCut rc;
      rc.axis = t.axis;
      rc.axis_point_mm = t.axis_point_mm;
      rc.radius_mm = t.finished_radius_mm;
      rc.nose_radius_mm = t.nose_radius_mm;
      rc.start_mm = t.start_mm;
      rc.end_mm = t.end_mm;
      // One cut record for the pass (it has no poses: first and last move 0).
      rc.tag = model->addCutRecord({t.tool_id, 0, static_cast<std::uint32_t>(pi), 0, 0});
      auto r = cutRevolved(*model, rc, options.threads);
      if (!r) return Error{"processes[" + std::to_string(pi) + "].turning: " + r.error().message};
      revolved.ray_tests += r->ray_tests;
      revolved.interval_updates += r->interval_updates;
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
