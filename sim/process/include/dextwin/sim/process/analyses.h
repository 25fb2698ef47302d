// ProcessAnalyses: the micro-topography and roughness of every process of a scene that has one
// (turning and grinding passes, broaching strokes), each with the index of its process.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/process/broaching_analysis.h"
#include "dextwin/sim/process/patch_source.h"
#include "dextwin/sim/process/scene.h"
#include "dextwin/sim/process/turning_analysis.h"

#include <cstddef>
#include <vector>

namespace dextwin::sim {

// One turning or grinding process's analysis.
struct RevolvingRun {
  std::size_t process = 0;
  const char* kind = "turning";  // or "grinding": the report array it goes to
  TurningAnalysis analysis;
};

// One broaching process's analysis.
struct BroachingRun {
  std::size_t process = 0;
  BroachingAnalysis analysis;
};

struct ProcessAnalyses {
  std::vector<RevolvingRun> revolving;  // turning and grinding, in scene order
  std::vector<BroachingRun> broaching;
};

// Analyses every turning, grinding and broaching process of the scene; an error names the process
// ("processes[2].grinding: ...").
Result<ProcessAnalyses> analyzeProcesses(const Scene& scene);

// Every analysed surface, turning and grinding first, pointing into `analyses`.
std::vector<PatchSource> patchSources(const ProcessAnalyses& analyses);

}  // namespace dextwin::sim
