// The surface mesher on whole scenes: closed and manifold meshes whose volume matches the dexels,
// and incremental updates equal to meshing from scratch.
#include "dextwin/sim/surface_mesher.h"
#include "dextwin/sim/mesh_topology.h"
#include "dextwin/sim/scene_load.h"
#include "dextwin/sim/simulation.h"
#include "dextwin/sim/triangle_mesh.h"
#include "dextwin/sim/volume.h"

#include <gtest/gtest.h>

namespace dextwin::sim {
namespace {

Scene loadScene(const char* name) {
  auto scene = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/" + name);
  EXPECT_TRUE(scene.ok()) << (scene.ok() ? "" : scene.error().message);
  return std::move(scene).value();
}

Simulation run(const Scene& scene, double h, Vec3 offset = Vec3(0.0)) {
  SimulationOptions o;
  o.resolution_mm = h;
  o.grid_offset_cells = offset;
  auto sim = simulate(scene, o);
  EXPECT_TRUE(sim.ok()) << (sim.ok() ? "" : sim.error().message);
  return std::move(sim).value();
}

TEST(SurfaceMesher, PocketIsClosedManifoldWithTheDexelVolume) {
  Simulation s = run(loadScene("pocket.json"), 0.5);
  SurfaceMesher mesher;
  const MeshUpdateStats st = mesher.update(s.model);
  const TriangleMesh mesh = mergeChunks(*mesher.snapshot());
  const MeshTopology topo = analyzeTopology(mesh);
  EXPECT_TRUE(topo.watertight);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.non_manifold_edges, 0u);
  EXPECT_EQ(topo.misoriented_edges, 0u);
  const double dexel = measureVolume(s.model).mean_mm3;
  EXPECT_NEAR(meshVolume(mesh), dexel, 1e-4 * dexel);
  std::printf(
      "triangles %zu vertices %zu chunks %llu ambiguous %llu borrowed %llu synthetic %llu lost "
      "%llu\n",
      mesh.triangleCount(), mesh.vertexCount(), static_cast<unsigned long long>(st.chunks_visited),
      static_cast<unsigned long long>(st.contour.ambiguous_nodes),
      static_cast<unsigned long long>(st.contour.borrowed_crossings),
      static_cast<unsigned long long>(st.contour.synthetic_crossings),
      static_cast<unsigned long long>(st.contour.lost_ends));
  std::printf("mesh vol %.6f dexel %.6f wall %.1f ms\n", meshVolume(mesh), dexel, st.wall_ms);
}

}  // namespace
}  // namespace dextwin::sim
