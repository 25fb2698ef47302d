// Simulation: runs a whole scene through the kernel — the stock as a TriDexel, the toolpaths
// planned into moves, every move cut — and keeps what it measured on the way.
#pragma once

#include "dextwin/sim/kernel/cutter.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/process/motion_plan.h"
#include "dextwin/sim/process/scene.h"

#include <optional>

namespace dextwin::sim {

struct SimulationOptions {
  std::optional<double> resolution_mm;       // default: the scene's
  std::optional<Vec3> grid_offset_cells;     // default: the scene's
  std::optional<double> merge_tolerance_mm;  // default: the scene's, or h / 20
  int chunk_cells = 48;                      // lattice cells per mesh chunk edge (4 ... 62)
  int threads = 1;
};

struct SimulationTimings {
  double setup_ms = 0;  // the stock as a lattice
  double plan_ms = 0;   // toolpaths to moves
  double cut_ms = 0;
  double measure_ms = 0;  // the stock's volume as the dexels measure it
};

struct Simulation {
  TriDexel model;
  double resolution_mm = 0;
  double merge_tolerance_mm = 0;
  double axis_tolerance_mm = 0;
  MotionPlanStats plan;
  CutStats cut;
  VolumeEstimate stock_volume;  // measured on the lattice before the first cut
  SimulationTimings timings;
};

// A Session (session.h) of the scene that runs its processes and hands over the model.
Result<Simulation> simulate(const Scene& scene, const SimulationOptions& options);

}  // namespace dextwin::sim
