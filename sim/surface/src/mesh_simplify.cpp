#include "dextwin/sim/surface/mesh_simplify.h"

#include "dextwin/sim/surface/mesh_deviation.h"
#include "sliver_flip.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <map>
#include <unordered_map>

namespace dextwin::sim {
namespace {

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

MeshLod simplifyChunk(const ChunkMesh& mesh, double error_mm, const MaterialKey& material,
                      std::size_t useful_below) {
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
    if (candidate.triangleCount() >= useful_below) break;
    if (lodWithin(mesh, candidate.indices, error_mm)) {
      candidate.target_error_mm = error_mm;
      candidate.attempts = attempt;
      return candidate;
    }
  }
  // None held (or the rest would be of no use): the full-resolution triangles (exact).
  lod.indices = mesh.indices;
  lod.groups = mesh.groups;
  lod.attempts = kLodAttempts + 1;
  return lod;
}

}  // namespace dextwin::sim
