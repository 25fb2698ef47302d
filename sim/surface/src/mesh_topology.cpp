#include "dextwin/sim/surface/mesh_topology.h"

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dextwin::sim {
namespace {

// Adds one undirected edge used `uses` times, `forward` of them from its lower to its higher
// vertex index. The classes are disjoint: boundary (one use), misoriented (two uses in the same
// direction), non-manifold (more than two uses, whatever their directions).
void countEdge(std::uint64_t uses, std::uint64_t forward, MeshTopology& topo) {
  ++topo.edges;
  if (uses == 1) {
    ++topo.boundary_edges;
  } else if (uses == 2) {
    if (forward != 1) ++topo.misoriented_edges;
  } else {
    ++topo.non_manifold_edges;
  }
}

// The directed edges of the non-degenerate triangles: (from, to) pairs, 3 per triangle.
template <typename Emit>
void forEachEdge(const TriangleMesh& mesh, Emit&& emit) {
  const std::vector<std::uint32_t>& idx = mesh.indices;
  for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
    const std::uint32_t a = idx[t], b = idx[t + 1], c = idx[t + 2];
    if (a == b || b == c || c == a) continue;
    emit(a, b);
    emit(b, c);
    emit(c, a);
  }
}

// Edge analysis when the vertex indices are dense (at most a few per edge): the directed edges
// bucketed by their lower vertex index by one counting sort, each entry the higher index and a
// forward bit, and each bucket (a handful of entries: the vertex's valence) sorted on its own.
// Two passes over the indices and one small sort per vertex of 4-byte entries (indices below
// 2^31): several times faster than sorting all edges by one key.
void countEdgesBucketed(const TriangleMesh& mesh, std::uint32_t max_index, std::size_t edge_count,
                        MeshTopology& topo) {
  using Entry = std::uint32_t;
  assert(max_index < (Entry{1} << 31));
  std::vector<std::size_t> start(std::size_t{max_index} + 2, 0);
  forEachEdge(mesh, [&](std::uint32_t from, std::uint32_t to) { ++start[std::min(from, to) + 1]; });
  for (std::size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
  assert(start.back() == edge_count);
  std::vector<Entry> entries(edge_count);
  {
    std::vector<std::size_t> next(start.begin(), start.end() - 1);
    forEachEdge(mesh, [&](std::uint32_t from, std::uint32_t to) {
      const Entry hi = std::max(from, to);
      entries[next[std::min(from, to)]++] = static_cast<Entry>((hi << 1) | (from < to ? 1 : 0));
    });
  }
  for (std::size_t v = 0; v + 1 < start.size(); ++v) {
    const auto first = entries.begin() + static_cast<std::ptrdiff_t>(start[v]);
    const auto last = entries.begin() + static_cast<std::ptrdiff_t>(start[v + 1]);
    std::sort(first, last);
    for (auto it = first; it != last;) {
      const Entry hi = *it >> 1;
      std::uint64_t uses = 0, forward = 0;
      for (; it != last && (*it >> 1) == hi; ++it) {
        ++uses;
        forward += *it & 1;
      }
      countEdge(uses, forward, topo);
    }
  }
}

// Edge analysis for any indices: (lower << 32 | higher) keys with a direction, sorted.
void countEdgesSparse(const TriangleMesh& mesh, std::size_t edge_count, MeshTopology& topo) {
  struct DirectedEdge {
    std::uint64_t key;
    bool forward;
  };
  std::vector<DirectedEdge> edges;
  edges.reserve(edge_count);
  forEachEdge(mesh, [&](std::uint32_t from, std::uint32_t to) {
    const std::uint64_t lo = std::min(from, to), hi = std::max(from, to);
    edges.push_back({(lo << 32) | hi, from < to});
  });
  std::sort(edges.begin(), edges.end(),
            [](const DirectedEdge& a, const DirectedEdge& b) { return a.key < b.key; });
  for (std::size_t i = 0; i < edges.size();) {
    const std::uint64_t edge = edges[i].key;
    std::uint64_t uses = 0, forward = 0;
    for (; i < edges.size() && edges[i].key == edge; ++i) {
      ++uses;
      forward += edges[i].forward ? 1 : 0;
    }
    countEdge(uses, forward, topo);
  }
}

// The tag of triangle t; a mesh without tags has tag 0 everywhere.
std::uint32_t tagOf(const TriangleMesh& mesh, std::size_t t) {
  return mesh.triangle_tags.empty() ? 0 : mesh.triangle_tags[t];
}

}  // namespace

MeshTopology analyzeTopology(const TriangleMesh& mesh) {
  assert(mesh.indices.size() % 3 == 0);
  MeshTopology topo;
  const std::size_t triangles = mesh.triangleCount();
  std::uint32_t max_index = 0;
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1],
                        c = mesh.indices[3 * t + 2];
    if (a == b || b == c || c == a) ++topo.degenerate_triangles;
    max_index = std::max({max_index, a, b, c});
  }
  // Degenerate triangles have no area and contribute no edges (they are counted on their own).
  const std::size_t edge_count = 3 * (triangles - topo.degenerate_triangles);
  // Bucketing by vertex needs a counter per index: fine for a mesh's own numbering, not for
  // indices spread far beyond the number of edges.
  const bool dense = std::uint64_t{max_index} <= 4 * std::uint64_t{edge_count} + 1024;
  if (dense && max_index < (1u << 31)) {
    countEdgesBucketed(mesh, max_index, edge_count, topo);
  } else {
    countEdgesSparse(mesh, edge_count, topo);
  }
  topo.watertight = triangles > 0 && topo.degenerate_triangles == 0 && topo.boundary_edges == 0 &&
                    topo.non_manifold_edges == 0 && topo.misoriented_edges == 0;
  return topo;
}

double meshVolume(const TriangleMesh& mesh) {
  assert(mesh.indices.size() % 3 == 0);
  if (mesh.positions_mm.empty()) return 0.0;
  const Vec3 origin = mesh.positions_mm[0];
  double six_volume = 0.0;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    assert(mesh.indices[t] < mesh.vertexCount() && mesh.indices[t + 1] < mesh.vertexCount() &&
           mesh.indices[t + 2] < mesh.vertexCount());
    const Vec3 a = mesh.positions_mm[mesh.indices[t]] - origin;
    const Vec3 b = mesh.positions_mm[mesh.indices[t + 1]] - origin;
    const Vec3 c = mesh.positions_mm[mesh.indices[t + 2]] - origin;
    six_volume += glm::dot(a, glm::cross(b, c));
  }
  return six_volume / 6.0;
}

std::map<std::uint32_t, double> meshAreaByTag(const TriangleMesh& mesh) {
  assert(mesh.indices.size() % 3 == 0);
  assert(mesh.triangle_tags.empty() || mesh.triangle_tags.size() == mesh.triangleCount());
  std::map<std::uint32_t, double> area;
  // Triangles come in runs of one tag: look the tag up once a run.
  auto run = area.end();
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const std::uint32_t tag = tagOf(mesh, t);
    if (run == area.end() || run->first != tag) run = area.try_emplace(tag, 0.0).first;
    const Vec3& a = mesh.positions_mm[mesh.indices[3 * t]];
    const Vec3& b = mesh.positions_mm[mesh.indices[3 * t + 1]];
    const Vec3& c = mesh.positions_mm[mesh.indices[3 * t + 2]];
    run->second += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  return area;
}

}  // namespace dextwin::sim
