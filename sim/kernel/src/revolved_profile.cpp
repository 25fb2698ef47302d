#include "revolved_profile.h"

#include <cmath>

namespace dextwin::sim {
namespace {

Vec2 lateralNormal(const Frustum& f) {
  return glm::normalize(Vec2(f.z1 - f.z0, -(f.r1 - f.r0)));
}

}  // namespace

bool axialSpan(const Frustum& f, double delta, AxialSpan& out) {
  const double rmin = std::min(f.r0, f.r1);
  const double rmax = std::max(f.r0, f.r1);
  if (delta <= rmin) {
    out = {f.z0, f.z1, Vec2(0, -1), Vec2(0, 1)};
    return true;
  }
  if (delta >= rmax) return false;  // at most a rim circle: no volume
  const double z = f.z0 + (delta - f.r0) * (f.z1 - f.z0) / (f.r1 - f.r0);
  if (f.r1 > f.r0) {
    out = {z, f.z1, lateralNormal(f), Vec2(0, 1)};
  } else {
    out = {f.z0, z, Vec2(0, -1), lateralNormal(f)};
  }
  return out.lo < out.hi;
}

bool axialSpan(const TorusDisk& t, double delta, AxialSpan& out) {
  if (delta <= t.a) {
    out = {t.zc - t.r, t.zc + t.r, Vec2(0, -1), Vec2(0, 1)};
    return t.r > 0.0;
  }
  const double d = delta - t.a;
  if (d >= t.r) return false;
  const double w = std::sqrt((t.r - d) * (t.r + d));
  out = {t.zc - w, t.zc + w, Vec2(d, -w) / t.r, Vec2(d, w) / t.r};
  return true;
}

bool radiusAt(const Frustum& f, double zeta, double& rho, Vec2& normal) {
  if (zeta < f.z0 || zeta > f.z1) return false;
  rho = f.r0 + (f.r1 - f.r0) * (zeta - f.z0) / (f.z1 - f.z0);
  normal = lateralNormal(f);
  return rho > 0.0;
}

bool radiusAt(const TorusDisk& t, double zeta, double& rho, Vec2& normal) {
  const double d = zeta - t.zc;
  if (std::abs(d) > t.r) return false;
  const double w = std::sqrt((t.r - d) * (t.r + d));
  rho = t.a + w;
  normal = Vec2(w, d) / t.r;
  return rho > 0.0;
}

bool maxRadius(const Frustum& f, double za, double zb, double& rho, double& zeta) {
  const double lo = std::max(za, f.z0);
  const double hi = std::min(zb, f.z1);
  if (lo > hi) return false;
  Vec2 n;
  const bool upper = f.r1 >= f.r0;
  zeta = upper ? hi : lo;
  if (f.r1 == f.r0) zeta = 0.5 * (lo + hi);
  return radiusAt(f, zeta, rho, n);
}

bool maxRadius(const TorusDisk& t, double za, double zb, double& rho, double& zeta) {
  const double lo = std::max(za, t.zc - t.r);
  const double hi = std::min(zb, t.zc + t.r);
  if (lo > hi) return false;
  zeta = std::clamp(t.zc, lo, hi);
  Vec2 n;
  return radiusAt(t, zeta, rho, n);
}

}  // namespace dextwin::sim
