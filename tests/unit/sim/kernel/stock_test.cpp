// Stock: ray spans of boxes (half-open across the ray), cylinders along and oblique to the grid
// axes and tubes, against an independent solver in the cylinder's own frame and against point
// membership sampled along the rays; normals, tags, bounds, volume and translation; cylinders
// along a lattice axis against the previous (general) implementation, double for double.
#include "dextwin/sim/kernel/stock.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace dextwin::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// An orthonormal pair perpendicular to the unit vector a.
void perpendicularBasis(const Vec3& a, Vec3& b1, Vec3& b2) {
  const Vec3 helper = std::abs(a.x) < 0.6 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  b1 = glm::normalize(helper - glm::dot(helper, a) * a);
  b2 = glm::cross(a, b1);
}

// Point membership of the closed solid (side, caps and bore included).
bool insideCylinder(const CylinderShape& c, const Vec3& p) {
  const Vec3 w = p - c.base_center_mm;
  const double s = glm::dot(w, c.axis);
  const double r = glm::length(w - s * c.axis);
  return s >= 0.0 && s <= c.length_mm && r <= c.radius_mm && r >= c.inner_radius_mm;
}

// An expected span: ends, which face each end lies on, and the outward normals.
struct RefSpan {
  double t0, t1;
  std::uint32_t tag0, tag1;
  Vec3 n0, n1;
};

// Roots of A t^2 + B t + C = 0 (A > 0) by the schoolbook formula; false when none.
bool solveQuadratic(double a, double b, double c, double& r0, double& r1) {
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return false;
  r0 = (-b - std::sqrt(disc)) / (2.0 * a);
  r1 = (-b + std::sqrt(disc)) / (2.0 * a);
  return true;
}

// The spans of the line {x : x_j = point_j for j != k} through the cylinder or tube, computed in
// the cylinder's own frame (b1, b2, axis): the radial conditions are circles there.
std::vector<RefSpan> referenceSpans(const CylinderShape& c, int k, const Vec3& point) {
  Vec3 e1, e2;
  perpendicularBasis(c.axis, e1, e2);
  Vec3 o = point;
  o[k] = 0.0;
  const Vec3 w = o - c.base_center_mm;
  // Cylinder-frame coordinates of the line: X(t) = x0 + t xd, and so on.
  const double x0 = glm::dot(w, e1), xd = e1[k];
  const double y0 = glm::dot(w, e2), yd = e2[k];
  const double z0 = glm::dot(w, c.axis), zd = c.axis[k];
  const double inf = std::numeric_limits<double>::infinity();
  const Vec3 e = axisVector(k);
  auto radial = [&](double t) {
    const Vec3 p = o + t * e - c.base_center_mm;
    return glm::normalize(p - glm::dot(p, c.axis) * c.axis);
  };

  // Slab 0 <= Z <= L.
  double s0 = -inf, s1 = inf;
  std::uint32_t slab_tag0 = kNoTag, slab_tag1 = kNoTag;
  Vec3 slab_n0(0.0), slab_n1(0.0);
  if (zd == 0.0) {
    if (z0 < 0.0 || z0 > c.length_mm) return {};
  } else {
    s0 = -z0 / zd;
    s1 = (c.length_mm - z0) / zd;
    slab_tag0 = kCylinderBase;
    slab_tag1 = kCylinderTop;
    slab_n0 = -c.axis;
    slab_n1 = c.axis;
    if (s0 > s1) {
      std::swap(s0, s1);
      std::swap(slab_tag0, slab_tag1);
      std::swap(slab_n0, slab_n1);
    }
  }
  // Outer circle.
  const double qa = xd * xd + yd * yd;
  const double qb = 2.0 * (x0 * xd + y0 * yd);
  const double qc_outer = x0 * x0 + y0 * y0 - c.radius_mm * c.radius_mm;
  double c0 = -inf, c1 = inf;
  bool radial_limited = false;
  if (qa < 1e-20) {
    if (qc_outer > 0.0) return {};
  } else {
    if (!solveQuadratic(qa, qb, qc_outer, c0, c1)) return {};
    radial_limited = true;
  }
  RefSpan span;
  span.t0 = std::max(c0, s0);
  span.t1 = std::min(c1, s1);
  if (!(span.t0 < span.t1)) return {};
  if (radial_limited && c0 >= s0) {
    span.tag0 = kCylinderSide;
    span.n0 = radial(span.t0);
  } else {
    span.tag0 = slab_tag0;
    span.n0 = slab_n0;
  }
  if (radial_limited && c1 <= s1) {
    span.tag1 = kCylinderSide;
    span.n1 = radial(span.t1);
  } else {
    span.tag1 = slab_tag1;
    span.n1 = slab_n1;
  }
  if (c.inner_radius_mm <= 0.0) return {span};

  // Bore: remove the open interval (b0, b1) where the line is inside the inner circle.
  const double qc_inner = x0 * x0 + y0 * y0 - c.inner_radius_mm * c.inner_radius_mm;
  if (qa < 1e-20) {
    if (qc_inner < 0.0) return {};  // runs inside the bore
    return {span};
  }
  double b0, b1;
  if (!solveQuadratic(qa, qb, qc_inner, b0, b1) || b1 <= span.t0 || b0 >= span.t1) return {span};
  std::vector<RefSpan> out;
  if (b0 > span.t0) {
    RefSpan left = span;
    left.t1 = b0;
    left.tag1 = kTubeBore;
    left.n1 = -radial(b0);
    out.push_back(left);
  }
  if (b1 < span.t1) {
    RefSpan right = span;
    right.t0 = b1;
    right.tag0 = kTubeBore;
    right.n0 = -radial(b1);
    out.push_back(right);
  }
  return out;
}

std::string describe(int k, const Vec3& p) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "ray along %c through (%.17g, %.17g, %.17g)", "xyz"[k], p.x, p.y,
                p.z);
  return buf;
}

// Whether an end of a reference span sits near a second face (a rim), where tags may go either
// way.
bool nearRim(const CylinderShape& c, int k, const Vec3& point, double t, double tol) {
  Vec3 p = point;
  p[k] = t;
  const Vec3 w = p - c.base_center_mm;
  const double s = glm::dot(w, c.axis);
  const double r = glm::length(w - s * c.axis);
  const bool on_cap = std::abs(s) < tol || std::abs(s - c.length_mm) < tol;
  const bool on_side = std::abs(r - c.radius_mm) < tol ||
                       (c.inner_radius_mm > 0.0 && std::abs(r - c.inner_radius_mm) < tol);
  return on_cap && on_side;
}

struct CompareTally {
  int rays = 0;
  int spans = 0;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> tag_pairs;
};

// Compares Stock::raySpans with the reference and with membership sampled along the ray.
void compareRay(const Stock& stock, const CylinderShape& c, int k, const Vec3& point,
                CompareTally& tally) {
  const double scale = std::max({1.0, c.radius_mm, c.length_mm});
  const double tol = 1e-9 * scale;
  StockSpan got[2];
  const int n = stock.raySpans(k, point, got);
  std::vector<RefSpan> want = referenceSpans(c, k, point);
  // Spans shorter than the tolerance are grazes either solver may drop.
  std::erase_if(want, [&](const RefSpan& s) { return s.t1 - s.t0 < 1e-7 * scale; });
  std::vector<StockSpan> have(got, got + n);
  std::erase_if(have, [&](const StockSpan& s) { return s.t1 - s.t0 < 1e-7 * scale; });
  const std::string what = describe(k, point);
  ++tally.rays;
  ASSERT_EQ(have.size(), want.size()) << what;
  for (std::size_t i = 0; i < have.size(); ++i) {
    const StockSpan& g = have[i];
    const RefSpan& r = want[i];
    ++tally.spans;
    EXPECT_NEAR(g.t0, r.t0, tol) << what << " span " << i;
    EXPECT_NEAR(g.t1, r.t1, tol) << what << " span " << i;
    EXPECT_NEAR(glm::length(g.n0), 1.0, 1e-12) << what;
    EXPECT_NEAR(glm::length(g.n1), 1.0, 1e-12) << what;
    if (!nearRim(c, k, point, r.t0, 1e-6 * scale)) {
      EXPECT_EQ(g.tag0, r.tag0) << what << " span " << i;
      EXPECT_LT(glm::length(g.n0 - r.n0), 1e-9) << what << " span " << i;
    }
    if (!nearRim(c, k, point, r.t1, 1e-6 * scale)) {
      EXPECT_EQ(g.tag1, r.tag1) << what << " span " << i;
      EXPECT_LT(glm::length(g.n1 - r.n1), 1e-9) << what << " span " << i;
    }
    ++tally.tag_pairs[{g.tag0, g.tag1}];
    // Outward: a step along the normal leaves the solid, a step against it enters (away from rims).
    const double step = 1e-4 * scale;
    for (int end = 0; end < 2; ++end) {
      Vec3 p = point;
      p[k] = end == 0 ? g.t0 : g.t1;
      const Vec3 nrm = end == 0 ? g.n0 : g.n1;
      if (nearRim(c, k, point, p[k], 10 * step)) continue;
      EXPECT_FALSE(insideCylinder(c, p + step * nrm)) << what << " end " << end;
      EXPECT_TRUE(insideCylinder(c, p - step * nrm)) << what << " end " << end;
    }
  }
  // Membership along the ray agrees with the spans away from their ends.
  const Aabb b = stock.bounds();
  const double lo = b.lo[k] - 1.0, hi = b.hi[k] + 1.0;
  for (int s = 0; s <= 64; ++s) {
    Vec3 p = point;
    p[k] = lo + (hi - lo) * s / 64.0;
    bool in_span = false, near_end = false;
    for (int i = 0; i < n; ++i) {
      in_span = in_span || (p[k] > got[i].t0 && p[k] < got[i].t1);
      near_end = near_end || std::abs(p[k] - got[i].t0) < 1e-6 * scale ||
                 std::abs(p[k] - got[i].t1) < 1e-6 * scale;
    }
    if (near_end) continue;
    EXPECT_EQ(in_span, insideCylinder(c, p)) << what << " at t = " << p[k];
  }
}

void compareRandomRays(const CylinderShape& c, int rays_per_axis, std::uint32_t seed,
                       CompareTally& tally) {
  const Stock stock{c};
  const Aabb b = stock.bounds().inflated(0.5);
  std::mt19937 rng(seed);
  for (int k = 0; k < 3; ++k) {
    for (int r = 0; r < rays_per_axis; ++r) {
      Vec3 p;
      for (int j = 0; j < 3; ++j)
        p[j] = std::uniform_real_distribution<double>(b.lo[j], b.hi[j])(rng);
      compareRay(stock, c, k, p, tally);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Box

TEST(StockBox, SpansAlongEachAxisWithFaceTagsAndNormals) {
  const Stock box{BoxShape{Vec3(1, 2, 3), Vec3(4, 6, 9)}};
  const Vec3 inside(2.5, 3.5, 7.0);
  for (int k = 0; k < 3; ++k) {
    for (double along : {-100.0, 0.0, 5.0, 1e6}) {  // the point's own coordinate is ignored
      Vec3 p = inside;
      p[k] = along;
      StockSpan s[2];
      ASSERT_EQ(box.raySpans(k, p, s), 1) << describe(k, p);
      const auto box_shape = std::get<BoxShape>(box.shape());
      EXPECT_EQ(s[0].t0, box_shape.min_mm[k]);
      EXPECT_EQ(s[0].t1, box_shape.max_mm[k]);
      EXPECT_EQ(s[0].n0, -axisVector(k));
      EXPECT_EQ(s[0].n1, axisVector(k));
      EXPECT_EQ(s[0].tag0, static_cast<std::uint32_t>(kBoxXMin + 2 * k));
      EXPECT_EQ(s[0].tag1, static_cast<std::uint32_t>(kBoxXMax + 2 * k));
    }
  }
}

TEST(StockBox, HalfOpenAcrossTheRay) {
  const Vec3 lo(1, 2, 3), hi(4, 6, 9);
  const Stock box{BoxShape{lo, hi}};
  for (int k = 0; k < 3; ++k) {
    for (int j : {axisU(k), axisV(k)}) {
      Vec3 p(2.5, 3.5, 7.0);
      StockSpan s[2];
      p[j] = lo[j];  // on the min face: inside
      EXPECT_EQ(box.raySpans(k, p, s), 1) << describe(k, p);
      p[j] = std::nextafter(lo[j], -1e9);  // just below: outside
      EXPECT_EQ(box.raySpans(k, p, s), 0) << describe(k, p);
      p[j] = hi[j];  // on the max face: outside
      EXPECT_EQ(box.raySpans(k, p, s), 0) << describe(k, p);
      p[j] = std::nextafter(hi[j], -1e9);  // just below the max face: inside
      EXPECT_EQ(box.raySpans(k, p, s), 1) << describe(k, p);
    }
  }
}

TEST(StockBox, BoundsVolumeAndTranslation) {
  const Stock box{BoxShape{Vec3(1, 2, 3), Vec3(4, 6, 9)}};
  const Aabb b = box.bounds();
  EXPECT_EQ(b.lo, Vec3(1, 2, 3));
  EXPECT_EQ(b.hi, Vec3(4, 6, 9));
  EXPECT_DOUBLE_EQ(box.volumeMm3(), 3.0 * 4.0 * 6.0);

  const Vec3 offset(-0.5, 10.25, 2.0);
  const Stock moved = box.translated(offset);
  EXPECT_EQ(moved.bounds().lo, Vec3(0.5, 12.25, 5.0));
  EXPECT_EQ(moved.bounds().hi, Vec3(3.5, 16.25, 11.0));
  EXPECT_DOUBLE_EQ(moved.volumeMm3(), box.volumeMm3());
  // The original is unchanged.
  EXPECT_EQ(box.bounds().lo, Vec3(1, 2, 3));
  StockSpan s[2];
  ASSERT_EQ(moved.raySpans(2, Vec3(2.5, 3.5, 0.0) + offset, s), 1);
  EXPECT_DOUBLE_EQ(s[0].t0, 5.0);
  EXPECT_DOUBLE_EQ(s[0].t1, 11.0);
  EXPECT_EQ(moved.raySpans(2, Vec3(0.6, 12.3, 0.0) - offset, s), 0);
}

TEST(StockFaceNames, DistinctForEveryFaceAndNoneOtherwise) {
  std::set<std::string> names;
  for (std::uint32_t tag = kBoxXMin; tag <= kTubeBore; ++tag) {
    const std::string name = stockFaceName(tag);
    EXPECT_FALSE(name.empty()) << tag;
    names.insert(name);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kTubeBore - kBoxXMin + 1));
  const std::string none = stockFaceName(kNoTag);
  EXPECT_EQ(names.count(none), 0u);
  EXPECT_EQ(std::string(stockFaceName(kFirstCutTag)), none);
  EXPECT_EQ(std::string(stockFaceName(12345)), none);
  // Box faces name their axis and side.
  EXPECT_NE(std::string(stockFaceName(kBoxXMin)).find('x'), std::string::npos);
  EXPECT_NE(std::string(stockFaceName(kBoxYMax)).find('y'), std::string::npos);
  EXPECT_NE(std::string(stockFaceName(kBoxZMin)).find('-'), std::string::npos);
  EXPECT_NE(std::string(stockFaceName(kBoxZMax)).find('+'), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Cylinder

TEST(StockCylinder, AxisAlongZ) {
  const CylinderShape c{Vec3(0, 0, 0), Vec3(0, 0, 1), 5.0, 20.0, 0.0};
  const Stock stock{c};
  StockSpan s[2];
  // Along the axis: base to top.
  ASSERT_EQ(stock.raySpans(2, Vec3(1, 2, -7), s), 1);
  EXPECT_DOUBLE_EQ(s[0].t0, 0.0);
  EXPECT_DOUBLE_EQ(s[0].t1, 20.0);
  EXPECT_EQ(s[0].tag0, static_cast<std::uint32_t>(kCylinderBase));
  EXPECT_EQ(s[0].tag1, static_cast<std::uint32_t>(kCylinderTop));
  EXPECT_EQ(s[0].n0, Vec3(0, 0, -1));
  EXPECT_EQ(s[0].n1, Vec3(0, 0, 1));
  // Across: a chord of the circle, x^2 + 3^2 = 5^2.
  ASSERT_EQ(stock.raySpans(0, Vec3(0, 3, 10), s), 1);
  EXPECT_NEAR(s[0].t0, -4.0, 1e-12);
  EXPECT_NEAR(s[0].t1, 4.0, 1e-12);
  EXPECT_EQ(s[0].tag0, static_cast<std::uint32_t>(kCylinderSide));
  EXPECT_EQ(s[0].tag1, static_cast<std::uint32_t>(kCylinderSide));
  EXPECT_LT(glm::length(s[0].n0 - Vec3(-0.8, 0.6, 0)), 1e-12);
  EXPECT_LT(glm::length(s[0].n1 - Vec3(0.8, 0.6, 0)), 1e-12);
  ASSERT_EQ(stock.raySpans(1, Vec3(-3, 0, 0.5), s), 1);
  EXPECT_NEAR(s[0].t0, -4.0, 1e-12);
  EXPECT_NEAR(s[0].t1, 4.0, 1e-12);
  // Outside the slab, outside the circle, along the axis outside the circle.
  EXPECT_EQ(stock.raySpans(0, Vec3(0, 0, 20.5), s), 0);
  EXPECT_EQ(stock.raySpans(0, Vec3(0, 0, -0.5), s), 0);
  EXPECT_EQ(stock.raySpans(0, Vec3(0, 5.5, 10), s), 0);
  EXPECT_EQ(stock.raySpans(2, Vec3(4, 4, 0), s), 0);
  // Tangent: no span of positive length.
  const int n = stock.raySpans(0, Vec3(0, 5, 10), s);
  for (int i = 0; i < n; ++i) EXPECT_LE(s[i].t1 - s[i].t0, 1e-9);

  CompareTally tally;
  compareRandomRays(c, 300, 11, tally);
}

TEST(StockCylinder, AxisAlongX) {
  const CylinderShape c{Vec3(-10, 0, 0), Vec3(1, 0, 0), 3.0, 20.0, 0.0};
  const Stock stock{c};
  StockSpan s[2];
  ASSERT_EQ(stock.raySpans(0, Vec3(0, 1, 1), s), 1);
  EXPECT_DOUBLE_EQ(s[0].t0, -10.0);
  EXPECT_DOUBLE_EQ(s[0].t1, 10.0);
  EXPECT_EQ(s[0].tag0, static_cast<std::uint32_t>(kCylinderBase));
  EXPECT_EQ(s[0].tag1, static_cast<std::uint32_t>(kCylinderTop));
  EXPECT_EQ(s[0].n0, Vec3(-1, 0, 0));
  EXPECT_EQ(s[0].n1, Vec3(1, 0, 0));
  ASSERT_EQ(stock.raySpans(2, Vec3(0, 1, 0), s), 1);
  EXPECT_NEAR(s[0].t0, -std::sqrt(8.0), 1e-12);
  EXPECT_NEAR(s[0].t1, std::sqrt(8.0), 1e-12);
  EXPECT_EQ(stock.raySpans(2, Vec3(10.5, 1, 0), s), 0);
  EXPECT_EQ(stock.raySpans(1, Vec3(-10.5, 0, 0), s), 0);

  CompareTally tally;
  compareRandomRays(c, 300, 12, tally);
}

TEST(StockCylinder, ObliqueAxisAgainstReferenceAndSampling) {
  const CylinderShape c{Vec3(1, -2, 0.5), glm::normalize(Vec3(1, 2, 2)), 2.0, 10.0, 0.0};
  CompareTally tally;
  compareRandomRays(c, 1500, 13, tally);
  EXPECT_EQ(tally.rays, 4500);
  // The random rays met the solid through every kind of end: side to side, cap to cap, mixed.
  EXPECT_GT(tally.spans, 500);
  EXPECT_GT((tally.tag_pairs[{kCylinderSide, kCylinderSide}]), 0);
  EXPECT_GT((tally.tag_pairs[{kCylinderSide, kCylinderTop}]) +
                (tally.tag_pairs[{kCylinderTop, kCylinderSide}]),
            0);
  EXPECT_GT((tally.tag_pairs[{kCylinderSide, kCylinderBase}]) +
                (tally.tag_pairs[{kCylinderBase, kCylinderSide}]),
            0);
}

// A short, wide oblique disc: lines along the grid axes can run from cap to cap (their shift
// across the axis between the caps, L tan(angle) <= 2 * 1.12 mm, is less than the diameter).
TEST(StockCylinder, ObliqueDiscCapToCap) {
  const CylinderShape c{Vec3(0.5, 0.25, -1), glm::normalize(Vec3(1, 2, 2)), 4.0, 2.0, 0.0};
  CompareTally tally;
  compareRandomRays(c, 1500, 14, tally);
  EXPECT_GT((tally.tag_pairs[{kCylinderBase, kCylinderTop}]) +
                (tally.tag_pairs[{kCylinderTop, kCylinderBase}]),
            0);
  EXPECT_GT((tally.tag_pairs[{kCylinderSide, kCylinderSide}]), 0);
}

TEST(StockCylinder, BoundsAreTightAroundTheRims) {
  for (const Vec3& axis_dir : {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(1, 2, 2), Vec3(-3, 0.5, 1)}) {
    const CylinderShape c{Vec3(1, -2, 0.5), glm::normalize(axis_dir), 2.0, 10.0, 0.0};
    const Aabb b = Stock{c}.bounds();
    Vec3 b1, b2;
    perpendicularBasis(c.axis, b1, b2);
    Aabb sampled;
    constexpr int kSamples = 2000;
    for (int i = 0; i < kSamples; ++i) {
      const double phi = 2.0 * kPi * i / kSamples;
      const Vec3 rim = c.radius_mm * (std::cos(phi) * b1 + std::sin(phi) * b2);
      sampled.extend(c.base_center_mm + rim);
      sampled.extend(c.base_center_mm + c.length_mm * c.axis + rim);
    }
    // A sampled circle falls short of its extreme by at most R (1 - cos(pi / samples)).
    const double slack = c.radius_mm * (1.0 - std::cos(kPi / kSamples)) + 1e-12;
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(b.lo[k], sampled.lo[k] + 1e-12) << "axis " << k;
      EXPECT_GE(b.hi[k], sampled.hi[k] - 1e-12) << "axis " << k;
      EXPECT_GE(b.lo[k], sampled.lo[k] - slack) << "axis " << k;
      EXPECT_LE(b.hi[k], sampled.hi[k] + slack) << "axis " << k;
    }
  }
}

TEST(StockCylinder, VolumeMatchesFormulaAndRayIntegral) {
  const CylinderShape c{Vec3(1, -2, 0.5), glm::normalize(Vec3(1, 2, 2)), 2.0, 10.0, 0.0};
  const Stock stock{c};
  EXPECT_NEAR(stock.volumeMm3(), kPi * 4.0 * 10.0, 1e-12);
  // The spans integrated over a lattice of rays along z (midpoint rule across the rays). The
  // error is that of counting lattice points in the projected outline, O(sqrt(P / h)) cells of
  // h^2 times the longest span: well under 1% here.
  const Aabb b = stock.bounds();
  const double h = 0.05;
  double sum = 0;
  for (double x = b.lo.x + 0.5 * h; x < b.hi.x; x += h) {
    for (double y = b.lo.y + 0.5 * h; y < b.hi.y; y += h) {
      StockSpan s[2];
      const int n = stock.raySpans(2, Vec3(x, y, 0), s);
      for (int i = 0; i < n; ++i) sum += (s[i].t1 - s[i].t0) * h * h;
    }
  }
  EXPECT_NEAR(sum, stock.volumeMm3(), 0.01 * stock.volumeMm3());
}

TEST(StockCylinder, Translated) {
  const CylinderShape c{Vec3(1, -2, 0.5), glm::normalize(Vec3(1, 2, 2)), 2.0, 10.0, 0.0};
  const Stock stock{c};
  const Vec3 offset(3.0, -1.5, 7.25);
  const Stock moved = stock.translated(offset);
  const auto& mc = std::get<CylinderShape>(moved.shape());
  EXPECT_EQ(mc.base_center_mm, c.base_center_mm + offset);
  EXPECT_EQ(mc.axis, c.axis);
  EXPECT_EQ(mc.radius_mm, c.radius_mm);
  EXPECT_EQ(mc.length_mm, c.length_mm);
  EXPECT_DOUBLE_EQ(moved.volumeMm3(), stock.volumeMm3());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(moved.bounds().lo[k], stock.bounds().lo[k] + offset[k], 1e-12);
    EXPECT_NEAR(moved.bounds().hi[k], stock.bounds().hi[k] + offset[k], 1e-12);
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-3, 8);
  int spans = 0;
  for (int r = 0; r < 200; ++r) {
    const int k = r % 3;
    const Vec3 p(d(rng), d(rng), d(rng));
    StockSpan a[2], m[2];
    const int na = stock.raySpans(k, p, a);
    ASSERT_EQ(moved.raySpans(k, p + offset, m), na);
    for (int i = 0; i < na; ++i) {
      ++spans;
      EXPECT_NEAR(m[i].t0, a[i].t0 + offset[k], 1e-9);
      EXPECT_NEAR(m[i].t1, a[i].t1 + offset[k], 1e-9);
      EXPECT_EQ(m[i].tag0, a[i].tag0);
      EXPECT_EQ(m[i].tag1, a[i].tag1);
      EXPECT_LT(glm::length(m[i].n0 - a[i].n0), 1e-9);
    }
  }
  EXPECT_GT(spans, 10);
}

// ---------------------------------------------------------------------------------------------
// Tube

TEST(StockTube, TwoSpansAcrossTheBoreOneBesideItNoneInsideIt) {
  const CylinderShape c{Vec3(0, 0, 0), Vec3(0, 0, 1), 5.0, 20.0, 3.0};
  const Stock stock{c};
  StockSpan s[2];
  // Through the axis: [-5, -3] and [3, 5].
  ASSERT_EQ(stock.raySpans(0, Vec3(0, 0, 10), s), 2);
  EXPECT_NEAR(s[0].t0, -5.0, 1e-12);
  EXPECT_NEAR(s[0].t1, -3.0, 1e-12);
  EXPECT_NEAR(s[1].t0, 3.0, 1e-12);
  EXPECT_NEAR(s[1].t1, 5.0, 1e-12);
  EXPECT_EQ(s[0].tag0, static_cast<std::uint32_t>(kCylinderSide));
  EXPECT_EQ(s[0].tag1, static_cast<std::uint32_t>(kTubeBore));
  EXPECT_EQ(s[1].tag0, static_cast<std::uint32_t>(kTubeBore));
  EXPECT_EQ(s[1].tag1, static_cast<std::uint32_t>(kCylinderSide));
  // Outward from the material: away from the axis outside, toward it in the bore.
  EXPECT_LT(glm::length(s[0].n0 - Vec3(-1, 0, 0)), 1e-12);
  EXPECT_LT(glm::length(s[0].n1 - Vec3(1, 0, 0)), 1e-12);
  EXPECT_LT(glm::length(s[1].n0 - Vec3(-1, 0, 0)), 1e-12);
  EXPECT_LT(glm::length(s[1].n1 - Vec3(1, 0, 0)), 1e-12);
  // Beside the bore (|y| = 4 > 3): one chord, x^2 + 16 = 25.
  ASSERT_EQ(stock.raySpans(0, Vec3(0, 4, 10), s), 1);
  EXPECT_NEAR(s[0].t0, -3.0, 1e-12);
  EXPECT_NEAR(s[0].t1, 3.0, 1e-12);
  EXPECT_EQ(s[0].tag0, static_cast<std::uint32_t>(kCylinderSide));
  EXPECT_EQ(s[0].tag1, static_cast<std::uint32_t>(kCylinderSide));
  // Parallel to the axis: in the wall, in the bore, outside.
  ASSERT_EQ(stock.raySpans(2, Vec3(4, 0, 0), s), 1);
  EXPECT_DOUBLE_EQ(s[0].t0, 0.0);
  EXPECT_DOUBLE_EQ(s[0].t1, 20.0);
  EXPECT_EQ(stock.raySpans(2, Vec3(1, 1, 0), s), 0);
  EXPECT_EQ(stock.raySpans(2, Vec3(0, 0, 0), s), 0);
  EXPECT_EQ(stock.raySpans(2, Vec3(4, 4, 0), s), 0);
  EXPECT_NEAR(stock.volumeMm3(), kPi * (25.0 - 9.0) * 20.0, 1e-9);
}

// A ray tangent to the bore touches it in one point: the material along it is still the whole
// chord of the outer circle (here [-4, 4] at y = 3), whether as one span or two that meet.
TEST(StockTube, RayTangentToTheBoreKeepsTheWholeChord) {
  const CylinderShape c{Vec3(0, 0, 0), Vec3(0, 0, 1), 5.0, 20.0, 3.0};
  const Stock stock{c};
  for (const Vec3& p : {Vec3(0, 3, 10), Vec3(0, -3, 10)}) {
    StockSpan s[2];
    const int n = stock.raySpans(0, p, s);
    double covered = 0;
    for (int i = 0; i < n; ++i) covered += s[i].t1 - s[i].t0;
    EXPECT_NEAR(covered, 8.0, 1e-9) << describe(0, p) << ": " << n << " spans";
    ASSERT_GE(n, 1);
    EXPECT_NEAR(s[0].t0, -4.0, 1e-9);
    EXPECT_NEAR(s[n - 1].t1, 4.0, 1e-9);
  }
}

TEST(StockTube, AxisAlongZAgainstReference) {
  const CylinderShape c{Vec3(2, 1, -3), Vec3(0, 0, 1), 5.0, 12.0, 3.0};
  CompareTally tally;
  compareRandomRays(c, 800, 21, tally);
  EXPECT_GT((tally.tag_pairs[{kCylinderSide, kTubeBore}]), 0);
  EXPECT_GT((tally.tag_pairs[{kTubeBore, kCylinderSide}]), 0);
  EXPECT_GT((tally.tag_pairs[{kCylinderBase, kCylinderTop}]), 0);
}

TEST(StockTube, ObliqueAxisAgainstReference) {
  const CylinderShape c{Vec3(-1, 2, 0), glm::normalize(Vec3(2, -1, 3)), 4.0, 9.0, 2.5};
  CompareTally tally;
  compareRandomRays(c, 1500, 22, tally);
  int bore_ends = 0;
  for (const auto& [tags, count] : tally.tag_pairs) {
    if (tags.first == kTubeBore || tags.second == kTubeBore) bore_ends += count;
  }
  EXPECT_GT(bore_ends, 50);
  EXPECT_NEAR(Stock{c}.volumeMm3(), kPi * (16.0 - 6.25) * 9.0, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Cylinders along a lattice axis: the short path against the previous implementation

// Stock::raySpans as it was before cylinders along a lattice axis took their own path (kept
// verbatim: the general path for every axis).
namespace previous {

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

}  // namespace previous

// Equal as doubles (a zero's sign aside, which quantize and encodeNormal do not see).
void expectSameSpans(const CylinderShape& c, int k, const Vec3& p, int& compared) {
  StockSpan want[2], got[2];
  const int n_want = previous::cylinderSpans(c, k, p, want);
  const int n_got = Stock{c}.raySpans(k, p, got);
  const std::string what = describe(k, p);
  ASSERT_EQ(n_got, n_want) << what;
  for (int i = 0; i < n_want; ++i) {
    EXPECT_EQ(got[i].t0, want[i].t0) << what;
    EXPECT_EQ(got[i].t1, want[i].t1) << what;
    EXPECT_EQ(got[i].n0, want[i].n0) << what;
    EXPECT_EQ(got[i].n1, want[i].n1) << what;
    EXPECT_EQ(got[i].tag0, want[i].tag0) << what;
    EXPECT_EQ(got[i].tag1, want[i].tag1) << what;
  }
  ++compared;
}

TEST(StockCylinder, AlongALatticeAxisEqualsThePreviousImplementation) {
  std::mt19937 rng(31);
  const auto uniform = [&](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
  };
  int compared = 0, with_spans = 0;
  for (int j = 0; j < 3; ++j) {
    for (const double sign : {1.0, -1.0}) {
      for (const double inner : {0.0, 2.5}) {
        Vec3 axis(0.0);
        axis[j] = sign;
        // Centres with zero coordinates (the sign of a zero decides a root's side) and without.
        for (const Vec3& centre : {Vec3(0.0), Vec3(1.25, -3.5, 0.75), Vec3(0.0, 2.0, -1.0)}) {
          const CylinderShape c{centre, axis, 5.0, 12.0, inner};
          // The rays of a lattice over the bounds (h = 0.1, shifted), as a TriDexel has them.
          const Aabb b = Stock{c}.bounds();
          for (int k = 0; k < 3; ++k) {
            const int u = axisU(k), v = axisV(k);
            for (double pu = b.lo[u] - 0.33; pu < b.hi[u] + 0.4; pu += 0.1) {
              for (double pv = b.lo[v] - 0.27; pv < b.hi[v] + 0.4; pv += 0.3) {
                Vec3 p(0.0);
                p[u] = pu;
                p[v] = pv;
                expectSameSpans(c, k, p, compared);
              }
            }
            // Random points (the ray's own coordinate too), rays through the axis, tangent to
            // the outer circle and the bore, and on the caps' planes.
            for (int r = 0; r < 300; ++r) {
              Vec3 p(uniform(-9, 9), uniform(-9, 9), uniform(-9, 14));
              const int m = 3 - j - k;
              if (k != j) {
                if (r % 5 == 0) p[m] = centre[m];
                if (r % 5 == 1) p[m] = centre[m] + (r % 2 ? 5.0 : -5.0);
                if (r % 5 == 2) p[m] = centre[m] + inner;
                if (r % 7 == 0) p[j] = centre[j];
                if (r % 7 == 1) p[j] = centre[j] + sign * 12.0;
              } else {
                if (r % 5 == 0) p[u] = centre[u];
                if (r % 5 == 1) p[v] = centre[v];
                if (r % 5 == 2) {
                  p[u] = centre[u] + 5.0;
                  p[v] = centre[v];
                }
              }
              expectSameSpans(c, k, p, compared);
              StockSpan s[2];
              with_spans += Stock{c}.raySpans(k, p, s) > 0 ? 1 : 0;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 100000);
  EXPECT_GT(with_spans, 5000);
}

}  // namespace
}  // namespace dextwin::sim
