// Incremental meshing equals meshing from scratch: a box cut by random short moves of a ball and
// a flat end mill in many batches (across chunk borders, along a border, at the stock's faces,
// plunging, ramping and once through the whole part), re-meshed after each batch; the chunks an
// update did not re-mesh keep their mesh objects, and a snapshot never changes once published.
#include "dextwin/sim/kernel/cutter.h"
#include "dextwin/sim/kernel/tool.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/surface/mesh_topology.h"
#include "dextwin/sim/surface/surface_mesher.h"
#include "dextwin/sim/surface/triangle_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <tuple>
#include <vector>

namespace dextwin::sim {
namespace {

using ChunkKey = std::tuple<int, int, int>;

ChunkKey keyOf(const glm::ivec3& c) {
  return {c.x, c.y, c.z};
}

// The box [0, 20] x [0, 20] x [0, 10] at h = 0.25 in chunks of 8 cells (2 mm): 10 x 10 x 5 chunks.
constexpr double kH = 0.25;
constexpr int kChunkCells = 8;
const Vec3 kStockLo(0, 0, 0), kStockHi(20, 20, 10);

class RandomMoves {
 public:
  explicit RandomMoves(std::uint32_t seed) : rng_(seed) {}

  // Uniform in [a, b], from the generator's raw output (the same on every standard library).
  double uniform(double a, double b) {
    return a + (b - a) * (static_cast<double>(rng_()) / 4294967296.0);
  }
  bool coin(double p) { return uniform(0, 1) < p; }

  // A short move (0.3 ... 3 mm) of the tip at a random depth (top z = 10 down to 4 mm below it,
  // or just above it), sometimes ramping, sometimes starting at one of the stock's side faces.
  std::pair<Vec3, Vec3> shortMove() {
    Vec3 a(uniform(-1, 21), uniform(-1, 21), uniform(6, 10.3));
    if (coin(0.3)) {  // at a side face: across it or along it
      const int axis = coin(0.5) ? 0 : 1;
      a[axis] = (coin(0.5) ? kStockLo[axis] : kStockHi[axis]) + uniform(-0.8, 0.8);
    }
    const double angle = uniform(0, 2 * std::numbers::pi);
    const double length = uniform(0.3, 3.0);
    Vec3 b = a + length * Vec3(std::cos(angle), std::sin(angle), 0);
    if (coin(0.3)) b.z += uniform(-1, 1);  // a ramp
    return {a, b};
  }

 private:
  std::mt19937 rng_;
};

// Deep copies of a snapshot's chunk meshes with their versions.
std::vector<ChunkMesh> copyChunks(const MeshSnapshot& snap) {
  std::vector<ChunkMesh> out;
  for (const auto& c : snap.chunks) out.push_back(*c);
  return out;
}

TEST(MeshIncremental, UpdatesEqualMeshingFromScratchAfterEveryBatch) {
  TriDexelSettings settings;
  settings.resolution_mm = kH;
  settings.chunk_cells = kChunkCells;
  auto created = TriDexel::create(Stock(BoxShape{kStockLo, kStockHi}), settings);
  ASSERT_TRUE(created.ok()) << created.error().message;
  TriDexel model = std::move(created).value();
  ASSERT_EQ(model.chunks().dims(), glm::ivec3(10, 10, 5));

  const Tool ball = makeBallEndMill(1, 1.5, 15);
  const Tool flat = makeFlatEndMill(2, 1.0, 15);
  const Cutter cutter;
  RandomMoves random(20240607u);
  std::uint32_t move_index = 0;
  const auto place = [&](const Tool& tool, const Vec3& from, const Vec3& to) {
    const std::uint32_t tag = model.addCutRecord({tool.id, 0, 0, move_index, move_index});
    ++move_index;
    return PlacedMove{&tool, Mat3(1.0), from, to, tag};
  };

  MesherSettings mesher_settings;
  mesher_settings.threads = 2;  // the reference below meshes with one thread
  SurfaceMesher incremental(mesher_settings);
  const MeshUpdateStats first = incremental.update(model);  // the first update meshes everything
  EXPECT_EQ(first.chunks_visited, chunksWithEnds(model).size());

  constexpr int kBatches = 24;
  constexpr int kAboveBatch = 3, kBorderBatch = 6, kPlungeBatch = 9, kThroughBatch = 14;
  for (int batch = 0; batch < kBatches; ++batch) {
    SCOPED_TRACE("batch " + std::to_string(batch));
    std::vector<PlacedMove> moves;
    bool small = true;
    if (batch == kAboveBatch) {
      // The tip 1 mm above the top: touches nothing.
      moves.push_back(place(flat, Vec3(2, 2, 11), Vec3(18, 17, 11)));
    } else if (batch == kBorderBatch) {
      // Along the chunk border y = 8 (between nodes 31 and 32), crossing the borders x = 4 ... 14.
      moves.push_back(place(ball, Vec3(3, 8, 8.5), Vec3(15, 8, 8.5)));
      small = false;
    } else if (batch == kPlungeBatch) {
      moves.push_back(place(flat, Vec3(6, 6, 12), Vec3(6, 6, 7)));
      moves.push_back(place(ball, Vec3(14.1, 5.9, 12), Vec3(14.1, 5.9, 6.5)));
    } else if (batch == kThroughBatch) {
      // Through the whole part: a slot from x = -3 to 23 with the tip below the bottom, leaving
      // two pieces.
      moves.push_back(place(flat, Vec3(-3, 13.3, -1), Vec3(23, 13.3, -1)));
      small = false;
    } else {
      const int n = 1 + static_cast<int>(random.uniform(0, 3));
      for (int i = 0; i < n; ++i) {
        const auto [a, b] = random.shortMove();
        moves.push_back(place(random.coin(0.5) ? ball : flat, a, b));
      }
    }

    const std::shared_ptr<const MeshSnapshot> before = incremental.snapshot();
    const std::uint64_t before_version = before->version;
    const std::vector<ChunkMesh> before_copy = copyChunks(*before);
    std::map<ChunkKey, const ChunkMesh*> before_chunks;
    for (const auto& c : before->chunks) before_chunks[keyOf(c->chunk)] = c.get();

    cutter.cut(model, moves);
    std::set<ChunkKey> dirty;
    for (const glm::ivec3& c : model.chunks().dirtyChunks()) dirty.insert(keyOf(c));

    const MeshUpdateStats inc = incremental.update(model);
    const std::shared_ptr<const MeshSnapshot> after = incremental.snapshot();
    SurfaceMesher scratch;
    const MeshUpdateStats full = scratch.rebuild(model);  // reads the dexels; flags already clear
    const std::shared_ptr<const MeshSnapshot> ref = scratch.snapshot();
    std::printf(
        "batch %2d: %zu moves, update visited %llu chunks (%llu changed), rebuild %llu; "
        "%zu chunks, %zu triangles\n",
        batch, moves.size(), static_cast<unsigned long long>(inc.chunks_visited),
        static_cast<unsigned long long>(inc.chunks_changed),
        static_cast<unsigned long long>(full.chunks_visited), after->chunks.size(),
        after->triangleCount());

    // Incremental equals from scratch, chunk for chunk, triangle for triangle.
    EXPECT_EQ(inc.chunks_visited, dirty.size());
    EXPECT_EQ(after->version, before_version + 1);
    ASSERT_EQ(after->chunks.size(), ref->chunks.size());
    for (std::size_t i = 0; i < ref->chunks.size(); ++i) {
      const ChunkMesh& got = *after->chunks[i];
      const ChunkMesh& want = *ref->chunks[i];
      ASSERT_EQ(got.chunk, want.chunk) << "chunk " << i;
      EXPECT_TRUE(got.sameSurface(want))
          << "chunk (" << got.chunk.x << ", " << got.chunk.y << ", " << got.chunk.z
          << "): " << got.triangleCount() << " triangles against " << want.triangleCount();
    }
    if (small) {
      EXPECT_LT(inc.chunks_visited, full.chunks_visited);
    }
    if (batch == kAboveBatch) {
      EXPECT_EQ(inc.chunks_visited, 0u);
      EXPECT_EQ(inc.chunks_changed, 0u);
    }

    // Chunks the update did not visit keep their mesh object (and version); a new object carries
    // the new version and is counted as changed, as is a chunk that lost its surface.
    std::uint64_t replaced = 0, removed = 0;
    std::set<ChunkKey> after_keys;
    for (const auto& c : after->chunks) {
      const ChunkKey key = keyOf(c->chunk);
      after_keys.insert(key);
      const auto old = before_chunks.find(key);
      const bool same_object = old != before_chunks.end() && old->second == c.get();
      if (!dirty.contains(key)) {
        EXPECT_TRUE(same_object) << "untouched chunk (" << c->chunk.x << ", " << c->chunk.y << ", "
                                 << c->chunk.z << ") got a new mesh";
      }
      if (same_object) {
        EXPECT_LT(c->version, after->version);
      } else {
        EXPECT_EQ(c->version, after->version);
        ++replaced;
      }
    }
    for (const auto& [key, mesh] : before_chunks) {
      if (after_keys.contains(key)) continue;
      ++removed;
      EXPECT_TRUE(dirty.contains(key)) << "an untouched chunk lost its surface";
    }
    EXPECT_EQ(replaced + removed, inc.chunks_changed);

    // The snapshot published before the update is unchanged: same version, chunks, surfaces.
    EXPECT_EQ(before->version, before_version);
    ASSERT_EQ(before->chunks.size(), before_copy.size());
    for (std::size_t i = 0; i < before_copy.size(); ++i) {
      EXPECT_TRUE(before->chunks[i]->sameSurface(before_copy[i])) << "chunk " << i;
      EXPECT_EQ(before->chunks[i]->version, before_copy[i].version) << "chunk " << i;
    }
  }

  // The final incremental mesh is closed and manifold — the random cuts leave walls thinner
  // than a cell, whose two sheets keep separate vertices — and has the dexels' volume within
  // 0.1 % (features of 1 ... 1.5 mm radius at h = 0.25; measured 4.3e-4).
  const TriangleMesh mesh = mergeChunks(*incremental.snapshot());
  const MeshTopology topo = analyzeTopology(mesh);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.misoriented_edges, 0u);
  EXPECT_EQ(topo.non_manifold_edges, 0u);
  const double dexel = measureVolume(model).mean_mm3;
  std::printf(
      "final: %zu triangles, %llu non-manifold edges, mesh volume %.4f mm^3, dexels %.4f "
      "(relative %.3g)\n",
      mesh.triangleCount(), static_cast<unsigned long long>(topo.non_manifold_edges),
      meshVolume(mesh), dexel, (meshVolume(mesh) - dexel) / dexel);
  EXPECT_NEAR(meshVolume(mesh), dexel, 1e-3 * dexel);
  // The through slot alone removes 26 x 2 x 10 mm^3 less its overlaps with the other cuts.
  EXPECT_LT(dexel, 4000.0 - 400.0);
}

}  // namespace
}  // namespace dextwin::sim
