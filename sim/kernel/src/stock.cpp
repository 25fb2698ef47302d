#include "dextwin/sim/kernel/stock.h"

#include <cmath>
#include <numbers>

namespace dextwin::sim {
namespace {

// Parameter range of the line o + t e_k inside an infinite cylinder (axis through c along unit a,
// radius r): returns false when the line misses; `all` when the line runs inside, parallel to a.
bool lineInCylinder(const Vec3& o, int k, const Vec3& c, const Vec3& a, double r, double& t0,
                    double& t1, bool& all) {
  const Vec3 w = o - c;
  const Vec3 w_perp = w - glm::dot(w, a) * a;
  const Vec3 d_perp = axisVector(k) - a[k] * a;
  const double qa = glm::dot(d_perp, d_perp);
  const double qb = glm::dot(w_perp, d_perp);
  const double qc = glm::dot(w_perp, w_perp) - r * r;
  all = false;
  if (qa < 1e-24) {
    all = qc <= 0.0;
    return all;
  }
  const double disc = qb * qb - qa * qc;
  if (disc < 0.0) return false;
  const double s = std::sqrt(disc);
  // Numerically stable roots.
  const double q = -(qb + std::copysign(s, qb));
  if (q == 0.0) {
    t0 = t1 = 0.0;
  } else {
    t0 = q / qa;
    t1 = qc / q;
    if (t0 > t1) std::swap(t0, t1);
  }
  return true;
}

Vec3 radialNormal(const Vec3& p, const Vec3& c, const Vec3& a) {
  const Vec3 w = p - c;
  const Vec3 q = w - glm::dot(w, a) * a;
  const double l = glm::length(q);
  return l > 0.0 ? q / l : Vec3(0.0);
}

// The fast paths below, for a cylinder whose axis is exactly a lattice axis j (the other two
// components zero), do the general path's arithmetic with the terms that are exactly zero left
// out: every double they return equals the general path's (up to the sign of a zero, which no
// consumer can tell: quantize, encodeNormal and comparisons treat -0 as 0); stock_test.cpp holds
// the previous implementation and compares them. A turned part's stock is such a cylinder.

// The ray along j: the slab gives the span when the ray lies within the radius (bore: outside
// the inner radius).
int alongAxisSpans(const CylinderShape& cyl, int k, const Vec3& point, StockSpan out[2]) {
  const Vec3& c = cyl.base_center_mm;
  const int u = axisU(k), v = axisV(k);
  const double sigma = cyl.axis[k];  // +-1
  const double wu = point[u] - c[u], wv = point[v] - c[v];
  const double r2 = wu * wu + wv * wv;  // the general path's |w_perp|^2
  if (!(r2 - cyl.radius_mm * cyl.radius_mm <= 0.0)) return 0;
  if (cyl.inner_radius_mm > 0.0 && r2 - cyl.inner_radius_mm * cyl.inner_radius_mm <= 0.0) return 0;
  const double w_a = sigma * (point[k] - c[k]) - sigma * point[k];
  StockSpan span{(0.0 - w_a) / sigma, (cyl.length_mm - w_a) / sigma,
                 -cyl.axis,           cyl.axis,
                 kCylinderBase,       kCylinderTop};
  if (span.t0 > span.t1) {
    std::swap(span.t0, span.t1);
    std::swap(span.tag0, span.tag1);
    std::swap(span.n0, span.n1);
  }
  out[0] = span;
  return 1;
}

// Roots c0 <= c1 of t^2 + 2 b t + qc = 0 for a ray across the axis, as lineInCylinder finds them
// with qa = 1 and qb = b; false when the line misses.
bool acrossRoots(double b, double qc, double& c0, double& c1) {
  const double disc = b * b - qc;
  if (disc < 0.0) return false;
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  if (q == 0.0) {
    c0 = c1 = 0.0;
  } else {
    c0 = q;
    c1 = qc / q;
    if (c0 > c1) std::swap(c0, c1);
  }
  return true;
}

// A ray along k across the axis j: the slab is a condition on the ray's j coordinate; the circle
// lies in the plane of k and m, the third axis. `wk` = -c_k is the circle centre's offset along
// the ray (with the general path's sign of zero: it decides copysign), `wm` the ray's across it.
int acrossAxisSpans(const CylinderShape& cyl, int j, int k, const Vec3& point, StockSpan out[2]) {
  const Vec3& c = cyl.base_center_mm;
  const int m = 3 - j - k;
  const double w_a = cyl.axis[j] * (point[j] - c[j]);
  if (w_a < 0.0 || w_a > cyl.length_mm) return 0;
  const double wk = 0.0 - c[k], wm = point[m] - c[m];
  const double wm2 = wm * wm;
  const double sum = wk * wk + wm2;
  double c0, c1;
  if (!acrossRoots(wk, sum - cyl.radius_mm * cyl.radius_mm, c0, c1)) return 0;
  if (!(c0 < c1)) return 0;
  // radialNormal at t: (t - c_k, wm) / its length, in the k and m components (the axis' own
  // component 0).
  const auto radial = [&](double t) {
    const double dk = t - c[k];
    const double l = std::sqrt(dk * dk + wm2);
    Vec3 n(0.0);
    if (l > 0.0) {
      n[k] = dk / l;
      n[m] = wm / l;
    }
    return n;
  };
  StockSpan span;
  span.t0 = c0;
  span.t1 = c1;
  span.tag0 = span.tag1 = kCylinderSide;
  const double d0 = c0 - c[k], d1 = c1 - c[k];
  const double l0 = std::sqrt(d0 * d0 + wm2), l1 = std::sqrt(d1 * d1 + wm2);
  if (l0 > 0.0) {
    span.n0[k] = d0 / l0;
    span.n0[m] = wm / l0;
  }
  if (l1 > 0.0) {
    span.n1[k] = d1 / l1;
    span.n1[m] = wm / l1;
  }
  if (cyl.inner_radius_mm <= 0.0) {
    out[0] = span;
    return 1;
  }
  double b0, b1;
  if (!acrossRoots(wk, sum - cyl.inner_radius_mm * cyl.inner_radius_mm, b0, b1) || !(b0 < b1)) {
    out[0] = span;  // the line misses the bore or only touches it
    return 1;
  }
  int n = 0;
  if (b0 > span.t0) {  // material before the bore
    StockSpan left = span;
    if (b0 < span.t1) {
      left.t1 = b0;
      left.n1 = -radial(b0);
      left.tag1 = kTubeBore;
    }
    out[n++] = left;
  }
  if (b1 < span.t1) {  // material after the bore
    StockSpan right = span;
    if (b1 > span.t0) {
      right.t0 = b1;
      right.n0 = -radial(b1);
      right.tag0 = kTubeBore;
    }
    if (n == 0 || right.t0 > out[0].t1) out[n++] = right;
  }
  return n;
}

int cylinderSpans(const CylinderShape& cyl, int k, const Vec3& point, StockSpan out[2]) {
  const Vec3& a = cyl.axis;
  const Vec3& c = cyl.base_center_mm;
  // Slab 0 <= (p - c).a <= L along the line.
  const double w_a = glm::dot(point - c, a) - a[k] * point[k];  // (p - c).a = w_a + t a_k
  double s0, s1;
  std::uint32_t tag_s0, tag_s1;
  Vec3 n_s0(0.0), n_s1(0.0);
  if (std::abs(a[k]) < 1e-15) {
    if (w_a < 0.0 || w_a > cyl.length_mm) return 0;
    s0 = -std::numeric_limits<double>::infinity();
    s1 = std::numeric_limits<double>::infinity();
    tag_s0 = tag_s1 = kNoTag;
  } else {
    s0 = (0.0 - w_a) / a[k];
    s1 = (cyl.length_mm - w_a) / a[k];
    tag_s0 = kCylinderBase;
    tag_s1 = kCylinderTop;
    n_s0 = -a;
    n_s1 = a;
    if (s0 > s1) {
      std::swap(s0, s1);
      std::swap(tag_s0, tag_s1);
      std::swap(n_s0, n_s1);
    }
  }
  Vec3 o = point;
  o[k] = 0.0;
  double c0, c1;
  bool all;
  if (!lineInCylinder(o, k, c, a, cyl.radius_mm, c0, c1, all)) return 0;
  StockSpan span;
  if (all) {
    span = {s0, s1, n_s0, n_s1, tag_s0, tag_s1};
  } else {
    span.t0 = std::max(c0, s0);
    span.t1 = std::min(c1, s1);
    if (!(span.t0 < span.t1)) return 0;
    const Vec3 e = axisVector(k);
    if (c0 >= s0) {
      span.n0 = radialNormal(o + c0 * e, c, a);
      span.tag0 = kCylinderSide;
    } else {
      span.n0 = n_s0;
      span.tag0 = tag_s0;
    }
    if (c1 <= s1) {
      span.n1 = radialNormal(o + c1 * e, c, a);
      span.tag1 = kCylinderSide;
    } else {
      span.n1 = n_s1;
      span.tag1 = tag_s1;
    }
  }
  if (cyl.inner_radius_mm <= 0.0) {
    out[0] = span;
    return 1;
  }
  double b0, b1;
  if (!lineInCylinder(o, k, c, a, cyl.inner_radius_mm, b0, b1, all) || (!all && !(b0 < b1))) {
    out[0] = span;  // the line misses the bore or only touches it
    return 1;
  }
  if (all) return 0;  // the line runs inside the bore
  int n = 0;
  const Vec3 e = axisVector(k);
  if (b0 > span.t0) {  // material before the bore
    StockSpan left = span;
    if (b0 < span.t1) {
      left.t1 = b0;
      left.n1 = -radialNormal(o + b0 * e, c, a);
      left.tag1 = kTubeBore;
    }
    out[n++] = left;
  }
  if (b1 < span.t1) {  // material after the bore
    StockSpan right = span;
    if (b1 > span.t0) {
      right.t0 = b1;
      right.n0 = -radialNormal(o + b1 * e, c, a);
      right.tag0 = kTubeBore;
    }
    if (n == 0 || right.t0 > out[0].t1) out[n++] = right;
  }
  return n;
}

}  // namespace

const char* stockFaceName(std::uint32_t tag) {
  switch (tag) {
    case kBoxXMin:
      return "stock -x";
    case kBoxXMax:
      return "stock +x";
    case kBoxYMin:
      return "stock -y";
    case kBoxYMax:
      return "stock +y";
    case kBoxZMin:
      return "stock -z";
    case kBoxZMax:
      return "stock +z";
    case kCylinderSide:
      return "stock side";
    case kCylinderBase:
      return "stock base";
    case kCylinderTop:
      return "stock top";
    case kTubeBore:
      return "stock bore";
    default:
      return "none";
  }
}

Stock::Stock(Shape shape) : shape_(shape) {
  if (const auto* cyl = std::get_if<CylinderShape>(&shape_)) {
    const Vec3& a = cyl->axis;
    for (int j = 0; j < 3; ++j) {
      if ((a[j] == 1.0 || a[j] == -1.0) && a[axisU(j)] == 0.0 && a[axisV(j)] == 0.0) {
        lattice_axis_ = j;
      }
    }
  }
}

Aabb Stock::bounds() const {
  if (const auto* box = std::get_if<BoxShape>(&shape_)) return {box->min_mm, box->max_mm};
  const auto& cyl = std::get<CylinderShape>(shape_);
  Aabb b;
  const Vec3 top = cyl.base_center_mm + cyl.length_mm * cyl.axis;
  for (int k = 0; k < 3; ++k) {
    const double ext = cyl.radius_mm * std::sqrt(std::max(0.0, 1.0 - cyl.axis[k] * cyl.axis[k]));
    b.lo[k] = std::min(cyl.base_center_mm[k], top[k]) - ext;
    b.hi[k] = std::max(cyl.base_center_mm[k], top[k]) + ext;
  }
  return b;
}

std::map<std::uint32_t, double> Stock::faceAreasMm2() const {
  if (const auto* box = std::get_if<BoxShape>(&shape_)) {
    const Vec3 d = box->max_mm - box->min_mm;
    return {{kBoxXMin, d.y * d.z}, {kBoxXMax, d.y * d.z}, {kBoxYMin, d.x * d.z},
            {kBoxYMax, d.x * d.z}, {kBoxZMin, d.x * d.y}, {kBoxZMax, d.x * d.y}};
  }
  const auto& cyl = std::get<CylinderShape>(shape_);
  const double r = cyl.radius_mm, ri = cyl.inner_radius_mm,
               cap = std::numbers::pi * (r * r - ri * ri);
  std::map<std::uint32_t, double> out{{kCylinderSide, 2 * std::numbers::pi * r * cyl.length_mm},
                                      {kCylinderBase, cap},
                                      {kCylinderTop, cap}};
  if (ri > 0) out[kTubeBore] = 2 * std::numbers::pi * ri * cyl.length_mm;
  return out;
}

double Stock::volumeMm3() const {
  if (const auto* box = std::get_if<BoxShape>(&shape_)) {
    const Vec3 d = box->max_mm - box->min_mm;
    return d.x * d.y * d.z;
  }
  const auto& cyl = std::get<CylinderShape>(shape_);
  return std::numbers::pi *
         (cyl.radius_mm * cyl.radius_mm - cyl.inner_radius_mm * cyl.inner_radius_mm) *
         cyl.length_mm;
}

Stock Stock::translated(const Vec3& offset_mm) const {
  Stock s = *this;
  if (auto* box = std::get_if<BoxShape>(&s.shape_)) {
    box->min_mm += offset_mm;
    box->max_mm += offset_mm;
  } else {
    std::get<CylinderShape>(s.shape_).base_center_mm += offset_mm;
  }
  return s;
}

int Stock::raySpans(int k, const Vec3& point, StockSpan out[2]) const {
  if (const auto* box = std::get_if<BoxShape>(&shape_)) {
    const int u = axisU(k), v = axisV(k);
    if (point[u] < box->min_mm[u] || point[u] >= box->max_mm[u]) return 0;
    if (point[v] < box->min_mm[v] || point[v] >= box->max_mm[v]) return 0;
    const auto face = static_cast<std::uint32_t>(kBoxXMin + 2 * k);
    out[0] = {box->min_mm[k], box->max_mm[k], -axisVector(k), axisVector(k), face, face + 1};
    return 1;
  }
  const auto& cyl = std::get<CylinderShape>(shape_);
  if (lattice_axis_ == k) return alongAxisSpans(cyl, k, point, out);
  if (lattice_axis_ >= 0) return acrossAxisSpans(cyl, lattice_axis_, k, point, out);
  return cylinderSpans(cyl, k, point, out);
}

}  // namespace dextwin::sim
