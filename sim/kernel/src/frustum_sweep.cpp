#include "frustum_sweep.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dextwin::sim {
namespace {

// Roots of A u^2 + 2 B u + C = 0, each passed to `at(u)`.
template <typename At>
void quadraticRoots(double A, double B, double C, const At& at) {
  if (std::abs(A) <= 1e-300) {
    if (B != 0.0) at(-C / (2 * B));
    return;
  }
  const double disc = B * B - A * C;
  if (disc < 0.0) {
    // A graze within rounding still touches.
    if (disc > -1e-12 * (B * B + std::abs(A * C))) at(-B / A);
    return;
  }
  // The stable pair: one root from the sum, the other from the product.
  const double q = -(B + std::copysign(std::sqrt(disc), B));
  if (q != 0.0) {
    at(q / A);
    at(C / q);
  } else {
    at(0.0);
  }
}

}  // namespace

// The best candidate so far for one end of the span, at (t, s). Left uninitialised: it is set
// before it is read, and this runs once per ray.
struct FrustumSweep::Best {
  double t, s;
  Kind kind;
};

FrustumSweep::FrustumSweep(const Frustum& f, const Vec3& d, const Vec3& m) : f_(f), d_(d), m_(m) {
  // Along the move w depends on t - s alone, up to the move's part across the ray (at most 1e-12
  // of its length here, ignored): the set has no isolated extremes.
  const Vec3 dxm = glm::cross(d, m);
  const double mm = glm::dot(m, m);
  if (mm > 0.0 && !(glm::dot(dxm, dxm) > 1e-24 * mm)) {
    along_ = glm::dot(d, m);
    m_ = Vec3(0.0);
  }
  lateral_ = glm::normalize(Vec2(f.z1 - f.z0, -(f.r1 - f.r0)));
  beta_ = (f.r1 - f.r0) / (f.z1 - f.z0);
  // r(t, s) = rho0 + rho_t t + rho_s s.
  rho_t_ = beta_ * d_.z;
  rho_s_ = -beta_ * m_.z;
  a_ = d_.x * d_.x + d_.y * d_.y - rho_t_ * rho_t_;
  b_ = -(d_.x * m_.x + d_.y * m_.y) - rho_t_ * rho_s_;
  c_ = m_.x * m_.x + m_.y * m_.y - rho_s_ * rho_s_;
  // The cap lines y0.z + t d.z - s m.z = zc, as (t, s) = p + u v.
  caps_ = d_.z != 0.0 || m_.z != 0.0;
  cap_s_ = std::abs(d_.z) >= std::abs(m_.z);
  if (cap_s_) {
    cap_vt_ = caps_ ? m_.z / d_.z : 0.0;
    cap_vs_ = 1.0;  // s = u
  } else {
    cap_vt_ = 1.0;  // t = u
    cap_vs_ = d_.z / m_.z;
  }
  cap_a_ = a_ * cap_vt_ * cap_vt_ + 2 * b_ * cap_vt_ * cap_vs_ + c_ * cap_vs_ * cap_vs_;
  tangent_ = std::abs(c_) > 1e-300;
  tangent_a_ = tangent_ ? a_ - b_ * b_ / c_ : 0.0;
  scale_ = std::max({1.0, std::abs(f.z1), std::abs(f.r1), std::abs(f.r0)});
  across_ = d_.z == 0.0;
  static_ = m_ == Vec3(0.0) && f.r0 == f.r1;
}

Vec3 FrustumSweep::normal(Kind kind, const Vec3& w, bool& ok) const {
  ok = true;
  const double rho = std::sqrt(w.x * w.x + w.y * w.y);
  switch (kind) {
    case Kind::Lateral:
      if (rho > 0.0) return Vec3(lateral_.x * w.x / rho, lateral_.x * w.y / rho, lateral_.y);
      break;
    case Kind::Bottom:
      return Vec3(0, 0, -1);
    case Kind::Top:
      return Vec3(0, 0, 1);
    case Kind::BottomRim:
    case Kind::TopRim: {
      // The rim swept along the move: normal to the rim's tangent and to the move, on the side
      // of the part's normals there (the lateral's and the cap's).
      const Vec3 n = glm::cross(Vec3(-w.y, w.x, 0.0), m_);
      const double len = glm::length(n);
      if (rho > 0.0 && len > 1e-12 * rho * glm::length(m_)) {
        const Vec3 side = Vec3(lateral_.x * w.x / rho, lateral_.x * w.y / rho, lateral_.y) +
                          Vec3(0, 0, kind == Kind::BottomRim ? -1.0 : 1.0);
        return glm::dot(n, side) >= 0.0 ? n / len : -n / len;
      }
      break;
    }
    case Kind::Edge:
      break;
  }
  ok = false;
  return Vec3(0.0);
}

inline void FrustumSweep::keepFurther(Best& best, bool& set, int end, Best candidate,
                                      const Vec3& y0, double tie) const {
  const double gain = end == 0 ? best.t - candidate.t : candidate.t - best.t;  // > 0: further
  if (!set || gain > tie) {
    best = candidate;
    set = true;
    return;
  }
  if (gain < -tie) return;
  // A tie: the end lies on two pieces of the surface (a cap swept within its own plane gives
  // many). One normal when theirs agree, else an edge.
  if (candidate.kind != best.kind) {
    bool ok_old = false, ok_new = false;
    const Vec3 n_old = normal(best.kind, y0 + best.t * d_ - best.s * m_, ok_old);
    const Vec3 n_new = normal(candidate.kind, y0 + candidate.t * d_ - candidate.s * m_, ok_new);
    if (!(ok_old && ok_new && glm::dot(n_old, n_new) > 1.0 - 1e-10)) candidate.kind = Kind::Edge;
  }
  if (gain > 0.0) {
    best.t = candidate.t;
    best.s = candidate.s;
  }
  best.kind = candidate.kind;
}

inline void FrustumSweep::putEnds(const Best (&ends)[2], const Vec3& y0, SweepEnd& lo, SweepEnd& hi,
                                  const Need& need) const {
  SweepEnd* out[2] = {&lo, &hi};
  for (int end = 0; end < 2; ++end) out[end]->t = ends[end].t;
  if (along_ != 0.0) (along_ > 0.0 ? hi.t : lo.t) += along_;
  for (int end = 0; end < 2; ++end) {
    bool ok = true;
    const bool needed = out[end]->t > need.lo && out[end]->t < need.hi;
    const Vec3 w = y0 + ends[end].t * d_ - ends[end].s * m_;
    out[end]->n = needed ? normal(ends[end].kind, w, ok) : Vec3(0.0);
    out[end]->edge = !ok;
  }
}

bool FrustumSweep::spanAcross(const Vec3& y0, SweepEnd& lo, SweepEnd& hi, const Need& need) const {
  // The ray lies at height Z; the frustum at pose s holds its points where z0 <= Z - s m.z <= z1
  // (s in [sa, sb]), within the radius rho(s) there: t in s Me - Pe -+ sqrt(Q(s)), with the ray's
  // origin P and the move M seen along the ray (e, unit) and across it, and Q = rho^2 - (the
  // distance across). The sweep's section in (t, s) is convex, so its upper end is concave in s
  // (and its lower convex): each end is at sa, at sb, or where the cone's tangent runs along s
  // (dQ/ds = 0, as in span()'s first group; never where only Q = 0, where the section rises or
  // falls steeply). Every candidate is a point of the section, so the furthest one is each end.
  const Frustum& f = f_;
  const double Z = y0.z;
  const double scale = std::max({scale_, std::abs(y0.x), std::abs(y0.y), std::abs(y0.z)});
  const double inner = 1e-9 * scale;  // strictly inside a constraint, not at an edge
  const double tie = 1e-12 * scale;
  // The poses' range and what bounds it at either end.
  double sa = 0.0, sb = 1.0;
  Kind ka = Kind::Lateral, kb = Kind::Lateral;  // a pose's lateral surface, or a cap's rim
  if (m_.z != 0.0) {
    const double s_bottom = (Z - f.z0) / m_.z, s_top = (Z - f.z1) / m_.z;
    const bool up = m_.z > 0.0;  // then the bottom bounds s from above
    const double lo_cap = up ? s_top : s_bottom, hi_cap = up ? s_bottom : s_top;
    if (lo_cap > sa) {
      sa = lo_cap;
      ka = up ? Kind::TopRim : Kind::BottomRim;
    }
    if (hi_cap < sb) {
      sb = hi_cap;
      kb = up ? Kind::BottomRim : Kind::TopRim;
    }
    if (!(sa <= sb)) return false;
  } else if (!(Z >= f.z0 && Z <= f.z1)) {
    return false;
  }
  const double rho0 = f.r0 + beta_ * (Z - f.z0), rho1 = rho_s_;
  const Vec2 e(d_.x, d_.y), n(-d_.y, d_.x), P(y0.x, y0.y), M(m_.x, m_.y);
  const double Pe = glm::dot(P, e), Pn = glm::dot(P, n), Me = glm::dot(M, e), Mn = glm::dot(M, n);

  Best ends[2];
  bool set[2] = {false, false};
  // The point (t, s) of the section's boundary as a candidate for either end.
  const auto consider = [&](double t, double s, Kind kind) {
    // On a cap's rim at a pose, a corner; on a lateral surface next to a cap, an edge.
    if ((kind == Kind::BottomRim || kind == Kind::TopRim) && !(s > 1e-12 && s < 1 - 1e-12)) {
      kind = Kind::Edge;
    }
    const double z = Z - s * m_.z;
    if (kind == Kind::Lateral && (z < f.z0 + inner || z > f.z1 - inner)) kind = Kind::Edge;
    for (int end = 0; end < 2; ++end) keepFurther(ends[end], set[end], end, {t, s, kind}, y0, tie);
  };
  // The pose-s disk's chord.
  const auto chord = [&](double s, Kind kind) {
    const double across = Pn - s * Mn, rho = rho0 + rho1 * s;
    const double q = (rho - across) * (rho + across);
    if (!(q >= 0.0)) return;
    const double root = std::sqrt(q), mid = s * Me - Pe;
    consider(mid - root, s, kind);
    consider(mid + root, s, kind);
  };
  chord(sa, ka);
  if (sb > sa) chord(sb, kb);
  if (tangent_) {
    // Q(t, s) = a t^2 + 2 b t s + c s^2 + 2 e t + 2 g s + h (span()'s), here with rho_t = 0.
    const double eq = Pe, g = -(y0.x * m_.x + y0.y * m_.y) - rho0 * rho1;
    const double h = y0.x * y0.x + y0.y * y0.y - rho0 * rho0;
    quadraticRoots(tangent_a_, eq - b_ * g / c_, h - g * g / c_, [&](double t) {
      const double s = -(b_ * t + g) / c_;
      if (s > sa && s < sb) consider(t, s, Kind::Lateral);
    });
  }
  if (!set[0] || !set[1] || !(ends[0].t < ends[1].t)) return false;
  putEnds(ends, y0, lo, hi, need);
  return true;
}

bool FrustumSweep::spanStatic(const Vec3& y0, SweepEnd& lo, SweepEnd& hi, const Need& need) const {
  // The caps' slab, then the lateral surface's quadratic |y0.xy + t d.xy|^2 <= r^2; each end is
  // the inner of the two, on an edge where they meet (as in span()'s tests).
  const Frustum& f = f_;
  const double scale = std::max({scale_, std::abs(y0.x), std::abs(y0.y), std::abs(y0.z)});
  const double inner = 1e-9 * scale;
  const double tie = 1e-12 * scale;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double cap[2] = {-kInf, kInf};
  Kind cap_kind[2] = {Kind::Bottom, Kind::Top};
  if (d_.z != 0.0) {
    cap[0] = (f.z0 - y0.z) / d_.z;
    cap[1] = (f.z1 - y0.z) / d_.z;
    if (d_.z < 0.0) {
      std::swap(cap[0], cap[1]);
      std::swap(cap_kind[0], cap_kind[1]);
    }
  } else if (!(y0.z >= f.z0 && y0.z <= f.z1)) {
    return false;
  }
  const double R = f.r0;
  const double A = d_.x * d_.x + d_.y * d_.y, B = y0.x * d_.x + y0.y * d_.y;
  const double C = y0.x * y0.x + y0.y * y0.y - R * R;
  double side[2] = {-kInf, kInf};
  if (A > 0.0) {
    if (!orderedRoots(A, B, C, side[0], side[1])) return false;
  } else if (C > 0.0) {
    return false;  // along the axis, outside the cylinder
  }
  Best ends[2];
  for (int end = 0; end < 2; ++end) {
    const double x = end == 0 ? 1.0 : -1.0;  // inward
    const bool on_cap = (cap[end] - side[end]) * x > tie;
    const bool corner = !on_cap && (side[end] - cap[end]) * x <= tie;
    const double t = on_cap ? cap[end] : side[end];
    Kind kind = on_cap ? cap_kind[end] : Kind::Lateral;
    const Vec3 w = y0 + t * d_;
    if (corner) kind = Kind::Edge;
    if (kind == Kind::Lateral && (w.z < f.z0 + inner || w.z > f.z1 - inner)) kind = Kind::Edge;
    if ((kind == Kind::Bottom || kind == Kind::Top) &&
        !(w.x * w.x + w.y * w.y - R * R < -inner * std::max(1.0, R))) {
      kind = Kind::Edge;
    }
    ends[end] = {t, 0.0, kind};
  }
  if (!std::isfinite(ends[0].t) || !std::isfinite(ends[1].t) || !(ends[0].t < ends[1].t)) {
    return false;
  }
  putEnds(ends, y0, lo, hi, need);
  return true;
}

bool FrustumSweep::span(const Vec3& y0, SweepEnd& lo, SweepEnd& hi, SpanHint* hint,
                        const Need& need) const {
  if (across_) return spanAcross(y0, lo, hi, need);
  if (static_) return spanStatic(y0, lo, hi, need);
  const Frustum& f = f_;
  const double rho0 = f.r0 + beta_ * (y0.z - f.z0);
  // Q = a t^2 + 2 b t s + c s^2 + 2 e t + 2 g s + h.
  const double e = y0.x * d_.x + y0.y * d_.y - rho0 * rho_t_;
  const double g = -(y0.x * m_.x + y0.y * m_.y) - rho0 * rho_s_;
  const double h = y0.x * y0.x + y0.y * y0.y - rho0 * rho0;
  const auto Q = [&](double t, double s) {
    return (a_ * t + 2 * b_ * s + 2 * e) * t + (c_ * s + 2 * g) * s + h;
  };
  const double scale = std::max({scale_, std::abs(y0.x), std::abs(y0.y), std::abs(y0.z)});
  const double tol = 1e-10 * scale;
  const double inner = 1e-9 * scale;  // strictly inside a constraint, not at an edge
  const double tie = 1e-12 * scale;
  const auto zAt = [&](double t, double s) { return y0.z + t * d_.z - s * m_.z; };
  const auto rAt = [&](double t, double s) { return rho0 + rho_t_ * t + rho_s_ * s; };
  // Whether (t, s) lies in F, to rounding; z, r and Q there when it does.
  const auto feasible = [&](double t, double s, double& z, double& r, double& q) {
    if (!std::isfinite(t) || s < -1e-12 || s > 1 + 1e-12) return false;
    z = zAt(t, s);
    if (z < f.z0 - tol || z > f.z1 + tol) return false;
    r = rAt(t, s);
    if (r < -tol) return false;
    q = Q(t, s);
    return q <= tol * std::max(1.0, r) * 2.0;
  };

  // The constraints' outward gradients in (t, s), for the optimality test: s >= 0, s <= 1,
  // w.z >= z0, w.z <= z1, and Q <= 0 (its gradient depends on the point).
  enum Constraint { kS0, kS1, kZ0, kZ1, kCone };
  const Vec2 fixed_gradient[4] = {Vec2(0, -1), Vec2(0, 1), Vec2(-d_.z, m_.z), Vec2(d_.z, -m_.z)};
  // An end (0: the lower, -t; 1: the upper, +t) is reached at a feasible point when the direction
  // it extends lies in the cone of the active constraints' gradients (KKT, which on a convex set
  // makes the point the extreme).
  const auto extreme = [&](int end, const Vec2& g1, const Vec2* g2) {
    const double x = end == 1 ? 1.0 : -1.0;
    if (g2 == nullptr) return x * g1.x > 0.0;  // a tangent point: g1 runs along t
    // The multipliers x g2.y / det and -x g1.y / det must not be negative.
    const double det = g1.x * g2->y - g1.y * g2->x;
    if (det == 0.0) return false;
    return x * g2->y * det >= 0.0 && -x * g1.y * det >= 0.0;
  };

  Best ends[2];       // the lower end and the upper one
  bool set[2] = {};   // ends[i] holds a feasible candidate
  bool done[2] = {};  // reached at a point shown to be the extreme
  // The best feasible candidate so far, where no candidate has been shown to be the extreme.
  const auto update = [&](int end, double t, double s, Kind kind) {
    keepFurther(ends[end], set[end], end, {t, s, kind}, y0, tie);
  };
  int group = 0;  // the candidate group being tried
  int found[2] = {-1, -1};
  // A candidate at (t, s) on the constraints c1 and c2 (kCone twice: a tangent point).
  const auto consider = [&](double t, double s, Kind kind, Constraint c1, Constraint c2) {
    double z, r, q;
    if (!feasible(t, s, z, r, q)) return;
    if (kind == Kind::Lateral && (z < f.z0 + inner || z > f.z1 - inner || s < 0.0 || s > 1.0)) {
      kind = Kind::Edge;
    }
    if ((kind == Kind::Bottom || kind == Kind::Top) && !(q < -inner * std::max(1.0, r))) {
      kind = Kind::Edge;
    }
    if ((kind == Kind::BottomRim || kind == Kind::TopRim) && !(s > 1e-12 && s < 1 - 1e-12)) {
      kind = Kind::Edge;  // the rim at a pose: a corner
    }
    const Vec2 cone(a_ * t + b_ * s + e, b_ * t + c_ * s + g);  // half Q's gradient
    const Vec2 g1 = c1 == kCone ? cone : fixed_gradient[c1];
    const Vec2 g2 = c2 == kCone ? cone : fixed_gradient[c2];
    for (int end = 0; end < 2; ++end) {
      if (done[end]) continue;
      if (kind != Kind::Edge && extreme(end, g1, c1 == c2 ? nullptr : &g2)) {
        ends[end] = {t, s, kind};
        set[end] = done[end] = true;
        found[end] = group;
      } else {
        update(end, t, s, kind);
      }
    }
  };
  // The candidates come in groups, each one or two quadratics' roots.
  const auto tryGroup = [&](int which) {
    group = which;
    switch (which) {
      case 0:
        // The conic's tangent along s: dQ/ds = 0, b t + c s + g = 0, so s = -(b t + g) / c and
        // Q = (a - b^2/c) t^2 + 2 (e - b g / c) t + (h - g^2 / c).
        if (tangent_) {
          quadraticRoots(tangent_a_, e - b_ * g / c_, h - g * g / c_, [&](double t) {
            consider(t, -(b_ * t + g) / c_, Kind::Lateral, kCone, kCone);
          });
        }
        break;
      case 1:
      case 2: {
        // A move's end line, s = 0 or 1 (t = u): on the conic, that pose's lateral surface.
        const double ps = which == 1 ? 0.0 : 1.0;
        quadraticRoots(a_, b_ * ps + e, Q(0.0, ps), [&](double t) {
          consider(t, ps, Kind::Lateral, which == 1 ? kS0 : kS1, kCone);
        });
        break;
      }
      case 3:
      case 4:
      case 5:
      case 6: {
        if (!caps_) break;
        const bool bottom = which == 3 || which == 5;
        const double zc = bottom ? f.z0 : f.z1;
        const Constraint cap = bottom ? kZ0 : kZ1;
        double pt = 0.0, ps = 0.0;
        if (cap_s_) {
          pt = (zc - y0.z) / d_.z;
        } else {
          ps = (y0.z - zc) / m_.z;
        }
        if (which <= 4) {
          // The cap line on the conic: the cap's rim swept along the move.
          const double B = a_ * pt * cap_vt_ + b_ * (pt * cap_vs_ + ps * cap_vt_) +
                           c_ * ps * cap_vs_ + e * cap_vt_ + g * cap_vs_;
          quadraticRoots(cap_a_, B, Q(pt, ps), [&](double u) {
            consider(pt + u * cap_vt_, ps + u * cap_vs_, bottom ? Kind::BottomRim : Kind::TopRim,
                     cap, kCone);
          });
        } else if (cap_vs_ != 0.0) {
          // The cap line at a move's end: that pose's cap, inside its disk.
          for (const double s : {0.0, 1.0}) {
            consider(pt + (s - ps) / cap_vs_ * cap_vt_, s, bottom ? Kind::Bottom : Kind::Top,
                     s == 0.0 ? kS0 : kS1, cap);
          }
        }
        break;
      }
    }
  };
  // The groups where the previous ray's ends were found first, then the rest, until both ends
  // are shown to be extremes (or every candidate was seen).
  constexpr int kGroups = 7;
  tryPieces(
      kGroups, hint, tryGroup, [&] { return done[0] && done[1]; }, found);
  if (!set[0] || !set[1] || !(ends[0].t < ends[1].t)) return false;
  putEnds(ends, y0, lo, hi, need);
  return true;
}

}  // namespace dextwin::sim
