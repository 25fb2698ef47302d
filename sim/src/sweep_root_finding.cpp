#include "dextwin/sim/sweep_root_finding.h"

#include "dextwin/sim/part_distance.h"
#include "dextwin/sim/part_sweep.h"

#include <cmath>

namespace dextwin::sim {
namespace {

constexpr int kInnerIterations = 56;  // bisection on [0, 1]: 2^-56 in s
constexpr int kOuterIterations = 80;  // Newton steps per end (grazing rays converge slowly)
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
  Vec3 g;
  const auto at = [&](double s) { return partDistance(*part_, y0 - s * move_tool_, g); };
  // d/ds phi(y0 - s m) = -grad . m; phi is convex in s, so the minimum is where this changes sign.
  double best_s = 0.0;
  if (glm::dot(move_tool_, move_tool_) > 0.0) {
    at(0.0);
    if (-glm::dot(g, move_tool_) < 0.0) {
      at(1.0);
      if (-glm::dot(g, move_tool_) <= 0.0) {
        best_s = 1.0;
      } else {
        double a = 0.0, b = 1.0;
        for (int i = 0; i < kInnerIterations; ++i) {
          const double c = 0.5 * (a + b);
          at(c);
          if (-glm::dot(g, move_tool_) < 0.0)
            a = c;
          else
            b = c;
        }
        // phi may be kinked at the minimum (two face distances equal there): then G's gradient is
        // the mix of the two sides' gradients that keeps d/ds at zero (Danskin's theorem).
        const double va = at(a);
        const Vec3 ga = g;
        const double vb = at(b);
        const Vec3 gb = g;
        const double da = -glm::dot(ga, move_tool_), db = -glm::dot(gb, move_tool_);
        const double lambda = db - da > 0.0 ? std::clamp(db / (db - da), 0.0, 1.0) : 0.5;
        gradient = rotation_ * (lambda * ga + (1.0 - lambda) * gb);
        return std::min(va, vb);
      }
    }
  }
  const double v = at(best_s);
  gradient = rotation_ * g;
  return v;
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
