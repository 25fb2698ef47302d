// An independent reference for ray/swept-volume intersection, slow and simple: each convex part
// is a convex function phi (<= 0 inside, = 0 on the surface); the swept volume is where
// min over s in [0, 1] of phi(x - s m) <= 0, convex in x; along a ray that function is convex in
// t, so golden-section search finds its minimum and bisection its two roots.
#pragma once

#include "dextwin/sim/core/math.h"
#include "dextwin/sim/kernel/convex_part.h"

#include <cmath>
#include <optional>

namespace dextwin::sim::testing {

inline double distToConvexPolygon(const std::vector<Vec2>& poly, const Vec2& p) {
  // Signed: the largest edge-plane distance inside (negative), Euclidean distance outside.
  double inside = -std::numeric_limits<double>::infinity();
  double outside = std::numeric_limits<double>::infinity();
  bool out = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % n];
    const Vec2 e = b - a;
    const Vec2 nrm = glm::normalize(Vec2(e.y, -e.x));
    const double d = glm::dot(p - a, nrm);
    inside = std::max(inside, d);
    if (d > 0) out = true;
    const double t = std::clamp(glm::dot(p - a, e) / glm::dot(e, e), 0.0, 1.0);
    outside = std::min(outside, glm::length(p - (a + t * e)));
  }
  return out ? outside : inside;
}

// phi of a part in its tool frame; of a torus disk's lower half (below its disk's plane) where
// lower_half.
inline double partPhi(const ConvexPart& part, const Vec3& x, bool lower_half = false) {
  if (const auto* f = std::get_if<Frustum>(&part.shape)) {
    const double r = f->r0 + (f->r1 - f->r0) * (x.z - f->z0) / (f->z1 - f->z0);
    return std::max({std::hypot(x.x, x.y) - r, f->z0 - x.z, x.z - f->z1});
  }
  if (const auto* t = std::get_if<TorusDisk>(&part.shape)) {
    const double radial = std::max(0.0, std::hypot(x.x, x.y) - t->a);
    const double phi = std::hypot(radial, x.z - t->zc) - t->r;
    return lower_half ? std::max(phi, x.z - t->zc) : phi;
  }
  const auto& p = std::get<Prism>(part.shape);
  const Vec2 q(glm::dot(x, p.u), glm::dot(x, p.v));
  const double w = glm::dot(x, p.w());
  double d = distToConvexPolygon(p.polygon, q);
  if (p.rounding > 0) d = std::max(d, 0.0) - p.rounding;
  return std::max({d, p.w0 - w, w - p.w1});
}

template <typename F>
double goldenMin(F&& f, double lo, double hi, int iterations, double* arg = nullptr) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo, b = hi;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int i = 0; i < iterations; ++i) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = f(d);
    }
  }
  const double x = 0.5 * (a + b);
  const double fx = f(x);
  const double fa = f(lo), fb = f(hi);
  double best = fx, at = x;
  if (fa < best) best = fa, at = lo;
  if (fb < best) best = fb, at = hi;
  if (arg) *arg = at;
  return best;
}

struct ReferenceSweep {
  const ConvexPart* part;
  Mat3 rotation;
  Vec3 from, move;
  bool lower_half = false;  // a torus disk's lower half only

  double phi(const Vec3& x) const {
    const Mat3 rt = glm::transpose(rotation);
    return goldenMin(
        [&](double s) { return partPhi(*part, rt * (x - from - s * move), lower_half); }, 0.0, 1.0,
        90);
  }

  // [t0, t1] of the ray point + t e_k inside the sweep, t in [lo, hi].
  std::optional<std::pair<double, double>> ray(const Vec3& point, int k, double lo,
                                               double hi) const {
    const auto g = [&](double t) {
      Vec3 p = point;
      p[k] = t;
      return phi(p);
    };
    double tmin;
    // A coarse scan first: the function is convex, but flat stretches slow golden search.
    double best = std::numeric_limits<double>::infinity(), at = lo;
    for (int i = 0; i <= 120; ++i) {
      const double t = lo + (hi - lo) * i / 120.0;
      const double v = g(t);
      if (v < best) best = v, at = t;
    }
    const double step = (hi - lo) / 120.0;
    const double m = goldenMin(g, std::max(lo, at - step), std::min(hi, at + step), 90, &tmin);
    if (m > 0) return std::nullopt;
    const auto root = [&](double a, double b) {  // g(a) > 0 >= g(b) or the reverse
      const bool a_out = g(a) > 0;
      for (int i = 0; i < 200 && b - a > 1e-13; ++i) {
        const double c = 0.5 * (a + b);
        if ((g(c) > 0) == a_out)
          a = c;
        else
          b = c;
      }
      return 0.5 * (a + b);
    };
    return std::make_pair(root(lo, tmin), root(tmin, hi));
  }
};

}  // namespace dextwin::sim::testing
