// A standard scene made ready to draw, for render tests and benchmarks: simulated at a given
// resolution, meshed with levels of detail, and each process's micro-topography analysed into a
// patch. Failures throw std::runtime_error (benchmarks have no test to fail).
#pragma once

#include "dextwin/render/scene_resources.h"
#include "dextwin/sim/process/broaching_analysis.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/process/turning_analysis.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/sim/surface/surface_mesher.h"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace dextwin::test {

struct RenderScene {
  sim::Scene scene;
  std::unique_ptr<sim::Simulation> run;  // stable address: the mesher and materials read it
  std::shared_ptr<const sim::MeshSnapshot> snapshot;
  std::vector<sim::TurningAnalysis> revolving;  // turning and grinding, in process order
  std::vector<sim::BroachingAnalysis> broaching;
  std::vector<sim::PatchSource> patches;  // into the analyses above
  sim::Aabb bounds;                       // of the mesh, mm

  RenderScene() = default;
  RenderScene(RenderScene&&) = default;  // vectors keep their buffers, so patches stay valid
  RenderScene& operator=(RenderScene&&) = default;
};

// `name` is a file of server/scenes/ without ".json".
// With levels of detail, cluster_chunks (tiers of chunks per side) also makes clusters
// (sim/cluster_lod.h).
inline RenderScene loadRenderScene(const std::string& name, double h_mm,
                                   std::vector<double> lod_errors_mm = {}, int threads = 2,
                                   std::vector<int> cluster_chunks = {}) {
  const auto fail = [&](const std::string& what) { throw std::runtime_error(name + ": " + what); };
  RenderScene r;
  auto scene = sim::loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/" + name + ".json");
  if (!scene) fail(scene.error().message);
  r.scene = std::move(scene).value();
  sim::SimulationOptions options;
  options.resolution_mm = h_mm;
  options.threads = threads;
  auto run = sim::simulate(r.scene, options);
  if (!run) fail(run.error().message);
  r.run = std::make_unique<sim::Simulation>(std::move(run).value());
  sim::MesherSettings mesher_settings;
  mesher_settings.threads = threads;
  mesher_settings.lod_errors_mm = std::move(lod_errors_mm);
  mesher_settings.cluster_chunks = std::move(cluster_chunks);
  sim::SurfaceMesher mesher(mesher_settings);
  mesher.update(r.run->model);
  r.snapshot = mesher.snapshot();
  for (const auto& c : r.snapshot->chunks)
    for (const glm::vec3& p : c->positions) r.bounds.extend(c->origin_mm + sim::Vec3(p));

  std::vector<std::size_t> revolving_process, broaching_process;
  for (std::size_t i = 0; i < r.scene.processes.size(); ++i) {
    const sim::Process& p = r.scene.processes[i];
    if (p.turning || p.grinding) {
      auto a = p.turning ? sim::analyzeTurning(*p.turning) : sim::analyzeGrinding(*p.grinding);
      if (!a) fail(a.error().message);
      r.revolving.push_back(std::move(a).value());
      revolving_process.push_back(i);
    } else if (p.broaching) {
      auto a = sim::analyzeBroaching(*p.broaching, p.broaching->teeth, r.scene.stock);
      if (!a) fail(a.error().message);
      r.broaching.push_back(std::move(a).value());
      broaching_process.push_back(i);
    }
  }
  for (std::size_t k = 0; k < r.revolving.size(); ++k)
    r.patches.push_back(sim::patchSource(revolving_process[k], r.revolving[k]));
  for (std::size_t k = 0; k < r.broaching.size(); ++k)
    r.patches.push_back(sim::patchSource(broaching_process[k], r.broaching[k]));
  return r;
}

}  // namespace dextwin::test
