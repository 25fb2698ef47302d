// The JSON report of an offline simulation (`dextwin simulate --report`). Keys are stable:
// later versions add keys, never rename them.
#pragma once

#include "dextwin/sim/scene.h"
#include "dextwin/sim/simulation.h"

#include <boost/json/object.hpp>

namespace dextwin::cli {

// Times the report cannot see for itself: loading the scene, and everything up to the report.
struct ReportTimings {
  double load_ms = 0;
  double total_ms = 0;
};

boost::json::object simulationReport(const sim::Scene& scene, const sim::Simulation& run,
                                     int threads, const ReportTimings& timings);

}  // namespace dextwin::cli
