#include "sweep_root_finding.h"

#include "part_distance.h"

#include <cmath>

namespace dextwin::sim {
namespace {

constexpr int kInnerIterations = 120;  // a cap: the bracket halves at least every second step
constexpr int kOuterIterations = 80;   // Newton steps per end (grazing rays converge slowly)
constexpr double kConvergedMm = 1e-13;

}  // namespace

SweepRootFinder::SweepRootFinder(const ConvexPart& part, const Mat3& rotation, const Vec3& from,
                                 const Vec3& move)
    : part_(&part),
      rotation_(rotation),
      inverse_(glm::transpose(rotation)),
      from_(from),
      move_tool_(glm::transpose(rotation) * move) {}

double SweepRootFinder::value(const Vec3& x, Vec3& gradient) const {
  const Vec3 y0 = inverse_ * (x - from_);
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
  Sample a = at(0.0);
  if (!(glm::dot(move_tool_, move_tool_) > 0.0) || a.slope >= 0.0) {
    gradient = rotation_ * a.grad;
    return a.value;
  }
  Sample b = at(1.0);
  if (b.slope <= 0.0) {
    gradient = rotation_ * b.grad;
    return b.value;
  }
  // Illinois regula falsi on the derivative, with a bisection step whenever the bracket fails to
  // halve in two steps: superlinear where phi is smooth, still bracketing where it is kinked.
  const double tiny_slope = 1e-14 * glm::length(move_tool_);
  double wa = a.slope, wb = b.slope;  // the secant's (Illinois-halved) end weights
  int side = 0;
  double width = 1.0;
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
  gradient = rotation_ * (lambda * a.grad + (1.0 - lambda) * b.grad);
  return std::min(a.value, b.value);
}

bool SweepRootFinder::end(Vec3 point, int k, double start, double stop, double dir, double& t,
                          Vec3& n) const {
  t = start;
  point[k] = t;
  Vec3 grad;
  double g = value(point, grad);
  for (int i = 0; i < kOuterIterations && g > kConvergedMm; ++i) {
    const double slope = dir * grad[k];  // dG/dt along the search direction
    if (!(slope < 0.0)) return false;    // G no longer falls: the ray misses
    const double next = t - g / slope * dir;
    if ((next - stop) * dir > 0.0) return false;
    point[k] = next;
    Vec3 grad_next;
    const double g_next = value(point, grad_next);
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

bool SweepRootFinder::intersect(const Vec3& point, int k, double lo, double hi,
                                SweepHit& hit) const {
  if (!end(point, k, lo, hi, 1.0, hit.t0, hit.n0)) return false;
  if (!end(point, k, hi, hit.t0, -1.0, hit.t1, hit.n1)) return false;
  return hit.t0 < hit.t1;
}

}  // namespace dextwin::sim
