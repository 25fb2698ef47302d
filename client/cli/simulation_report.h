// The JSON report of an offline simulation (`dextwin simulate --report`). Keys are stable:
// later versions add keys, never rename them.
#pragma once

#include "dextwin/sim/scene.h"
#include "dextwin/sim/simulation.h"

#include "mesh_run.h"

#include <boost/json/object.hpp>

namespace dextwin::cli {

// Times the report cannot see for itself: loading the scene, and everything up to the report.
struct ReportTimings {
  double load_ms = 0;
  double export_ms = 0;  // writing --mesh
  double total_ms = 0;
};

// `mesh` may be null (no surface was made).
boost::json::object simulationReport(const sim::Scene& scene, const sim::Simulation& run,
                                     const MeshRun* mesh, int threads,
                                     const ReportTimings& timings);

}  // namespace dextwin::cli
