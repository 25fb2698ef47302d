// Math value types of the simulation kernel: GLM double vectors, axis indices, boxes.
#pragma once

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace dextwin::sim {

using Vec2 = glm::dvec2;
using Vec3 = glm::dvec3;
using Mat3 = glm::dmat3;

// The three dexel directions. The grid of rays along axis k is indexed by the two other axes,
// u = (k + 1) % 3 (fastest) and v = (k + 2) % 3.
inline constexpr int kAxisCount = 3;
constexpr int axisU(int k) {
  return (k + 1) % 3;
}
constexpr int axisV(int k) {
  return (k + 2) % 3;
}

// An axis-aligned box; empty when lo > hi on any axis.
struct Aabb {
  Vec3 lo{std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity()};

  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  void extend(const Vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void extend(const Aabb& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  Aabb inflated(double d) const { return {lo - Vec3(d), hi + Vec3(d)}; }
  bool overlaps(const Aabb& b) const {
    return lo.x <= b.hi.x && b.lo.x <= hi.x && lo.y <= b.hi.y && b.lo.y <= hi.y && lo.z <= b.hi.z &&
           b.lo.z <= hi.z;
  }
};

inline bool isFinite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Unit vector along grid axis k.
inline Vec3 axisVector(int k) {
  Vec3 e(0.0);
  e[k] = 1.0;
  return e;
}

// The shortest rotation taking +z onto the unit vector `axis` (the tool frame's orientation).
Mat3 rotationFromZ(const Vec3& axis);

}  // namespace dextwin::sim
