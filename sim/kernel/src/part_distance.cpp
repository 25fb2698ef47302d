#include "part_distance.h"

#include <cmath>

namespace dextwin::sim {
namespace {

// The radial distance from the tool axis (std::hypot guards against overflow that no part in
// this kernel's range can reach, and costs a third of the general method's time).
double radialOf(const Vec3& x) {
  return std::sqrt(x.x * x.x + x.y * x.y);
}

double distance(const Frustum& f, const Vec3& x, Vec3& grad) {
  const double rho = radialOf(x);
  const Vec2 u = rho > 0.0 ? Vec2(x.x, x.y) / rho : Vec2(1, 0);
  // Outward unit normal of the lateral surface in (radial, axial) and its signed distance.
  const Vec2 n = glm::normalize(Vec2(f.z1 - f.z0, -(f.r1 - f.r0)));
  const double lateral = n.x * (rho - f.r0) + n.y * (x.z - f.z0);
  const double bottom = f.z0 - x.z;
  const double top = x.z - f.z1;
  if (lateral >= bottom && lateral >= top) {
    grad = Vec3(n.x * u.x, n.x * u.y, n.y);
    return lateral;
  }
  if (bottom >= top) {
    grad = Vec3(0, 0, -1);
    return bottom;
  }
  grad = Vec3(0, 0, 1);
  return top;
}

double distance(const TorusDisk& t, const Vec3& x, Vec3& grad) {
  const double rho = radialOf(x);
  const double radial = std::max(0.0, rho - t.a);
  const double h = x.z - t.zc;
  const double d = std::sqrt(radial * radial + h * h);
  if (d > 0.0) {
    const Vec2 u = rho > 0.0 ? Vec2(x.x, x.y) / rho : Vec2(0.0);
    grad = Vec3(radial * u.x / d, radial * u.y / d, h / d);
  } else {
    grad = Vec3(0, 0, 1);
  }
  return d - t.r;
}

double distance(const Prism& p, const Vec3& x, Vec3& grad) {
  const Vec2 q(glm::dot(x, p.u), glm::dot(x, p.v));
  const Vec3 w = p.w();
  const double wz = glm::dot(x, w);
  // In-plane: signed distance to the polygon (largest edge distance inside, Euclidean outside).
  double inside = -std::numeric_limits<double>::infinity();
  Vec2 inside_n(0.0);
  double outside = std::numeric_limits<double>::infinity();
  Vec2 outside_n(0.0);
  bool out = false;
  const std::size_t n = p.polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = p.polygon[i], b = p.polygon[(i + 1) % n];
    const Vec2 e = b - a;
    const Vec2 en = glm::normalize(Vec2(e.y, -e.x));
    const double d = glm::dot(q - a, en);
    if (d > inside) {
      inside = d;
      inside_n = en;
    }
    if (d > 0.0) {
      out = true;
      const double s = std::clamp(glm::dot(q - a, e) / glm::dot(e, e), 0.0, 1.0);
      const Vec2 c = a + s * e;
      const double l = glm::length(q - c);
      if (l < outside) {
        outside = l;
        outside_n = l > 0.0 ? (q - c) / l : en;
      }
    }
  }
  double planar = out ? outside : inside;
  Vec2 planar_n = out ? outside_n : inside_n;
  if (p.rounding > 0.0) planar = std::max(planar, 0.0) - p.rounding;
  const double lo = p.w0 - wz, hi = wz - p.w1;
  if (planar >= lo && planar >= hi) {
    grad = planar_n.x * p.u + planar_n.y * p.v;
    return planar;
  }
  if (lo >= hi) {
    grad = -w;
    return lo;
  }
  grad = w;
  return hi;
}

}  // namespace

double partDistance(const ConvexPart& part, const Vec3& x, Vec3& gradient) {
  return std::visit([&](const auto& s) { return distance(s, x, gradient); }, part.shape);
}

}  // namespace dextwin::sim
