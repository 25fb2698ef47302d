#include "dextwin/sim/surface/mesh_simplify.h"

#include "dextwin/sim/surface/mesh_deviation.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <unordered_map>

namespace dextwin::sim {
namespace {

// Removes slivers that simplification leaves between collinear locked vertices (a vertex b on
// the segment a-c of its own triangle): each is flipped with the triangle across its longest
// edge, (a, b, c) + (a, c, d) -> (a, b, d) + (b, c, d), which keeps every outer edge and so
// every border. Repeats while a flip makes another sliver flippable.
void flipSlivers(std::vector<std::uint32_t>& tris, std::size_t first, std::size_t count,
                 const std::vector<glm::vec3>& positions) {
  // Slivers this flat are flipped: the seam polylines of curved edges bulge by about
  // chord / (8 R) over a chord, 0.005 for two cells on a R5 arc at h = 0.1, 0.03 at R0.8.
  constexpr double kSliver = 0.05;
  const auto normal = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    const glm::dvec3 pa(positions[a]);
    return glm::cross(glm::dvec3(positions[b]) - pa, glm::dvec3(positions[c]) - pa);
  };
  const auto edgeKey = [](std::uint32_t a, std::uint32_t b) {
    return (std::uint64_t{a} << 32) | b;
  };
  std::unordered_map<std::uint64_t, std::size_t> edge_to_tri;  // directed edge -> triangle
  // The longest edge of triangle (x0, x1, x2) if its height is below kSliver of that edge.
  const auto sliverEdgeOf = [&](std::uint32_t x0, std::uint32_t x1, std::uint32_t x2) -> int {
    const glm::dvec3 p[3] = {glm::dvec3(positions[x0]), glm::dvec3(positions[x1]),
                             glm::dvec3(positions[x2])};
    int longest = 0;
    double l2 = -1;
    for (int e = 0; e < 3; ++e) {
      const double d = glm::dot(p[(e + 1) % 3] - p[e], p[(e + 1) % 3] - p[e]);
      if (d > l2) l2 = d, longest = e;
    }
    const double twice_area = glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
    return twice_area <= kSliver * l2 ? longest : -1;
  };
  const auto sliverEdge = [&](std::size_t t) {
    return sliverEdgeOf(tris[t], tris[t + 1], tris[t + 2]);
  };
  for (std::size_t t = first; t < first + count; t += 3) {
    for (int e = 0; e < 3; ++e) edge_to_tri[edgeKey(tris[t + e], tris[t + (e + 1) % 3])] = t;
  }
  const auto setTriangle = [&](std::size_t t, std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    for (int e = 0; e < 3; ++e) edge_to_tri.erase(edgeKey(tris[t + e], tris[t + (e + 1) % 3]));
    tris[t] = x, tris[t + 1] = y, tris[t + 2] = z;
    for (int e = 0; e < 3; ++e) edge_to_tri[edgeKey(tris[t + e], tris[t + (e + 1) % 3])] = t;
  };
  // Each flip replaces a sliver's longest edge by a shorter one, so this ends; the bound only
  // guards against a cycle (a fin of border vertices, below, or exactly coincident points).
  // Passes in triangle order, as a full rescan after every pass with a flip would make them, but
  // each pass looks only at what a flip can have made flippable: the two triangles it rewrote and
  // those that meet them at an edge. (Rescanning every triangle cost passes x triangles: where a
  // fin cycled until the budget ran out, that was quadratic in the chunk's triangles — 139 s
  // for the turning scene's levels of detail at h 0.5, now 17 s with the clusters.) A
  // triangle after the current one joins this pass, one before it the next, so the flips come
  // in the same order as a full rescan's.
  std::size_t budget = 4 * count;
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
  while ((!pass.empty() || !next.empty()) && budget > 0) {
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
    // flipped in turn. A fin of border vertices (a curved seam that the simplifier closed
    // with chords) only moves its diagonals; the budget ends that.
    const glm::dvec3 n_ref = normal(c, a, d);
    if (!(glm::dot(normal(b, a, d), n_ref) > 0) || !(glm::dot(normal(c, b, d), n_ref) > 0)) {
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
    --budget;
    requeue(t);
    requeue(n);
    around();
  }
}

// Removes fins: two triangles over the same three vertices in opposite orientations. The
// per-material simplification leaves them where both sides of a material border close the same
// notch of the locked border (a - c - b) with the same chord (a - b): the chord is then used by
// four triangles. A pair is removed only where its other two edges are used by nobody else and
// its chord by exactly two more triangles, so that the surface is closed and manifold again with
// the border along the chord (lodWithin then checks the chord against the bound). Vertices are
// compared by their welding key (vertex_cells), since the two sides of a sharp material border
// hold split copies of its vertices; without keys, by index.
void removeFins(MeshLod& lod, const ChunkMesh& mesh) {
  const std::size_t n = lod.indices.size() / 3;
  const bool keyed = mesh.vertex_cells.size() == mesh.vertexCount();
  const auto id = [&](std::uint32_t v) { return keyed ? mesh.vertex_cells[v] : v; };
  const auto edgeKey = [](std::uint32_t a, std::uint32_t b) {
    return a < b ? (std::uint64_t{a} << 32) | b : (std::uint64_t{b} << 32) | a;
  };
  std::unordered_map<std::uint64_t, int> uses;
  std::map<std::array<std::uint32_t, 3>, std::vector<std::size_t>> by_vertices;
  for (std::size_t t = 0; t < n; ++t) {
    const std::uint32_t v[3] = {id(lod.indices[3 * t]), id(lod.indices[3 * t + 1]),
                                id(lod.indices[3 * t + 2])};
    for (int e = 0; e < 3; ++e) ++uses[edgeKey(v[e], v[(e + 1) % 3])];
    std::array<std::uint32_t, 3> sorted{v[0], v[1], v[2]};
    std::sort(sorted.begin(), sorted.end());
    by_vertices[sorted].push_back(t);
  }
  const auto opposite = [&](std::size_t t, std::size_t u) {
    const std::uint32_t a[3] = {id(lod.indices[3 * t]), id(lod.indices[3 * t + 1]),
                                id(lod.indices[3 * t + 2])};
    const std::uint32_t b[3] = {id(lod.indices[3 * u]), id(lod.indices[3 * u + 1]),
                                id(lod.indices[3 * u + 2])};
    for (int r = 0; r < 3; ++r)
      if (b[r] == a[0] && b[(r + 1) % 3] == a[2] && b[(r + 2) % 3] == a[1]) return true;
    return false;
  };
  std::vector<std::uint8_t> removed(n, 0);
  bool any = false;
  for (const auto& [vertices, tris] : by_vertices) {
    if (tris.size() != 2 || !opposite(tris[0], tris[1])) continue;
    const std::uint32_t v[3] = {vertices[0], vertices[1], vertices[2]};
    int chords = 0, private_edges = 0;
    for (int e = 0; e < 3; ++e) {
      const int u = uses[edgeKey(v[e], v[(e + 1) % 3])];
      chords += u == 4;
      private_edges += u == 2;
    }
    if (chords != 1 || private_edges != 2) continue;
    for (int e = 0; e < 3; ++e) uses[edgeKey(v[e], v[(e + 1) % 3])] -= 2;
    removed[tris[0]] = removed[tris[1]] = 1;
    any = true;
  }
  if (!any) return;
  std::vector<std::uint32_t> indices;
  std::vector<TagRange> groups;
  for (const TagRange& g : lod.groups) {
    TagRange out{g.tag, static_cast<std::uint32_t>(indices.size()), 0};
    for (std::uint32_t i = g.first_index; i < g.first_index + g.index_count; i += 3) {
      if (removed[i / 3]) continue;
      indices.insert(indices.end(), lod.indices.begin() + i, lod.indices.begin() + i + 3);
      out.index_count += 3;
    }
    if (out.index_count > 0) groups.push_back(out);
  }
  lod.indices = std::move(indices);
  lod.groups = std::move(groups);
}

// One simplification of every material of the chunk with meshoptimizer's error `error_mm`.
MeshLod simplifyOnce(const ChunkMesh& mesh, double error_mm, const MaterialKey& material) {
  MeshLod lod;
  const float* positions = &mesh.positions[0].x;
  const std::size_t vertices = mesh.vertexCount();
  const float scale = meshopt_simplifyScale(positions, vertices, sizeof(glm::vec3));
  // The groups of each material, in the order the materials first appear.
  std::map<std::uint64_t, std::vector<std::size_t>> by_material;
  std::vector<std::uint64_t> order;
  for (std::size_t g = 0; g < mesh.groups.size(); ++g) {
    const std::uint64_t key = material(mesh.groups[g].tag);
    auto [it, inserted] = by_material.try_emplace(key);
    if (inserted) order.push_back(key);
    it->second.push_back(g);
  }
  std::vector<std::uint32_t> in, out;
  for (std::uint64_t key : order) {
    const std::vector<std::size_t>& groups = by_material[key];
    in.clear();
    for (std::size_t g : groups) {
      const TagRange& r = mesh.groups[g];
      in.insert(in.end(), mesh.indices.begin() + r.first_index,
                mesh.indices.begin() + r.first_index + r.index_count);
    }
    out.resize(in.size());
    float error = 0.0f;
    std::size_t n = 0;
    if (scale > 0.0f) {
      n = meshopt_simplify(out.data(), in.data(), in.size(), positions, vertices, sizeof(glm::vec3),
                           0, static_cast<float>(error_mm / scale), meshopt_SimplifyLockBorder,
                           &error);
    }
    if (n == 0) {  // a material never vanishes: keep it whole
      out = in;
      n = in.size();
      error = 0.0f;
    }
    flipSlivers(out, 0, n, mesh.positions);
    lod.groups.push_back({mesh.groups[groups.front()].tag,
                          static_cast<std::uint32_t>(lod.indices.size()),
                          static_cast<std::uint32_t>(n)});
    lod.indices.insert(lod.indices.end(), out.begin(), out.begin() + static_cast<long>(n));
    lod.estimated_error_mm = std::max(lod.estimated_error_mm, double(error) * scale);
  }
  return lod;
}

}  // namespace

MeshLod simplifyChunk(const ChunkMesh& mesh, double error_mm, const MaterialKey& material) {
  MeshLod lod;
  lod.target_error_mm = error_mm;
  if (mesh.empty()) return lod;
  // meshoptimizer's error is a quadric estimate (distance to the planes of the collapsed
  // triangles), which can be half the true distance near curved walls and edges: each level is
  // checked against the bound (lodWithin) and redone with half the error until it holds.
  double meshopt_error = error_mm;
  for (int attempt = 1; attempt <= kLodAttempts; ++attempt, meshopt_error *= 0.5) {
    MeshLod candidate = simplifyOnce(mesh, meshopt_error, material);
    removeFins(candidate, mesh);
    if (lodWithin(mesh, candidate.indices, error_mm)) {
      candidate.target_error_mm = error_mm;
      candidate.attempts = attempt;
      return candidate;
    }
  }
  // None held: the full-resolution triangles (exact).
  lod.indices = mesh.indices;
  lod.groups = mesh.groups;
  lod.attempts = kLodAttempts + 1;
  return lod;
}

}  // namespace dextwin::sim
