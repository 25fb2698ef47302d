#include "dextwin/sim/part_sweep.h"

#include "dextwin/sim/revolved_profile.h"

#include <cmath>

namespace dextwin::sim {
namespace {

// Move components below this length (mm) count as zero for choosing a closed form; the error
// this admits is at most the same length.
constexpr double kExactMoveMm = 1e-9;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool rayCircle(const Vec2& f, const Vec2& d, const Vec2& c, double rho, double& t0, double& t1) {
  const Vec2 rel = f - c;
  const double b = glm::dot(rel, d);
  const double disc = b * b - (glm::dot(rel, rel) - rho * rho);
  if (disc < 0.0) return false;
  const double s = std::sqrt(disc);
  t0 = -b - s;
  t1 = -b + s;
  return true;
}

// Liang–Barsky: narrows [lo, hi] to where p0 + t dp stays within [a, b].
bool clipSlab(double p0, double dp, double a, double b, double& lo, double& hi) {
  if (dp == 0.0) return p0 >= a && p0 <= b;
  double s0 = (a - p0) / dp, s1 = (b - p0) / dp;
  if (s0 > s1) std::swap(s0, s1);
  lo = std::max(lo, s0);
  hi = std::min(hi, s1);
  return lo <= hi;
}

// The ray f + t d (d unit) against the points within rho of segment [a, b] (a 2-D stadium).
bool rayStadium(const Vec2& f, const Vec2& d, const Vec2& a, const Vec2& b, double rho, double& t0,
                double& t1) {
  t0 = kInf;
  t1 = -kInf;
  double s0, s1;
  if (rayCircle(f, d, a, rho, s0, s1)) {
    t0 = s0;
    t1 = s1;
  }
  const Vec2 ab = b - a;
  const double len = glm::length(ab);
  if (len > 0.0) {
    if (rayCircle(f, d, b, rho, s0, s1)) {
      t0 = std::min(t0, s0);
      t1 = std::max(t1, s1);
    }
    const Vec2 s = ab / len;
    const Vec2 n(-s.y, s.x);
    const Vec2 rel = f - a;
    double lo = -kInf, hi = kInf;
    if (clipSlab(glm::dot(rel, s), glm::dot(d, s), 0.0, len, lo, hi) &&
        clipSlab(glm::dot(rel, n), glm::dot(d, n), -rho, rho, lo, hi)) {
      t0 = std::min(t0, lo);
      t1 = std::max(t1, hi);
    }
  }
  return t0 < t1;
}

Vec2 closestOnSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  if (!(len2 > 0.0)) return a;
  return a + std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) * ab;
}

Vec2 unitOr(const Vec2& v, const Vec2& fallback) {
  const double l = glm::length(v);
  return l > 0.0 ? v / l : fallback;
}

template <typename F>
decltype(auto) visitRevolved(const ConvexPart& part, F&& f) {
  if (const auto* fr = std::get_if<Frustum>(&part.shape)) return f(*fr);
  return f(std::get<TorusDisk>(part.shape));
}

}  // namespace

PartSweep::PartSweep(const ConvexPart& part, const Mat3& rotation, const Vec3& from, const Vec3& to,
                     int ray_axis)
    : part_(&part),
      ray_axis_(ray_axis),
      from_(from),
      to_(to),
      general_(part, rotation, from, to - from) {
  bounds_ = partBounds(part, rotation, from);
  bounds_.extend(partBounds(part, rotation, to));
  const Vec3 axis = rotation[2];
  const Vec3 m = to - from;
  const auto* prism = std::get_if<Prism>(&part.shape);

  int k = -1;
  for (int c = 0; c < 3; ++c) {
    if (std::abs(std::abs(axis[c]) - 1.0) < 1e-12) k = c;
  }
  if (prism == nullptr && k >= 0) {
    k_ = k;
    i_ = axisU(k);
    j_ = axisV(k);
    sigma_ = axis[k] > 0 ? 1.0 : -1.0;
    a2_ = Vec2(from[i_], from[j_]);
    b2_ = Vec2(to[i_], to[j_]);
    if (std::abs(m[k]) <= kExactMoveMm) {
      method_ = ray_axis == k ? Method::kAxialPlanar : Method::kRadialPlanar;
      return;
    }
    if (std::hypot(m[i_], m[j_]) <= kExactMoveMm) {
      mu_ = sigma_ * m[k];
      b2_ = a2_;
      method_ = ray_axis == k ? Method::kAxialPlunge : Method::kRadialPlunge;
      return;
    }
  }
  if (prism != nullptr && prism->rounding <= 0.0) {
    method_ = Method::kPolytope;
    const Vec3 w = rotation * prism->w();
    std::vector<Vec3> vertices;
    for (const Vec2& q : prism->polygon) {
      for (double wz : {prism->w0, prism->w1}) {
        vertices.push_back(from + rotation * (q.x * prism->u + q.y * prism->v) + wz * w);
      }
    }
    std::vector<Vec3> candidates{w, -w, glm::cross(w, m), -glm::cross(w, m)};
    const std::size_t n = prism->polygon.size();
    for (std::size_t e = 0; e < n; ++e) {
      const Vec2 d2 = prism->polygon[(e + 1) % n] - prism->polygon[e];
      const Vec3 edge = rotation * (d2.x * prism->u + d2.y * prism->v);
      candidates.push_back(rotation * (d2.y * prism->u - d2.x * prism->v));
      candidates.push_back(glm::cross(edge, m));
      candidates.push_back(-glm::cross(edge, m));
    }
    for (const Vec3& c : candidates) {
      const double l = glm::length(c);
      if (!(l > 1e-12)) continue;
      const Vec3 nu = c / l;
      double h = -kInf;
      for (const Vec3& x : vertices) h = std::max(h, glm::dot(nu, x));
      planes_.push_back({nu, h + std::max(0.0, glm::dot(nu, m))});
    }
    return;
  }
  method_ = Method::kGeneral;
}

bool PartSweep::intersect(const Vec3& point, SweepHit& hit) const {
  switch (method_) {
    case Method::kAxialPlanar:
    case Method::kAxialPlunge:
      return intersectAxial(point, hit);
    case Method::kRadialPlanar:
    case Method::kRadialPlunge:
      return intersectRadial(point, hit);
    case Method::kPolytope:
      return intersectPolytope(point, hit);
    case Method::kGeneral:
      return intersectGeneral(point, hit);
  }
  return false;
}

bool PartSweep::intersectAxial(const Vec3& point, SweepHit& hit) const {
  const Vec2 f(point[i_], point[j_]);
  const Vec2 c = method_ == Method::kAxialPlanar ? closestOnSegment(f, a2_, b2_) : a2_;
  const Vec2 d = f - c;
  const double delta = glm::length(d);
  const Vec2 u = delta > 0.0 ? d / delta : Vec2(1, 0);
  AxialSpan span;
  if (!visitRevolved(*part_, [&](const auto& s) { return axialSpan(s, delta, span); })) {
    return false;
  }
  double lo = span.lo, hi = span.hi;
  if (method_ == Method::kAxialPlunge) {
    lo += std::min(0.0, mu_);
    hi += std::max(0.0, mu_);
  }
  const auto normal3 = [&](const Vec2& pn) {
    Vec3 n(0.0);
    n[i_] = pn.x * u.x;
    n[j_] = pn.x * u.y;
    n[k_] = sigma_ * pn.y;
    return n;
  };
  const double base = from_[k_];
  if (sigma_ > 0) {
    hit = {base + lo, base + hi, normal3(span.n_lo), normal3(span.n_hi)};
  } else {
    hit = {base - hi, base - lo, normal3(span.n_hi), normal3(span.n_lo)};
  }
  return hit.t0 < hit.t1;
}

bool PartSweep::intersectRadial(const Vec3& point, SweepHit& hit) const {
  const double zeta = sigma_ * (point[k_] - from_[k_]);
  double rho;
  Vec2 pn;
  if (method_ == Method::kRadialPlanar) {
    if (!visitRevolved(*part_, [&](const auto& s) { return radiusAt(s, zeta, rho, pn); })) {
      return false;
    }
  } else {
    const double za = zeta - std::max(0.0, mu_), zb = zeta - std::min(0.0, mu_);
    double zs;
    if (!visitRevolved(*part_, [&](const auto& s) { return maxRadius(s, za, zb, rho, zs); })) {
      return false;
    }
    if (zs > za && zs < zb) {
      pn = Vec2(1, 0);
    } else {
      double r2;
      visitRevolved(*part_, [&](const auto& s) { return radiusAt(s, zs, r2, pn); });
    }
  }
  const bool along_i = ray_axis_ == i_;
  const Vec2 d = along_i ? Vec2(1, 0) : Vec2(0, 1);
  const Vec2 f = along_i ? Vec2(0, point[j_]) : Vec2(point[i_], 0);
  double t0, t1;
  if (!rayStadium(f, d, a2_, b2_, rho, t0, t1)) return false;
  const auto normalAt = [&](double t, const Vec2& fallback) {
    const Vec2 p = f + t * d;
    const Vec2 u = unitOr(p - closestOnSegment(p, a2_, b2_), fallback);
    Vec3 n(0.0);
    n[i_] = pn.x * u.x;
    n[j_] = pn.x * u.y;
    n[k_] = sigma_ * pn.y;
    return n;
  };
  hit = {t0, t1, normalAt(t0, -d), normalAt(t1, d)};
  return true;
}

bool PartSweep::intersectPolytope(const Vec3& point, SweepHit& hit) const {
  Vec3 o = point;
  o[ray_axis_] = 0.0;
  double t0 = -kInf, t1 = kInf;
  Vec3 n0(0.0), n1(0.0);
  for (const HalfSpace& hs : planes_) {
    const double num = hs.h - glm::dot(hs.n, o);
    const double den = hs.n[ray_axis_];
    if (std::abs(den) < 1e-15) {
      if (num < 0.0) return false;
      continue;
    }
    const double t = num / den;
    if (den < 0.0) {
      if (t > t0) {
        t0 = t;
        n0 = hs.n;
      }
    } else if (t < t1) {
      t1 = t;
      n1 = hs.n;
    }
  }
  if (!(t0 < t1)) return false;
  hit = {t0, t1, n0, n1};
  return true;
}

bool PartSweep::intersectGeneral(const Vec3& point, SweepHit& hit) const {
  const int g = ray_axis_;
  return general_.intersect(point, g, bounds_.lo[g] - 1.0, bounds_.hi[g] + 1.0, hit);
}

}  // namespace dextwin::sim
