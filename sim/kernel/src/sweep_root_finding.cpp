#include "sweep_root_finding.h"

#include "part_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

namespace dextwin::sim {
namespace {

constexpr int kInnerIterations = 120;  // a cap: the bracket halves at least every second step
constexpr int kOuterIterations = 80;   // Newton steps per end (grazing rays converge slowly)
constexpr double kConvergedMm = 1e-13;

// One of a frustum's three distance pieces along the move: its value and tool-frame gradient at
// y = y0 - s m, and d/ds.
struct Piece {
  double value = 0, slope = 0;
  Vec3 grad{0.0};
};

// The frustum's distance (part_distance.cpp: the largest of the lateral, bottom and top pieces)
// along y0 - s m, minimised over s in [0, 1] in closed form. The pieces are convex in s: the
// bottom and top linear, the lateral nx |p - s q| + linear. The minimum of their maximum lies at
// an end of [0, 1], at a stationary point of one piece, or where two pieces cross; each is the
// root of at most a quadratic, so the candidates are few and the best of them is the minimum.
double frustumSweepValue(const Frustum& f, const Vec3& y0, const Vec3& m, Vec3& grad) {
  const Vec2 n = glm::normalize(Vec2(f.z1 - f.z0, -(f.r1 - f.r0)));  // (radial, axial), nx > 0
  const Vec2 p(y0.x, y0.y), q(m.x, m.y);
  const double A = glm::dot(q, q), B = glm::dot(p, q), C = glm::dot(p, p);
  const auto pieces = [&](double s, Piece out[3]) {
    const Vec3 y = y0 - s * m;
    const double rho = std::sqrt(y.x * y.x + y.y * y.y);
    const Vec2 u = rho > 0.0 ? Vec2(y.x, y.y) / rho : Vec2(1, 0);
    out[0].value = n.x * (rho - f.r0) + n.y * (y.z - f.z0);
    out[0].grad = Vec3(n.x * u.x, n.x * u.y, n.y);
    out[1].value = f.z0 - y.z;
    out[1].grad = Vec3(0, 0, -1);
    out[2].value = y.z - f.z1;
    out[2].grad = Vec3(0, 0, 1);
    for (int i = 0; i < 3; ++i) out[i].slope = -glm::dot(out[i].grad, m);
  };
  double candidates[8] = {0.0, 1.0};
  int count = 2;
  const auto add = [&](double s) {
    if (s > 0.0 && s < 1.0 && count < 8) candidates[count++] = s;
  };
  // The lateral piece's stationary point: nx (A s - B) / rho(s) = ny m.z, i.e. (A s - B) =
  // k rho(s) with k = ny m.z / nx; squared, (A s - B)^2 (A - k^2) = k^2 (A C - B^2) at the root.
  if (A > 0.0) {
    const double k = n.y * m.z / n.x, det = std::max(0.0, A * C - B * B);
    if (A > k * k) add(B / A + k / A * std::sqrt(det / (A - k * k)));
  }
  // The lateral piece crossing a cap's: nx rho(s) = -(e + f s) with the linear parts' difference
  // e + f s; squared, a quadratic in s whose roots must keep -(e + f s) >= 0.
  const auto crossings = [&](double e, double fs) {
    const double g = -e / n.x, j = -fs / n.x;  // rho(s) = g + j s
    const double a2 = A - j * j, b1 = -2.0 * (B + g * j), c0 = C - g * g;
    const auto keep = [&](double s) {
      if (g + j * s >= 0.0) add(s);
    };
    if (std::abs(a2) < 1e-300) {
      if (b1 != 0.0) keep(-c0 / b1);
      return;
    }
    const double disc = b1 * b1 - 4.0 * a2 * c0;
    if (disc < 0.0) return;
    const double root = std::sqrt(disc);
    // The stable pair: one root from the sum, the other from the product.
    const double qq = -0.5 * (b1 + std::copysign(root, b1));
    if (qq != 0.0) {
      keep(qq / a2);
      keep(c0 / qq);
    } else {
      keep(0.0);
    }
  };
  // lateral - bottom = nx rho - nx r0 + ny (y.z - z0) - (z0 - y.z), with y.z = y0.z - s m.z.
  crossings(-n.x * f.r0 + (n.y + 1.0) * (y0.z - f.z0), -(n.y + 1.0) * m.z);
  // lateral - top = nx rho - nx r0 + ny (y.z - z0) - (y.z - z1).
  crossings(-n.x * f.r0 + n.y * (y0.z - f.z0) - (y0.z - f.z1), -(n.y - 1.0) * m.z);

  // The candidates' values alone (the gradients only at the best).
  const auto valueAt = [&](double s) {
    const double rho = std::sqrt(std::max(0.0, (A * s - 2.0 * B) * s + C));
    const double z = y0.z - s * m.z;
    return std::max({n.x * (rho - f.r0) + n.y * (z - f.z0), f.z0 - z, z - f.z1});
  };
  double best = std::numeric_limits<double>::infinity(), best_s = 0.0;
  for (int c = 0; c < count; ++c) {
    const double v = valueAt(candidates[c]);
    if (v < best) {
      best = v;
      best_s = candidates[c];
    }
  }
  Piece at[3];
  pieces(best_s, at);
  // The active pieces; where two meet with slopes of opposite signs the gradient is the mix that
  // keeps d/ds at zero (Danskin's theorem), as in the iterative method.
  const double tie = 1e-12 * std::max(1.0, std::abs(best));
  int first = -1, second = -1;
  for (int i = 0; i < 3; ++i) {
    if (at[i].value < best - tie) continue;
    if (first < 0) {
      first = i;
    } else if (second < 0) {
      second = i;
    }
  }
  if (second < 0 || !(at[first].slope * at[second].slope < 0.0)) {
    // One piece, or a kink that is not the minimum over s: the first active piece, in
    // partDistance's order (lateral, bottom, top).
    grad = at[first].grad;
    return best;
  }
  const double lambda = at[second].slope / (at[second].slope - at[first].slope);
  grad = lambda * at[first].grad + (1.0 - lambda) * at[second].grad;
  return best;
}

}  // namespace

SweepRootFinder::SweepRootFinder(const ConvexPart& part, const Mat3& rotation, const Vec3& from,
                                 const Vec3& move, int ray_axis)
    : part_(&part),
      rotation_(rotation),
      inverse_(glm::transpose(rotation)),
      from_(from),
      move_tool_(glm::transpose(rotation) * move),
      ray_axis_(ray_axis) {
  Vec3 axis(0.0);
  axis[ray_axis] = 1.0;
  if (const auto* f = std::get_if<Frustum>(&part.shape)) {
    frustum_.emplace(*f, inverse_ * axis, move_tool_);
  } else if (const auto* t = std::get_if<TorusDisk>(&part.shape);
             t != nullptr && t->a > 0.0 && TorusSweep::conditioned(move_tool_)) {
    torus_.emplace(*t, inverse_ * axis, move_tool_, part.covered_above);
  }
}

double SweepRootFinder::value(const Vec3& x, Vec3& gradient, double* s_hint) const {
  const Vec3 y0 = inverse_ * (x - from_);
  if (const auto* f = std::get_if<Frustum>(&part_->shape)) {
    Vec3 grad;
    const double g = frustumSweepValue(*f, y0, move_tool_, grad);
    gradient = rotation_ * grad;
    return g;
  }
  // phi(y0 - s m) and its gradient at s; d/ds = -grad . m, monotone since phi is convex, so the
  // minimum over [0, 1] is where the derivative changes sign.
  struct Sample {
    double s, value, slope;
    Vec3 grad;
  };
  const auto at = [&](double s) {
    Sample q{s, 0.0, 0.0, Vec3(0.0)};
    q.value = partDistance(*part_, y0 - s * move_tool_, q.grad);
    q.slope = -glm::dot(q.grad, move_tool_);
    return q;
  };
  Sample a{}, b{};
  bool bracketed = false;
  if (s_hint != nullptr && *s_hint > 0.0 && *s_hint < 1.0) {
    constexpr double kHintBracket = 1e-3;
    a = at(std::max(0.0, *s_hint - kHintBracket));
    b = at(std::min(1.0, *s_hint + kHintBracket));
    bracketed = a.slope < 0.0 && b.slope > 0.0;
  }
  if (!bracketed) {
    a = at(0.0);
    if (!(glm::dot(move_tool_, move_tool_) > 0.0) || a.slope >= 0.0) {
      if (s_hint != nullptr) *s_hint = 0.0;
      gradient = rotation_ * a.grad;
      return a.value;
    }
    b = at(1.0);
    if (b.slope <= 0.0) {
      if (s_hint != nullptr) *s_hint = 1.0;
      gradient = rotation_ * b.grad;
      return b.value;
    }
  }
  // Illinois regula falsi on the derivative, with a bisection step whenever the bracket fails to
  // halve in two steps: superlinear where phi is smooth, still bracketing where it is kinked.
  const double tiny_slope = 1e-14 * glm::length(move_tool_);
  double wa = a.slope, wb = b.slope;  // the secant's (Illinois-halved) end weights
  int side = 0;
  double width = b.s - a.s;
  for (int i = 0; i < kInnerIterations && b.s - a.s > 1e-15; ++i) {
    double c = (a.s * wb - b.s * wa) / (wb - wa);
    if (i % 2 == 1) {
      if (b.s - a.s > 0.5 * width) c = 0.5 * (a.s + b.s);
      width = b.s - a.s;
    }
    if (!(c > a.s && c < b.s)) c = 0.5 * (a.s + b.s);
    const Sample m = at(c);
    if (std::abs(m.slope) <= tiny_slope) {
      a = b = m;
      break;
    }
    if (m.slope < 0.0) {
      a = m;
      wa = m.slope;
      if (side == -1) wb *= 0.5;
      side = -1;
    } else {
      b = m;
      wb = m.slope;
      if (side == 1) wa *= 0.5;
      side = 1;
    }
  }
  // phi may be kinked at the minimum (two face distances equal there): then G's gradient is the
  // mix of the two sides' gradients that keeps d/ds at zero (Danskin's theorem).
  const double lambda =
      b.slope - a.slope > 0.0 ? std::clamp(b.slope / (b.slope - a.slope), 0.0, 1.0) : 0.5;
  if (s_hint != nullptr) *s_hint = 0.5 * (a.s + b.s);
  gradient = rotation_ * (lambda * a.grad + (1.0 - lambda) * b.grad);
  return std::min(a.value, b.value);
}

bool SweepRootFinder::end(Vec3 point, int k, double start, double stop, double dir, double& t,
                          Vec3& n) const {
  t = start;
  point[k] = t;
  Vec3 grad;
  double s_hint = -1.0;  // the minimising s moves little between Newton steps
  double g = value(point, grad, &s_hint);
  for (int i = 0; i < kOuterIterations && g > kConvergedMm; ++i) {
    const double slope = dir * grad[k];  // dG/dt along the search direction
    if (!(slope < 0.0)) return false;    // G no longer falls: the ray misses
    const double next = t - g / slope * dir;
    if ((next - stop) * dir > 0.0) return false;
    point[k] = next;
    Vec3 grad_next;
    const double g_next = value(point, grad_next, &s_hint);
    if (g_next < -1e-9) {
      // Rounding made the step overshoot: bisect between the last outside point and this one.
      double out = t, in = next;
      for (int j = 0; j < 60 && std::abs(in - out) > 1e-14; ++j) {
        const double mid = 0.5 * (out + in);
        point[k] = mid;
        if (value(point, grad_next) > 0.0)
          out = mid;
        else
          in = mid;
      }
      t = in;
      point[k] = t;
      value(point, n);
      n = glm::normalize(n);
      return true;
    }
    if (std::abs(next - t) < 1e-15 * std::max(1.0, std::abs(t))) {
      t = next;
      g = g_next;
      grad = grad_next;
      break;
    }
    t = next;
    g = g_next;
    grad = grad_next;
  }
  if (g > 1e-9) return false;  // stalled at a graze without touching
  n = glm::normalize(grad);
  return true;
}

double SweepRootFinder::outsideStart(Vec3 point, int k, double guess, double bound, double dir,
                                     double margin) const {
  // dir: the direction the end's search runs (+1 from below for the lower end, -1 from above).
  for (int i = 0; i < 6; ++i) {
    const double t = guess - dir * margin;
    if ((t - bound) * dir <= 0.0) return bound;
    point[k] = t;
    Vec3 grad;
    if (value(point, grad) > 1e3 * kConvergedMm && dir * grad[k] < 0.0) return t;
    margin *= 4.0;
  }
  return bound;
}

bool SweepRootFinder::intersect(const Vec3& point, double lo, double hi, SweepHit& hit,
                                Row* row) const {
  const SweepHit* near = row != nullptr ? row->near : nullptr;
  SpanHint* hint = row != nullptr ? &row->hint : nullptr;
  const int k = ray_axis_;
  if (frustum_ || torus_) {
    // In closed form; the normals are the surfaces' at the ends, G's gradient on edges.
    Vec3 p = point;
    p[k] = 0.0;
    const Vec3 y0 = inverse_ * (p - from_);
    SweepEnd a, b;
    const auto normalAt = [&](const SweepEnd& end) {
      if (row != nullptr && !(end.t > row->need.lo && end.t < row->need.hi)) return Vec3(0.0);
      if (!end.edge) return rotation_ * end.n;
      Vec3 q = p, grad;
      q[k] = end.t;
      value(q, grad);
      return glm::normalize(grad);
    };
    const auto hitFrom = [&] {
      hit.t0 = a.t;
      hit.t1 = b.t;
      hit.n0 = normalAt(a);
      hit.n1 = normalAt(b);
      return true;
    };
    if (frustum_) return frustum_->span(y0, a, b, hint, row ? row->need : Need{}) && hitFrom();
    switch (torus_->span(y0, a, b, hint)) {
      case TorusSweep::Result::Hit:
        return hitFrom();
      case TorusSweep::Result::Miss:
        return false;
      case TorusSweep::Result::Unsure:
        break;  // a graze: the iteration below decides
    }
  }
  const double margin = row != nullptr ? row->margin : 0.0;
  const double start_lo = near ? outsideStart(point, k, near->t0, lo, 1.0, margin) : lo;
  if (!end(point, k, start_lo, hi, 1.0, hit.t0, hit.n0)) return false;
  const double start_hi = near ? outsideStart(point, k, near->t1, hi, -1.0, margin) : hi;
  if (!end(point, k, start_hi, hit.t0, -1.0, hit.t1, hit.n1)) return false;
  if (row != nullptr) {
    if (!(hit.t0 > row->need.lo && hit.t0 < row->need.hi)) hit.n0 = Vec3(0.0);
    if (!(hit.t1 > row->need.lo && hit.t1 < row->need.hi)) hit.n1 = Vec3(0.0);
  }
  return hit.t0 < hit.t1;
}

}  // namespace dextwin::sim
