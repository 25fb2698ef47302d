#include "part_sweep.h"

#include "revolved_profile.h"

#include <cmath>

namespace dextwin::sim {
namespace {

// Move components below this length (mm) count as zero for choosing a closed form; the error
// this admits is at most the same length.
constexpr double kExactMoveMm = 1e-9;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Liang–Barsky: narrows [lo, hi] to where p0 + t dp stays within [a, b].
bool clipSlab(double p0, double dp, double a, double b, double& lo, double& hi) {
  if (dp == 0.0) return p0 >= a && p0 <= b;
  double s0 = (a - p0) / dp, s1 = (b - p0) / dp;
  if (s0 > s1) std::swap(s0, s1);
  lo = std::max(lo, s0);
  hi = std::min(hi, s1);
  return lo <= hi;
}

// Which piece of a stadium bounds a line's span there: the circle at a, at b, or a side of the
// band.
enum class Piece { CircleA, CircleB, SideMinus, SidePlus };

// The line y = w (running along x) against the points within rho of segment [a, b] (a 2-D
// stadium); s, n and len are the segment's unit direction, unit normal and length. Reports which
// piece bounds the span at each end, so that normals need no search.
bool lineStadium(double w, const Vec2& a, const Vec2& b, const Vec2& s, const Vec2& n, double len,
                 double rho, double& x0, double& x1, Piece& p0, Piece& p1) {
  x0 = kInf;
  x1 = -kInf;
  const double rho2 = rho * rho;
  const double da = w - a.y;
  if (da * da <= rho2) {
    const double h = std::sqrt(rho2 - da * da);
    x0 = a.x - h;
    x1 = a.x + h;
    p0 = p1 = Piece::CircleA;
  }
  if (len > 0.0) {
    const double db = w - b.y;
    if (db * db <= rho2) {
      const double h = std::sqrt(rho2 - db * db);
      if (b.x - h < x0) {
        x0 = b.x - h;
        p0 = Piece::CircleB;
      }
      if (b.x + h > x1) {
        x1 = b.x + h;
        p1 = Piece::CircleB;
      }
    }
    // The band: 0 <= (p - a).s <= len and |(p - a).n| <= rho, with p = (x, w). Where the band
    // bounds the union, it is by a side (its ends lie inside the circles).
    double lo = -kInf, hi = kInf;
    if (clipSlab(-a.x * s.x + da * s.y, s.x, 0.0, len, lo, hi) &&
        clipSlab(-a.x * n.x + da * n.y, n.x, -rho, rho, lo, hi)) {
      if (lo < x0) {
        x0 = lo;
        p0 = n.x > 0.0 ? Piece::SideMinus : Piece::SidePlus;
      }
      if (hi > x1) {
        x1 = hi;
        p1 = n.x > 0.0 ? Piece::SidePlus : Piece::SideMinus;
      }
    }
  }
  return x0 < x1;
}

// The outward unit normal (2-D) of the stadium at (x, w), known to lie on `piece`.
Vec2 stadiumNormal(Piece piece, double x, double w, const Vec2& a, const Vec2& b, const Vec2& n,
                   double inv_rho) {
  switch (piece) {
    case Piece::CircleA:
      return Vec2(x - a.x, w - a.y) * inv_rho;
    case Piece::CircleB:
      return Vec2(x - b.x, w - b.y) * inv_rho;
    case Piece::SideMinus:
      return -n;
    case Piece::SidePlus:
      return n;
  }
  return n;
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
      general_(part, rotation, from, to - from, ray_axis) {
  bounds_ = partBounds(part, rotation, from);
  bounds_.extend(partBounds(part, rotation, to));
  const Vec3 axis = rotation[2];
  const Vec3 m = to - from;
  const auto* prism = std::get_if<Prism>(&part.shape);
  move_ = m;
  if (const auto* f = std::get_if<Frustum>(&part.shape)) {
    core0_ = from + rotation * Vec3(0, 0, f->z0);
    core1_ = from + rotation * Vec3(0, 0, f->z1);
    core_rho_ = std::max(f->r0, f->r1);
    if (axis[ray_axis] == 0.0) {
      const double along = glm::dot(m, axis);
      axis_ = axis;
      slab_lo_ = f->z0 + std::min(0.0, along);
      slab_hi_ = f->z1 + std::max(0.0, along);
    }
  } else if (const auto* t = std::get_if<TorusDisk>(&part.shape)) {
    core0_ = core1_ = from + rotation * Vec3(0, 0, t->zc);
    core_rho_ = t->a + t->r;
    if (axis[ray_axis] == 0.0) {
      // The part at pose s lies within r of the height zc + s (m . axis).
      const double along = glm::dot(m, axis);
      axis_ = axis;
      slab_lo_ = t->zc - t->r + std::min(0.0, along);
      // Where the closed form gives only what a covered corner's lower half adds to the union
      // (torus_sweep.h), above every pose's equator a ray meets only upper halves, inside the
      // covering part's sweep.
      slab_hi_ = t->zc + (general_.lowerHalfOnly() ? 0.0 : t->r) + std::max(0.0, along);
    }
  }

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
      method_ = ray_axis == k ? Method::AxialPlanar : Method::RadialPlanar;
    } else if (std::hypot(m[i_], m[j_]) <= kExactMoveMm) {
      mu_ = sigma_ * m[k];
      b2_ = a2_;
      method_ = ray_axis == k ? Method::AxialPlunge : Method::RadialPlunge;
    } else if (const auto* f = std::get_if<Frustum>(&part.shape); f != nullptr && f->r0 == f->r1) {
      mu_ = sigma_ * m[k];
      method_ = ray_axis == k ? Method::AxialRamp : Method::RadialRamp;
    }
  }
  if (method_ == Method::General) {
    if (const auto* t = std::get_if<TorusDisk>(&part.shape); t != nullptr && t->a == 0.0) {
      c0_ = from + rotation * Vec3(0, 0, t->zc);
      c1_ = to + rotation * Vec3(0, 0, t->zc);
      radius_ = t->r;
      method_ = Method::Capsule;
      return;
    }
  }
  if (method_ != Method::General) {
    d2_ = b2_ - a2_;
    len2_ = glm::dot(d2_, d2_);
    if (const auto* f = std::get_if<Frustum>(&part.shape)) {
      rho_max_ = std::max(f->r0, f->r1);
      zeta_lo_ = f->z0;
      zeta_hi_ = f->z1;
      flat_r2_ = std::min(f->r0, f->r1);
      cylinder_ = f->r0 == f->r1;
    } else {
      const auto& t = std::get<TorusDisk>(part.shape);
      rho_max_ = t.a + t.r;
      zeta_lo_ = t.zc - t.r;
      zeta_hi_ = t.zc + t.r;
      flat_r2_ = t.a;
    }
    flat_r2_ = flat_r2_ > 0.0 ? flat_r2_ * flat_r2_ : -1.0;
    if (method_ == Method::AxialRamp || method_ == Method::RadialRamp) flat_r2_ = -1.0;
    if (ray_axis == k_) {
      if (method_ == Method::AxialRamp) return;
      if (!axialSpanHit(0.0, Vec2(1, 0), flat_hit_)) flat_r2_ = -1.0;
    } else {
      // x' along the ray; y' the other coordinate of the (i, j) plane.
      swap_ = ray_axis == j_;
      ra_ = swap_ ? Vec2(a2_.y, a2_.x) : a2_;
      rb_ = swap_ ? Vec2(b2_.y, b2_.x) : b2_;
      rlen_ = glm::length(rb_ - ra_);
      if (rlen_ > 0.0) {
        rs_ = (rb_ - ra_) / rlen_;
        rn_ = Vec2(-rs_.y, rs_.x);
      }
    }
    return;
  }
  if (prism != nullptr && prism->rounding <= 0.0) {
    method_ = Method::Polytope;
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
  }
}

bool PartSweep::axialSpanHit(double delta, const Vec2& u, SweepHit& hit) const {
  AxialSpan span;
  if (!visitRevolved(*part_, [&](const auto& s) { return axialSpan(s, delta, span); })) {
    return false;
  }
  double lo = span.lo, hi = span.hi;
  if (method_ == Method::AxialPlunge) {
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

Vec2 PartSweep::axialOffset(const Vec2& f) const {
  Vec2 c = a2_;
  if (len2_ > 0.0) c += std::clamp(glm::dot(f - a2_, d2_) / len2_, 0.0, 1.0) * d2_;
  return f - c;
}

double PartSweep::axialDelta2(const Vec2& f) const {
  const Vec2 d = axialOffset(f);
  return glm::dot(d, d);
}

bool PartSweep::axialAt(const Vec2& f, SweepHit& hit) const {
  const Vec2 d = axialOffset(f);
  const double delta2 = glm::dot(d, d);
  if (delta2 <= flat_r2_) {
    hit = flat_hit_;
    return true;
  }
  const double delta = std::sqrt(delta2);
  return axialSpanHit(delta, delta > 0.0 ? d / delta : Vec2(1, 0), hit);
}

bool PartSweep::radialProfile(double zeta, double& rho, Vec2& pn) const {
  if (method_ == Method::RadialPlanar) {
    return visitRevolved(*part_, [&](const auto& s) { return radiusAt(s, zeta, rho, pn); });
  }
  const double za = zeta - std::max(0.0, mu_), zb = zeta - std::min(0.0, mu_);
  double zs;
  if (!visitRevolved(*part_, [&](const auto& s) { return maxRadius(s, za, zb, rho, zs); })) {
    return false;
  }
  if (zs > za && zs < zb) {
    pn = Vec2(1, 0);  // the widest section passes this height during the plunge: a vertical wall
  } else {
    double r2;
    visitRevolved(*part_, [&](const auto& s) { return radiusAt(s, zs, r2, pn); });
  }
  return true;
}

bool PartSweep::radialAt(double w, double rho, const Vec2& pn, SweepHit& hit) const {
  double x0, x1;
  Piece p0 = Piece::CircleA, p1 = Piece::CircleA;
  if (!lineStadium(w, ra_, rb_, rs_, rn_, rlen_, rho, x0, x1, p0, p1)) return false;
  const double inv_rho = 1.0 / rho;
  const auto normal3 = [&](Piece piece, double x) {
    Vec2 u = stadiumNormal(piece, x, w, ra_, rb_, rn_, inv_rho);
    if (swap_) u = Vec2(u.y, u.x);
    Vec3 n(0.0);
    n[i_] = pn.x * u.x;
    n[j_] = pn.x * u.y;
    n[k_] = sigma_ * pn.y;
    return n;
  };
  hit = {x0, x1, normal3(p0, x0), normal3(p1, x1)};
  return true;
}

bool PartSweep::polytopeAt(const Vec3& point, SweepHit& hit) const {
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

Vec3 PartSweep::rimNormal(const Vec2& u) const {
  // The rim's tangent (in the cap's plane) crossed with the move, turned to face outward.
  const Vec3 tangent(-u.y, u.x, 0.0);
  Vec3 n = glm::cross(tangent, Vec3(d2_.x, d2_.y, mu_));
  if (n.x * u.x + n.y * u.y < 0.0) n = -n;
  n = glm::normalize(n);
  Vec3 out(0.0);
  out[i_] = n.x;
  out[j_] = n.y;
  out[k_] = sigma_ * n.z;
  return out;
}

bool PartSweep::axialRampAt(const Vec2& f, SweepHit& hit) const {
  // The tool covers the ray's foot while |f - a - s d| <= R: s in [sa, sb].
  const auto& cyl = std::get<Frustum>(part_->shape);
  const double r = cyl.r0;
  const Vec2 w = f - a2_;
  const double b = glm::dot(w, d2_);
  const double disc = b * b - len2_ * (glm::dot(w, w) - r * r);
  if (disc < 0.0) return false;
  const double root = std::sqrt(disc);
  const double sa = (b - root) / len2_, sb = (b + root) / len2_;
  const double s0 = std::max(0.0, sa), s1 = std::min(1.0, sb);
  if (!(s0 <= s1)) return false;
  // Heights along the tool axis from the start's frame: the bottom cap at s mu + z0 reaches
  // lowest at one end of [s0, s1], the top cap highest at the other.
  const double s_low = mu_ > 0 ? s0 : s1, s_high = mu_ > 0 ? s1 : s0;
  const double lo = cyl.z0 + s_low * mu_, hi = cyl.z1 + s_high * mu_;
  // An end where the foot leaves the tool's disk lies on the swept rim; else on the flat cap.
  const auto normalAt = [&](double s, bool rim, double axial) {
    if (rim) return rimNormal((f - (a2_ + s * d2_)) / r);
    Vec3 n(0.0);
    n[k_] = sigma_ * axial;
    return n;
  };
  const bool low_rim = mu_ > 0 ? sa > 0.0 : sb < 1.0;
  const bool high_rim = mu_ > 0 ? sb < 1.0 : sa > 0.0;
  const Vec3 n_lo = normalAt(s_low, low_rim, -1.0), n_hi = normalAt(s_high, high_rim, 1.0);
  const double base = from_[k_];
  if (sigma_ > 0) {
    hit = {base + lo, base + hi, n_lo, n_hi};
  } else {
    hit = {base - hi, base - lo, n_hi, n_lo};
  }
  return hit.t0 < hit.t1;
}

bool PartSweep::radialRampAt(double w, double zeta, SweepHit& hit) const {
  // The tool's height band [z0, z1] + s mu covers the ray's height for s in [s0, s1]; there the
  // cross-section is the full disk, so the ray meets the stadium of that part of the move.
  const auto& cyl = std::get<Frustum>(part_->shape);
  const double r = cyl.r0;
  double s0 = (zeta - cyl.z1) / mu_, s1 = (zeta - cyl.z0) / mu_;
  if (s0 > s1) std::swap(s0, s1);
  const bool rim0 = s0 > 0.0, rim1 = s1 < 1.0;
  s0 = std::max(0.0, s0);
  s1 = std::min(1.0, s1);
  if (!(s0 <= s1)) return false;
  const Vec2 p0 = ra_ + s0 * (rb_ - ra_), p1 = ra_ + s1 * (rb_ - ra_);
  double x0, x1;
  Piece e0 = Piece::CircleA, e1 = Piece::CircleA;
  if (!lineStadium(w, p0, p1, rs_, rn_, rlen_ * (s1 - s0), r, x0, x1, e0, e1)) return false;
  const double inv_r = 1.0 / r;
  const auto normal3 = [&](Piece piece, double x) {
    Vec2 u = stadiumNormal(piece, x, w, p0, p1, rn_, inv_r);
    if (swap_) u = Vec2(u.y, u.x);
    const bool rim = (piece == Piece::CircleA && rim0) || (piece == Piece::CircleB && rim1);
    if (rim) return rimNormal(u);
    Vec3 n(0.0);  // the cylinder's side: horizontal
    n[i_] = u.x;
    n[j_] = u.y;
    return n;
  };
  hit = {x0, x1, normal3(e0, x0), normal3(e1, x1)};
  return true;
}

bool PartSweep::capsuleAt(const Vec3& point, SweepHit& hit) const {
  const int k = ray_axis_;
  Vec3 o = point;
  o[k] = 0.0;
  const double r2 = radius_ * radius_;
  double t0 = kInf, t1 = -kInf;
  Vec3 n0(0.0), n1(0.0);
  const auto take = [&](double a, double b, const Vec3& na, const Vec3& nb) {
    if (a < t0) {
      t0 = a;
      n0 = na;
    }
    if (b > t1) {
      t1 = b;
      n1 = nb;
    }
  };
  const auto at = [&](double t) {
    Vec3 p = o;
    p[k] = t;
    return p;
  };
  for (const Vec3& c : {c0_, c1_}) {
    const Vec3 rel = o - c;
    const double b = rel[k];
    const double disc = b * b - (glm::dot(rel, rel) - r2);
    if (disc < 0.0) continue;
    const double root = std::sqrt(disc);
    const double a = -b - root, e = -b + root;
    take(a, e, (at(a) - c) / radius_, (at(e) - c) / radius_);
  }
  const Vec3 axis = c1_ - c0_;
  const double len = glm::length(axis);
  if (len > 0.0) {
    const Vec3 d = axis / len;
    const Vec3 w = o - c0_;
    const double wd = glm::dot(w, d), ed = d[k];
    const Vec3 w_perp = w - wd * d;
    Vec3 e_perp = -ed * d;
    e_perp[k] += 1.0;
    const double qa = glm::dot(e_perp, e_perp), qb = glm::dot(w_perp, e_perp);
    const double qc = glm::dot(w_perp, w_perp) - r2;
    double lo = -kInf, hi = kInf;
    bool ok = true;
    if (qa < 1e-20) {
      ok = qc <= 0.0;
    } else {
      const double disc = qb * qb - qa * qc;
      if (disc < 0.0) {
        ok = false;
      } else {
        const double root = std::sqrt(disc);
        lo = (-qb - root) / qa;
        hi = (-qb + root) / qa;
      }
    }
    if (ok && clipSlab(wd, ed, 0.0, len, lo, hi) && lo < hi) {
      const auto radial = [&](double t) {
        const Vec3 q = at(t) - c0_;
        return (q - glm::dot(q, d) * d) / radius_;
      };
      take(lo, hi, radial(lo), radial(hi));
    }
  }
  if (!(t0 < t1)) return false;
  hit = {t0, t1, glm::normalize(n0), glm::normalize(n1)};
  return true;
}

bool PartSweep::intersect(const Vec3& point, SweepHit& hit) const {
  switch (method_) {
    case Method::AxialRamp:
      return axialRampAt(Vec2(point[i_], point[j_]), hit);
    case Method::RadialRamp:
      return radialRampAt(swap_ ? point[i_] : point[j_], sigma_ * (point[k_] - from_[k_]), hit);
    case Method::Capsule:
      return capsuleAt(point, hit);
    case Method::AxialPlanar:
    case Method::AxialPlunge:
      return axialAt(Vec2(point[i_], point[j_]), hit);
    case Method::RadialPlanar:
    case Method::RadialPlunge: {
      double rho;
      Vec2 pn;
      if (!radialProfile(sigma_ * (point[k_] - from_[k_]), rho, pn)) return false;
      return radialAt(swap_ ? point[i_] : point[j_], rho, pn, hit);
    }
    case Method::Polytope:
      return polytopeAt(point, hit);
    case Method::General: {
      const int g = ray_axis_;
      return general_.intersect(point, bounds_.lo[g] - 1.0, bounds_.hi[g] + 1.0, hit);
    }
  }
  return false;
}

int PartSweep::intersectRow(const GridFrame& frame, int iv, int u0, int u1, RowRun* out,
                            int* searched, RowBreaks* breaks) const {
  const int ga = ray_axis_, gu = axisU(ga), gv = axisV(ga);
  const double v = frame.node(iv);
  int n = 0;
  // Ray iu's hit: it extends the last run when that ends at the ray before with the same span.
  const auto emit = [&](int iu, const SweepHit& hit) {
    if (n > 0 && out[n - 1].iu1 == iu - 1 && out[n - 1].hit == hit) {
      out[n - 1].iu1 = iu;
    } else {
      out[n++] = {iu, iu, hit};
    }
  };
  SweepHit hit;
  int lo = u0, hi = u1;
  const auto clampRange = [&](int axis, double a, double b) {
    int l, h;
    frame.nodeRange(axis, a, b, l, h);
    lo = std::max(lo, l);
    hi = std::min(hi, h);
  };
  switch (method_) {
    case Method::AxialPlanar:
    case Method::AxialPlunge: {
      // gu = i_, gv = j_: the row is y = v in the (i, j) plane; only rays within rho_max of the
      // moving axis can meet the part.
      double xa, xb;
      Piece pa, pb;
      const Vec2 s = len2_ > 0.0 ? d2_ / std::sqrt(len2_) : Vec2(1, 0);
      if (!lineStadium(v, a2_, b2_, s, Vec2(-s.y, s.x), std::sqrt(len2_), rho_max_, xa, xb, pa,
                       pb)) {
        return 0;
      }
      clampRange(gu, xa, xb);
      // The flat floor's rays, [fa, fb]: one run, whose ends are found by the rays' own test.
      int fa = hi + 1, fb = hi;
      if (flat_r2_ > 0.0 && lineStadium(v, a2_, b2_, s, Vec2(-s.y, s.x), std::sqrt(len2_),
                                        std::sqrt(flat_r2_), xa, xb, pa, pb)) {
        frame.nodeRange(gu, xa, xb, fa, fb);
        fa = std::max(fa, lo);
        fb = std::min(fb, hi);
        const auto flat = [&](int iu) { return axialDelta2(Vec2(frame.node(iu), v)) <= flat_r2_; };
        while (fa <= fb && !flat(fa)) ++fa;
        while (fb >= fa && !flat(fb)) --fb;
        if (fa > fb) {  // none: the first loop below covers [lo, hi], the second nothing
          fa = hi + 1;
          fb = hi;
        }
      }
      for (int iu = lo; iu < std::min(fa, hi + 1); ++iu) {
        if (axialAt(Vec2(frame.node(iu), v), hit)) emit(iu, hit);
      }
      if (fa <= fb) {
        emit(fa, flat_hit_);
        out[n - 1].iu1 = fb;
      }
      for (int iu = std::max(lo, fb + 1); iu <= hi; ++iu) {
        if (axialAt(Vec2(frame.node(iu), v), hit)) emit(iu, hit);
      }
      return n;
    }
    case Method::RadialPlanar:
    case Method::RadialPlunge: {
      const double zeta_lo = zeta_lo_ + std::min(0.0, mu_), zeta_hi = zeta_hi_ + std::max(0.0, mu_);
      double rho;
      Vec2 pn;
      if (gv == k_) {  // the row's height along the tool axis is fixed: one cross-section
        if (!radialProfile(sigma_ * (v - from_[k_]), rho, pn)) return 0;
        clampRange(gu, std::min(ra_.y, rb_.y) - rho, std::max(ra_.y, rb_.y) + rho);
        for (int iu = lo; iu <= hi; ++iu) {
          if (radialAt(frame.node(iu), rho, pn, hit)) emit(iu, hit);
        }
        return n;
      }
      // gu == k_: the height varies along the row, the across coordinate is the row's.
      const double base = from_[k_];
      if (sigma_ > 0) {
        clampRange(gu, base + zeta_lo, base + zeta_hi);
      } else {
        clampRange(gu, base - zeta_hi, base - zeta_lo);
      }
      if (method_ == Method::RadialPlanar && cylinder_) {
        // A cylinder's cross-section is the same at every height: one span for the rays within
        // its length, whose ends the rays' own test finds.
        int a = lo, b = hi;
        while (a <= b && !radialProfile(sigma_ * (frame.node(a) - base), rho, pn)) ++a;
        while (b >= a && !radialProfile(sigma_ * (frame.node(b) - base), rho, pn)) --b;
        if (a <= b && radialAt(v, rho, pn, hit)) out[n++] = {a, b, hit};
        return n;
      }
      // Where the cross-section repeats, so does the span: reuse it.
      double last_rho = -1.0;
      Vec2 last_pn(0.0);
      bool last_hit = false;
      SweepHit last;
      for (int iu = lo; iu <= hi; ++iu) {
        if (!radialProfile(sigma_ * (frame.node(iu) - base), rho, pn)) continue;
        if (rho != last_rho || pn != last_pn) {
          last_rho = rho;
          last_pn = pn;
          last_hit = radialAt(v, rho, pn, last);
        }
        if (last_hit) emit(iu, last);
      }
      return n;
    }
    case Method::AxialRamp: {
      double xa, xb;
      Piece pa, pb;
      const double len = std::sqrt(len2_);
      const Vec2 s = d2_ / len;
      if (!lineStadium(v, a2_, b2_, s, Vec2(-s.y, s.x), len, rho_max_, xa, xb, pa, pb)) return 0;
      clampRange(gu, xa, xb);
      for (int iu = lo; iu <= hi; ++iu) {
        if (axialRampAt(Vec2(frame.node(iu), v), hit)) emit(iu, hit);
      }
      return n;
    }
    case Method::RadialRamp: {
      const double base = from_[k_];
      const double zeta_lo = zeta_lo_ + std::min(0.0, mu_), zeta_hi = zeta_hi_ + std::max(0.0, mu_);
      if (gv == k_) {
        const double zeta = sigma_ * (v - base);
        if (zeta < zeta_lo || zeta > zeta_hi) return 0;
        clampRange(gu, std::min(ra_.y, rb_.y) - rho_max_, std::max(ra_.y, rb_.y) + rho_max_);
        for (int iu = lo; iu <= hi; ++iu) {
          if (radialRampAt(frame.node(iu), zeta, hit)) emit(iu, hit);
        }
        return n;
      }
      if (sigma_ > 0) {
        clampRange(gu, base + zeta_lo, base + zeta_hi);
      } else {
        clampRange(gu, base - zeta_hi, base - zeta_lo);
      }
      for (int iu = lo; iu <= hi; ++iu) {
        if (radialRampAt(v, sigma_ * (frame.node(iu) - base), hit)) emit(iu, hit);
      }
      return n;
    }
    case Method::Capsule:
    case Method::Polytope:
    case Method::General: {
      // The row's plane meets the convex sweep in a convex set, so the rays that hit are
      // consecutive: stop at the first miss after a hit. Each ray's search starts from its
      // neighbour's span (warm start), a frustum's from the pieces its neighbour's ends lay on
      // (capsules and polytopes are in closed form, searched alike).
      // Rays between two whose ends lie on the same planes (onOnePlane, sweep_hit.h) end on
      // them too and are interpolated instead of searched (flat faces, a cylinder's or cone's
      // flank, surfaces swept along the row). Probes gallop ahead 1, 2, 4, ... rays while they
      // land on the same planes, and bisect back to where they leave them.
      if (core_rho_ >= 0.0) {
        // Only rays within core_rho_ of the core swept along the move can meet the sweep. Seen
        // along the rays that is a parallelogram widened by core_rho_: the union of its four
        // edges' stadiums, convex, which the row meets in one interval (misses cost the most).
        const auto seen = [&](const Vec3& q) { return Vec2(q[gu], q[gv]); };
        const Vec2 corners[4] = {seen(core0_), seen(core1_), seen(core1_ + move_),
                                 seen(core0_ + move_)};
        double xa = kInf, xb = -kInf;
        for (int e = 0; e < 4; ++e) {
          const Vec2 e0 = corners[e], e1 = corners[(e + 1) % 4];
          const double len = glm::length(e1 - e0);
          const Vec2 dir = len > 0.0 ? (e1 - e0) / len : Vec2(1, 0);
          double x0, x1;
          Piece p0, p1;
          if (lineStadium(v, e0, e1, dir, Vec2(-dir.y, dir.x), len, core_rho_, x0, x1, p0, p1)) {
            xa = std::min(xa, x0);
            xb = std::max(xb, x1);
          }
        }
        if (!(xa <= xb)) return n;
        const double pad = 1e-9 * (1.0 + std::abs(xa) + std::abs(xb));
        clampRange(gu, xa - pad, xb + pad);
        if (lo > hi) return n;
      }
      if (slab_lo_ <= slab_hi_) {
        // Rays across the axis: only those at heights within the sweep's slab.
        const double base = axis_[gv] * v - glm::dot(axis_, from_), rate = axis_[gu];
        const double pad = 1e-9 * (1.0 + std::abs(slab_lo_) + std::abs(slab_hi_));
        const double zlo = slab_lo_ - pad - base, zhi = slab_hi_ + pad - base;
        if (rate == 0.0) {
          if (zlo > 0.0 || zhi < 0.0) return n;
        } else {
          if (rate > 0.0) {
            clampRange(gu, zlo / rate, zhi / rate);
          } else {
            clampRange(gu, zhi / rate, zlo / rate);
          }
          if (lo > hi) return n;
        }
      }
      Vec3 p(0.0);
      p[gv] = v;
      const double a = bounds_.lo[ga] - 1.0, b = bounds_.hi[ga] + 1.0;
      const double length = frame.rayLength(ga);
      SweepRootFinder::Row row;
      row.margin = 2.0 * frame.h_mm;  // row.need stays whole: the planes' test needs normals
      int last = lo - 2;              // the ray probed last, and its span when it hit
      SweepHit last_hit;
      const auto probe = [&](int iu, SweepHit& got) {
        if (searched != nullptr) ++*searched;
        p[gu] = frame.node(iu);
        row.near = last == iu - 1 ? &last_hit : nullptr;
        const bool ok =
            method_ == Method::General ? general_.intersect(p, a, b, got, &row) : intersect(p, got);
        last = ok ? iu : lo - 2;
        if (ok) last_hit = got;
        return ok;
      };
      // Normals are left zero outside the ray, where no material lies.
      const auto emitNeeded = [&](int iu, SweepHit got) {
        if (!(got.t0 > 0.0 && got.t0 < length)) got.n0 = Vec3(0.0);
        if (!(got.t1 > 0.0 && got.t1 < length)) got.n1 = Vec3(0.0);
        emit(iu, got);
      };
      const auto samePlane = [&](double ua, double ta, const Vec3& na, double ub, double tb,
                                 const Vec3& nb) {
        Vec3 dx(0.0);
        dx[gu] = ub - ua;
        dx[ga] = tb - ta;
        return onOnePlane(na, nb, dx);
      };
      int iu = lo;
      SweepHit at;
      while (iu <= hi && !probe(iu, at)) ++iu;
      if (iu > hi) return n;
      emitNeeded(iu, at);
      // Whether ray ib's span `hb` ends on the planes of iu's span `at`; if so the rays between
      // are interpolated and ib's span emitted, and ib becomes iu.
      const auto extend = [&](int ib, const SweepHit& hb) {
        const double ua = frame.node(iu), ub = frame.node(ib);
        if (!samePlane(ua, at.t0, at.n0, ub, hb.t0, hb.n0) ||
            !samePlane(ua, at.t1, at.n1, ub, hb.t1, hb.n1)) {
          return false;
        }
        const double w = 1.0 / (ib - iu);
        for (int j = iu + 1; j < ib; ++j) {
          const double f = (j - iu) * w;
          SweepHit mid = at;
          mid.t0 = at.t0 + (hb.t0 - at.t0) * f;
          mid.t1 = at.t1 + (hb.t1 - at.t1) * f;
          emitNeeded(j, mid);
        }
        emitNeeded(ib, hb);
        iu = ib;
        at = hb;
        return true;
      };
      int step = 1;
      // The nearest ray ahead known to leave iu's planes, and its probe (kept: it may start the
      // next planes, or the row's misses).
      int off = hi + 1;
      SweepHit off_hit;
      bool off_ok = false;
      // The row before's breaks, the next one ahead of iu.
      const std::vector<int>* guess = breaks != nullptr ? &breaks->before : nullptr;
      std::size_t gi = 0;
      if (breaks != nullptr) breaks->now.clear();
      while (iu < hi) {
        if (off == iu + 1) {
          // The next ray was probed: it starts new planes, or the row's hits ended.
          if (!off_ok) break;
          if (breaks != nullptr) breaks->now.push_back(off);
          emitNeeded(off, off_hit);
          iu = off;
          at = off_hit;
          off = hi + 1;
          step = 1;
          continue;
        }
        int next = std::min({hi, iu + step, off - 1});
        if (guess != nullptr && off > hi) {
          // Not bisecting: probe where the row before's stretch ended, or its next began.
          while (gi < guess->size() && (*guess)[gi] <= iu) ++gi;
          if (gi < guess->size()) {
            const int brk = (*guess)[gi];
            next = std::min(hi, brk == iu + 1 ? brk : brk - 1);
          }
        }
        SweepHit got;
        const bool ok = probe(next, got);
        if (ok && extend(next, got)) {
          // Galloping until a probe left the planes, then halving toward where it did.
          step = off <= hi ? std::max(1, (off - iu) / 2) : std::min(2 * step, hi - iu + 1);
          continue;
        }
        if (next > iu + 1) {
          off = next;
          off_hit = got;
          off_ok = ok;
          step = std::max(1, (off - iu) / 2);
          continue;
        }
        // The next ray starts new planes, or the row's hits ended (the first miss after a hit).
        if (!ok) break;
        if (breaks != nullptr) breaks->now.push_back(next);
        emitNeeded(next, got);
        iu = next;
        at = got;
        step = 1;
        // The probe ahead may lie on the new planes; else it still bounds them.
        if (off <= hi && off_ok && extend(off, off_hit)) off = hi + 1;
        if (off <= hi) step = std::max(1, (off - iu) / 2);
      }
      return n;
    }
  }
  return n;
}

}  // namespace dextwin::sim
