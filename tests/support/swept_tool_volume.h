// The exact volume a revolved end mill removes from a box's top in one straight horizontal move,
// the tool tilted across the move or along it (a lead angle), for tests of the removed volume at
// any lattice alignment (no mesh boolean needed).
//
// With the move along x and the axis a = (0, -sin theta, cos theta), the tool K keeps its
// meridian profile (|rho| <= r(s), s from the tip along a) in the y-z plane, and the top's
// half-space H = {z < top} is a product with the x line. So (K sweep) cut by H is
// (K cut by H) swept, whose volume is vol(K cut by H) + L area(profile cut by H): both are
// integrals over s of closed forms (a disk's segment, a chord's length), done here by adaptive
// Gauss-Kronrod to 1e-12. Tilted along the move, a = (sin theta, 0, cos theta), the second term's
// area is that of the tool seen along x instead: the union of its sections' images, ellipses of
// half-width r(s) and half-height r(s) sin(theta) about the axis point's depth, whose half-width
// at each depth is a maximum over s (golden-section search: the sections' squared half-widths
// are concave in s for these tools), integrated by tanh-sinh between the depths where the
// maximising section changes regime. Valid while the swept tool stays inside the box's other
// faces.
#pragma once

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/quadrature/tanh_sinh.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

namespace dextwin::sim {

struct RevolvedProfile {
  std::function<double(double)> radius_mm;  // r(s), s in [0, length_mm] from the tip
  double length_mm = 0;
  double kink_mm = 0;  // where r(s) stops being smooth (0: nowhere inside)
};

inline RevolvedProfile flatProfile(double R, double length) {
  return {[R](double) { return R; }, length, 0};
}
inline RevolvedProfile ballProfile(double R, double length) {
  return {[R](double s) { return s < R ? std::sqrt(std::max(0.0, s * (2 * R - s))) : R; }, length,
          R};
}
inline RevolvedProfile bullNoseProfile(double R, double rc, double length) {
  return {[R, rc](double s) {
            return s < rc ? R - rc + std::sqrt(std::max(0.0, s * (2 * rc - s))) : R;
          },
          length, rc};
}
inline RevolvedProfile taperedProfile(double r0, double half_angle_rad, double length) {
  const double t = std::tan(half_angle_rad);
  return {[r0, t](double s) { return r0 + s * t; }, length, 0};
}

// Removed by the tool (tip at depth_mm below the top along z, axis tilted by theta_rad in the
// y-z plane) moving length_mm along x.
inline double sweptRemovedMm3(const RevolvedProfile& p, double theta_rad, double depth_mm,
                              double length_mm) {
  const double c = std::cos(theta_rad), sn = std::sin(theta_rad);
  // Below the top: rho sin(theta) < depth - s cos(theta), rho along the tilt direction.
  const auto chord = [&](double s) {
    const double r = p.radius_mm(s), m = depth_mm - s * c;
    if (sn == 0.0) return m > 0 ? 2 * r : 0.0;
    return std::clamp(m / sn + r, 0.0, 2 * r);
  };
  const auto segment = [&](double s) {
    const double r = p.radius_mm(s), m = depth_mm - s * c;
    if (sn == 0.0) return m > 0 ? std::numbers::pi * r * r : 0.0;
    const double d = m / sn;  // the disk's part with rho < d
    if (d <= -r) return 0.0;
    if (d >= r) return std::numbers::pi * r * r;
    return r * r * std::acos(-d / r) + d * std::sqrt(r * r - d * d);
  };
  // Break the integrals where they are not smooth: r(s)'s kink and where the top's plane starts
  // or stops cutting the disk (found by sampling and bisection), and take the sqrt-like start of
  // a rounded tip away with s = u^2.
  const auto state = [&](double s) {
    const double r = p.radius_mm(s), m = depth_mm - s * c;
    if (sn == 0.0) return m > 0 ? 2 : 0;
    const double d = m / sn;
    return d <= -r ? 0 : d >= r ? 2 : 1;
  };
  std::vector<double> breaks{0.0, p.length_mm};
  if (p.kink_mm > 0 && p.kink_mm < p.length_mm) breaks.push_back(p.kink_mm);
  constexpr int kSamples = 4000;
  for (int i = 0; i < kSamples; ++i) {
    double lo = p.length_mm * i / kSamples, hi = p.length_mm * (i + 1) / kSamples;
    if (state(lo) == state(hi)) continue;
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      (state(mid) == state(lo) ? lo : hi) = mid;
    }
    breaks.push_back(0.5 * (lo + hi));
  }
  std::sort(breaks.begin(), breaks.end());
  const auto integrate = [&](const std::function<double(double)>& f) {
    using GK = boost::math::quadrature::gauss_kronrod<double, 31>;
    double total = 0;
    for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
      const double a = breaks[i], b = breaks[i + 1];
      if (!(b > a)) continue;
      if (a == 0.0 && p.kink_mm > 0) {
        const auto g = [&](double u) { return f(u * u) * 2 * u; };
        total += GK::integrate(g, 0.0, std::sqrt(b), 12, 1e-12);
      } else {
        total += GK::integrate(f, a, b, 12, 1e-12);
      }
    }
    return total;
  };
  return integrate(segment) + length_mm * integrate(chord);
}

// Removed by the tool (tip at depth_mm below the top along z, axis tilted by theta_rad toward +x,
// 0 < theta_rad < pi / 2) moving length_mm along x.
inline double sweptRemovedLeadMm3(const RevolvedProfile& p, double theta_rad, double depth_mm,
                                  double length_mm) {
  const double c = std::cos(theta_rad), sn = std::sin(theta_rad);
  const double volume = sweptRemovedMm3(p, theta_rad, depth_mm, 0.0);  // vol(K cut by H)
  // Golden-section maximum of a concave f on [a, b].
  const auto maximum = [](const auto& f, double a, double b, double* arg) {
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x0 = b - g * (b - a), x1 = a + g * (b - a), f0 = f(x0), f1 = f(x1);
    for (int i = 0; i < 120 && b - a > 1e-15 * std::max(1.0, std::abs(b)); ++i) {
      if (f0 < f1) {
        a = x0, x0 = x1, f0 = f1, x1 = a + g * (b - a), f1 = f(x1);
      } else {
        b = x1, x1 = x0, f1 = f0, x0 = b - g * (b - a), f0 = f(x0);
      }
    }
    double best = f(0.5 * (a + b)), at = 0.5 * (a + b);
    for (const double x : {a, b}) {
      if (const double v = f(x); v > best) best = v, at = x;
    }
    if (arg != nullptr) *arg = at;
    return best;
  };
  // The pieces of [0, length] on which r(s) is smooth.
  std::vector<double> pieces{0.0};
  if (p.kink_mm > 0 && p.kink_mm < p.length_mm) pieces.push_back(p.kink_mm);
  pieces.push_back(p.length_mm);
  // The squared half-width at depth w of the section at s (axis point at depth depth - s c), its
  // maximum over s, and which piece (or piece end) gives it.
  const auto best = [&](double w, int* regime) {
    const auto g = [&](double s) {
      const double r = p.radius_mm(s), dz = (w - (depth_mm - s * c)) / sn;
      return r * r - dz * dz;
    };
    double top = -std::numeric_limits<double>::infinity(), at = 0.0;
    for (std::size_t i = 0; i + 1 < pieces.size(); ++i) {
      double arg;
      const double v = maximum(g, pieces[i], pieces[i + 1], &arg);
      if (v > top) top = v, at = arg;
    }
    if (regime != nullptr) {
      *regime = 0;
      for (const double q : pieces) {
        *regime += at > q + 1e-9 ? 2 : (at >= q - 1e-9 ? 1 : 0);
      }
    }
    return top;
  };
  // Depths from the top down to the tool's lowest point (the deepest point of any section).
  double w_bottom = 0;
  for (std::size_t i = 0; i + 1 < pieces.size(); ++i) {
    w_bottom =
        std::max(w_bottom, maximum([&](double s) { return depth_mm - s * c + p.radius_mm(s) * sn; },
                                   pieces[i], pieces[i + 1], nullptr));
  }
  std::vector<double> breaks{0.0, std::min(depth_mm, w_bottom), w_bottom};
  constexpr int kSamples = 2000;
  const auto regimeAt = [&](double w) {
    int regime = 0;
    best(w, &regime);
    return regime;
  };
  for (int i = 0; i < kSamples; ++i) {
    double lo = w_bottom * i / kSamples, hi = w_bottom * (i + 1) / kSamples;
    const int r0 = regimeAt(lo);
    if (r0 == regimeAt(hi)) continue;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (regimeAt(mid) == r0 ? lo : hi) = mid;
    }
    breaks.push_back(0.5 * (lo + hi));
  }
  std::sort(breaks.begin(), breaks.end());
  boost::math::quadrature::tanh_sinh<double> quadrature;
  double area = 0;
  for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
    if (!(breaks[i + 1] > breaks[i])) continue;
    area += quadrature.integrate(
        [&](double w) { return 2.0 * std::sqrt(std::max(0.0, best(w, nullptr))); }, breaks[i],
        breaks[i + 1], 1e-13);
  }
  return volume + length_mm * area;
}

}  // namespace dextwin::sim
