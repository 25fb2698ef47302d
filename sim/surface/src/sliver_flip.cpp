#include "sliver_flip.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_map>

namespace dextwin::sim {

std::size_t flipSlivers(std::vector<std::uint32_t>& tris, std::size_t first, std::size_t count,
                        const std::vector<glm::vec3>& positions) {
  // A sliver's angles at the ends of its longest edge are both below asin(kSliver), 5.7 degrees.
  // A vertex b on a seam polyline of a curved edge makes angles of about chord / (4 R) there
  // (chord a-c, evenly spaced vertices): 0.01 for two cells on a R5 arc at h = 0.1, 0.06 at
  // R0.8, 0.05 for two cells on R5 at h = 0.5. A needle (a short edge and two long ones, as a
  // long thin quad on a cylinder's wall or a fan from a far vertex to a curved border has) makes
  // one of them near 90 degrees and is left: flipping it only moves the diagonal of its quad,
  // and the new diagonal is as long.
  constexpr double kSliver = 0.1;
  const auto point = [&](std::uint32_t v) { return glm::dvec3(positions[v]); };
  const auto normal = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    const glm::dvec3 pa = point(a);
    return glm::cross(point(b) - pa, point(c) - pa);
  };
  const auto edgeKey = [](std::uint32_t a, std::uint32_t b) {
    return (std::uint64_t{a} << 32) | b;
  };
  std::unordered_map<std::uint64_t, std::size_t> edge_to_tri;  // directed edge -> triangle
  // The longest edge of triangle (x0, x1, x2) if it is a sliver, else -1.
  const auto sliverEdgeOf = [&](std::uint32_t x0, std::uint32_t x1, std::uint32_t x2) -> int {
    const glm::dvec3 p[3] = {point(x0), point(x1), point(x2)};
    double l2[3];
    int longest = 0;
    for (int e = 0; e < 3; ++e) {
      l2[e] = glm::dot(p[(e + 1) % 3] - p[e], p[(e + 1) % 3] - p[e]);
      if (l2[e] > l2[longest]) longest = e;
    }
    // The height of the opposite vertex over the longest edge, against the shorter of its
    // other two edges: the sine of the larger angle at the longest edge's ends.
    const double twice_area = glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
    const double shorter = std::min(l2[(longest + 1) % 3], l2[(longest + 2) % 3]);
    return twice_area <= kSliver * std::sqrt(l2[longest] * shorter) ? longest : -1;
  };
  const auto sliverEdge = [&](std::size_t t) {
    return sliverEdgeOf(tris[t], tris[t + 1], tris[t + 2]);
  };
  // The largest angle of triangle (x0, x1, x2), in radians (atan2: exact near 180 degrees).
  const auto largestAngle = [&](std::uint32_t x0, std::uint32_t x1, std::uint32_t x2) {
    const glm::dvec3 p[3] = {point(x0), point(x1), point(x2)};
    double largest = 0;
    for (int v = 0; v < 3; ++v) {
      const glm::dvec3 u = p[(v + 1) % 3] - p[v], w = p[(v + 2) % 3] - p[v];
      largest = std::max(largest, std::atan2(glm::length(glm::cross(u, w)), glm::dot(u, w)));
    }
    return largest;
  };
  for (std::size_t t = first; t < first + count; t += 3) {
    for (int e = 0; e < 3; ++e) edge_to_tri[edgeKey(tris[t + e], tris[t + (e + 1) % 3])] = t;
  }
  const auto setTriangle = [&](std::size_t t, std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    for (int e = 0; e < 3; ++e) edge_to_tri.erase(edgeKey(tris[t + e], tris[t + (e + 1) % 3]));
    tris[t] = x, tris[t + 1] = y, tris[t + 2] = z;
    for (int e = 0; e < 3; ++e) edge_to_tri[edgeKey(tris[t + e], tris[t + (e + 1) % 3])] = t;
  };
  // Passes in triangle order, as a full rescan after every pass with a flip would make them, but
  // each pass looks only at what a flip can have made flippable: the two triangles it rewrote and
  // those that meet them at an edge. A triangle after the current one joins this pass, one
  // before it the next, so the flips come in the same order as a full rescan's.
  //
  // Every flip lowers the largest angle of its pair, so it ends (see the header). Before that
  // rule, the test "height under 0.05 of the longest edge" also took needles for slivers: a
  // pair of them over a thin quad flipped back and forth, as did two slivers over four vertices
  // of an arc (a notch of a curved seam closed with a chord), until a budget of 4 x count
  // flips ran out, in nearly every material of every level (12 flips per triangle of the
  // result; 90 % of the turning scene's cluster time). The budget stays as a guard only.
  std::size_t budget = 4 * count, flips = 0;
  std::set<std::size_t> pass, next;
  for (std::size_t t = first; t < first + count; t += 3) pass.insert(pass.end(), t);
  std::size_t current = first;
  const auto requeue = [&](std::size_t t) { (t > current ? pass : next).insert(t); };
  // The triangles holding the directed edges between x and y, either way.
  const auto requeueAt = [&](std::uint32_t x, std::uint32_t y) {
    if (const auto it = edge_to_tri.find(edgeKey(x, y)); it != edge_to_tri.end())
      requeue(it->second);
    if (const auto it = edge_to_tri.find(edgeKey(y, x)); it != edge_to_tri.end())
      requeue(it->second);
  };
  while ((!pass.empty() || !next.empty()) && flips < budget) {
    if (pass.empty()) std::swap(pass, next), current = first;
    const std::size_t t = *pass.begin();
    pass.erase(pass.begin());
    current = t;
    const int e = sliverEdge(t);
    if (e < 0) continue;
    // Longest edge a -> c; b opposite. The sliver runs a -> c -> b -> a.
    const std::uint32_t a = tris[t + e], c = tris[t + (e + 1) % 3], b = tris[t + (e + 2) % 3];
    const auto it = edge_to_tri.find(edgeKey(c, a));
    if (it == edge_to_tri.end() || it->second == t) continue;
    const std::size_t n = it->second;
    std::uint32_t d = a;
    for (int j = 0; j < 3; ++j) {
      if (tris[n + j] != a && tris[n + j] != c) d = tris[n + j];
    }
    if (d == a || d == b) continue;
    // Only where both new triangles face the way the neighbour does (b projects inside a-c).
    // A new triangle may be a sliver again (a run of collinear border vertices): it is
    // flipped in turn.
    const glm::dvec3 n_ref = normal(c, a, d);
    if (!(glm::dot(normal(b, a, d), n_ref) > 0) || !(glm::dot(normal(c, b, d), n_ref) > 0)) {
      continue;
    }
    // Only where the pair's largest angle shrinks, by more than rounding (the same triangle
    // computed from another first vertex differs by about 1e-15).
    constexpr double kShrink = 1e-9;
    if (!(std::max(largestAngle(b, a, d), largestAngle(c, b, d)) <
          std::max(largestAngle(a, c, b), largestAngle(c, a, d)) - kShrink)) {
      continue;
    }
    // Keeps the outer edges c -> b, b -> a (sliver) and a -> d, d -> c (neighbour).
    const auto around = [&] {
      requeueAt(a, c), requeueAt(b, d), requeueAt(c, b), requeueAt(b, a), requeueAt(a, d),
          requeueAt(d, c);
    };
    around();
    setTriangle(t, b, a, d);
    setTriangle(n, c, b, d);
    ++flips;
    requeue(t);
    requeue(n);
    around();
  }
  return flips;
}

}  // namespace dextwin::sim
