#include "dextwin/sim/process/simulation.h"

#include "dextwin/sim/process/session.h"

namespace dextwin::sim {

Result<Simulation> simulate(const Scene& scene, const SimulationOptions& options) {
  SessionOptions session_options;
  session_options.resolution_mm = options.resolution_mm;
  session_options.grid_offset_cells = options.grid_offset_cells;
  session_options.merge_tolerance_mm = options.merge_tolerance_mm;
  session_options.chunk_cells = options.chunk_cells;
  session_options.threads = options.threads;
  auto session = Session::create(scene, session_options);
  if (!session) return session.error();
  if (auto cut = session->runProcesses(); !cut) return cut.error();
  return std::move(*session).takeSimulation();
}

}  // namespace dextwin::sim
