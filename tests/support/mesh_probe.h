// Probes of a merged mesh for tests and benchmarks: vertical rays onto its top surface.
#pragma once

#include "dextwin/sim/surface/triangle_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace dextwin::sim {

// Möller–Trumbore for the ray from `origin` straight down (-z); the hit's distance along it.
inline std::optional<double> rayDown(const Vec3& origin, const Vec3& a, const Vec3& b,
                                     const Vec3& c) {
  constexpr double kEps = 1e-9;  // inclusive on edges: rays through mesh edges and vertices hit
  const Vec3 dir(0, 0, -1);
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 pvec = glm::cross(dir, e2);
  const double det = glm::dot(e1, pvec);
  if (std::abs(det) < 1e-15) return std::nullopt;  // a vertical triangle
  const double inv = 1.0 / det;
  const Vec3 tvec = origin - a;
  const double u = glm::dot(tvec, pvec) * inv;
  if (u < -kEps || u > 1 + kEps) return std::nullopt;
  const Vec3 qvec = glm::cross(tvec, e1);
  const double v = glm::dot(dir, qvec) * inv;
  if (v < -kEps || u + v > 1 + kEps) return std::nullopt;
  return glm::dot(e2, qvec) * inv;
}

// The mesh's top surface z(y) along the line x = x0, for y in [y0, y1].
class TopProfile {
 public:
  TopProfile(const TriangleMesh& mesh, double x0, double y0, double y1) : x0_(x0) {
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
      const Vec3& a = mesh.positions_mm[mesh.indices[3 * t]];
      const Vec3& b = mesh.positions_mm[mesh.indices[3 * t + 1]];
      const Vec3& c = mesh.positions_mm[mesh.indices[3 * t + 2]];
      if (std::min({a.x, b.x, c.x}) > x0 || std::max({a.x, b.x, c.x}) < x0) continue;
      if (std::min({a.y, b.y, c.y}) > y1 || std::max({a.y, b.y, c.y}) < y0) continue;
      triangles_.push_back({a, b, c});
    }
  }
  std::size_t triangles() const { return triangles_.size(); }
  // The highest hit, or NaN when the ray misses.
  double z(double y) const {
    const double top = 100.0;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : triangles_) {
      if (const auto hit = rayDown(Vec3(x0_, y, top), t[0], t[1], t[2]))
        best = std::min(best, *hit);
    }
    return std::isfinite(best) ? top - best : std::nan("");
  }

 private:
  double x0_;
  std::vector<std::array<Vec3, 3>> triangles_;
};

}  // namespace dextwin::sim
