#include "dextwin/sim/mesh_deviation.h"

#include <cmath>
#include <limits>
#include <vector>

namespace dextwin::sim {
namespace {

struct Triangles {
  std::vector<Vec3> corners;  // 3 per triangle
  std::vector<Aabb> bounds;
};

Triangles trianglesOf(const ChunkMesh& mesh, const std::vector<std::uint32_t>& indices) {
  Triangles t;
  for (std::size_t i = 0; i + 2 < indices.size(); i += 3) {
    Aabb b;
    for (int j = 0; j < 3; ++j) {
      const Vec3 p(mesh.positions[indices[i + j]]);  // chunk-relative: small numbers
      t.corners.push_back(p);
      b.extend(p);
    }
    t.bounds.push_back(b);
  }
  return t;
}

double boxDistance2(const Vec3& p, const Aabb& b) {
  const Vec3 d = glm::max(glm::max(b.lo - p, p - b.hi), Vec3(0.0));
  return glm::dot(d, d);
}

double nearest(const Vec3& p, const Triangles& t) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < t.bounds.size(); ++i) {
    if (boxDistance2(p, t.bounds[i]) >= best * best) continue;
    best = std::min(best, pointTriangleDistance(p, t.corners[3 * i], t.corners[3 * i + 1],
                                                t.corners[3 * i + 2]));
  }
  return best;
}

}  // namespace

double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Closest point by Voronoi regions (Ericson, Real-Time Collision Detection, 5.1.5).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return glm::length(p - a);
  const Vec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return glm::length(p - b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return glm::length(p - (a + ab * (d1 / (d1 - d3))));
  const Vec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return glm::length(p - c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return glm::length(p - (a + ac * (d2 / (d2 - d6))));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return glm::length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) {  // degenerate: the nearest of its edges' ends
    return std::min({glm::length(p - a), glm::length(p - b), glm::length(p - c)});
  }
  const double v = vb / denom, w = vc / denom;
  return glm::length(p - (a + ab * v + ac * w));
}

MeshDeviation lodDeviation(const ChunkMesh& mesh, std::size_t lod) {
  MeshDeviation dev;
  if (lod >= mesh.lods.size() || mesh.empty()) return dev;
  const Triangles full = trianglesOf(mesh, mesh.indices);
  const Triangles coarse = trianglesOf(mesh, mesh.lods[lod].indices);
  if (coarse.bounds.empty()) return dev;
  double sum2 = 0;
  std::vector<std::uint8_t> used(mesh.vertexCount(), 0);
  for (std::uint32_t i : mesh.indices) used[i] = 1;
  for (std::size_t v = 0; v < used.size(); ++v) {
    if (!used[v]) continue;
    const double d = nearest(Vec3(mesh.positions[v]), coarse);
    dev.full_to_lod_max_mm = std::max(dev.full_to_lod_max_mm, d);
    sum2 += d * d;
    ++dev.samples;
  }
  for (std::size_t t = 0; t < coarse.bounds.size(); ++t) {
    const Vec3& a = coarse.corners[3 * t];
    const Vec3& b = coarse.corners[3 * t + 1];
    const Vec3& c = coarse.corners[3 * t + 2];
    for (const Vec3& p :
         {a, b, c, 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a), (a + b + c) / 3.0}) {
      const double d = nearest(p, full);
      dev.lod_to_full_max_mm = std::max(dev.lod_to_full_max_mm, d);
      sum2 += d * d;
      ++dev.samples;
    }
  }
  dev.rms_mm = std::sqrt(sum2 / static_cast<double>(dev.samples));
  return dev;
}

}  // namespace dextwin::sim
