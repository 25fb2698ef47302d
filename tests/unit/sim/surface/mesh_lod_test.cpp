// Levels of detail: error-bounded simplification per chunk with locked seams — the measured
// deviation from the full mesh, the triangle budget, closed seams, and materials kept apart.
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/sim/surface/mesh_deviation.h"
#include "dextwin/sim/surface/mesh_topology.h"
#include "dextwin/sim/surface/surface_mesher.h"
#include "dextwin/sim/surface/triangle_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace dextwin::sim {
namespace {

struct LodRun {
  Simulation sim;
  std::shared_ptr<const MeshSnapshot> snapshot;
};

LodRun meshWithLod(const char* scene_name, double h, double lod_error_mm) {
  auto scene = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/" + scene_name);
  EXPECT_TRUE(scene.ok());
  SimulationOptions o;
  o.resolution_mm = h;
  auto sim = simulate(*scene, o);
  EXPECT_TRUE(sim.ok());
  MesherSettings settings;
  settings.lod_errors_mm = {lod_error_mm};
  SurfaceMesher mesher(settings);
  mesher.update(sim->model);
  return {std::move(sim).value(), mesher.snapshot()};
}

class PocketLod : public ::testing::Test {
 protected:
  static constexpr double kH = 0.25;
  static void SetUpTestSuite() { run_ = new LodRun(meshWithLod("pocket.json", kH, 0.5 * kH)); }
  static void TearDownTestSuite() {
    delete run_;
    run_ = nullptr;
  }
  static LodRun* run_;
};
LodRun* PocketLod::run_ = nullptr;

TEST(PocketLodDeviation, EveryChunkWithinHalfACellOfItsFullMesh) {
  // The brute-force sampled Hausdorff distance (lodDeviation, independent of the mesher's own
  // binned check) over every chunk at h = 0.5, where the chunks are 24 mm and the walls' arcs
  // coarse: the bound asked for is 0.5 h. (meshoptimizer's quadric estimate alone reached 0.55 mm
  // here: the mesher's check redoes such chunks with a smaller error.)
  const double h = 0.5;
  const LodRun run = meshWithLod("pocket.json", h, 0.5 * h);
  double worst = 0;
  std::size_t samples = 0, redone = 0;
  for (const auto& c : run.snapshot->chunks) {
    const MeshDeviation d = lodDeviation(*c, 0);
    worst = std::max(worst, d.maxMm());
    samples += d.samples;
    redone += c->lods[0].attempts > 1;
    EXPECT_LE(c->lods[0].attempts, kLodAttempts);  // none fell back to full resolution
  }
  std::printf("%zu chunks (%zu simplified again), %zu samples: deviation max %.4f mm\n",
              run.snapshot->chunks.size(), redone, samples, worst);
  EXPECT_LE(worst, 0.5 * h);
  EXPECT_GT(samples, 100000u);
}

TEST_F(PocketLod, UsesUnderFivePercentOfTheTrianglesWithClosedSeams) {
  const TriangleMesh full = mergeChunks(*run_->snapshot);
  const TriangleMesh lod = mergeChunks(*run_->snapshot, {0});
  const double ratio =
      static_cast<double>(lod.triangleCount()) / static_cast<double>(full.triangleCount());
  std::printf("full %zu triangles, level %zu (%.2f %%)\n", full.triangleCount(),
              lod.triangleCount(), 100 * ratio);
  EXPECT_LT(ratio, 0.05);
  const MeshTopology topo = analyzeTopology(lod);
  EXPECT_EQ(topo.boundary_edges, 0u);  // seams locked: no cracks between chunks
  EXPECT_EQ(topo.misoriented_edges, 0u);
  // Volume: within 1e-4 of the full mesh's (flat faces are exact; walls move by < 0.5 h).
  EXPECT_NEAR(meshVolume(lod), meshVolume(full), 1e-4 * meshVolume(full));
}

TEST_F(PocketLod, FlatFloorCollapsesToItsChunkBorders) {
  // Triangles with all three corners on the floor plane z = 40. Chunk borders are locked, so a
  // flat face keeps about one triangle per border vertex of each chunk it crosses: for 48-cell
  // chunks that is about 4 % of the full count (measured 4.3 % at h = 0.25).
  std::size_t full_floor = 0, lod_floor = 0;
  for (const auto& c : run_->snapshot->chunks) {
    const auto onFloor = [&](const std::vector<std::uint32_t>& idx, std::size_t t) {
      for (int j = 0; j < 3; ++j) {
        if (std::abs(c->worldPosition(idx[t + j]).z - 40.0) > 1e-6) return false;
      }
      return true;
    };
    for (std::size_t t = 0; t < c->indices.size(); t += 3) full_floor += onFloor(c->indices, t);
    const auto& li = c->lods[0].indices;
    for (std::size_t t = 0; t < li.size(); t += 3) lod_floor += onFloor(li, t);
  }
  std::printf("floor: full %zu triangles, level %zu\n", full_floor, lod_floor);
  EXPECT_GT(full_floor, 100000u);
  EXPECT_LT(static_cast<double>(lod_floor), 0.05 * static_cast<double>(full_floor));
}

TEST_F(PocketLod, MaterialsNeverMerge) {
  // Every vertex a material's level-of-detail triangles use is a vertex of that material's
  // full-resolution triangles in the chunk (simplification never crosses a material border),
  // and the level keeps every material of the chunk.
  const MaterialKey material = materialKeyOf(run_->sim.model);
  std::size_t checked = 0;
  for (const auto& c : run_->snapshot->chunks) {
    std::map<std::uint64_t, std::vector<std::uint8_t>> full_vertices;
    for (const TagRange& g : c->groups) {
      auto& used = full_vertices[material(g.tag)];
      used.resize(c->vertexCount(), 0);
      for (std::uint32_t i = g.first_index; i < g.first_index + g.index_count; ++i) {
        used[c->indices[i]] = 1;
      }
    }
    std::map<std::uint64_t, std::size_t> lod_triangles;
    for (const TagRange& g : c->lods[0].groups) {
      const auto it = full_vertices.find(material(g.tag));
      ASSERT_NE(it, full_vertices.end()) << "tag " << g.tag;
      lod_triangles[material(g.tag)] += g.index_count / 3;
      for (std::uint32_t i = g.first_index; i < g.first_index + g.index_count; ++i) {
        ASSERT_TRUE(it->second[c->lods[0].indices[i]])
            << "chunk " << c->chunk.x << " " << c->chunk.y << " " << c->chunk.z;
        ++checked;
      }
    }
    for (const auto& [key, used] : full_vertices) EXPECT_GT(lod_triangles[key], 0u);
  }
  EXPECT_GT(checked, 100000u);
}

}  // namespace
}  // namespace dextwin::sim
