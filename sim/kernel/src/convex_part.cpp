#include "dextwin/sim/kernel/convex_part.h"

#include <cmath>

namespace dextwin::sim {
namespace {

// Half-extent along world axis k of a disk of radius r whose normal is the unit vector a.
double diskExtent(double r, const Vec3& a, int k) {
  return r * std::sqrt(std::max(0.0, 1.0 - a[k] * a[k]));
}

}  // namespace

Aabb partBounds(const ConvexPart& part, const Mat3& rotation, const Vec3& position) {
  const Vec3 axis = rotation[2];
  Aabb box;
  if (const auto* f = std::get_if<Frustum>(&part.shape)) {
    for (int end = 0; end < 2; ++end) {
      const double z = end == 0 ? f->z0 : f->z1;
      const double r = end == 0 ? f->r0 : f->r1;
      const Vec3 c = position + z * axis;
      for (int k = 0; k < 3; ++k) {
        const double e = diskExtent(r, axis, k);
        box.lo[k] = std::min(box.lo[k], c[k] - e);
        box.hi[k] = std::max(box.hi[k], c[k] + e);
      }
    }
  } else if (const auto* t = std::get_if<TorusDisk>(&part.shape)) {
    const Vec3 c = position + t->zc * axis;
    for (int k = 0; k < 3; ++k) {
      const double e = diskExtent(t->a, axis, k) + t->r;
      box.lo[k] = c[k] - e;
      box.hi[k] = c[k] + e;
    }
  } else {
    const auto& p = std::get<Prism>(part.shape);
    const Vec3 w = p.w();
    for (const Vec2& q : p.polygon) {
      for (double wz : {p.w0, p.w1}) {
        box.extend(position + rotation * (q.x * p.u + q.y * p.v + wz * w));
      }
    }
    box = box.inflated(p.rounding);
  }
  return box;
}

double partReach(const ConvexPart& part) {
  if (const auto* f = std::get_if<Frustum>(&part.shape)) {
    return std::max(std::hypot(f->r0, f->z0), std::hypot(f->r1, f->z1));
  }
  if (const auto* t = std::get_if<TorusDisk>(&part.shape)) {
    return std::hypot(t->a, std::abs(t->zc)) + t->r;
  }
  const auto& p = std::get<Prism>(part.shape);
  double reach = 0;
  for (const Vec2& q : p.polygon) {
    for (double wz : {p.w0, p.w1}) reach = std::max(reach, std::hypot(q.x, q.y, wz));
  }
  return reach + p.rounding;
}

}  // namespace dextwin::sim
