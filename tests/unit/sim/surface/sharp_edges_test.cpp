// Sharp-edge splitting: a cube's welded corners (normals along the diagonals, 54.7 degrees off
// every face) become three copies with their faces' normals; a finely faceted cylinder stays as
// it was; a rim between a smooth side and a flat cap splits along the rim only.
#include "dextwin/sim/surface/sharp_edges.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace dextwin::sim {
namespace {

// A unit cube of 8 welded vertices, each normal the average of its three faces.
TriangleMesh cube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    const Vec3 p((i & 1) ? 1.0 : 0.0, (i & 2) ? 1.0 : 0.0, (i & 4) ? 1.0 : 0.0);
    m.positions_mm.push_back(p);
    m.normals.push_back(glm::normalize(glm::vec3(p) - glm::vec3(0.5f)));
  }
  // Each face as two counter-clockwise triangles seen from outside.
  const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.indices.insert(m.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
    m.triangle_tags.push_back(7);
    m.triangle_tags.push_back(7);
  }
  return m;
}

Vec3 faceNormal(const TriangleMesh& m, std::size_t t) {
  const Vec3& a = m.positions_mm[m.indices[3 * t]];
  return glm::normalize(glm::cross(m.positions_mm[m.indices[3 * t + 1]] - a,
                                   m.positions_mm[m.indices[3 * t + 2]] - a));
}

// The largest angle (degrees) between a corner's vertex normal and its triangle's face normal.
double worstCornerDeg(const TriangleMesh& m) {
  double worst = 0;
  for (std::size_t c = 0; c < m.indices.size(); ++c) {
    const double d = glm::dot(Vec3(m.normals[m.indices[c]]), faceNormal(m, c / 3));
    worst = std::max(worst, std::acos(std::clamp(d, -1.0, 1.0)) * 180.0 / std::numbers::pi);
  }
  return worst;
}

TEST(SharpEdges, ACubesCornersBecomeThreeCopiesWithTheirFacesNormals) {
  const TriangleMesh welded = cube();
  EXPECT_NEAR(worstCornerDeg(welded), 54.7356, 1e-3);  // acos(1 / sqrt 3)
  const TriangleMesh split = splitSharpEdges(welded);
  EXPECT_EQ(split.vertexCount(), 24u);
  EXPECT_EQ(split.triangleCount(), 12u);
  EXPECT_EQ(split.triangle_tags, welded.triangle_tags);
  EXPECT_LT(worstCornerDeg(split), 1e-5);
  // Every copy sits where its original was.
  for (std::size_t c = 0; c < split.indices.size(); ++c) {
    EXPECT_EQ(split.positions_mm[split.indices[c]], welded.positions_mm[welded.indices[c]]);
  }
  // The first fan keeps the vertex's index: indices 0..7 are still used.
  for (std::uint32_t v = 0; v < 8; ++v) {
    EXPECT_NE(std::find(split.indices.begin(), split.indices.end(), v), split.indices.end());
  }
}

// A closed cylinder of `sides` facets around z (radius 10, height 5) with flat caps; the side's
// vertices are shared by the side and the caps.
TriangleMesh cylinder(int sides, bool caps) {
  TriangleMesh m;
  for (int z = 0; z < 2; ++z) {
    for (int i = 0; i < sides; ++i) {
      const double a = 2.0 * std::numbers::pi * i / sides;
      m.positions_mm.emplace_back(10 * std::cos(a), 10 * std::sin(a), 5.0 * z);
      m.normals.emplace_back(std::cos(a), std::sin(a), 0.0);
    }
  }
  const auto n = static_cast<std::uint32_t>(sides);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    m.indices.insert(m.indices.end(), {i, j, n + j, i, n + j, n + i});
  }
  if (caps) {
    for (std::uint32_t i = 1; i + 1 < n; ++i) {
      m.indices.insert(m.indices.end(), {0, i + 1, i});          // bottom, facing -z
      m.indices.insert(m.indices.end(), {n, n + i, n + i + 1});  // top, facing +z
    }
  }
  return m;
}

TEST(SharpEdges, AFinelyFacetedSurfaceStaysAsItWas) {
  const TriangleMesh side = cylinder(64, false);  // 5.6 degrees between neighbours
  const TriangleMesh split = splitSharpEdges(side);
  EXPECT_EQ(split.positions_mm, side.positions_mm);
  EXPECT_EQ(split.normals, side.normals);
  EXPECT_EQ(split.indices, side.indices);
}

TEST(SharpEdges, ARimSplitsIntoTheSidesNormalAndTheCaps) {
  const TriangleMesh welded = cylinder(64, true);
  const TriangleMesh split = splitSharpEdges(welded);
  // Each of the 128 rim vertices gets one copy: the cap's.
  EXPECT_EQ(split.vertexCount(), 256u);
  for (std::size_t c = 0; c < split.indices.size(); ++c) {
    const std::size_t t = c / 3;
    const glm::vec3 n = split.normals[split.indices[c]];
    if (t < 128) {  // the side: smooth, its vertices keep their radial normals
      EXPECT_NEAR(n.z, 0.0f, 1e-6f) << "corner " << c;
      EXPECT_NEAR(glm::length(glm::vec2(n)), 1.0f, 1e-6f);
    } else {  // a cap: its own normal
      EXPECT_NEAR(std::abs(n.z), 1.0f, 1e-6f) << "corner " << c;
      EXPECT_GT(glm::dot(Vec3(n), faceNormal(split, t)), 1 - 1e-9);
    }
  }
}

TEST(SharpEdges, ATriangleWithoutAreaJoinsItsNeighboursAndNoNormalsIsNoChange) {
  TriangleMesh m = cube();
  // A sliver on face 0's diagonal (0, 2 ... 3 repeated): zero area.
  m.indices.insert(m.indices.end(), {0, 3, 3});
  m.triangle_tags.push_back(7);
  const TriangleMesh split = splitSharpEdges(m);
  EXPECT_EQ(split.vertexCount(), 24u);
  TriangleMesh bare = cube();
  bare.normals.clear();
  const TriangleMesh same = splitSharpEdges(bare);
  EXPECT_EQ(same.positions_mm, bare.positions_mm);
  EXPECT_EQ(same.indices, bare.indices);
}

}  // namespace
}  // namespace dextwin::sim
