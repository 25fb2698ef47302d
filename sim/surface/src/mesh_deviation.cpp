#include "dextwin/sim/surface/mesh_deviation.h"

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

// Triangles binned on a uniform grid over a box: which lie within r of a point (r <= bin).
class TriangleGrid {
 public:
  TriangleGrid(const Triangles& t, const Aabb& box, double bin, double reach)
      : t_(t), lo_(box.lo - Vec3(reach)), bin_(bin) {
    for (int a = 0; a < 3; ++a) {
      dims_[a] =
          std::max(1, static_cast<int>(std::ceil((box.hi[a] - box.lo[a] + 2 * reach) / bin)));
    }
    const std::size_t bins = static_cast<std::size_t>(dims_.x) * dims_.y * dims_.z;
    start_.assign(bins + 1, 0);
    // Counting sort of (bin, triangle) by bin: each triangle in the bins its box grown by
    // `reach` covers.
    const auto forBins = [&](std::size_t i, auto&& f) {
      const glm::ivec3 a = binOf(t_.bounds[i].lo - Vec3(reach));
      const glm::ivec3 b = binOf(t_.bounds[i].hi + Vec3(reach));
      for (int z = a.z; z <= b.z; ++z) {
        for (int y = a.y; y <= b.y; ++y) {
          for (int x = a.x; x <= b.x; ++x) f(index({x, y, z}));
        }
      }
    };
    for (std::size_t i = 0; i < t_.bounds.size(); ++i)
      forBins(i, [&](std::size_t b) { ++start_[b + 1]; });
    for (std::size_t b = 0; b < bins; ++b) start_[b + 1] += start_[b];
    entries_.resize(start_[bins]);
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < t_.bounds.size(); ++i) {
      forBins(i, [&](std::size_t b) { entries_[fill[b]++] = static_cast<std::uint32_t>(i); });
    }
  }

  // Some triangle within r (<= the reach the grid was built with) of p?
  bool within(const Vec3& p, double r) const {
    const std::size_t b = index(binOf(p));
    for (std::uint32_t k = start_[b]; k < start_[b + 1]; ++k) {
      const std::uint32_t i = entries_[k];
      if (boxDistance2(p, t_.bounds[i]) > r * r) continue;
      if (pointTriangleDistance(p, t_.corners[3 * i], t_.corners[3 * i + 1],
                                t_.corners[3 * i + 2]) <= r) {
        return true;
      }
    }
    return false;
  }

 private:
  glm::ivec3 binOf(const Vec3& p) const {
    const Vec3 q = (p - lo_) / bin_;
    return glm::clamp(glm::ivec3(glm::floor(q)), glm::ivec3(0), dims_ - 1);
  }
  std::size_t index(const glm::ivec3& c) const {
    return (static_cast<std::size_t>(c.z) * dims_.y + c.y) * dims_.x + c.x;
  }

  const Triangles& t_;
  Vec3 lo_;
  double bin_;
  glm::ivec3 dims_{1};
  std::vector<std::uint32_t> start_, entries_;
};

}  // namespace

bool lodWithin(const ChunkMesh& mesh, const std::vector<std::uint32_t>& lod_indices,
               double bound_mm) {
  if (mesh.empty()) return true;
  const Triangles full = trianglesOf(mesh, mesh.indices);
  const Triangles coarse = trianglesOf(mesh, lod_indices);
  if (coarse.bounds.empty()) return false;
  Aabb box;
  for (const Aabb& b : full.bounds) box.extend(b);
  const Vec3 size = box.hi - box.lo;
  // Bins of about a 32nd of the chunk, never smaller than the bound (so a query reads one bin).
  const double bin = std::max(bound_mm, std::max({size.x, size.y, size.z}) / 32.0);
  const TriangleGrid full_grid(full, box, bin, bound_mm);
  const TriangleGrid coarse_grid(coarse, box, bin, bound_mm);
  std::vector<std::uint8_t> used(mesh.vertexCount(), 0);
  for (std::uint32_t i : mesh.indices) used[i] = 1;
  for (std::size_t v = 0; v < used.size(); ++v) {
    if (used[v] && !coarse_grid.within(Vec3(mesh.positions[v]), bound_mm)) return false;
  }
  for (std::size_t t = 0; t < coarse.bounds.size(); ++t) {
    const Vec3& a = coarse.corners[3 * t];
    const Vec3& b = coarse.corners[3 * t + 1];
    const Vec3& c = coarse.corners[3 * t + 2];
    for (const Vec3& p :
         {0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a), (a + b + c) / 3.0}) {  // corners: on it
      if (!full_grid.within(p, bound_mm)) return false;
    }
  }
  return true;
}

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
