// Sliver flipping (white-box, sliver_flip.h): slivers between collinear vertices are flipped
// away with every border kept, while needles (long thin quads on a cylinder's wall, a fan from a
// far vertex to a curved border) are left alone and two slivers over four vertices of an arc
// settle after at most one flip. (Before, those cycled until a budget of 4 x the indices ran out.)
#include "sliver_flip.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace dextwin::sim {
namespace {

// The directed edges used once (the outer edges of a patch), sorted.
std::vector<std::pair<std::uint32_t, std::uint32_t>> outerEdges(
    const std::vector<std::uint32_t>& tris) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (std::size_t t = 0; t < tris.size(); t += 3) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = tris[t + e], b = tris[t + (e + 1) % 3];
      ++uses[{a, b}];
      --uses[{b, a}];
    }
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> outer;
  for (const auto& [edge, n] : uses)
    if (n > 0) outer.push_back(edge);
  return outer;
}

double twiceArea(const std::vector<glm::vec3>& p, const std::vector<std::uint32_t>& tris,
                 std::size_t t) {
  return glm::length(glm::cross(p[tris[t + 1]] - p[tris[t]], p[tris[t + 2]] - p[tris[t]]));
}

TEST(SliverFlip, CollinearRunOfBorderVerticesIsFannedFromTheOppositeVertex) {
  // v0 ... v4 on the line y = 0 (a locked border), d above them; the three triangles along the
  // line have no area.
  const std::vector<glm::vec3> p{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}, {2, 1, 0}};
  std::vector<std::uint32_t> tris{0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 5};
  const auto outer = outerEdges(tris);
  EXPECT_EQ(flipSlivers(tris, 0, tris.size(), p), 3u);
  EXPECT_EQ(outerEdges(tris), outer);
  for (std::size_t t = 0; t < tris.size(); t += 3) {
    EXPECT_GT(twiceArea(p, tris, t), 0.5) << "triangle " << t / 3;
    EXPECT_NE(std::find(tris.begin() + t, tris.begin() + t + 3, 5u), tris.begin() + t + 3);
  }
  EXPECT_EQ(flipSlivers(tris, 0, tris.size(), p), 0u);
}

TEST(SliverFlip, NeedlesOnACylinderWallAreLeft) {
  // A strip of a R50 cylinder's wall between two locked rows 24 mm apart, 0.25 mm per column:
  // every triangle is 100 times longer than wide, none has a vertex on its longest edge.
  std::vector<glm::vec3> p;
  constexpr int kColumns = 40;
  for (int i = 0; i <= kColumns; ++i) {
    const float a = 0.005f * static_cast<float>(i);
    p.push_back({50 * std::cos(a), 50 * std::sin(a), 0});
    p.push_back({50 * std::cos(a), 50 * std::sin(a), 24});
  }
  std::vector<std::uint32_t> tris;
  for (std::uint32_t i = 0; i < kColumns; ++i) {
    const std::uint32_t b0 = 2 * i, t0 = b0 + 1, b1 = b0 + 2, t1 = b0 + 3;
    tris.insert(tris.end(), {b0, b1, t1, b0, t1, t0});  // outward: away from the axis
  }
  const auto before = tris;
  EXPECT_EQ(flipSlivers(tris, 0, tris.size(), p), 0u);
  EXPECT_EQ(tris, before);
}

TEST(SliverFlip, FanFromAFarVertexToACurvedBorderIsLeft) {
  // A border on a R50 arc (0.25 mm apart) and one vertex 10 mm inside it, as a flat face's
  // simplification leaves them: each triangle is a needle from the far vertex.
  std::vector<glm::vec3> p{{40, 0, 0}};
  for (int i = 0; i <= 20; ++i) {
    const float a = 0.005f * static_cast<float>(i);
    p.push_back({50 * std::cos(a), 50 * std::sin(a), 0});
  }
  std::vector<std::uint32_t> tris;
  for (std::uint32_t i = 1; i < 21; ++i) tris.insert(tris.end(), {0, i, i + 1});
  const auto before = tris;
  EXPECT_EQ(flipSlivers(tris, 0, tris.size(), p), 0u);
  EXPECT_EQ(tris, before);
}

TEST(SliverFlip, TwoSliversOverFourVerticesOfAnArcSettle) {
  // A notch of a curved seam closed with a chord: four vertices of a R5 arc, 0.2 mm to 0.3 mm
  // apart. Each of the two triangulations is a pair of slivers; the one with the smaller largest
  // angle is kept after at most one flip.
  const auto on = [](double a) {
    return glm::vec3(static_cast<float>(5 * std::cos(a)), static_cast<float>(5 * std::sin(a)), 0);
  };
  const std::vector<glm::vec3> p{on(0.0), on(0.04), on(0.1), on(0.14)};
  for (const auto& start : {std::vector<std::uint32_t>{0, 2, 1, 0, 3, 2},
                            std::vector<std::uint32_t>{0, 3, 1, 1, 3, 2}}) {
    std::vector<std::uint32_t> tris = start;
    const auto outer = outerEdges(tris);
    EXPECT_LE(flipSlivers(tris, 0, tris.size(), p), 1u);
    EXPECT_EQ(outerEdges(tris), outer);
    const std::vector<std::uint32_t> settled = tris;
    EXPECT_EQ(flipSlivers(tris, 0, tris.size(), p), 0u);
    EXPECT_EQ(tris, settled);
  }
}

TEST(SliverFlip, OnlyTheGivenRangeIsTouched) {
  // Two copies of a sliver (0, 1, 2) with its neighbour (0, 2, 3); only the second is in range.
  const std::vector<glm::vec3> p{{0, 0, 0},  {1, 0, 0},  {2, 0, 0},  {1, 1, 0},
                                 {10, 0, 0}, {11, 0, 0}, {12, 0, 0}, {11, 1, 0}};
  std::vector<std::uint32_t> tris{0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
  EXPECT_EQ(flipSlivers(tris, 6, 6, p), 1u);
  EXPECT_EQ((std::vector<std::uint32_t>(tris.begin(), tris.begin() + 6)),
            (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_GT(twiceArea(p, tris, 6), 0.5);
  EXPECT_GT(twiceArea(p, tris, 9), 0.5);
}

}  // namespace
}  // namespace dextwin::sim
