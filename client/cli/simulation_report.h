// The JSON report of an offline simulation (`dextwin simulate --report`). Keys are stable:
// later versions add keys, never rename them.
#pragma once

#include "dextwin/sim/scene.h"
#include "dextwin/sim/simulation.h"
#include "dextwin/sim/turning_analysis.h"

#include "mesh_run.h"

#include <boost/json/object.hpp>

#include <vector>

namespace dextwin::cli {

// Times the report cannot see for itself: loading the scene, and everything up to the report.
struct ReportTimings {
  double load_ms = 0;
  double export_ms = 0;  // writing --mesh
  double total_ms = 0;
};

// One turning process's analysis, with the index of the process in the scene.
struct TurningRun {
  std::size_t process = 0;
  sim::TurningAnalysis analysis;
};

// `mesh` may be null (no surface was made).
boost::json::object simulationReport(const sim::Scene& scene, const sim::Simulation& run,
                                     const MeshRun* mesh, const std::vector<TurningRun>& turning,
                                     int threads, const ReportTimings& timings);

}  // namespace dextwin::cli
