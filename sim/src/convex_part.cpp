#include "dextwin/sim/convex_part.h"

#include <cmath>

namespace dextwin::sim {
namespace {

// Unit direction of the (x, y) part of d, or zero when d is axial.
Vec2 radialDirection(const Vec3& d) {
  const double l = std::hypot(d.x, d.y);
  return l > 0.0 ? Vec2(d.x / l, d.y / l) : Vec2(0.0);
}

Vec3 support(const Frustum& f, const Vec3& d) {
  const Vec2 u = radialDirection(d);
  const Vec3 p0(f.r0 * u.x, f.r0 * u.y, f.z0);
  const Vec3 p1(f.r1 * u.x, f.r1 * u.y, f.z1);
  return glm::dot(d, p1) > glm::dot(d, p0) ? p1 : p0;
}

Vec3 support(const TorusDisk& t, const Vec3& d) {
  const Vec2 u = radialDirection(d);
  const double l = glm::length(d);
  const Vec3 ball = l > 0.0 ? d * (t.r / l) : Vec3(0.0);
  return Vec3(t.a * u.x, t.a * u.y, t.zc) + ball;
}

Vec3 support(const Prism& p, const Vec3& d) {
  const Vec2 d2(glm::dot(d, p.u), glm::dot(d, p.v));
  std::size_t best = 0;
  double best_dot = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.polygon.size(); ++i) {
    const double s = glm::dot(d2, p.polygon[i]);
    if (s > best_dot) {
      best_dot = s;
      best = i;
    }
  }
  Vec2 q = p.polygon[best];
  const double l = glm::length(d2);
  if (p.rounding > 0.0 && l > 0.0) q += d2 * (p.rounding / l);
  const double w = glm::dot(d, p.w()) > 0.0 ? p.w1 : p.w0;
  return q.x * p.u + q.y * p.v + w * p.w();
}

// Half-extent along world axis k of a disk of radius r whose normal is the unit vector a.
double diskExtent(double r, const Vec3& a, int k) {
  return r * std::sqrt(std::max(0.0, 1.0 - a[k] * a[k]));
}

}  // namespace

Vec3 partSupport(const ConvexPart& part, const Vec3& dir) {
  return std::visit([&](const auto& s) { return support(s, dir); }, part.shape);
}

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
