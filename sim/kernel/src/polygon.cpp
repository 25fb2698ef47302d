#include "dextwin/sim/kernel/polygon.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <list>
#include <sstream>

namespace dextwin::sim {
namespace {

double cross(const Vec2& a, const Vec2& b) {
  return a.x * b.y - a.y * b.x;
}
double orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  return cross(b - a, c - a);
}

bool onSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

// Closed segments [a, b] and [c, d] share a point.
bool segmentsTouch(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d);
  const double o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) {
    return true;
  }
  if (o1 == 0 && onSegment(c, a, b)) return true;
  if (o2 == 0 && onSegment(d, a, b)) return true;
  if (o3 == 0 && onSegment(a, c, d)) return true;
  if (o4 == 0 && onSegment(b, c, d)) return true;
  return false;
}

// p strictly inside triangle (a, b, c) counter-clockwise, or on its edges.
bool inTriangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return orient(a, b, p) >= 0 && orient(b, c, p) >= 0 && orient(c, a, p) >= 0;
}

bool isConvexCcw(const std::vector<Vec2>& poly) {
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (orient(poly[i], poly[(i + 1) % n], poly[(i + 2) % n]) < 0) return false;
  }
  return true;
}

// Drops vertices where the outline runs straight on (zero-area corners).
std::vector<Vec2> dropCollinear(std::vector<Vec2> poly) {
  bool changed = true;
  while (changed && poly.size() > 3) {
    changed = false;
    for (std::size_t i = 0; i < poly.size() && poly.size() > 3; ++i) {
      const std::size_t n = poly.size();
      const Vec2& a = poly[(i + n - 1) % n];
      const Vec2& b = poly[i];
      const Vec2& c = poly[(i + 1) % n];
      const double scale = glm::length(b - a) * glm::length(c - b);
      if (std::abs(orient(a, b, c)) <= 1e-14 * scale && glm::dot(b - a, c - b) > 0) {
        poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
      }
    }
  }
  return poly;
}

}  // namespace

double signedArea(std::span<const Vec2> polygon) {
  double a = 0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    a += cross(polygon[i], polygon[(i + 1) % polygon.size()]);
  }
  return 0.5 * a;
}

std::string simplePolygonProblem(std::span<const Vec2> polygon) {
  const std::size_t n = polygon.size();
  std::ostringstream msg;
  if (n < 3) {
    msg << "has " << n << " vertices; a profile needs at least 3";
    return msg.str();
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(polygon[i].x) || !std::isfinite(polygon[i].y)) {
      msg << "vertex " << i << " is not finite";
      return msg.str();
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (polygon[i] == polygon[j]) {
        msg << "vertices " << i << " and " << j << " coincide";
        return msg.str();
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool neighbours = j == i + 1 || (i == 0 && j == n - 1);
      const Vec2 &a = polygon[i], &b = polygon[(i + 1) % n];
      const Vec2 &c = polygon[j], &d = polygon[(j + 1) % n];
      if (neighbours) {
        // Neighbours may only share their common vertex: reject an edge folding back on the next.
        const Vec2& shared = j == i + 1 ? b : a;
        const Vec2& other_i = j == i + 1 ? a : b;
        const Vec2& other_j = j == i + 1 ? d : c;
        if (orient(shared, other_i, other_j) == 0 &&
            glm::dot(other_i - shared, other_j - shared) > 0) {
          msg << "edges " << i << " and " << j << " overlap";
          return msg.str();
        }
        continue;
      }
      if (segmentsTouch(a, b, c, d)) {
        msg << "edges " << i << " and " << j << " cross or touch";
        return msg.str();
      }
    }
  }
  if (std::abs(signedArea(polygon)) <= 0.0) return "has zero area";
  return {};
}

std::vector<std::vector<Vec2>> convexDecomposition(std::span<const Vec2> polygon) {
  std::vector<Vec2> poly(polygon.begin(), polygon.end());
  if (signedArea(poly) < 0) std::reverse(poly.begin(), poly.end());
  poly = dropCollinear(std::move(poly));
  if (isConvexCcw(poly)) return {poly};

  // Ear clipping over vertex indices.
  const std::size_t n = poly.size();
  std::vector<std::array<std::size_t, 3>> triangles;
  std::vector<std::size_t> ring(n);
  for (std::size_t i = 0; i < n; ++i) ring[i] = i;
  std::size_t guard = 0;
  while (ring.size() > 3 && guard < 4 * n * n) {
    ++guard;
    bool clipped = false;
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const std::size_t m = ring.size();
      const std::size_t ia = ring[(i + m - 1) % m], ib = ring[i], ic = ring[(i + 1) % m];
      const Vec2 &a = poly[ia], &b = poly[ib], &c = poly[ic];
      if (orient(a, b, c) <= 0) continue;  // reflex or flat corner
      bool blocked = false;
      for (std::size_t j : ring) {
        if (j == ia || j == ib || j == ic) continue;
        if (inTriangle(poly[j], a, b, c)) {
          blocked = true;
          break;
        }
      }
      if (blocked) continue;
      triangles.push_back({ia, ib, ic});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
      break;
    }
    if (!clipped) break;  // numerically stuck: take what remains as it is below
  }
  if (ring.size() == 3) triangles.push_back({ring[0], ring[1], ring[2]});

  // Hertel–Mehlhorn: merge neighbouring parts across a shared diagonal while the union stays
  // convex. Parts are index lists, counter-clockwise.
  std::vector<std::vector<std::size_t>> parts;
  for (const auto& t : triangles) parts.push_back({t[0], t[1], t[2]});
  auto toPoints = [&](const std::vector<std::size_t>& idx) {
    std::vector<Vec2> pts;
    for (std::size_t i : idx) pts.push_back(poly[i]);
    return pts;
  };
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t p = 0; p < parts.size() && !merged; ++p) {
      for (std::size_t q = p + 1; q < parts.size() && !merged; ++q) {
        const auto& A = parts[p];
        const auto& B = parts[q];
        // Find an edge (a0 -> a1) of A that B has as (a1 -> a0).
        for (std::size_t i = 0; i < A.size() && !merged; ++i) {
          const std::size_t a0 = A[i], a1 = A[(i + 1) % A.size()];
          for (std::size_t j = 0; j < B.size(); ++j) {
            if (B[j] != a1 || B[(j + 1) % B.size()] != a0) continue;
            // Union: A from a1 around to a0, then B from a0 around to a1 (exclusive).
            std::vector<std::size_t> u;
            for (std::size_t s = 0; s < A.size(); ++s) u.push_back(A[(i + 1 + s) % A.size()]);
            for (std::size_t s = 2; s < B.size(); ++s) u.push_back(B[(j + s) % B.size()]);
            if (isConvexCcw(toPoints(u))) {
              parts[p] = std::move(u);
              parts.erase(parts.begin() + static_cast<std::ptrdiff_t>(q));
              merged = true;
            }
            break;
          }
        }
      }
    }
  }
  std::vector<std::vector<Vec2>> out;
  for (const auto& part : parts) out.push_back(dropCollinear(toPoints(part)));
  return out;
}

}  // namespace dextwin::sim
