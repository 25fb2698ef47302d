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

std::optional<Frustum> frustumWithin(const Frustum& f, const Mat3& rotation, const Vec3& from,
                                     const Vec3& to, const Aabb& box) {
  // A point at height z on the axis and radius rho <= r_max has world coordinate k within
  // position[k] + axis[k] z +- r_max e_k (e_k as diskExtent's): a bound on z per axis.
  const Vec3 axis = rotation[2];
  const double r_max = std::max(f.r0, f.r1);
  double z_lo = f.z0, z_hi = f.z1;
  for (int k = 0; k < 3; ++k) {
    const double e = diskExtent(r_max, axis, k);
    const double p_lo = std::min(from[k], to[k]), p_hi = std::max(from[k], to[k]);
    // The section at z can reach the box along k only if axis[k] z lies within [below, above].
    const double below = box.lo[k] - p_hi - e, above = box.hi[k] - p_lo + e;
    if (axis[k] > 0.0) {
      z_lo = std::max(z_lo, below / axis[k]);
      z_hi = std::min(z_hi, above / axis[k]);
    } else if (axis[k] < 0.0) {
      z_lo = std::max(z_lo, above / axis[k]);
      z_hi = std::min(z_hi, below / axis[k]);
    } else if (below > 0.0 || above < 0.0) {
      return std::nullopt;
    }
  }
  if (!(z_lo < z_hi)) return std::nullopt;
  if (z_lo == f.z0 && z_hi == f.z1) return f;
  const auto radius = [&](double z) { return f.r0 + (f.r1 - f.r0) * (z - f.z0) / (f.z1 - f.z0); };
  return Frustum{z_lo, z_hi, radius(z_lo), radius(z_hi)};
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
