#include "torus_sweep.h"

#include <algorithm>
#include <cmath>

namespace dextwin::sim {
namespace {

constexpr int kNewtonSteps = 60;
constexpr double kConvergedMm = 1e-13;
constexpr int kFeatures = 6;  // faces +r, -r; edges +a, -a; round ends at pose 0, 1
// A warm start lies this fraction of the part's reach outside the previous ray's end.
constexpr double kWarmMargin = 0.05;

}  // namespace

bool TorusSweep::applies(const Vec3& m) {
  return std::abs(m.z) <= 1e-12 * glm::length(m);
}

TorusSweep::TorusSweep(const TorusDisk& torus, const Vec3& d, const Vec3& m)
    : torus_(torus), d_(d), m_(m.x, m.y), len_(glm::length(Vec2(m.x, m.y))) {
  e_ = len_ > 0.0 ? m_ / len_ : Vec2(1, 0);
  n_ = Vec2(-e_.y, e_.x);
  sd_ = d.x * e_.x + d.y * e_.y;
  td_ = d.x * n_.x + d.y * n_.y;
}

TorusSweep::Result TorusSweep::span(const Vec3& y0, SweepEnd& lo, SweepEnd& hi,
                                    SpanHint* hint) const {
  const double a = torus_.a, r = torus_.r;
  // The ray in the stadium's coordinates: along the move, across it, and above the disk's plane.
  const double s0 = y0.x * e_.x + y0.y * e_.y, q0 = y0.x * n_.x + y0.y * n_.y;
  const double h0 = y0.z - torus_.zc, hd = d_.z;
  const double scale = std::max({1.0, std::abs(s0), std::abs(q0), std::abs(h0), a + r, len_});
  const double tol = 1e-11 * scale;  // a crossing this close to a feature's border belongs to it

  SweepEnd* out[2] = {&lo, &hi};
  bool set[2] = {false, false};
  int found[2] = {-1, -1};
  bool unsure = false;
  const auto accept = [&](int end, double t, const Vec3& n, int feature) {
    if (set[end]) return;
    out[end]->t = t;
    out[end]->n = n;
    out[end]->edge = false;
    set[end] = true;
    found[end] = feature;
  };
  // The in-plane distance from the ray's point at t to the move's segment.
  const auto planeDistance = [&](double t) {
    const double s = s0 + sd_ * t, q = q0 + td_ * t;
    const double ds = s < 0.0 ? s : (s > len_ ? s - len_ : 0.0);
    return std::sqrt(ds * ds + q * q);
  };

  const auto tryFeature = [&](int feature) {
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
        const double disc = B * B - A * C;
        if (disc < 0.0) return;
        const double q = -(B + std::copysign(std::sqrt(disc), B));
        double ta = q / A, tb = q != 0.0 ? C / q : ta;
        if (tb < ta) std::swap(ta, tb);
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
        // A round end: the part at pose 0 or 1. Its distance is convex, so Newton's method from
        // the ray's entry into (exit from) its bounding sphere runs monotonically to the crossing.
        if (feature == 5 && len_ == 0.0) return;
        const Vec2 c = feature == 4 ? Vec2(0.0) : m_;
        const Vec3 w0(y0.x - c.x, y0.y - c.y, h0);
        const double reach = a + r;
        const double B = glm::dot(w0, d_), C = glm::dot(w0, w0) - reach * reach;
        const double disc = B * B - C;
        if (disc < 0.0) return;
        const double root = std::sqrt(disc);
        for (int end = 0; end < 2; ++end) {
          if (set[end]) continue;
          const double dir = end == 0 ? 1.0 : -1.0;
          double t = -B - dir * root;
          bool converged = false, missed = false;
          Vec3 w;
          double rho = 0, q = 0, dist = 0;
          const auto distanceAt = [&](double at) {
            w = w0 + at * d_;
            rho = std::sqrt(w.x * w.x + w.y * w.y);
            q = std::max(0.0, rho - a);
            dist = std::sqrt(q * q + w.z * w.z);
            return dist - r;
          };
          const auto slopeAt = [&] {
            const double dq = rho > a ? (w.x * d_.x + w.y * d_.y) / rho : 0.0;
            return (q * dq + w.z * d_.z) / dist;
          };
          // The previous ray's end on this feature, moved out a little, is a closer start if it
          // is outside and the distance falls from it toward the part.
          if (hint != nullptr && hint->has_t && hint->piece[end] == feature) {
            const double start = hint->t[end] - dir * kWarmMargin * reach;
            if ((start - t) * dir > 0.0 && distanceAt(start) > kConvergedMm &&
                dir * slopeAt() < 0.0) {
              t = start;
            }
          }
          for (int i = 0; i < kNewtonSteps; ++i) {
            const double g = distanceAt(t);
            if (g <= kConvergedMm) {
              converged = true;
              break;
            }
            const double slope = slopeAt();
            if (!(dir * slope < 0.0)) {
              missed = true;  // the distance no longer falls: the ray passes the part
              break;
            }
            t -= g / slope;
          }
          if (missed) continue;
          if (!converged) {
            unsure = true;  // a graze, converging slowly
            continue;
          }
          // Its own round end is the nearest feature: beyond the move's end, off the face.
          const double s = s0 + sd_ * t;
          if (len_ > 0.0 && (feature == 4 ? s > tol : s < len_ - tol)) continue;
          if (rho < a - tol || !(dist > 0.0)) continue;
          const Vec3 n(q * w.x / rho, q * w.y / rho, w.z);
          accept(end, t, n / glm::length(n), feature);
        }
        return;
      }
    }
  };

  unsigned tried = 0;
  const auto tryOnce = [&](int feature) {
    if (feature < 0 || feature >= kFeatures || (tried >> feature & 1u) != 0) return;
    tried |= 1u << feature;
    tryFeature(feature);
  };
  if (hint != nullptr) {
    tryOnce(hint->piece[0]);
    if (!set[1]) tryOnce(hint->piece[1]);
  }
  for (int feature = 0; feature < kFeatures && !(set[0] && set[1]); ++feature) tryOnce(feature);
  if (hint != nullptr) {
    for (int end = 0; end < 2; ++end) {
      if (found[end] >= 0) hint->piece[end] = static_cast<std::int8_t>(found[end]);
    }
    hint->has_t = set[0] && set[1];
    if (hint->has_t) {
      hint->t[0] = lo.t;
      hint->t[1] = hi.t;
    }
  }
  if (set[0] && set[1]) return lo.t < hi.t ? Result::Hit : Result::Miss;
  // One end without the other, or a graze: not decided here.
  if (set[0] || set[1] || unsure) return Result::Unsure;
  return Result::Miss;
}

}  // namespace dextwin::sim
