#include "dextwin/sim/process/mesh_figures.h"

#include "dextwin/sim/core/stopwatch.h"

#include <algorithm>
#include <chrono>
#include <vector>

namespace dextwin::sim {

MeshFigures measureMesh(Session& session, std::optional<double> lod_error_mm) {
  using Clock = std::chrono::steady_clock;
  MeshFigures run;
  run.lod_error_mm = lod_error_mm;
  run.stats = session.updateMesh();
  run.snapshot = session.snapshot();
  for (const auto& c : run.snapshot->chunks) {
    if (!c->lods.empty()) {
      run.lod_estimated_error_mm =
          std::max(run.lod_estimated_error_mm, c->lods[0].estimated_error_mm);
    }
  }

  const auto measure = [&](int lod) {
    auto t0 = Clock::now();
    MeasuredMesh m;
    m.mesh = mergeChunks(*run.snapshot, {lod});
    run.merge_ms += msSince(t0);
    t0 = Clock::now();
    m.topology = analyzeTopology(m.mesh);
    m.volume_mm3 = meshVolume(m.mesh);
    m.area_by_tag_mm2 = meshAreaByTag(m.mesh);
    run.measure_ms += msSince(t0);
    return m;
  };
  run.full = measure(-1);
  if (lod_error_mm) run.lod = measure(0);
  return run;
}

}  // namespace dextwin::sim
