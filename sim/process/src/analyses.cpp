#include "dextwin/sim/process/analyses.h"

#include <string>
#include <utility>

namespace dextwin::sim {

Result<ProcessAnalyses> analyzeProcesses(const Scene& scene) {
  ProcessAnalyses out;
  for (std::size_t i = 0; i < scene.processes.size(); ++i) {
    const Process& p = scene.processes[i];
    if (!p.turning && !p.grinding) continue;
    const char* kind = p.turning ? "turning" : "grinding";
    auto analysis = p.turning ? analyzeTurning(*p.turning) : analyzeGrinding(*p.grinding);
    if (!analysis) {
      return Error{"processes[" + std::to_string(i) + "]." + kind + ": " +
                   analysis.error().message};
    }
    out.revolving.push_back({i, kind, std::move(analysis).value()});
  }
  for (std::size_t i = 0; i < scene.processes.size(); ++i) {
    const Process& p = scene.processes[i];
    if (!p.broaching) continue;
    auto analysis = analyzeBroaching(*p.broaching, p.broaching->teeth, scene.stock);
    if (!analysis) {
      return Error{"processes[" + std::to_string(i) + "].broaching: " + analysis.error().message};
    }
    out.broaching.push_back({i, std::move(analysis).value()});
  }
  return out;
}

std::vector<PatchSource> patchSources(const ProcessAnalyses& analyses) {
  std::vector<PatchSource> sources;
  for (const RevolvingRun& r : analyses.revolving)
    sources.push_back(patchSource(r.process, r.analysis));
  for (const BroachingRun& b : analyses.broaching)
    sources.push_back(patchSource(b.process, b.analysis));
  return sources;
}

}  // namespace dextwin::sim
