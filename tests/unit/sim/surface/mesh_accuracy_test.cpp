// The surface mesh of the standard scenes against their exact geometry (DESIGN.md): the distance
// of its vertices to the machined solid on smooth faces and everywhere, flat faces exactly flat,
// closed and manifold, the enclosed volume against the dexels' and the exact one, and the scallop
// height between two passes measured on the mesh by vertical rays.
#include "dextwin/sim/core/stopwatch.h"
#include "dextwin/sim/kernel/cutter.h"
#include "dextwin/sim/kernel/tool.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/sim/surface/mesh_topology.h"
#include "dextwin/sim/surface/surface_mesher.h"
#include "dextwin/sim/surface/triangle_mesh.h"
#include "exact_solid.h"
#include "mesh_probe.h"
#include "scene_runs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace dextwin::sim {
namespace {

// A stock face region of the pocket kind: the plane z = z_mm over [lo, hi] in xy, away from walls.
struct FloorRegion {
  double z_mm = 0;
  Vec2 lo{0.0}, hi{0.0};
};

// One pass over every vertex of every chunk mesh of a snapshot against the exact solid.
struct VertexSurvey {
  // |sdf| over vertices alone in their cell within their chunk mesh (smooth faces: split cells
  // are sharp-edge cells), and over all vertices.
  std::size_t all = 0, smooth = 0;
  double rms_smooth_mm = 0, max_mm = 0;
  Vec3 worst_at{0.0};
  // Vertices within 0.25 h of a stock face's plane and more than h from every other stock face
  // and from the cuts: how many, how many off the plane by more than 1e-6 mm, the largest offset.
  std::size_t face_checked = 0, face_off = 0;
  double face_worst_mm = 0;
  Vec3 face_worst_at{0.0};
  // The same for the floor region, if any: within 0.25 h of its plane, inside its xy range and
  // more than h from the pocket's walls.
  std::size_t floor_checked = 0, floor_off = 0;
  double floor_worst_mm = 0;
  Vec3 floor_worst_at{0.0};
};

VertexSurvey surveyVertices(const MeshSnapshot& snap, const ExactSolid& solid, double h,
                            const std::optional<FloorRegion>& floor = std::nullopt) {
  constexpr double kFlat = 1e-6;  // mm: float positions relative to their chunk (a few mm)
  VertexSurvey s;
  double sum2 = 0;
  std::vector<std::uint32_t> cells;
  for (const auto& chunk : snap.chunks) {
    cells = chunk->vertex_cells;
    std::sort(cells.begin(), cells.end());
    for (std::uint32_t v = 0; v < chunk->vertexCount(); ++v) {
      const Vec3 p = chunk->worldPosition(v);
      const double cut = solid.cutSdf(p);
      const double d = std::abs(std::max(solid.boxSdf(p), -cut));
      ++s.all;
      if (d > s.max_mm) {
        s.max_mm = d;
        s.worst_at = p;
      }
      const auto [first, last] =
          std::equal_range(cells.begin(), cells.end(), chunk->vertex_cells[v]);
      if (last - first == 1) {
        ++s.smooth;
        sum2 += d * d;
      }
      for (int a = 0; a < 3; ++a) {
        for (const double plane : {solid.lo()[a], solid.hi()[a]}) {
          const double off = std::abs(p[a] - plane);
          if (off >= 0.25 * h) continue;
          double other = cut;
          for (int b = 0; b < 3; ++b) {
            if (b != a) other = std::min({other, p[b] - solid.lo()[b], solid.hi()[b] - p[b]});
          }
          if (other <= h) continue;
          ++s.face_checked;
          s.face_off += off > kFlat;
          if (off > s.face_worst_mm) {
            s.face_worst_mm = off;
            s.face_worst_at = p;
          }
        }
      }
      if (floor && std::abs(p.z - floor->z_mm) < 0.25 * h && p.x >= floor->lo.x &&
          p.x <= floor->hi.x && p.y >= floor->lo.y && p.y <= floor->hi.y && -solid.wallSdf(p) > h) {
        const double off = std::abs(p.z - floor->z_mm);
        ++s.floor_checked;
        s.floor_off += off > kFlat;
        if (off > s.floor_worst_mm) {
          s.floor_worst_mm = off;
          s.floor_worst_at = p;
        }
      }
    }
  }
  s.rms_smooth_mm = s.smooth ? std::sqrt(sum2 / static_cast<double>(s.smooth)) : 0.0;
  std::printf(
      "vertices %zu (%zu alone in their cell): |sdf| RMS %.3g mm on smooth faces, max %.3g "
      "mm at (%.4f, %.4f, %.6f)\n",
      s.all, s.smooth, s.rms_smooth_mm, s.max_mm, s.worst_at.x, s.worst_at.y, s.worst_at.z);
  std::printf(
      "stock faces: %zu vertices checked, %zu off their plane, worst %.3g mm at (%.4f, "
      "%.4f, %.4f)\n",
      s.face_checked, s.face_off, s.face_worst_mm, s.face_worst_at.x, s.face_worst_at.y,
      s.face_worst_at.z);
  if (floor) {
    std::printf(
        "floor z = %g: %zu vertices checked, %zu off it, worst %.3g mm at (%.4f, %.4f, "
        "%.4f)\n",
        floor->z_mm, s.floor_checked, s.floor_off, s.floor_worst_mm, s.floor_worst_at.x,
        s.floor_worst_at.y, s.floor_worst_at.z);
  }
  return s;
}

// (a) RMS of |sdf| on smooth faces below 0.02 h, (b) every vertex within h / 2, and the stock's
// faces exactly flat (every vertex near one, away from other faces and cuts, on its plane within
// 1e-6 mm).
void expectVerticesOnTheSolid(const VertexSurvey& s, double h) {
  EXPECT_LT(s.rms_smooth_mm, 0.02 * h);
  EXPECT_LT(s.max_mm, 0.5 * h) << "at " << s.worst_at.x << ", " << s.worst_at.y << ", "
                               << s.worst_at.z;
  EXPECT_GT(s.face_checked, 1000u);
  EXPECT_EQ(s.face_off, 0u) << "worst " << s.face_worst_mm << " mm at " << s.face_worst_at.x << ", "
                            << s.face_worst_at.y << ", " << s.face_worst_at.z;
}

void expectClosedManifold(const TriangleMesh& mesh) {
  const MeshTopology topo = analyzeTopology(mesh);
  EXPECT_TRUE(topo.watertight);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.non_manifold_edges, 0u);
  EXPECT_EQ(topo.misoriented_edges, 0u);
  EXPECT_EQ(topo.degenerate_triangles, 0u);
  std::printf(
      "triangles %zu, vertices %zu, edges %llu: boundary %llu, non-manifold %llu, "
      "misoriented %llu, degenerate %llu\n",
      mesh.triangleCount(), mesh.vertexCount(), static_cast<unsigned long long>(topo.edges),
      static_cast<unsigned long long>(topo.boundary_edges),
      static_cast<unsigned long long>(topo.non_manifold_edges),
      static_cast<unsigned long long>(topo.misoriented_edges),
      static_cast<unsigned long long>(topo.degenerate_triangles));
}

// The mesh's volume against the exact remaining volume and the dexels' measure, each within a
// relative tolerance; prints both errors and each grid's measure.
void expectVolume(const TriangleMesh& mesh, const TriDexel& model, double exact_mm3,
                  double exact_tolerance, std::optional<double> dexel_tolerance) {
  const double got = meshVolume(mesh);
  const VolumeEstimate dexels = measureVolume(model);
  const double dexel = dexels.mean_mm3;
  std::printf(
      "volume: mesh %.4f mm^3; exact %.4f (mesh - exact %.3g, relative %.3g); dexels %.4f "
      "(mesh - dexels %.3g, relative %.3g; grids x %.4f y %.4f z %.4f)\n",
      got, exact_mm3, got - exact_mm3, (got - exact_mm3) / exact_mm3, dexel, got - dexel,
      (got - dexel) / dexel, dexels.grid_mm3[0], dexels.grid_mm3[1], dexels.grid_mm3[2]);
  EXPECT_NEAR(got, exact_mm3, exact_tolerance * exact_mm3);
  if (dexel_tolerance) {
    EXPECT_NEAR(got, dexel, *dexel_tolerance * dexel);
  }
}

struct Meshed {
  Simulation sim;
  std::shared_ptr<const MeshSnapshot> snapshot;
  TriangleMesh mesh;
};

// Simulates the scene at h and meshes it; merges the chunks into one mesh when `merge`.
Meshed simulateAndMesh(const Scene& scene, double h, Vec3 offset = Vec3(0.0), bool merge = true) {
  auto t0 = std::chrono::steady_clock::now();
  Simulation sim = run(scene, h, 1, offset);
  const double sim_ms = msSince(t0);
  t0 = std::chrono::steady_clock::now();
  SurfaceMesher mesher;
  const MeshUpdateStats st = mesher.update(sim.model);
  auto snap = mesher.snapshot();
  const double mesh_ms = msSince(t0);
  t0 = std::chrono::steady_clock::now();
  TriangleMesh mesh = merge ? mergeChunks(*snap) : TriangleMesh{};
  std::printf(
      "%s h = %.4g mm offset (%.2g, %.2g, %.2g): simulate %.0f ms, mesh %.0f ms (%llu "
      "chunks), merge %.0f ms; ambiguous nodes %llu, borrowed %llu, synthetic %llu, lost "
      "ends %llu\n",
      scene.name.c_str(), h, offset.x, offset.y, offset.z, sim_ms, mesh_ms,
      static_cast<unsigned long long>(st.chunks_visited), msSince(t0),
      static_cast<unsigned long long>(st.contour.ambiguous_nodes),
      static_cast<unsigned long long>(st.contour.borrowed_crossings),
      static_cast<unsigned long long>(st.contour.synthetic_crossings),
      static_cast<unsigned long long>(st.contour.lost_ends));
  return {std::move(sim), std::move(snap), std::move(mesh)};
}

// ---------------------------------------------------------------------------------------------
// Pocket: flat end mill R5 (length 25, pocket.json), tip at z = 40.

ExactSolid pocketSolid(const Scene& scene) {
  EXPECT_EQ(scene.tools.at(0).kind, ToolKind::FlatEndMill);
  return ExactSolid(scene, ExactSolid::Kind::Flat, 5.0, 25.0);
}

// (a)-(c) on the chunk meshes; (d) and (e) on the merged mesh when `whole_mesh`.
void checkPocket(double h, bool whole_mesh) {
  const Scene scene = loadScene("pocket.json");
  const ExactSolid solid = pocketSolid(scene);
  const Meshed m = simulateAndMesh(scene, h, Vec3(0.0), whole_mesh);
  // (c) the floor: vertices within 0.25 h of z = 40, inside [20, 80]^2 and more than h from the
  // walls, at z = 40 within 1e-6 mm; [20, 80]^2 holds (60 / h)^2 cells.
  const VertexSurvey s =
      surveyVertices(*m.snapshot, solid, h, FloorRegion{40.0, {20, 20}, {80, 80}});
  expectVerticesOnTheSolid(s, h);
  EXPECT_GT(s.floor_checked, static_cast<std::size_t>(0.9 * (60 / h) * (60 / h)));
  EXPECT_EQ(s.floor_off, 0u) << "worst " << s.floor_worst_mm << " mm at " << s.floor_worst_at.x
                             << ", " << s.floor_worst_at.y;
  if (!whole_mesh) return;
  // (d), (e): the volume within 0.005 % of the exact one and 0.01 % of the dexels' (measured at
  // h = 0.25: 4e-6 and 1.3e-5).
  expectClosedManifold(m.mesh);
  expectVolume(m.mesh, m.sim.model, 500000.0 - kPocketRemovedMm3, 5e-5, 1e-4);
}

// Measured at h = 0.25: RMS 2.3e-4 mm on smooth faces, max 0.039 mm (at a notch's cusp on the
// floor, (15.63, 22.5, 40)).
TEST(MeshAccuracy, PocketVerticesOnTheExactSurfaceAtQuarterMillimetre) {
  checkPocket(0.25, true);
}

// The vertex checks alone (the mesh is 2.9 million vertices): measured RMS 5.5e-5 mm, max 6.4e-4
// mm, so the smooth-face error falls as h^2.
TEST(MeshAccuracy, PocketVerticesOnTheExactSurfaceAtEighthMillimetre) {
  checkPocket(0.125, false);
}

// ---------------------------------------------------------------------------------------------
// Scallops: ball end mill R5, centre at z = 50, passes along x on y = 10, 12, ..., 50.

ExactSolid scallopsSolid(const Scene& scene) {
  EXPECT_EQ(scene.tools.at(0).kind, ToolKind::BallEndMill);
  return ExactSolid(scene, ExactSolid::Kind::Ball, 5.0, 20.0);
}

// Between the passes y = 30 and y = 32 at x = x0: the scallop height (max z - min z) and the cusp
// (y = 31) against the exact answers, within 0.05 h.
void expectScallop(const TriangleMesh& mesh, double h, double x0) {
  const TopProfile profile(mesh, x0, 29.9, 32.1);
  ASSERT_GT(profile.triangles(), 0u);
  std::vector<double> ys = {30.0, 31.0, 32.0};
  const double step = h / 50;
  for (int i = 0; 30.0 + i * step <= 32.0; ++i) ys.push_back(30.0 + i * step);
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin, ymax = 0;
  for (double y : ys) {
    const double z = profile.z(y);
    ASSERT_TRUE(std::isfinite(z)) << "no hit at x = " << x0 << ", y = " << y;
    if (z < zmin) zmin = z;
    if (z > zmax) {
      zmax = z;
      ymax = y;
    }
  }
  const double cusp_z = profile.z(31.0);
  std::printf(
      "x = %.4f: scallop height %.5f mm (exact %.5f, error %.3g), highest at y = %.4f; "
      "z at the cusp y = 31: %.5f (exact %.5f, error %.3g); valleys y = 30: %.5f, y = 32: "
      "%.5f (exact 45)\n",
      x0, zmax - zmin, kScallopHeightMm, zmax - zmin - kScallopHeightMm, ymax, cusp_z,
      45 + kScallopHeightMm, cusp_z - 45 - kScallopHeightMm, profile.z(30.0), profile.z(32.0));
  EXPECT_NEAR(zmax - zmin, kScallopHeightMm, 0.05 * h) << "x = " << x0;
  EXPECT_NEAR(cusp_z, 45 + kScallopHeightMm, 0.05 * h) << "x = " << x0;
  EXPECT_NEAR(profile.z(30.0), 45.0, 0.05 * h) << "x = " << x0;
  EXPECT_NEAR(profile.z(32.0), 45.0, 0.05 * h) << "x = " << x0;
}

// Measured: RMS 7.0e-4 mm on smooth faces, max 2.5e-3 mm; scallop height 0.10094 mm (exact
// 0.10102), cusp z 45.09937 (exact 45.10102), valleys 44.99844.
TEST(MeshAccuracy, ScallopsVerticesOnTheExactSurfaceAtQuarterMillimetre) {
  const double h = 0.25;
  const Scene scene = loadScene("scallops.json");
  const ExactSolid solid = scallopsSolid(scene);
  const Meshed m = simulateAndMesh(scene, h);
  expectVerticesOnTheSolid(surveyVertices(*m.snapshot, solid, h), h);
  expectClosedManifold(m.mesh);
  // The volume within 0.005 % of the exact one (measured 1.1e-5). Against the dexels only within
  // 0.1 %: their mean is itself 3.6e-4 below the exact volume here (the X and Y grids' midpoint
  // rule across the scallops; the Z grid is within 2.5e-5), the mesh 3.55e-4 above it.
  expectVolume(m.mesh, m.sim.model, 300000.0 - scallopsRemovedMm3(), 5e-5, 1e-3);
  // The cusp on a lattice column (x = 50 = 200 h: vertices sit there) and between columns.
  expectScallop(m.mesh, h, 50.0);
  expectScallop(m.mesh, h, 50.0 + 0.37 * h);
}

// Nodes at integer multiples of h: on the stock's faces, on the pass centres (y even) and on the
// cusps (y odd), the worst case for sign decisions at nodes. Measured: RMS 8.3e-4 mm, max 3.7e-3
// mm (the cusp lines: the cusp lies on a cell face, so the mesh cuts it by a chord); scallop
// height 0.09728 mm, cusp z 45.09728, valleys exactly 45.
TEST(MeshAccuracy, ScallopHeightWithTheLatticeOffsetHalfACell) {
  const double h = 0.25;
  const Scene scene = loadScene("scallops.json");
  const Meshed m = simulateAndMesh(scene, h, Vec3(0.5));
  expectVerticesOnTheSolid(surveyVertices(*m.snapshot, scallopsSolid(scene), h), h);
  expectClosedManifold(m.mesh);
  // The volume within 0.005 % of the exact one (measured 1.1e-5); not against the dexels, whose
  // X and Y grids count 0.36 % too much with nodes on the stock's faces (mean 2.4e-3 high).
  expectVolume(m.mesh, m.sim.model, 300000.0 - scallopsRemovedMm3(), 5e-5, std::nullopt);
  expectScallop(m.mesh, h, 50.0);
  expectScallop(m.mesh, h, 50.0 + 0.37 * h);
}

// ---------------------------------------------------------------------------------------------
// A wall thinner than a cell between two slots of a flat end mill R1 (h = 0.25): an oblique slot
// from (8.2, 18, 7) to (10.6, 18.4, 7) and a second one ending `wall_mm` beside its middle. The
// merged mesh must stay manifold whatever the wall's thickness.

// Edges used by more than two triangles of the merged mesh, for the failure message.
std::string overusedEdges(const TriangleMesh& mesh, std::size_t at_most) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    for (std::size_t e = 0; e < 3; ++e) {
      std::uint32_t a = mesh.indices[3 * t + e], b = mesh.indices[3 * t + (e + 1) % 3];
      if (a > b) std::swap(a, b);
      ++uses[{a, b}];
    }
  }
  std::string out;
  char line[160];
  for (const auto& [edge, n] : uses) {
    if (n <= 2 || at_most == 0) continue;
    --at_most;
    const Vec3& a = mesh.positions_mm[edge.first];
    const Vec3& b = mesh.positions_mm[edge.second];
    std::snprintf(line, sizeof line, "  used %d times: (%.4f, %.4f, %.4f) - (%.4f, %.4f, %.4f)\n",
                  n, a.x, a.y, a.z, b.x, b.y, b.z);
    out += line;
  }
  return out;
}

MeshTopology twoSlotsTopology(double wall_mm, double shift_mm) {
  TriDexelSettings settings;
  settings.resolution_mm = 0.25;
  auto created = TriDexel::create(Stock(BoxShape{Vec3(0), Vec3(20, 20, 10)}), settings);
  EXPECT_TRUE(created.ok());
  TriDexel model = std::move(created).value();
  const Tool flat = makeFlatEndMill(1, 1.0, 15);
  const Vec3 a0(8.2 + shift_mm, 18.0, 7), a1(10.6 + shift_mm, 18.4, 7);
  const Vec3 along = glm::normalize(a1 - a0);
  const Vec3 aside(along.y, -along.x, 0);
  const Vec3 b1 = 0.5 * (a0 + a1) + (2.0 + wall_mm) * aside;  // its end cap 2 R + wall away
  const Vec3 b0 = b1 + 2.0 * glm::normalize(Vec3(1.9, -1.0, 0));
  const std::vector<PlacedMove> moves = {
      {&flat, Mat3(1.0), a0, a1, model.addCutRecord({1, 0, 0, 0, 0})},
      {&flat, Mat3(1.0), b0, b1, model.addCutRecord({1, 0, 0, 1, 1})}};
  Cutter().cut(model, moves);
  SurfaceMesher mesher;
  mesher.update(model);
  const TriangleMesh mesh = mergeChunks(*mesher.snapshot());
  const MeshTopology topo = analyzeTopology(mesh);
  std::printf("wall %.2f mm, shift %.1f mm: non-manifold edges %llu, boundary %llu\n%s", wall_mm,
              shift_mm, static_cast<unsigned long long>(topo.non_manifold_edges),
              static_cast<unsigned long long>(topo.boundary_edges), overusedEdges(mesh, 3).c_str());
  return topo;
}

// Fails today for walls of 0.05 ... 0.2 mm: a cell holding both faces of the wall gets two
// vertices (their normals about 150 degrees apart) at one position, and mergeChunks welds them
// into one, so the column of edges along the wall is used by four triangles. The chunk meshes
// themselves, unwelded, have no edge used more than twice.
TEST(MeshAccuracy, WallThinnerThanACellBetweenTwoSlotsStaysManifold) {
  for (const double wall : {0.05, 0.1, 0.15, 0.2, 0.3, 0.5}) {
    for (const double shift : {0.0, 0.1}) {
      char trace[64];
      std::snprintf(trace, sizeof trace, "wall %.2f mm, slots shifted %.1f mm", wall, shift);
      SCOPED_TRACE(trace);
      const MeshTopology topo = twoSlotsTopology(wall, shift);
      EXPECT_EQ(topo.non_manifold_edges, 0u);
      EXPECT_EQ(topo.boundary_edges, 0u);
      EXPECT_TRUE(topo.watertight);
    }
  }
}

}  // namespace
}  // namespace dextwin::sim
