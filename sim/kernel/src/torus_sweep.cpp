#include "torus_sweep.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace dextwin::sim {
namespace {

constexpr int kNewtonSteps = 60;
constexpr double kConvergedMm = 1e-13;
// Features 0 to 5 are the torus disk's (their meaning depends on the move); 6 is the sweep of
// the disk's equator, E, where only the lower half is swept.
constexpr int kFeatures = 7, kEquator = 6;
// Moves whose axial part is at most this fraction of their length are taken as in the plane;
// the oblique cylinder's closed forms are well conditioned from the second fraction up.
constexpr double kPlanarFraction = 1e-12, kObliqueFraction = 1e-5;
// A warm start lies this fraction of the part's reach outside the previous ray's end.
constexpr double kWarmMargin = 0.05;

double cross(const Vec2& u, const Vec2& v) {
  return u.x * v.y - u.y * v.x;
}

// Turns (cs, sn), the cosine and sine of an angle, by `step` to those of `to`: by Taylor series
// to step^10 where |step| <= 0.1 (under 3e-19 off there), else evaluated at `to`.
void turn(double& cs, double& sn, double step, double to) {
  if (std::abs(step) <= 0.1) {
    const double s2 = step * step;
    const double sd = step * (1 - s2 / 6 * (1 - s2 / 20 * (1 - s2 / 42 * (1 - s2 / 72))));
    const double cd = 1 - s2 / 2 * (1 - s2 / 12 * (1 - s2 / 30 * (1 - s2 / 56 * (1 - s2 / 90))));
    const double c = cs * cd - sn * sd;
    sn = sn * cd + cs * sd;
    cs = c;
  } else {
    cs = std::cos(to);
    sn = std::sin(to);
  }
}

// Where the ray w0 + t d (w0 relative to a torus disk's centre) crosses the disk's distance r:
// Newton's method on the convex distance, from the ray's entry into (end 0) or exit from (end 1)
// the bounding sphere, or from a warm start: the previous ray's end `warm` moved on by the
// `step` expected from it (inside or out, where the distance falls there), else moved out by a
// twentieth of the part's reach (where that is outside and the distance falls from it). Found:
// t, and the point w, its radius rho and its distance q beyond the rim.
enum class RoundEnd { Found, Missed, Unsettled };
struct RoundEndPoint {
  double t = 0, rho = 0, q = 0;
  Vec3 w{0.0};
};

// The row's hint after a span whose pieces it already holds, ends t0 and t1 (the pieces' own t):
// the steps from the ray before (`before`) where it ended on the same piece, and the next step
// extrapolated from the last two (second order where both are known).
void advanceHint(SpanHint& hint, const SpanHint& before, double t0, double t1) {
  const double t[2] = {t0, t1};
  for (int end = 0; end < 2; ++end) {
    const bool same = before.has_t && before.piece[end] == hint.piece[end];
    hint.step[end] = same ? t[end] - before.t[end] : 0.0;
    const double curve = same && before.step[end] != 0.0 ? hint.step[end] - before.step[end] : 0.0;
    hint.next_step[end] = hint.step[end] + curve;
    hint.t[end] = t[end];
  }
}

RoundEnd crossRoundEnd(const Vec3& w0, const Vec3& d, double a, double r, int end,
                       const double* warm, double step, RoundEndPoint& at) {
  if (d.z == 0.0) {
    // A ray in a plane across the axis (the rays across a tool tilted about their lattice
    // axis) meets the disk's cross-section there, a disk of radius a + sqrt(r^2 - h^2): a
    // quadratic.
    const double h = w0.z;
    if (!(std::abs(h) <= r)) return RoundEnd::Missed;
    const double q = std::sqrt((r - h) * (r + h)), R = a + q;
    double t0, t1;  // d.xy is a unit vector
    if (!orderedRoots(1.0, w0.x * d.x + w0.y * d.y, w0.x * w0.x + w0.y * w0.y - R * R, t0, t1)) {
      return RoundEnd::Missed;
    }
    at.t = end == 0 ? t0 : t1;
    at.w = w0 + at.t * d;
    at.rho = std::sqrt(at.w.x * at.w.x + at.w.y * at.w.y);
    at.q = q;
    return at.rho > 0.0 ? RoundEnd::Found : RoundEnd::Missed;
  }
  const double reach = a + r;
  const double B = glm::dot(w0, d), C = glm::dot(w0, w0) - reach * reach;
  const double disc = B * B - C;
  if (disc < 0.0) return RoundEnd::Missed;
  const double dir = end == 0 ? 1.0 : -1.0;
  double t = -B - dir * std::sqrt(disc);
  double dist = 0;
  const auto distanceAt = [&](double s) {
    at.w = w0 + s * d;
    at.rho = std::sqrt(at.w.x * at.w.x + at.w.y * at.w.y);
    at.q = std::max(0.0, at.rho - a);
    dist = std::sqrt(at.q * at.q + at.w.z * at.w.z);
    return dist - r;
  };
  const auto slope = [&] {
    const double dq = at.rho > a ? (at.w.x * d.x + at.w.y * d.y) / at.rho : 0.0;
    return (at.q * dq + at.w.z * d.z) / dist;
  };
  if (warm != nullptr) {
    // The previous ray's end moved on by its expected step, where the distance falls along dir:
    // inside or out, the tangent there meets zero outside before the crossing (the distance is
    // convex, so it lies above its tangents, and it falls all the way from there back to the
    // crossing), whence Newton's method approaches the crossing monotonically.
    bool warmed = false;
    const double moved = *warm + step;
    if ((moved - t) * dir > 0.0) {
      const double g = distanceAt(moved);
      if (dist > 0.0) {
        const double s = slope();
        if (dir * s < 0.0) {
          t = moved - g / s;  // from outside too: the step stops short of the crossing
          warmed = true;
        }
      }
    }
    const double outside = *warm - dir * kWarmMargin * reach;
    if (!warmed && (outside - t) * dir > 0.0 && distanceAt(outside) > kConvergedMm &&
        dir * slope() < 0.0) {
      t = outside;
    }
  }
  for (int i = 0; i < kNewtonSteps; ++i) {
    const double g = distanceAt(t);
    if (g <= kConvergedMm) {
      at.t = t;
      return dist > 0.0 ? RoundEnd::Found : RoundEnd::Missed;
    }
    const double s = slope();
    if (!(dir * s < 0.0)) return RoundEnd::Missed;  // the distance no longer falls: it passes
    const double newton = g / s;
    t -= newton;
    // From outside, Newton's steps stop short of the crossing by what the distance's curvature
    // allows: at most 1/r outside the part's offset, so a step D leaves e = (D + e)^2 / (2 r
    // |slope|), under 1.5 D^2 / (2 r |slope|) where D <= 0.2 r |slope|, and the distance there
    // under 0.75 D^2 / r beyond r. Where that meets the tolerance the point reached is the
    // crossing, and its normal is taken there.
    if (0.75 * newton * newton <= kConvergedMm * r && std::abs(newton) <= 0.2 * r * std::abs(s)) {
      at.w = w0 + t * d;
      at.rho = std::sqrt(at.w.x * at.w.x + at.w.y * at.w.y);
      at.q = std::max(0.0, at.rho - a);
      at.t = t;
      return RoundEnd::Found;
    }
  }
  return RoundEnd::Unsettled;  // a graze, converging slowly
}

}  // namespace

bool TorusSweep::conditioned(const Vec3& m) {
  const double axial = std::abs(m.z), length = glm::length(m);
  return axial <= kPlanarFraction * length || axial >= kObliqueFraction * length;
}

TorusSweep::TorusSweep(const TorusDisk& torus, const Vec3& d, const Vec3& m, bool lower_half)
    : torus_(torus),
      lower_half_(lower_half),
      d_(d),
      m3_(m),
      m_(m.x, m.y),
      len_(glm::length(Vec2(m.x, m.y))) {
  move_length_ = glm::length(m);
  oblique_ = std::abs(m.z) > kPlanarFraction * move_length_;
  // Moves in the plane sweep E flat, on the covering part's swept bottom: the two parts' spans
  // would meet at a plane each computes its own way, and rounding could leave a gap.
  lower_half_ = lower_half_ && oblique_;
  e_ = len_ > 0.0 ? m_ / len_ : Vec2(1, 0);
  n_ = Vec2(-e_.y, e_.x);
  sd_ = d.x * e_.x + d.y * e_.y;
  td_ = d.x * n_.x + d.y * n_.y;
  if (!oblique_) return;
  // The poses' centres, lower one first; and the plane across the move, for the lateral surface.
  const Vec3 c0(0, 0, torus.zc), c1 = c0 + m;
  low_ = m.z > 0.0 ? c0 : c1;
  high_ = m.z > 0.0 ? c1 : c0;
  const Vec3 axis = m / move_length_;
  const Vec3 e1 =
      glm::normalize(glm::cross(axis, std::abs(axis.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
  const Vec3 e2 = glm::cross(axis, e1);
  const auto project = [&](const Vec3& v) { return Vec2(glm::dot(v, e1), glm::dot(v, e2)); };
  px_ = project(Vec3(1, 0, 0));
  py_ = project(Vec3(0, 1, 0));
  pc_ = project(c0);
  pd_ = project(d);
  e1_ = e1;
  e2_ = e2;
  orient_ = cross(px_, py_) > 0.0 ? 1.0 : -1.0;
  // The lateral surface (span's feature 4): f(phi) = cross(P'd, O(phi) - P0) is extreme at
  // phi_a = atan2(cross(P'd, Y), cross(P'd, X)) and phi_a + pi, whatever the ray's origin P0.
  pd2_ = glm::dot(pd_, pd_);
  const double ca = cross(pd_, px_), sa = cross(pd_, py_), hyp = std::hypot(ca, sa);
  lateral_ = pd2_ > 1e-24 && hyp > 0.0;  // else the rays run along the move
  if (!lateral_) return;
  phi_a_ = std::atan2(sa, ca);
  cos_a_ = ca / hyp;
  sin_a_ = sa / hyp;
  across_a_ = cross(pd_, curveAt(cos_a_, sin_a_).o);
  across_b_ = cross(pd_, curveAt(-cos_a_, -sin_a_).o);
  samples_.resize(2 * (kArcSamples + 1));
  for (int arc = 0; arc < 2; ++arc) {
    for (int i = 0; i <= kArcSamples; ++i) {
      const double phi = phi_a_ + (arc + static_cast<double>(i) / kArcSamples) * std::numbers::pi;
      ArcSample& at = samples_[static_cast<std::size_t>(arc * (kArcSamples + 1) + i)];
      at.cs = std::cos(phi);
      at.sn = std::sin(phi);
      at.across = cross(pd_, curveAt(at.cs, at.sn).o);
    }
    // The arc's ends as the lateral test takes them.
    samples_[static_cast<std::size_t>(arc * (kArcSamples + 1))].across =
        arc == 0 ? across_a_ : across_b_;
    samples_[static_cast<std::size_t>(arc * (kArcSamples + 1) + kArcSamples)].across =
        arc == 0 ? across_b_ : across_a_;
  }
  // The arc whose normals face against the line's direction holds the entering crossing: the
  // sign at the first arc's middle, phi_a + pi/2.
  const Vec2 mid_tangent = -torus.a * cos_a_ * px_ - torus.a * sin_a_ * py_;
  entering_arc_ = orient_ * cross(pd_, mid_tangent) < 0.0 ? 0 : 1;
}

TorusSweep::Curve TorusSweep::curveAt(double cs, double sn) const {
  const double a = torus_.a;
  const Vec2 e = pc_ + a * cs * px_ + a * sn * py_;
  const Vec2 e1 = -a * sn * px_ + a * cs * py_, e2 = pc_ - e;
  const double len = glm::length(e1);
  const Vec2 j(e1.y, -e1.x), j2(e2.y, -e2.x);
  const Vec2 n = orient_ * j / len;
  const Vec2 n1 = orient_ * (j2 / len - j * (glm::dot(e1, e2) / (len * len * len)));
  return Curve{e + torus_.r * n, e1 + torus_.r * n1};
}

Vec2 TorusSweep::curvatureAt(double cs, double sn) const {
  // With E the ellipse: E'' = C - E, E''' = -E'; N = J E' / L (L = |E'|, J the turn in
  // curveAt); O = E + r N.
  const double a = torus_.a;
  const Vec2 e1 = -a * sn * px_ + a * cs * py_, e2 = -a * cs * px_ - a * sn * py_, e3 = -e1;
  const double len = glm::length(e1), l2 = len * len, l3 = l2 * len;
  const double e12 = glm::dot(e1, e2);
  const auto j = [](const Vec2& v) { return Vec2(v.y, -v.x); };
  const Vec2 n2 =
      orient_ *
      (j(e3) / len - 2.0 * j(e2) * (e12 / l3) -
       j(e1) * ((glm::dot(e2, e2) + glm::dot(e1, e3)) / l3 - 3.0 * e12 * e12 / (l3 * l2)));
  return e2 + torus_.r * n2;
}

TorusSweep::Result TorusSweep::spanAlong(const Vec3& y0, SweepEnd& lo, SweepEnd& hi,
                                         SpanHint* hint) const {
  // The ray's point at t is in the part at pose s where its point at t - s along is in the part
  // at pose 0 (along = d . m, the ray running along the move, up to 1e-12 of its length across
  // it, as lateral_ decides): the span is pose 0's [t_in, t_out] lengthened by the move.
  const double a = torus_.a, r = torus_.r;
  const Vec3 w0(y0.x, y0.y, y0.z - torus_.zc);  // from pose 0's centre
  const double along = glm::dot(d_, m3_);
  const double shift[2] = {std::min(0.0, along), std::max(0.0, along)};
  SweepEnd* out[2] = {&lo, &hi};
  double t[2] = {0.0, 0.0};
  int piece[2] = {2, 2};  // the hint's pieces: 2 a crossing of the torus, kEquator the equator's
  const auto solve = [&](int end) {
    RoundEndPoint at;
    const bool warm = hint != nullptr && hint->has_t && hint->piece[end] == 2;
    const double* from = warm ? &hint->t[end] : nullptr;
    const RoundEnd got =
        crossRoundEnd(w0, d_, a, r, end, from, warm ? hint->next_step[end] : 0.0, at);
    if (got != RoundEnd::Found) return got;
    t[end] = at.t;
    const Vec3 n = at.q > 0.0 ? Vec3(at.q * at.w.x / at.rho, at.q * at.w.y / at.rho, at.w.z)
                              : Vec3(0.0, 0.0, at.w.z);
    out[end]->n = n / glm::length(n);
    out[end]->edge = false;
    return got;
  };
  const auto unsure = [](RoundEnd got) {
    return got == RoundEnd::Unsettled ? Result::Unsure : Result::Miss;
  };
  if (!lower_half_) {
    for (int end = 0; end < 2; ++end) {
      if (const RoundEnd got = solve(end); got != RoundEnd::Found) return unsure(got);
    }
  } else {
    // Only the lower half, below the equator's plane, which the ray crosses at t_e (d.z != 0 on
    // a move with an axial part). Through the equator's disk E: one end is there (the top of
    // the lower half, inside the covering part's sweep), the other a crossing below it.
    // Beside E: the ray's span in the part lies on one side of the plane, and adds nothing
    // above it.
    const double t_e = -w0.z / d_.z;
    const Vec3 p = w0 + t_e * d_;
    const int below_end = d_.z > 0.0 ? 0 : 1;  // the end below the plane
    if (p.x * p.x + p.y * p.y <= (a + r) * (a + r)) {
      const int top = 1 - below_end;
      t[top] = t_e;
      piece[top] = kEquator;
      out[top]->n = Vec3(0.0, 0.0, 1.0);
      out[top]->edge = false;
      if (const RoundEnd got = solve(below_end); got != RoundEnd::Found) return unsure(got);
    } else {
      if (const RoundEnd got = solve(0); got != RoundEnd::Found) return unsure(got);
      if ((t[0] - t_e) * d_.z > 0.0) return Result::Miss;  // entered above the plane
      if (const RoundEnd got = solve(1); got != RoundEnd::Found) return unsure(got);
    }
  }
  if (!(t[0] < t[1])) return Result::Miss;
  if (hint != nullptr) {
    const SpanHint before = *hint;
    for (int end = 0; end < 2; ++end) hint->piece[end] = static_cast<std::int8_t>(piece[end]);
    hint->has_t = true;
    advanceHint(*hint, before, t[0], t[1]);
  }
  for (int end = 0; end < 2; ++end) out[end]->t = t[end] + shift[end];
  return Result::Hit;
}

TorusSweep::Result TorusSweep::span(const Vec3& y0, SweepEnd& lo, SweepEnd& hi,
                                    SpanHint* hint) const {
  if (oblique_ && !lateral_) return spanAlong(y0, lo, hi, hint);
  const double a = torus_.a, r = torus_.r;
  // The ray in the stadium's coordinates: along the move, across it, and above the disk's plane.
  const double s0 = y0.x * e_.x + y0.y * e_.y, q0 = y0.x * n_.x + y0.y * n_.y;
  const double h0 = y0.z - torus_.zc, hd = d_.z;
  const double scale =
      std::max({1.0, std::abs(s0), std::abs(q0), std::abs(h0), a + r, move_length_});
  const double tol = 1e-11 * scale;  // a crossing this close to a feature's border belongs to it

  SweepEnd* out[2] = {&lo, &hi};
  bool set[2] = {false, false};
  int found[2] = {-1, -1};
  bool unsure = false;
  // Ends inside the covering part's sweep: E's, and the upper half's (n.z > 0).
  bool inside[2] = {false, false};
  const auto accept = [&](int end, double t, const Vec3& n, int feature) {
    if (set[end]) return false;
    inside[end] = lower_half_ && (feature == kEquator || n.z > 1e-12);
    out[end]->t = t;
    out[end]->n = n;
    out[end]->edge = false;
    set[end] = true;
    found[end] = feature;
    return true;
  };
  const auto warm = [&](int end, int feature) {
    return hint != nullptr && hint->has_t && hint->piece[end] == feature ? &hint->t[end] : nullptr;
  };
  // The ends the feature being tried is asked for (bits 0 and 1): a feature tried first for one
  // end's hint does not search for the other (the costly features: round ends, the lateral).
  unsigned asked = 3u;
  // The torus of a pose (w0: the ray's origin from its centre) crossed for each end not yet
  // found, each crossing kept where `nearest` says the pose's rim is the nearest feature.
  const auto roundEnds = [&](const Vec3& w0, int feature, const auto& nearest) {
    for (int end = 0; end < 2; ++end) {
      if (set[end] || (asked >> end & 1u) == 0) continue;
      RoundEndPoint at;
      const RoundEnd got = crossRoundEnd(w0, d_, a, r, end, warm(end, feature),
                                         hint != nullptr ? hint->next_step[end] : 0.0, at);
      if (got != RoundEnd::Found) {
        unsure = unsure || got == RoundEnd::Unsettled;
        continue;
      }
      if (!nearest(at)) continue;
      const Vec3 n(at.q * at.w.x / at.rho, at.q * at.w.y / at.rho, at.w.z);
      accept(end, at.t, n / glm::length(n), feature);
    }
  };
  // The in-plane distance from the ray's point at t to the move's segment.
  const auto planeDistance = [&](double t) {
    const double s = s0 + sd_ * t, q = q0 + td_ * t;
    const double ds = s < 0.0 ? s : (s > len_ ? s - len_ : 0.0);
    return std::sqrt(ds * ds + q * q);
  };

  // Features of a move in the plane: faces +r, -r; edges +a, -a; round ends at pose 0, 1.
  const auto tryPlanar = [&](int feature) {
    switch (feature) {
      case 0:
      case 1: {
        // A face, z = zc +- r, where the nearest point of S is inside the stadium.
        if (hd == 0.0) return;
        const double side = feature == 0 ? 1.0 : -1.0;
        const double t = (side * r - h0) / hd;
        if (!(planeDistance(t) <= a + tol)) return;
        // The outside of the +r face is above it: the ray enters where it moves down.
        accept(side * hd < 0.0 ? 0 : 1, t, Vec3(0, 0, side), feature);
        return;
      }
      case 2:
      case 3: {
        // A straight edge, across = +-a: at distance u = +-across - a beside it and h above it,
        // u^2 + h^2 = r^2.
        if (len_ == 0.0) return;
        const double side = feature == 2 ? 1.0 : -1.0;
        const double u0 = side * q0 - a, ud = side * td_;
        const double A = ud * ud + hd * hd, B = u0 * ud + h0 * hd, C = u0 * u0 + h0 * h0 - r * r;
        if (!(A > 0.0)) return;  // along the edge: it stays at one distance
        double ta, tb;
        if (!orderedRoots(A, B, C, ta, tb)) return;
        for (int end = 0; end < 2; ++end) {
          const double t = end == 0 ? ta : tb;
          const double s = s0 + sd_ * t, u = u0 + ud * t;
          if (s < -tol || s > len_ + tol || u < -tol) continue;
          const double h = h0 + hd * t;
          const Vec3 n(side * u * n_.x, side * u * n_.y, h);
          accept(end, t, n / glm::length(n), feature);
        }
        return;
      }
      default: {
        // A round end: the part at pose 0 or 1.
        if (feature == 5 && len_ == 0.0) return;
        const Vec2 c = feature == 4 ? Vec2(0.0) : m_;
        roundEnds(Vec3(y0.x - c.x, y0.y - c.y, h0), feature, [&](const RoundEndPoint& at) {
          // Its own round end is the nearest feature: beyond the move's end, off the face.
          const double s = s0 + sd_ * at.t;
          if (len_ > 0.0 && (feature == 4 ? s > tol : s < len_ - tol)) return false;
          return at.rho >= a - tol;
        });
        return;
      }
    }
  };

  // Features of a move with an axial part, where S is an oblique cylinder over the disk: the
  // lower and upper poses' faces and rims, and the lateral surface.
  const auto tryOblique = [&](int feature) {
    switch (feature) {
      case 0:
      case 1: {
        // A face, r below the lower pose's disk or above the upper's, inside that disk.
        if (hd == 0.0) return;
        const double side = feature == 0 ? -1.0 : 1.0;
        const Vec3& c = feature == 0 ? low_ : high_;
        const double t = (c.z + side * r - y0.z) / hd;
        const Vec3 p = y0 + t * d_;
        if (!(std::hypot(p.x - c.x, p.y - c.y) <= a + tol)) return;
        accept(side * hd < 0.0 ? 0 : 1, t, Vec3(0, 0, side), feature);
        return;
      }
      case 2:
      case 3: {
        // A rim of the lower or upper pose: the torus there, where the point's offset from the
        // rim lies between the face's normal and the lateral surface's (the rim's normal cone).
        const double side = feature == 2 ? -1.0 : 1.0;
        const Vec3& c = feature == 2 ? low_ : high_;
        roundEnds(y0 - c, feature, [&](const RoundEndPoint& at) {
          if (at.rho < a - tol || !(at.rho > 0.0)) return false;
          const Vec2 u(at.w.x / at.rho, at.w.y / at.rho);
          // In the (radial, axial) plane: the offset, the face's normal, the lateral's (tau x m
          // with tau the rim's tangent, turned outward).
          const Vec2 v(at.q, at.w.z), face(0.0, side);
          const Vec2 lateral(std::abs(m3_.z), -std::copysign(1.0, m3_.z) * glm::dot(u, m_));
          const double turn = cross(face, lateral);
          return cross(face, v) * turn >= -tol * r && cross(v, lateral) * turn >= -tol * r;
        });
        return;
      }
      case 4: {
        // The lateral surface: seen along the move it is the ellipse E(phi), the rim's image,
        // and the sweep's edge there the ellipse offset by r, O(phi) = E + r N. The ray's image
        // is a line, which meets the convex O twice or not at all: f(phi) = cross(P'd, O - P0)
        // is extreme where the line runs along O (and along E, whose tangent O's follows), at
        // phi_a = atan2(cross(P'd, Y), cross(P'd, X)) and phi_a + pi, and monotone between.
        if (!lateral_) return;
        const Vec2 p0(glm::dot(y0, e1_), glm::dot(y0, e2_));
        Curve c;  // O and O' at the last angle evaluated
        const auto f = [&](double cs, double sn, double& slope) {
          c = curveAt(cs, sn);
          slope = cross(pd_, c.o1);
          return cross(pd_, c.o - p0);
        };
        const double across0 = cross(pd_, p0);
        const double fa = across_a_ - across0, fb = across_b_ - across0;
        if (!(fa * fb < 0.0)) return;
        double slope;
        for (int arc = 0; arc < 2; ++arc) {
          const int end = arc == entering_arc_ ? 0 : 1;
          if (set[end] || (asked >> end & 1u) == 0) continue;
          double x0 = phi_a_ + arc * std::numbers::pi, x1 = x0 + std::numbers::pi;
          double f0 = arc == 0 ? fa : fb;
          // The samples bracketing the crossing (f's sign changes between them), and a start
          // between them where the parabola through three samples' (across, angle) meets the
          // ray's across (the chord's where that falls outside).
          const ArcSample* at = &samples_[static_cast<std::size_t>(arc * (kArcSamples + 1))];
          int i0 = 0;  // the last sample on the arc start's side: f0's sign
          for (int half = kArcSamples / 2; half > 0; half /= 2) {
            i0 += (at[i0 + half].across - across0 > 0.0) == (f0 > 0.0) ? half : 0;
          }
          const int i1 = i0 + 1;
          const double step = std::numbers::pi / kArcSamples;
          const double f_lo = at[i0].across - across0, f_hi = at[i1].across - across0;
          double u = f_lo / (f_lo - f_hi);  // the start's place between them, 0 to 1
          {
            const int i2 = i1 < kArcSamples ? i1 + 1 : i0 - 1;
            const double f2 = at[i2].across - across0, u2 = i2 - i0;
            // Lagrange in f through (f_lo, 0), (f_hi, 1), (f2, u2), at f = 0.
            const double q = f_lo * f2 / ((f_hi - f_lo) * (f_hi - f2)) +
                             u2 * f_lo * f_hi / ((f2 - f_lo) * (f2 - f_hi));
            if (q > 0.0 && q < 1.0) u = q;
          }
          if (!(u > 0.0 && u < 1.0)) u = 0.5;
          x1 = x0 + i1 * step;
          x0 += i0 * step;
          f0 = f_lo;
          double x = x0 + u * step, cs = at[i0].cs, sn = at[i0].sn;
          turn(cs, sn, u * step, x);
          // cos and sin of x, turned by each Newton step rather than evaluated again.
          const auto moveTo = [&](double next) {
            turn(cs, sn, next - x, next);
            x = next;
          };
          // The crossing's point O, where the loop below leaves it from the last evaluation.
          bool have_point = false;
          Vec2 point(0.0);
          for (int i = 0; i < kNewtonSteps && x1 - x0 > 1e-15; ++i) {
            const double fx = f(cs, sn, slope);
            if (fx == 0.0) {
              point = c.o;
              have_point = true;
              break;
            }
            if ((fx > 0.0) == (f0 > 0.0)) {
              x0 = x;
              f0 = fx;
            } else {
              x1 = x;
            }
            double next = slope != 0.0 ? x - fx / slope : 0.5 * (x0 + x1);
            // A step at rounding's level: converged (f's sign there is noise, so the bracket
            // must not judge it).
            const double newton = next - x, limit = 1e-15 * std::max(1.0, std::abs(x));
            if (std::abs(newton) <= limit) {
              point = c.o + newton * c.o1;  // to rounding
              have_point = true;
              moveTo(next);
              break;
            }
            // Or a small step whose successor would be: Newton's error after a step D is
            // about k D^2 with k = |f''| / (2 |f'|), here taken ten times over. The point is
            // then O's Taylor polynomial to D^2 (its error about |O'''| D^3 / 6).
            if (std::abs(newton) <= 1e-6 && next > x0 && next < x1) {
              const Vec2 o2 = curvatureAt(cs, sn);
              const double k = std::abs(cross(pd_, o2)) / (2.0 * std::abs(slope));
              if (k * std::abs(newton) <= 0.1 && 10.0 * k * newton * newton <= limit) {
                point = c.o + newton * c.o1 + (0.5 * newton * newton) * o2;
                have_point = true;
                moveTo(next);
                break;
              }
            }
            if (!(next > x0 && next < x1)) next = 0.5 * (x0 + x1);  // Newton left the arc
            moveTo(next);
          }
          // On the lateral surface proper: the nearest rim point's ruling, between the poses.
          if (!have_point) point = curveAt(cs, sn).o;
          const double t = glm::dot(point - p0, pd_) / pd2_;
          const Vec3 w = y0 + t * d_ - Vec3(a * cs, a * sn, torus_.zc);
          const double s = glm::dot(w, m3_) / (move_length_ * move_length_);
          if (s < -tol / move_length_ || s > 1.0 + tol / move_length_) continue;
          const Vec3 n = w - s * m3_;
          const double len = glm::length(n);
          if (!(std::abs(len - r) <= 1e-6 * r)) continue;
          accept(end, t, n / len, feature);
        }
        return;
      }
      default:
        return;
    }
  };

  // The sweep of the equator disk (radius R = a + r in the plane z = zc) along an oblique move,
  // E: it lies in the lower half's sweep, and where the ray leaves E through the lower half's
  // boundary, that is the lower half's end too: through E's top (+z, the support of the lower
  // half's sweep there) or through the equator's swept circle where its normal points up
  // (within the lower half's normal cone at the equator, between radial and +z). Such ends lie
  // inside the covering part's sweep, not on it (but at the top's rim), so the two parts' spans
  // overlap by more than rounding.
  const auto tryEquator = [&] {
    const double R = a + r;
    // The ray's point at t less s m lies in the disk's plane at s = sp + sd t, at u(t) = A + t B
    // from the disk's centre there; E is where s is in [0, 1] and |u| <= R.
    const double mz = m3_.z, sp = h0 / mz, sd = hd / mz;
    const Vec2 A(y0.x - sp * m3_.x, y0.y - sp * m3_.y), B(d_.x - sd * m3_.x, d_.y - sd * m3_.y);
    double ts[2] = {-std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity()};
    if (sd != 0.0) {
      ts[0] = -sp / sd;
      ts[1] = (1.0 - sp) / sd;
      if (ts[1] < ts[0]) std::swap(ts[0], ts[1]);
    } else if (sp < 0.0 || sp > 1.0) {
      return;
    }
    const double qa = glm::dot(B, B), qb = glm::dot(A, B), qc = glm::dot(A, A) - R * R;
    double tq[2] = {-std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity()};
    if (qa > 0.0) {
      if (!orderedRoots(qa, qb, qc, tq[0], tq[1])) return;
    } else if (qc > 0.0) {
      return;  // the ray runs along the move, outside the equator's circle
    }
    const double e0 = std::max(ts[0], tq[0]), e1 = std::min(ts[1], tq[1]);
    if (!(e0 <= e1)) return;
    for (int end = 0; end < 2; ++end) {
      if (set[end] || (asked >> end & 1u) == 0) continue;
      const double t = end == 0 ? e0 : e1;
      if (t == ts[end]) {
        // On a pose's cap: the top one (the upper pose's) is the lower half's boundary.
        const double s = sp + sd * t;
        if ((mz > 0.0) == (s > 0.5)) accept(end, t, Vec3(0, 0, 1), kEquator);
        continue;
      }
      // On the equator's swept circle, whose outward normal is tau x m turned outward:
      // (|mz| rho^, -sign(mz) m.rho^).
      const Vec2 u = A + t * B;
      const double len = glm::length(u);
      if (!(len > 0.0)) continue;
      const Vec2 radial = u / len;
      const Vec3 n(std::abs(mz) * radial.x, std::abs(mz) * radial.y,
                   -std::copysign(1.0, mz) * (m3_.x * radial.x + m3_.y * radial.y));
      if (n.z >= -1e-12 * move_length_) accept(end, t, n / glm::length(n), kEquator);
    }
  };

  const SpanHint before = hint != nullptr ? *hint : SpanHint{};
  // The features where the row's previous ray ended, each for the ends that ended there; then
  // every feature for the ends still open and not yet asked of it.
  unsigned tried[kFeatures] = {};
  const auto tryFeature = [&](int feature, unsigned ends) {
    if (feature < 0 || feature >= kFeatures) return;
    asked = ends & ~tried[feature] & (set[0] ? 2u : 3u) & (set[1] ? 1u : 3u);
    if (asked == 0) return;
    tried[feature] |= asked;
    if (feature == kEquator) {
      if (lower_half_) tryEquator();
    } else if (oblique_) {
      tryOblique(feature);
    } else {
      tryPlanar(feature);
    }
  };
  // E first: a closed form that shows itself an end or not, where the whole sweep's end would
  // be a Newton solve on the upper half.
  if (lower_half_) {
    tryFeature(kEquator, 3u);
    if (set[0] && set[1] && inside[0] && inside[1]) {
      // Both ends on E: in the covering part's sweep (see the end); nothing to warm-start.
      if (hint != nullptr) {
        hint->piece[0] = hint->piece[1] = static_cast<std::int8_t>(kEquator);
        hint->has_t = false;
      }
      return Result::Miss;
    }
  }
  if (hint != nullptr) {
    for (int end = 0; end < 2; ++end) {
      const int piece = hint->piece[end];
      tryFeature(piece, (hint->piece[0] == piece ? 1u : 0u) | (hint->piece[1] == piece ? 2u : 0u));
    }
  }
  for (int feature = 0; feature < kFeatures && !(set[0] && set[1]); ++feature) {
    tryFeature(feature, 3u);
  }
  if (hint != nullptr) {
    for (int end = 0; end < 2; ++end) {
      if (found[end] >= 0) hint->piece[end] = static_cast<std::int8_t>(found[end]);
    }
  }
  if (hint != nullptr) {
    hint->has_t = set[0] && set[1];
    if (hint->has_t) advanceHint(*hint, before, lo.t, hi.t);
  }
  if (set[0] && set[1]) {
    // A span with both ends in the covering part's sweep lies in it (convex): it adds nothing.
    if (inside[0] && inside[1]) return Result::Miss;
    return lo.t < hi.t ? Result::Hit : Result::Miss;
  }
  // One end without the other, or a graze: not decided here.
  if (set[0] || set[1] || unsure) return Result::Unsure;
  return Result::Miss;
}

}  // namespace dextwin::sim
