// The JSON report of an offline simulation (`dextwin simulate --report`). Keys are stable:
// later versions add keys, never rename them.
#pragma once

#include "dextwin/sim/process/broaching_analysis.h"
#include "dextwin/sim/process/patch_source.h"
#include "dextwin/sim/process/scene.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/process/turning_analysis.h"

#include "mesh_run.h"
#include "patch_output.h"

#include <boost/json/object.hpp>

#include <vector>

namespace dextwin::cli {

// Times the report cannot see for itself: loading the scene, and everything up to the report.
struct ReportTimings {
  double load_ms = 0;
  double export_ms = 0;   // writing --mesh
  double patches_ms = 0;  // writing --patches
  double total_ms = 0;
};

// One turning or grinding process's analysis, with the index of the process in the scene.
struct TurningRun {
  std::size_t process = 0;
  const char* kind = "turning";  // or "grinding": the report array it goes to
  sim::TurningAnalysis analysis;
};

// One broaching process's analysis, with the index of the process in the scene.
struct BroachingRun {
  std::size_t process = 0;
  sim::BroachingAnalysis analysis;
};

// The micro-topography of every process that has one.
struct ProcessAnalyses {
  std::vector<TurningRun> revolving;  // turning and grinding
  std::vector<BroachingRun> broaching;
};

// Every analysed surface, turning and grinding first, pointing into `analyses`.
std::vector<sim::PatchSource> patchSources(const ProcessAnalyses& analyses);

// `mesh` may be null (no surface was made); `patch_files` lists what --patches wrote.
boost::json::object simulationReport(const sim::Scene& scene, const sim::Simulation& run,
                                     const MeshRun* mesh, const ProcessAnalyses& analyses,
                                     int threads, const ReportTimings& timings,
                                     const std::vector<PatchFiles>& patch_files = {});

}  // namespace dextwin::cli
