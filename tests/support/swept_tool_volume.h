// The exact volume a revolved end mill removes from a box's top in one straight horizontal move
// whose direction is perpendicular to the plane the tool is tilted in, for tests of the removed
// volume at any lattice alignment (no mesh boolean needed).
//
// With the move along x and the axis a = (0, -sin theta, cos theta), the tool K keeps its
// meridian profile (|rho| <= r(s), s from the tip along a) in the y-z plane, and the top's
// half-space H = {z < top} is a product with the x line. So (K sweep) cut by H is
// (K cut by H) swept, whose volume is vol(K cut by H) + L area(profile cut by H): both are
// integrals over s of closed forms (a disk's segment, a chord's length), done here by adaptive
// Gauss-Kronrod to 1e-12. Valid while the swept tool stays inside the box's other faces.
#pragma once

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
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

}  // namespace dextwin::sim
