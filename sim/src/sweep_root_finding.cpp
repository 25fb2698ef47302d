#include "dextwin/sim/sweep_root_finding.h"

#include "dextwin/sim/part_distance.h"
#include "dextwin/sim/part_sweep.h"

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
        // Illinois regula falsi on the derivative (monotone in s), with a bisection step whenever
        // the bracket fails to halve in two steps: superlinear where phi is smooth, bracketing
        // where it is kinked.
        const double dm = glm::length(move_tool_);
        double a = 0.0, b = 1.0;
        at(0.0);
        double da = -glm::dot(g, move_tool_);
        at(1.0);
        double db = -glm::dot(g, move_tool_);
        int side = 0;
        double width = 1.0;
        for (int i = 0; i < kInnerIterations && b - a > 1e-15; ++i) {
          double c = (a * db - b * da) / (db - da);
          if (i % 2 == 1) {
            if (b - a > 0.5 * width) c = 0.5 * (a + b);
            width = b - a;
          }
          if (!(c > a && c < b)) c = 0.5 * (a + b);
          at(c);
          const double dc = -glm::dot(g, move_tool_);
          if (std::abs(dc) <= 1e-14 * dm) {
            a = b = c;
            break;
          }
          if (dc < 0.0) {
            a = c;
            da = dc;
            if (side == -1) db *= 0.5;
            side = -1;
          } else {
            b = c;
            db = dc;
            if (side == 1) da *= 0.5;
            side = 1;
          }
        }
        // phi may be kinked at the minimum (two face distances equal there): then G's gradient is
        // the mix of the two sides' gradients that keeps d/ds at zero (Danskin's theorem).
        const double va = at(a);
        const Vec3 ga = g;
        const double vb = at(b);
        const Vec3 gb = g;
        const double sa = -glm::dot(ga, move_tool_), sb = -glm::dot(gb, move_tool_);
        const double lambda = sb - sa > 0.0 ? std::clamp(sb / (sb - sa), 0.0, 1.0) : 0.5;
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
