// Mesh topology and measures on hand-built meshes with known answers: closed boxes (also far from
// the origin and finely subdivided), a box with a hole, a flipped triangle, edges shared by three
// and four triangles, degenerate triangles and the empty mesh; vertex numberings that need the
// radix sort's high digits and indices of 2^31 and above.
#include "dextwin/sim/surface/mesh_topology.h"
#include "box_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

namespace dextwin::sim {
namespace {

constexpr std::uint32_t kTagBase = 10;  // face f of a box has tag kTagBase + f

// An axis-aligned box [origin, origin + size] of 8 vertices and 12 outward triangles, two per face.
TriangleMesh boxMesh(const Vec3& origin_mm, const Vec3& size_mm) {
  return dextwin::sim::boxMesh(
      origin_mm, size_mm,
      {kTagBase, kTagBase + 1, kTagBase + 2, kTagBase + 3, kTagBase + 4, kTagBase + 5});
}

// The unit cube [0, 1]^3.
TriangleMesh unitCube() {
  return boxMesh(Vec3(0), Vec3(1));
}

// The box [0, n]^3 with every face split into n x n unit squares, two triangles each, its
// vertices welded (shared along the box's edges), in a shuffled vertex order.
TriangleMesh subdividedCube(int n, std::uint32_t seed) {
  TriangleMesh mesh;
  std::map<std::tuple<int, int, int>, std::uint32_t> index_of;
  auto vertex = [&](int x, int y, int z) {
    const auto [it, inserted] =
        index_of.try_emplace({x, y, z}, static_cast<std::uint32_t>(mesh.positions_mm.size()));
    if (inserted) mesh.positions_mm.emplace_back(x, y, z);
    return it->second;
  };
  for (std::uint32_t f = 0; f < 6; ++f) {
    const auto& q = kBoxQuads[f];
    auto corner = [&](int c) {
      const std::uint32_t i = q[c];
      return std::array<int, 3>{static_cast<int>(i & 1), static_cast<int>((i >> 1) & 1),
                                static_cast<int>((i >> 2) & 1)};
    };
    // The face as corner + s (q1 - q0) + t (q3 - q0), cells (s, t) in [0, n)^2.
    const std::array<int, 3> c0 = corner(0), c1 = corner(1), c3 = corner(3);
    auto at = [&](int s, int t) {
      std::array<int, 3> p{};
      for (int k = 0; k < 3; ++k) p[k] = n * c0[k] + s * (c1[k] - c0[k]) + t * (c3[k] - c0[k]);
      return vertex(p[0], p[1], p[2]);
    };
    for (int s = 0; s < n; ++s) {
      for (int t = 0; t < n; ++t) {
        const std::uint32_t a = at(s, t), b = at(s + 1, t), c = at(s + 1, t + 1), d = at(s, t + 1);
        mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
        mesh.triangle_tags.insert(mesh.triangle_tags.end(), {kTagBase + f, kTagBase + f});
      }
    }
  }
  // Renumber the vertices at random: the topology must not depend on the order.
  std::vector<std::uint32_t> perm(mesh.positions_mm.size());
  for (std::uint32_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), std::mt19937(seed));
  std::vector<Vec3> positions(perm.size());
  for (std::size_t i = 0; i < perm.size(); ++i) positions[perm[i]] = mesh.positions_mm[i];
  mesh.positions_mm = std::move(positions);
  for (std::uint32_t& i : mesh.indices) i = perm[i];
  return mesh;
}

// Two meshes as one, vertices of equal position welded into one.
TriangleMesh weldedUnion(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh out;
  std::map<std::tuple<double, double, double>, std::uint32_t> index_of;
  for (const TriangleMesh* m : {&a, &b}) {
    for (const std::uint32_t i : m->indices) {
      const Vec3& p = m->positions_mm[i];
      const auto [it, inserted] =
          index_of.try_emplace({p.x, p.y, p.z}, static_cast<std::uint32_t>(out.vertexCount()));
      if (inserted) out.positions_mm.push_back(p);
      out.indices.push_back(it->second);
    }
    out.triangle_tags.insert(out.triangle_tags.end(), m->triangle_tags.begin(),
                             m->triangle_tags.end());
  }
  return out;
}

void expectTopology(const MeshTopology& t, std::uint64_t edges, std::uint64_t boundary,
                    std::uint64_t non_manifold, std::uint64_t misoriented, std::uint64_t degenerate,
                    bool watertight) {
  EXPECT_EQ(t.edges, edges);
  EXPECT_EQ(t.boundary_edges, boundary);
  EXPECT_EQ(t.non_manifold_edges, non_manifold);
  EXPECT_EQ(t.misoriented_edges, misoriented);
  EXPECT_EQ(t.degenerate_triangles, degenerate);
  EXPECT_EQ(t.watertight, watertight);
}

TEST(MeshTopologyTest, UnitCubeIsWatertight) {
  const TriangleMesh cube = unitCube();
  ASSERT_EQ(cube.triangleCount(), 12u);
  // 12 box edges and 6 face diagonals; Euler: 8 - 18 + 12 = 2.
  expectTopology(analyzeTopology(cube), 18, 0, 0, 0, 0, true);
}

TEST(MeshTopologyTest, UnitCubeVolumeAndAreaPerTag) {
  const TriangleMesh cube = unitCube();
  EXPECT_NEAR(meshVolume(cube), 1.0, 1e-12);
  const std::map<std::uint32_t, double> area = meshAreaByTag(cube);
  ASSERT_EQ(area.size(), 6u);
  for (std::uint32_t f = 0; f < 6; ++f) {
    ASSERT_EQ(area.count(kTagBase + f), 1u) << "face " << f;
    EXPECT_NEAR(area.at(kTagBase + f), 1.0, 1e-12) << "face " << f;
  }
}

TEST(MeshTopologyTest, BoxVolumeAndAreaPerTag) {
  const TriangleMesh box = boxMesh(Vec3(-1, 2, 5), Vec3(2, 3, 4));
  EXPECT_NEAR(meshVolume(box), 24.0, 1e-12);
  const std::map<std::uint32_t, double> area = meshAreaByTag(box);
  const std::map<std::uint32_t, double> expected = {{kTagBase + 0, 6.0},  {kTagBase + 1, 6.0},
                                                    {kTagBase + 2, 8.0},  {kTagBase + 3, 8.0},
                                                    {kTagBase + 4, 12.0}, {kTagBase + 5, 12.0}};
  ASSERT_EQ(area.size(), expected.size());
  for (const auto& [tag, a] : expected) EXPECT_NEAR(area.at(tag), a, 1e-12) << "tag " << tag;
}

TEST(MeshTopologyTest, VolumeFarFromOriginKeepsPrecision) {
  const TriangleMesh cube = boxMesh(Vec3(1e4), Vec3(1));
  EXPECT_NEAR(meshVolume(cube), 1.0, 1e-9);
  const TriangleMesh far_box = boxMesh(Vec3(1e4, -1e4, 1e4), Vec3(0.5, 0.25, 2));
  EXPECT_NEAR(meshVolume(far_box), 0.25, 1e-9);
}

TEST(MeshTopologyTest, InwardOrientationGivesNegativeVolume) {
  TriangleMesh cube = unitCube();
  for (std::size_t t = 0; t < cube.triangleCount(); ++t) {
    std::swap(cube.indices[3 * t + 1], cube.indices[3 * t + 2]);
  }
  EXPECT_NEAR(meshVolume(cube), -1.0, 1e-12);
  // Consistently (if inward) oriented: still closed and manifold.
  expectTopology(analyzeTopology(cube), 18, 0, 0, 0, 0, true);
}

TEST(MeshTopologyTest, RemovedTriangleLeavesThreeBoundaryEdges) {
  TriangleMesh cube = unitCube();
  cube.indices.erase(cube.indices.begin() + 3 * 5, cube.indices.begin() + 3 * 6);
  cube.triangle_tags.erase(cube.triangle_tags.begin() + 5);
  ASSERT_EQ(cube.triangleCount(), 11u);
  expectTopology(analyzeTopology(cube), 18, 3, 0, 0, 0, false);
}

TEST(MeshTopologyTest, FlippedTriangleMisorientsItsThreeEdges) {
  TriangleMesh cube = unitCube();
  std::swap(cube.indices[3 * 7 + 1], cube.indices[3 * 7 + 2]);
  expectTopology(analyzeTopology(cube), 18, 0, 0, 3, 0, false);
}

TEST(MeshTopologyTest, DuplicatedTriangleIsNonManifoldAndMisoriented) {
  // A triangle and its copy, the same way round: all three edges used twice, in one direction.
  TriangleMesh mesh;
  mesh.positions_mm = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  mesh.indices = {0, 1, 2, 1, 2, 0};
  expectTopology(analyzeTopology(mesh), 3, 0, 0, 3, 0, false);
}

TEST(MeshTopologyTest, ThreeTrianglesOnOneEdgeAreNonManifold) {
  TriangleMesh mesh;
  mesh.positions_mm = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1)};
  mesh.indices = {0, 1, 2, 1, 0, 3, 0, 1, 4};
  // Edge 0-1 is used three times (counted as non-manifold only); the six others once each.
  expectTopology(analyzeTopology(mesh), 7, 6, 1, 0, 0, false);
}

TEST(MeshTopologyTest, CubesSharingAnEdgeAreNonManifoldThere) {
  // The second cube touches the first along the edge x = y = 1: four triangles use it, two each
  // way, so it is non-manifold but not misoriented.
  const TriangleMesh mesh = weldedUnion(unitCube(), boxMesh(Vec3(1, 1, 0), Vec3(1)));
  ASSERT_EQ(mesh.vertexCount(), 14u);
  expectTopology(analyzeTopology(mesh), 35, 0, 1, 0, 0, false);
  EXPECT_NEAR(meshVolume(mesh), 2.0, 1e-12);
}

TEST(MeshTopologyTest, DegenerateTriangleBreaksWatertightness) {
  TriangleMesh cube = unitCube();
  cube.indices.insert(cube.indices.end(), {0, 0, 7});
  cube.triangle_tags.push_back(kTagBase);
  // The degenerate triangle adds no edges; everything else is still closed.
  expectTopology(analyzeTopology(cube), 18, 0, 0, 0, 1, false);
  EXPECT_NEAR(meshVolume(cube), 1.0, 1e-12);

  TriangleMesh single;
  single.positions_mm = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
  single.indices = {0, 1, 1, 1, 0, 1, 1, 1, 1};
  expectTopology(analyzeTopology(single), 0, 0, 0, 0, 3, false);
}

TEST(MeshTopologyTest, EmptyMeshIsNotWatertight) {
  const TriangleMesh empty;
  expectTopology(analyzeTopology(empty), 0, 0, 0, 0, 0, false);
  EXPECT_EQ(meshVolume(empty), 0.0);
  EXPECT_TRUE(meshAreaByTag(empty).empty());
}

TEST(MeshTopologyTest, MeshWithoutTagsHasAllAreaUnderTagZero) {
  TriangleMesh box = boxMesh(Vec3(0), Vec3(1, 2, 3));
  box.triangle_tags.clear();
  const std::map<std::uint32_t, double> area = meshAreaByTag(box);
  ASSERT_EQ(area.size(), 1u);
  EXPECT_NEAR(area.at(0), 22.0, 1e-12);
}

TEST(MeshTopologyTest, SubdividedCubeIsWatertight) {
  constexpr int kN = 60;
  const TriangleMesh cube = subdividedCube(kN, 7);
  const std::uint64_t triangles = 6ull * 2 * kN * kN;
  ASSERT_EQ(cube.triangleCount(), triangles);
  ASSERT_EQ(cube.vertexCount(), 6ull * kN * kN + 2);
  expectTopology(analyzeTopology(cube), triangles * 3 / 2, 0, 0, 0, 0, true);
  EXPECT_NEAR(meshVolume(cube), kN * kN * kN, 1e-6);

  // One interior triangle flipped and another removed, somewhere in the shuffled numbering.
  TriangleMesh broken = cube;
  std::swap(broken.indices[3 * 1000 + 1], broken.indices[3 * 1000 + 2]);
  broken.indices.erase(broken.indices.begin() + 3 * 20000, broken.indices.begin() + 3 * 20001);
  broken.triangle_tags.erase(broken.triangle_tags.begin() + 20000);
  expectTopology(analyzeTopology(broken), triangles * 3 / 2, 3, 0, 3, 0, false);
}

TEST(MeshTopologyTest, SparseAndHugeVertexIndices) {
  // Topology reads only the indices: renumber the cube's vertices to values that need every
  // digit of the packed key, and to values of 2^31 and above (the unpacked path).
  // One triangle is flipped so that every class but one stays empty.
  TriangleMesh cube = unitCube();
  std::swap(cube.indices[1], cube.indices[2]);
  const std::array<std::array<std::uint32_t, 8>, 3> numberings = {{
      {7, 6, 5, 4, 3, 2, 1, 0},
      {0x7FFFFFFFu, 3, 0x40000000u, 0x12345678u, 0x00010000u, 0x7FFFFF00u, 1u << 20, 0x2AAAAAAAu},
      {0xFFFFFFFFu, 0x80000000u, 0, 0xFFFFFFFEu, 0x80000001u, 42, 0xC0000000u, 0x7FFFFFFFu},
  }};
  for (const auto& to : numberings) {
    TriangleMesh renumbered;
    for (const std::uint32_t i : cube.indices) renumbered.indices.push_back(to[i]);
    expectTopology(analyzeTopology(renumbered), 18, 0, 0, 3, 0, false);
  }
}

}  // namespace
}  // namespace dextwin::sim
