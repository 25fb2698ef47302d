// Cluster levels of detail: blocks of chunks welded and simplified as one (cluster_lod.h) cover
// each chunk once, stay closed on their own and beside chunks at any level, keep the volume
// within their error bound, need far fewer triangles than the chunks' own levels, and an update
// rebuilds only the clusters whose members changed.
#include "dextwin/sim/surface/cluster_lod.h"
#include "dextwin/sim/kernel/cutter.h"
#include "dextwin/sim/kernel/tool.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/surface/mesh_deviation.h"
#include "dextwin/sim/surface/mesh_topology.h"
#include "dextwin/sim/surface/surface_mesher.h"
#include "dextwin/sim/surface/triangle_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <tuple>

namespace dextwin::sim {
namespace {

using Key = std::tuple<int, int, int>;
Key keyOf(const glm::ivec3& c) {
  return {c.x, c.y, c.z};
}

// The box [0, 20] x [0, 20] x [0, 10] at h = 0.25 in chunks of 8 cells: 10 x 10 x 5 chunks, in
// clusters of 4 x 4 x 4 chunks (3 x 3 x 2 blocks), with a pocket and a slot cut across seams.
constexpr double kH = 0.25;
constexpr double kError = 0.5 * kH;
constexpr int kClusterChunks = 4;

struct Fixture {
  TriDexel model;
  Tool ball = makeBallEndMill(1, 1.5, 15);
  Tool flat = makeFlatEndMill(2, 1.0, 15);
  std::uint32_t moves = 0;

  static TriDexel makeModel() {
    TriDexelSettings settings;
    settings.resolution_mm = kH;
    settings.chunk_cells = 8;
    auto created = TriDexel::create(Stock(BoxShape{Vec3(0, 0, 0), Vec3(20, 20, 10)}), settings);
    EXPECT_TRUE(created.ok());
    return std::move(created).value();
  }
  Fixture() : model(makeModel()) {}

  void cut(const Tool& tool, const Vec3& from, const Vec3& to) {
    const std::uint32_t tag = model.addCutRecord({tool.id, 0, 0, moves, moves});
    ++moves;
    const PlacedMove move{&tool, Mat3(1.0), from, to, tag};
    Cutter().cut(model, {&move, 1});
  }
};

MesherSettings clustered() {
  MesherSettings s;
  s.lod_errors_mm = {kError};
  s.cluster_chunks = {kClusterChunks};
  s.threads = 2;
  return s;
}

// A snapshot of the given meshes, shaped like `like` (cells, chunking).
MeshSnapshot withChunks(const MeshSnapshot& like, std::vector<std::shared_ptr<const ChunkMesh>> c) {
  MeshSnapshot s;
  s.version = like.version;
  s.h_mm = like.h_mm;
  s.cells = like.cells;
  s.chunk_cells = like.chunk_cells;
  s.chunk_dims = like.chunk_dims;
  s.chunks = std::move(c);
  return s;
}

// The clusters' meshes, plus the chunks no cluster covers; `use` picks the clusters to take.
template <class Use>
MeshSnapshot clustersAndRest(const MeshSnapshot& snap, Use use) {
  std::vector<std::shared_ptr<const ChunkMesh>> meshes;
  std::set<Key> covered;
  for (const auto& c : snap.clusters) {
    if (!use(*c)) continue;
    meshes.push_back(std::shared_ptr<const ChunkMesh>(c, &c->mesh));
    for (const glm::ivec3& m : c->members) covered.insert(keyOf(m));
  }
  for (const auto& c : snap.chunks)
    if (!covered.count(keyOf(c->chunk))) meshes.push_back(c);
  return withChunks(snap, std::move(meshes));
}

class ClusterLod : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    f_ = new Fixture;
    f_->cut(f_->flat, Vec3(3, 3, 12), Vec3(3, 3, 7));           // a plunge
    f_->cut(f_->flat, Vec3(3, 3, 7), Vec3(17, 12, 7));          // a pocket floor across seams
    f_->cut(f_->ball, Vec3(-2, 8.3, 8.5), Vec3(22, 8.3, 8.5));  // a slot through the side faces
    mesher_ = new SurfaceMesher(clustered());
    mesher_->update(f_->model);
  }
  static void TearDownTestSuite() {
    delete mesher_;
    delete f_;
  }
  static Fixture* f_;
  static SurfaceMesher* mesher_;
};
Fixture* ClusterLod::f_ = nullptr;
SurfaceMesher* ClusterLod::mesher_ = nullptr;

TEST_F(ClusterLod, CoversEachChunkOnceWithinItsBlock) {
  const auto snap = mesher_->snapshot();
  EXPECT_EQ(snap->cluster_chunks, std::vector<int>{kClusterChunks});
  ASSERT_EQ(snap->clusters.size(), 18u);  // 3 x 3 x 2 blocks, each with surface
  std::map<Key, int> covered;
  for (const auto& c : snap->clusters) {
    EXPECT_NEAR(c->error_mm, kError, 1e-12);
    EXPECT_EQ(c->chunks_per_side, kClusterChunks);
    EXPECT_FALSE(c->mesh.empty());
    EXPECT_EQ(c->mesh.vertex_cells.size(), c->mesh.vertexCount());
    for (const glm::ivec3& m : c->members) {
      EXPECT_EQ(m / kClusterChunks, c->cluster);
      ++covered[keyOf(m)];
    }
  }
  EXPECT_EQ(covered.size(), snap->chunks.size());
  for (const auto& [k, n] : covered) EXPECT_EQ(n, 1);
}

TEST_F(ClusterLod, ClustersAloneAreWatertightAndKeepTheVolume) {
  const auto snap = mesher_->snapshot();
  const TriangleMesh full = mergeChunks(*snap);
  const TriangleMesh clusters = mergeChunks(clustersAndRest(*snap, [](auto&) { return true; }));
  const MeshTopology topo = analyzeTopology(clusters);
  EXPECT_TRUE(topo.watertight) << topo.boundary_edges << " boundary, " << topo.non_manifold_edges
                               << " non-manifold, " << topo.misoriented_edges << " misoriented";
  // The bound itself is checked point by point (EveryClusterWithinItsBoundOfItsMembersBothWays);
  // here the enclosed volume, with the tolerance of the chunk levels' test (measured: 0.23 mm^3
  // of 3833).
  const double dv = std::abs(meshVolume(clusters) - meshVolume(full));
  std::printf("clusters: %zu of %zu triangles, volume off by %.4f mm^3 of %.1f\n",
              clusters.triangleCount(), full.triangleCount(), dv, meshVolume(full));
  EXPECT_LT(dv, 1e-4 * meshVolume(full));
}

// The brute-force sampled Hausdorff distance (lodDeviation, independent of the mesher's check)
// between each cluster and its members' full-resolution triangles, both ways.
TEST_F(ClusterLod, EveryClusterWithinItsBoundOfItsMembersBothWays) {
  const auto snap = mesher_->snapshot();
  std::map<Key, const ChunkMesh*> chunks;
  for (const auto& c : snap->chunks) chunks[keyOf(c->chunk)] = c.get();
  double worst = 0;
  for (const auto& c : snap->clusters) {
    // One mesh: the members' vertices (full resolution), then the cluster's (its level).
    ChunkMesh both;
    both.origin_mm = c->mesh.origin_mm;
    for (const glm::ivec3& k : c->members) {
      const ChunkMesh& m = *chunks.at(keyOf(k));
      const auto base = static_cast<std::uint32_t>(both.positions.size());
      for (const glm::vec3& p : m.positions)
        both.positions.push_back(glm::vec3(m.origin_mm - both.origin_mm) + p);
      for (std::uint32_t i : m.indices) both.indices.push_back(base + i);
    }
    const auto base = static_cast<std::uint32_t>(both.positions.size());
    both.positions.insert(both.positions.end(), c->mesh.positions.begin(), c->mesh.positions.end());
    MeshLod level;
    for (std::uint32_t i : c->mesh.indices) level.indices.push_back(base + i);
    both.lods.push_back(std::move(level));
    const MeshDeviation d = lodDeviation(both, 0);
    EXPECT_LE(d.maxMm(), kError * (1 + 1e-6))
        << "cluster " << c->cluster.x << " " << c->cluster.y << " " << c->cluster.z;
    worst = std::max(worst, d.maxMm());
  }
  std::printf("largest cluster deviation %.4f mm (bound %.4f)\n", worst, kError);
}

TEST_F(ClusterLod, ClustersBesideChunkLevelsStayWatertight) {
  const auto snap = mesher_->snapshot();
  // A checkerboard of clusters; the other blocks' chunks at their own level (lod 0; a cluster has
  // no level 0 of its own, so mergeChunks takes its mesh).
  const MeshSnapshot mixed = clustersAndRest(*snap, [](const ClusterMesh& c) {
    return (c.cluster.x + c.cluster.y + c.cluster.z) % 2 == 0;
  });
  for (int lod : {-1, 0}) {
    SCOPED_TRACE("chunks at lod " + std::to_string(lod));
    const MeshTopology topo = analyzeTopology(mergeChunks(mixed, {lod}));
    EXPECT_TRUE(topo.watertight) << topo.boundary_edges << " boundary, " << topo.non_manifold_edges
                                 << " non-manifold";
  }
}

TEST_F(ClusterLod, NeedFarFewerTrianglesThanTheChunkLevels) {
  const auto snap = mesher_->snapshot();
  std::size_t chunk_level = 0, cluster = 0, full = 0;
  for (const auto& c : snap->chunks) {
    ASSERT_FALSE(c->lods.empty());
    chunk_level += c->lods[0].triangleCount();
  }
  for (const auto& c : snap->clusters) {
    cluster += c->mesh.triangleCount();
    full += c->full_triangles;
  }
  EXPECT_EQ(full, snap->triangleCount());
  std::printf("triangles: full %zu, chunk levels %zu, clusters %zu\n", full, chunk_level, cluster);
  // Flat faces keep only their chunk seams at the chunk level; a cluster keeps only its block's.
  EXPECT_LT(static_cast<double>(cluster), 0.5 * static_cast<double>(chunk_level));
}

// buildCluster on one block's members as the mesher made them; then on copies whose own levels
// have exactly as many triangles as that cluster, and one fewer: a cluster that saves nothing over
// its members' levels is not made.
TEST_F(ClusterLod, NoClusterWhereItSavesNothingOverTheMembersLevels) {
  const auto snap = mesher_->snapshot();
  const MaterialKey material = materialKeyOf(f_->model);
  const std::vector<double> errors{kError};
  const ClusterMesh& block = *snap->clusters.front();
  std::map<Key, const ChunkMesh*> chunks;
  for (const auto& c : snap->chunks) chunks[keyOf(c->chunk)] = c.get();
  std::vector<ChunkMesh> copies;
  for (const glm::ivec3& k : block.members) copies.push_back(*chunks.at(keyOf(k)));
  const auto build = [&] {
    std::vector<const ChunkMesh*> members;
    for (const ChunkMesh& m : copies) members.push_back(&m);
    return buildCluster(members, block.cluster, errors, material);
  };
  const std::optional<ClusterMesh> made = build();
  ASSERT_TRUE(made.has_value());
  const std::size_t triangles = made->mesh.triangleCount();
  EXPECT_EQ(triangles, block.mesh.triangleCount());
  // Levels for the members with `total` triangles in all: their full triangles, member by
  // member, until that many are given.
  const auto membersLevelsOf = [&](std::size_t total) {
    for (ChunkMesh& m : copies) {
      const std::size_t n = std::min(total, m.triangleCount());
      m.lods.assign(1, MeshLod{});
      m.lods[0].indices.assign(m.indices.begin(), m.indices.begin() + static_cast<long>(3 * n));
      total -= n;
    }
  };
  membersLevelsOf(triangles + 1);
  EXPECT_TRUE(build().has_value());
  membersLevelsOf(triangles);
  EXPECT_FALSE(build().has_value());
}

TEST(ClusterLodUpdate, RebuildsOnlyTheClustersOfChangedChunks) {
  Fixture f;
  SurfaceMesher mesher(clustered());
  const MeshUpdateStats first = mesher.update(f.model);
  EXPECT_EQ(first.clusters_built, 18u);  // all blocks on the first update
  const auto before = mesher.snapshot();
  std::map<Key, const ClusterMesh*> old;
  for (const auto& c : before->clusters) old[keyOf(c->cluster)] = c.get();

  // A short cut inside block (0, 0, 1) (chunks x, y 0 ... 3, z 4), away from its faces.
  f.cut(f.flat, Vec3(2.5, 2.5, 11), Vec3(4.5, 3.5, 9.5));
  std::set<Key> dirty_blocks;
  for (const glm::ivec3& c : f.model.chunks().dirtyChunks())
    dirty_blocks.insert(keyOf(c / kClusterChunks));
  const MeshUpdateStats next = mesher.update(f.model);
  EXPECT_EQ(next.clusters_built, dirty_blocks.size());
  EXPECT_LT(next.clusters_built, 18u);
  const auto after = mesher.snapshot();
  ASSERT_EQ(after->clusters.size(), 18u);
  for (const auto& c : after->clusters) {
    const bool rebuilt = dirty_blocks.count(keyOf(c->cluster)) > 0;
    EXPECT_EQ(c.get() != old[keyOf(c->cluster)], rebuilt);
    EXPECT_EQ(c->version, rebuilt ? after->version : before->version);
  }
  EXPECT_TRUE(
      analyzeTopology(mergeChunks(clustersAndRest(*after, [](auto&) { return true; }))).watertight);
}

TEST(ClusterLodBuild, NoMembersOrNoErrorsGiveNoCluster) {
  const MaterialKey material = [](std::uint32_t) { return std::uint64_t{0}; };
  const std::vector<double> errors{0.1};
  EXPECT_FALSE(buildCluster({}, glm::ivec3(0), errors, material).has_value());
  ChunkMesh empty;
  const ChunkMesh* members[] = {&empty};
  EXPECT_FALSE(buildCluster(members, glm::ivec3(0), {}, material).has_value());
  EXPECT_FALSE(buildCluster(members, glm::ivec3(0), errors, material).has_value());
}

}  // namespace
}  // namespace dextwin::sim
