#include "mesh_run.h"

#include "dextwin/sim/core/stopwatch.h"

#include <algorithm>
#include <chrono>
#include <vector>

namespace dextwin::cli {

sim::MesherSettings meshSettings(std::optional<double> lod_error_mm,
                                 std::vector<int> cluster_chunks) {
  sim::MesherSettings settings;
  if (lod_error_mm) {
    settings.lod_errors_mm = {*lod_error_mm};
    // Tiers ascending, zeros (none) dropped.
    std::erase(cluster_chunks, 0);
    std::sort(cluster_chunks.begin(), cluster_chunks.end());
    cluster_chunks.erase(std::unique(cluster_chunks.begin(), cluster_chunks.end()),
                         cluster_chunks.end());
    settings.cluster_chunks = std::move(cluster_chunks);
  }
  return settings;
}

MeshRun runMesh(sim::Session& session, std::optional<double> lod_error_mm) {
  using Clock = std::chrono::steady_clock;
  MeshRun run;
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
    m.mesh = sim::mergeChunks(*run.snapshot, {lod});
    run.merge_ms += sim::msSince(t0);
    t0 = Clock::now();
    m.topology = sim::analyzeTopology(m.mesh);
    m.volume_mm3 = sim::meshVolume(m.mesh);
    m.area_by_tag_mm2 = sim::meshAreaByTag(m.mesh);
    run.measure_ms += sim::msSince(t0);
    return m;
  };
  run.full = measure(-1);
  if (lod_error_mm) run.lod = measure(0);
  return run;
}

}  // namespace dextwin::cli
