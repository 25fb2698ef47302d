#include "dextwin/sim/surface/sharp_edges.h"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <vector>

namespace dextwin::sim {
namespace {

// Union-find over the few corners around one vertex.
std::uint32_t root(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

TriangleMesh splitSharpEdges(const TriangleMesh& mesh, double crease_deg) {
  const std::size_t triangles = mesh.triangleCount(), vertices = mesh.vertexCount();
  if (mesh.normals.size() != vertices) return mesh;  // no normals: nothing to split for
  TriangleMesh out = mesh;
  // Face normals, area-weighted (twice the area), and their unit directions.
  std::vector<Vec3> area_normal(triangles), unit(triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    const Vec3& a = mesh.positions_mm[mesh.indices[3 * t]];
    const Vec3& b = mesh.positions_mm[mesh.indices[3 * t + 1]];
    const Vec3& c = mesh.positions_mm[mesh.indices[3 * t + 2]];
    area_normal[t] = glm::cross(b - a, c - a);
    const double len = glm::length(area_normal[t]);
    unit[t] = len > 0 ? area_normal[t] / len : Vec3(0.0);
  }
  // The corners (3 t + k) at each vertex, grouped by vertex.
  std::vector<std::uint32_t> first(vertices + 1, 0);
  for (std::uint32_t v : mesh.indices) ++first[v + 1];
  std::partial_sum(first.begin(), first.end(), first.begin());
  std::vector<std::uint32_t> corners(mesh.indices.size());
  {
    std::vector<std::uint32_t> next(first.begin(), first.end() - 1);
    for (std::uint32_t c = 0; c < mesh.indices.size(); ++c) corners[next[mesh.indices[c]]++] = c;
  }
  const double cos_crease = std::cos(crease_deg * std::numbers::pi / 180.0);
  std::vector<std::uint32_t> parent, fan_vertex;
  std::vector<Vec3> fan_normal;
  for (std::size_t v = 0; v < vertices; ++v) {
    const std::uint32_t begin = first[v], n = first[v + 1] - begin;
    if (n < 2) continue;
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), 0u);
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t ti = corners[begin + i] / 3;
      for (std::uint32_t j = i + 1; j < n; ++j) {
        const std::uint32_t tj = corners[begin + j] / 3;
        // Neighbours across an edge through v: they share one more vertex.
        bool neighbours = false;
        for (int a = 0; a < 3 && !neighbours; ++a) {
          const std::uint32_t w = mesh.indices[3 * ti + a];
          if (w == v) continue;
          for (int b = 0; b < 3; ++b) neighbours |= mesh.indices[3 * tj + b] == w;
        }
        if (!neighbours) continue;
        const bool flat = unit[ti] == Vec3(0.0) || unit[tj] == Vec3(0.0);
        if (flat || glm::dot(unit[ti], unit[tj]) >= cos_crease) {
          parent[root(parent, i)] = root(parent, j);
        }
      }
    }
    // One fan: nothing to split.
    std::uint32_t fans = 0;
    for (std::uint32_t i = 0; i < n; ++i) fans += root(parent, i) == i ? 1u : 0u;
    if (fans == 1) continue;
    fan_vertex.assign(n, UINT32_MAX);
    fan_normal.assign(n, Vec3(0.0));
    for (std::uint32_t i = 0; i < n; ++i)
      fan_normal[root(parent, i)] += area_normal[corners[begin + i] / 3];
    bool kept = false;  // the first fan keeps the vertex's index
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t r = root(parent, i);
      if (fan_vertex[r] == UINT32_MAX) {
        const double len = glm::length(fan_normal[r]);
        const glm::vec3 normal = len > 0 ? glm::vec3(fan_normal[r] / len) : mesh.normals[v];
        if (!kept) {
          fan_vertex[r] = static_cast<std::uint32_t>(v);
          out.normals[v] = normal;
          kept = true;
        } else {
          fan_vertex[r] = static_cast<std::uint32_t>(out.positions_mm.size());
          out.positions_mm.push_back(mesh.positions_mm[v]);
          out.normals.push_back(normal);
        }
      }
      out.indices[corners[begin + i]] = fan_vertex[r];
    }
  }
  return out;
}

}  // namespace dextwin::sim
