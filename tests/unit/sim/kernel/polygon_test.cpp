// Polygons: signed area, the simple-polygon check (and that its messages name the indices at
// fault), and convex decomposition of convex, L, comb, tree, star, U and spiral outlines in both
// windings: parts convex and counter-clockwise, areas adding up, and points inside the polygon
// in exactly one part.
#include "dextwin/sim/kernel/polygon.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace dextwin::sim {
namespace {

using Polygon = std::vector<Vec2>;

double cross(const Vec2& a, const Vec2& b) {
  return a.x * b.y - a.y * b.x;
}

// All integers written in a message.
std::set<int> numbersIn(const std::string& msg) {
  std::set<int> out;
  for (std::size_t i = 0; i < msg.size();) {
    if (std::isdigit(static_cast<unsigned char>(msg[i])) != 0) {
      std::size_t j = i;
      while (j < msg.size() && std::isdigit(static_cast<unsigned char>(msg[j])) != 0) ++j;
      out.insert(std::stoi(msg.substr(i, j - i)));
      i = j;
    } else {
      ++i;
    }
  }
  return out;
}

// Even-odd rule: is p inside the polygon (p not on its outline)?
bool insideEvenOdd(const Polygon& poly, const Vec2& p) {
  bool in = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) in = !in;
    }
  }
  return in;
}

double distanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 e = b - a;
  const double t = std::clamp(glm::dot(p - a, e) / glm::dot(e, e), 0.0, 1.0);
  return glm::length(p - (a + t * e));
}

double distanceToOutline(const Polygon& poly, const Vec2& p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    d = std::min(d, distanceToSegment(p, poly[i], poly[(i + 1) % poly.size()]));
  }
  return d;
}

// Strictly inside a counter-clockwise convex polygon, by more than eps from every edge line.
bool strictlyInsideConvex(const Polygon& part, const Vec2& p, double eps) {
  for (std::size_t i = 0; i < part.size(); ++i) {
    const Vec2 a = part[i], b = part[(i + 1) % part.size()];
    if (cross(b - a, p - a) / glm::length(b - a) <= eps) return false;
  }
  return true;
}

// Reflex vertices of a counter-clockwise polygon (interior angle above 180 degrees).
int reflexCount(const Polygon& ccw) {
  int r = 0;
  const std::size_t n = ccw.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = ccw[(i + n - 1) % n], b = ccw[i], c = ccw[(i + 1) % n];
    if (cross(b - a, c - b) < 0) ++r;
  }
  return r;
}

Polygon reversed(Polygon p) {
  std::reverse(p.begin(), p.end());
  return p;
}

// Checks a decomposition of `poly` (either winding) whose exact area is `area`.
void checkDecomposition(const std::string& name, const Polygon& poly, double area) {
  SCOPED_TRACE(name);
  ASSERT_EQ(simplePolygonProblem(poly), "");
  EXPECT_NEAR(std::abs(signedArea(poly)), area, 1e-12 * area);
  const auto parts = convexDecomposition(poly);
  ASSERT_FALSE(parts.empty());
  double sum = 0;
  double scale = 0;
  for (const Vec2& v : poly) scale = std::max(scale, glm::length(v));
  const double eps = 1e-12 * std::max(1.0, scale);
  for (std::size_t pi = 0; pi < parts.size(); ++pi) {
    const Polygon& part = parts[pi];
    ASSERT_GE(part.size(), 3u) << "part " << pi;
    const double a = signedArea(part);
    EXPECT_GT(a, 0.0) << "part " << pi << " is not counter-clockwise";
    sum += a;
    // Convex: every corner turns left (or runs straight on).
    for (std::size_t i = 0; i < part.size(); ++i) {
      const Vec2 p0 = part[i], p1 = part[(i + 1) % part.size()], p2 = part[(i + 2) % part.size()];
      EXPECT_GE(cross(p1 - p0, p2 - p1), -eps * glm::length(p1 - p0) * glm::length(p2 - p1))
          << "part " << pi << " turns right at its vertex " << (i + 1) % part.size();
    }
    // No new vertices: ear clipping and diagonal removal only use the polygon's own.
    for (const Vec2& v : part) {
      EXPECT_NE(std::find(poly.begin(), poly.end(), v), poly.end())
          << "part " << pi << " has a vertex (" << v.x << ", " << v.y << ") not in the polygon";
    }
  }
  EXPECT_NEAR(sum, area, 1e-9 * area);
  // Hertel-Mehlhorn keeps only essential diagonals, at most two per reflex vertex.
  const Polygon ccw = signedArea(poly) > 0 ? poly : reversed(poly);
  EXPECT_LE(parts.size(), static_cast<std::size_t>(2 * reflexCount(ccw) + 1));

  // Random points: inside the polygon -> in exactly one part; outside -> in none. Points within a
  // hair of any part's outline (a shared diagonal, an edge) are left out.
  Vec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const Vec2& v : poly) {
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  const Vec2 pad = 0.1 * (hi - lo);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> dx(lo.x - pad.x, hi.x + pad.x);
  std::uniform_real_distribution<double> dy(lo.y - pad.y, hi.y + pad.y);
  const double margin = 1e-9 * std::max(1.0, scale);
  int inside_points = 0, outside_points = 0;
  for (int s = 0; s < 4000; ++s) {
    const Vec2 p(dx(rng), dy(rng));
    bool near_border = distanceToOutline(poly, p) < margin;
    for (const Polygon& part : parts)
      near_border = near_border || distanceToOutline(part, p) < margin;
    if (near_border) continue;
    int in_parts = 0;
    for (const Polygon& part : parts) in_parts += strictlyInsideConvex(part, p, 0.0);
    if (insideEvenOdd(poly, p)) {
      ++inside_points;
      EXPECT_EQ(in_parts, 1) << "(" << p.x << ", " << p.y << ") is inside the polygon";
    } else {
      ++outside_points;
      EXPECT_EQ(in_parts, 0) << "(" << p.x << ", " << p.y << ") is outside the polygon";
    }
  }
  EXPECT_GT(inside_points, 200);
  EXPECT_GT(outside_points, 200);
}

// ---------------------------------------------------------------------------------------------

TEST(SignedArea, CounterClockwisePositive) {
  const Polygon square = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_DOUBLE_EQ(signedArea(square), 4.0);
  EXPECT_DOUBLE_EQ(signedArea(reversed(square)), -4.0);
  const Polygon triangle = {{1, 1}, {5, 1}, {1, 4}};  // legs 4 and 3
  EXPECT_DOUBLE_EQ(signedArea(triangle), 6.0);
  EXPECT_DOUBLE_EQ(signedArea(reversed(triangle)), -6.0);
  // Independent of where the polygon sits.
  Polygon moved = triangle;
  for (Vec2& v : moved) v += Vec2(-100.5, 37.25);
  EXPECT_NEAR(signedArea(moved), 6.0, 1e-12);
  EXPECT_EQ(signedArea(Polygon{}), 0.0);
  EXPECT_EQ(signedArea(Polygon{{1, 1}, {2, 3}}), 0.0);
}

TEST(SimplePolygonProblem, AcceptsSimplePolygons) {
  EXPECT_EQ(simplePolygonProblem(Polygon{{0, 0}, {1, 0}, {0, 1}}), "");
  EXPECT_EQ(simplePolygonProblem(Polygon{{0, 0}, {1, 0}, {1, 1}, {0, 1}}), "");
  EXPECT_EQ(simplePolygonProblem(reversed({{0, 0}, {1, 0}, {1, 1}, {0, 1}})), "");
  // A vertex on the straight run between its neighbours is still simple.
  EXPECT_EQ(simplePolygonProblem(Polygon{{0, 0}, {2, 0}, {4, 0}, {4, 4}, {0, 4}}), "");
  // Non-convex, both windings.
  const Polygon l_shape = {{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 4}, {0, 4}};
  EXPECT_EQ(simplePolygonProblem(l_shape), "");
  EXPECT_EQ(simplePolygonProblem(reversed(l_shape)), "");
}

TEST(SimplePolygonProblem, TooFewVertices) {
  for (const Polygon& p : {Polygon{}, Polygon{{0, 0}}, Polygon{{0, 0}, {1, 1}}}) {
    const std::string msg = simplePolygonProblem(p);
    EXPECT_NE(msg, "");
    EXPECT_TRUE(numbersIn(msg).count(static_cast<int>(p.size()))) << msg;
  }
}

TEST(SimplePolygonProblem, RepeatedVertex) {
  // Vertex 4 repeats vertex 1.
  const Polygon p = {{0, 0}, {2, 0}, {3, 1}, {2, 2}, {2, 0}, {0, 2}};
  const std::string msg = simplePolygonProblem(p);
  ASSERT_NE(msg, "");
  const auto nums = numbersIn(msg);
  EXPECT_TRUE(nums.count(1) && nums.count(4)) << msg;
}

TEST(SimplePolygonProblem, BowTie) {
  // Edge 0 ((0,0)-(2,2)) crosses edge 2 ((2,0)-(0,2)).
  const Polygon p = {{0, 0}, {2, 2}, {2, 0}, {0, 2}};
  const std::string msg = simplePolygonProblem(p);
  ASSERT_NE(msg, "");
  const auto nums = numbersIn(msg);
  EXPECT_TRUE(nums.count(0) && nums.count(2)) << msg;
}

TEST(SimplePolygonProblem, VertexTouchingAnotherEdge) {
  // Vertex 4 (3, 0) lies on edge 0 ((0,0)-(6,0)): edges 3 and 4 touch edge 0.
  const Polygon p = {{0, 0}, {6, 0}, {6, 4}, {4, 4}, {3, 0}, {2, 4}, {0, 4}};
  const std::string msg = simplePolygonProblem(p);
  ASSERT_NE(msg, "");
  const auto nums = numbersIn(msg);
  EXPECT_TRUE(nums.count(0) && (nums.count(3) || nums.count(4))) << msg;
  // Moved off the edge by a little it is simple.
  Polygon ok = p;
  ok[4].y = 1e-6;
  EXPECT_EQ(simplePolygonProblem(ok), "");
}

TEST(SimplePolygonProblem, EdgesOverlappingAlongALine) {
  // Edge 1 runs back along edge 3's line and overlaps it: (2,0)-(2,2) and (2,3)-(2,1).
  const Polygon p = {{0, 0}, {2, 0}, {2, 2}, {4, 2}, {4, 3}, {2, 3}, {2, 1}, {0, 1}};
  const std::string msg = simplePolygonProblem(p);
  EXPECT_NE(msg, "");
}

TEST(SimplePolygonProblem, CollinearBackAndForthSpike) {
  // Edges 3 ((2,4)-(2,7)) and 4 ((2,7)-(2,5)) fold back along one line: a zero-width spike.
  const Polygon p = {{0, 0}, {4, 0}, {4, 4}, {2, 4}, {2, 7}, {2, 5}, {0, 4}};
  const std::string msg = simplePolygonProblem(p);
  ASSERT_NE(msg, "");
  const auto nums = numbersIn(msg);
  int named = 0;
  for (int i : {3, 4, 5}) named += static_cast<int>(nums.count(i));
  EXPECT_GE(named, 2) << msg;
  // Three collinear vertices in a row that double back: zero area.
  EXPECT_NE(simplePolygonProblem(Polygon{{0, 0}, {1, 0}, {2, 0}}), "");
}

TEST(SimplePolygonProblem, NonFiniteVertex) {
  const Polygon p = {{0, 0}, {1, 0}, {std::numeric_limits<double>::quiet_NaN(), 1}, {0, 1}};
  const std::string msg = simplePolygonProblem(p);
  ASSERT_NE(msg, "");
  EXPECT_TRUE(numbersIn(msg).count(2)) << msg;
}

// ---------------------------------------------------------------------------------------------

TEST(ConvexDecomposition, ConvexInputIsOnePart) {
  const Polygon square = {{0, 0}, {3, 0}, {3, 2}, {0, 2}};
  for (const Polygon& p : {square, reversed(square)}) {
    const auto parts = convexDecomposition(p);
    ASSERT_EQ(parts.size(), 1u);
    EXPECT_EQ(parts[0].size(), 4u);
    EXPECT_NEAR(signedArea(parts[0]), 6.0, 1e-12);
  }
  // A regular hexagon, and a square with a vertex on one edge's straight run.
  Polygon hex;
  for (int i = 0; i < 6; ++i) {
    const double a = std::numbers::pi / 3 * i;
    hex.emplace_back(std::cos(a), std::sin(a));
  }
  checkDecomposition("hexagon", hex, 1.5 * std::sqrt(3.0));
  EXPECT_EQ(convexDecomposition(hex).size(), 1u);
  const Polygon with_midpoint = {{0, 0}, {1.5, 0}, {3, 0}, {3, 2}, {0, 2}};
  const auto parts = convexDecomposition(with_midpoint);
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_NEAR(signedArea(parts[0]), 6.0, 1e-12);
  const Polygon triangle = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_EQ(convexDecomposition(reversed(triangle)).size(), 1u);
}

TEST(ConvexDecomposition, LShape) {
  const Polygon l_shape = {{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 4}, {0, 4}};
  checkDecomposition("L", l_shape, 4.0 + 3.0);
  checkDecomposition("L clockwise", reversed(l_shape), 7.0);
  // One reflex vertex: two parts suffice, and Hertel-Mehlhorn finds two.
  EXPECT_EQ(convexDecomposition(l_shape).size(), 2u);
}

TEST(ConvexDecomposition, CombLikeABroachToothWithThreeTeeth) {
  // A base 10 x 2 with three teeth 2 x 2 on top, at x in [0, 2], [4, 6], [8, 10]; the four
  // inner corners on y = 2 are collinear.
  const Polygon comb = {{0, 0}, {10, 0}, {10, 4}, {8, 4}, {8, 2}, {6, 2},
                        {6, 4}, {4, 4},  {4, 2},  {2, 2}, {2, 4}, {0, 4}};
  checkDecomposition("comb", comb, 20.0 + 3 * 4.0);
  checkDecomposition("comb clockwise", reversed(comb), 32.0);
}

TEST(ConvexDecomposition, TreeShapedTooth) {
  // A base 8 x 2 under a trapezoid widening from 3 to 6 over a height of 2.
  const Polygon tree = {{-4, 0}, {4, 0}, {4, 2}, {1.5, 2}, {3, 4}, {-3, 4}, {-1.5, 2}, {-4, 2}};
  checkDecomposition("tree", tree, 16.0 + 0.5 * (3.0 + 6.0) * 2.0);
  checkDecomposition("tree clockwise", reversed(tree), 25.0);
}

TEST(ConvexDecomposition, Star) {
  // Five points at radius 2, inner corners at radius 0.8: ten triangles of area r R sin(36deg)/2.
  const double outer = 2.0, inner = 0.8;
  Polygon star;
  for (int i = 0; i < 10; ++i) {
    const double a = std::numbers::pi / 2 + std::numbers::pi / 5 * i;
    const double r = i % 2 == 0 ? outer : inner;
    star.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  const double area = 10 * 0.5 * outer * inner * std::sin(std::numbers::pi / 5);
  checkDecomposition("star", star, area);
  checkDecomposition("star clockwise", reversed(star), area);
  // Off the origin and scaled up.
  Polygon big = star;
  for (Vec2& v : big) v = 25.0 * v + Vec2(300, -120);
  checkDecomposition("big star", big, 625.0 * area);
}

TEST(ConvexDecomposition, UWithCollinearVertices) {
  // A 6 x 6 square less a 2 x 4 notch from the top, with extra vertices on straight runs.
  const Polygon u = {{0, 0}, {3, 0}, {6, 0}, {6, 6}, {4, 6}, {4, 4},
                     {4, 2}, {2, 2}, {2, 6}, {0, 6}, {0, 3}};
  checkDecomposition("U", u, 36.0 - 8.0);
  checkDecomposition("U clockwise", reversed(u), 28.0);
}

TEST(ConvexDecomposition, SquareSpiral) {
  // A strip of width 1 winding inward: bottom [0,5]x[0,1], right [4,5]x[1,5], top [1,4]x[4,5],
  // left [1,2]x[2,4], inner [2,3]x[2,3]; extra vertices on the long straight runs.
  const Polygon spiral = {{0, 0}, {2.5, 0}, {5, 0}, {5, 2.5}, {5, 5}, {3, 5}, {1, 5}, {1, 2},
                          {3, 2}, {3, 3},   {2, 3}, {2, 4},   {4, 4}, {4, 1}, {0, 1}};
  checkDecomposition("spiral", spiral, 5.0 + 4.0 + 3.0 + 2.0 + 1.0);
  checkDecomposition("spiral clockwise", reversed(spiral), 15.0);
}

TEST(ConvexDecomposition, RandomStarShapedPolygons) {
  // Star-shaped about the origin (simple by construction): random radii at sorted angles.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> radius(0.3, 3.0);
  for (int c = 0; c < 20; ++c) {
    const int n = 5 + c;
    Polygon p;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * std::numbers::pi * (i + 0.5 * (c % 3) / 3.0) / n;
      const double r = radius(rng);
      p.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    // Exact area: the sum of the triangles from the origin (all counter-clockwise).
    double area = 0;
    for (int i = 0; i < n; ++i) area += 0.5 * cross(p[i], p[(i + 1) % n]);
    checkDecomposition("random star " + std::to_string(c), c % 2 ? reversed(p) : p, area);
  }
}

TEST(ConvexDecomposition, RandomHistograms) {
  // Columns of integer heights on a common base: many collinear vertices, and vertices lying
  // exactly on the lines of candidate diagonals. Area: the sum of the heights.
  std::mt19937 rng(23);
  for (int c = 0; c < 40; ++c) {
    const int n = 2 + c % 11;
    std::vector<int> heights(static_cast<std::size_t>(n));
    for (int& h : heights) h = 1 + static_cast<int>(rng() % 5);
    Polygon p = {{0, 0}, {n, 0}};
    for (int i = n - 1; i >= 0; --i) {
      const double h = heights[static_cast<std::size_t>(i)];
      if (p.back().y != h) p.emplace_back(i + 1, h);
      p.emplace_back(i, h);
    }
    double area = 0;
    for (int h : heights) area += h;
    checkDecomposition("histogram " + std::to_string(c), c % 2 ? reversed(p) : p, area);
  }
}

}  // namespace
}  // namespace dextwin::sim
