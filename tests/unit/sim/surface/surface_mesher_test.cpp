// The surface mesher on whole scenes: closed and manifold meshes whose volume matches the dexels,
// and incremental updates equal to meshing from scratch.
#include "dextwin/sim/surface/surface_mesher.h"
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/sim/surface/mesh_topology.h"
#include "dextwin/sim/surface/triangle_mesh.h"
#include "exact_solid.h"
#include "scene_runs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace dextwin::sim {
namespace {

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

// The exact solid's outward normal at p (central differences of its signed distance).
Vec3 exactNormal(const ExactSolid& solid, const Vec3& p) {
  const double e = 1e-5;
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    Vec3 d(0.0);
    d[a] = e;
    g[a] = (solid.sdf(p + d) - solid.sdf(p - d)) / (2 * e);
  }
  return glm::normalize(g);
}

double angleDeg(const Vec3& a, const Vec3& b) {
  return glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), b), -1.0, 1.0)));
}

TEST(SurfaceMesher, VertexNormalsFollowTheScallopsBallSurfaces) {
  // Vertices on the balls' surfaces (below z = 49.9, at least 0.3 mm from a cusp line y = 11,
  // 13, ..., 49 and from the stock faces): the vertex normal against the exact normal there.
  const double h = 0.25;
  const Scene scene = loadScene("scallops.json");
  Simulation s = run(scene, h);
  SurfaceMesher mesher;
  mesher.update(s.model);
  const ExactSolid solid(scene, ExactSolid::Kind::Ball, 5.0, 20.0);
  double sum2 = 0, worst = 0;
  std::size_t n = 0;
  for (const auto& c : mesher.snapshot()->chunks) {
    for (std::uint32_t v = 0; v < c->vertexCount(); ++v) {
      const Vec3 p = c->worldPosition(v);
      const double to_cusp = std::abs(std::fmod(p.y - 11.0 + 100.0, 2.0) - 1.0);  // 1 at a cusp
      if (p.z > 49.9 || p.y < 12 || p.y > 48 || 1.0 - to_cusp < 0.3 || p.x < 1 || p.x > 99) {
        continue;
      }
      const double a = angleDeg(Vec3(c->normal(v)), exactNormal(solid, p));
      sum2 += a * a;
      worst = std::max(worst, a);
      ++n;
    }
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(n));
  std::printf("%zu vertices: normal error RMS %.3g deg, max %.3g deg\n", n, rms, worst);
  EXPECT_GT(n, 20000u);
  // The mean of a sphere's normals is the normal at the mean point (3e-4 degrees before packing);
  // the 10-bit packing leaves RMS 0.023, max 0.052 degrees.
  EXPECT_LT(rms, 0.05);
  EXPECT_LT(worst, 0.1);
}

TEST(SurfaceMesher, PocketWallFloorEdgeSplitsItsVertices) {
  // At the floor's edge along the straight wall y = 15 (x in 25 ... 75), each cell holding the
  // edge has two vertices: one with the floor's normal +z, one with the wall's +y, each within
  // 0.15 degrees, at the same position on the edge (z = 40, y = 15 within 1e-5 mm).
  const double h = 0.25;
  Simulation s = run(loadScene("pocket.json"), h);
  SurfaceMesher mesher;
  mesher.update(s.model);
  std::size_t split_cells = 0;
  for (const auto& c : mesher.snapshot()->chunks) {
    for (std::uint32_t v = 0; v + 1 < c->vertexCount(); ++v) {
      if (c->vertex_cells[v] != c->vertex_cells[v + 1]) continue;
      const Vec3 p = c->worldPosition(v);
      if (p.x < 25 || p.x > 75 || std::abs(p.y - 15) > h || std::abs(p.z - 40) > h) continue;
      ++split_cells;
      EXPECT_NEAR(p.y, 15.0, 1e-5);
      EXPECT_NEAR(p.z, 40.0, 1e-5);
      EXPECT_EQ(c->worldPosition(v + 1), p);
      const Vec3 n0(c->normal(v)), n1(c->normal(v + 1));
      const bool floor_first = n0.z > n1.z;
      EXPECT_LT(angleDeg(floor_first ? n0 : n1, Vec3(0, 0, 1)), 0.15);  // 10-bit normals
      EXPECT_LT(angleDeg(floor_first ? n1 : n0, Vec3(0, 1, 0)), 0.15);
    }
  }
  // One cell per lattice step along the 50 mm of edge (seam copies in a neighbour chunk count
  // again).
  EXPECT_GE(split_cells, static_cast<std::size_t>(50 / h) - 2);
}

}  // namespace
}  // namespace dextwin::sim
