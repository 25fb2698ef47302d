#include "dextwin/sim/topography/broach_topography.h"

#include "dextwin/sim/core/format.h"
#include "dextwin/sim/kernel/polygon.h"

// GCC 12 reports maybe-uninitialized false positives inside Boost.Geometry's overlay code at -O2
// (the warning is issued where the header's code was inlined, so it escapes the system-header
// exemption).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/linestring.hpp>
#include <boost/geometry/geometries/multi_linestring.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <span>

namespace dextwin::sim {
namespace {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint, false, true>;  // counter-clockwise outer rings, closed
using BMulti = bg::model::multi_polygon<BPolygon>;
using BLine = bg::model::linestring<BPoint>;
using BMultiLine = bg::model::multi_linestring<BLine>;

constexpr double kInf = std::numeric_limits<double>::infinity();

double cross(const Vec2& a, const Vec2& b) {
  return a.x * b.y - a.y * b.x;
}

bool finite(const Vec2& v) {
  return std::isfinite(v.x) && std::isfinite(v.y);
}

std::vector<Vec2> counterClockwise(std::span<const Vec2> polygon) {
  std::vector<Vec2> p(polygon.begin(), polygon.end());
  if (signedArea(p) < 0) std::reverse(p.begin(), p.end());
  return p;
}

BPolygon toBoost(const std::vector<Vec2>& ccw) {
  BPolygon out;
  for (const Vec2& v : ccw) out.outer().emplace_back(v.x, v.y);
  out.outer().emplace_back(ccw.front().x, ccw.front().y);
  return out;
}

double segmentDistance(const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(glm::dot(q - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(q - (a + t * ab));
}

double boundaryDistance(const Vec2& q, const std::vector<Vec2>& poly) {
  double d = kInf;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    d = std::min(d, segmentDistance(q, poly[k], poly[(k + 1) % poly.size()]));
  }
  return d;
}

// Crossing number (half-open in y, so a vertex on the ray counts once).
bool inside(const Vec2& q, const std::vector<Vec2>& poly) {
  bool in = false;
  for (std::size_t k = 0, j = poly.size() - 1; k < poly.size(); j = k++) {
    const Vec2& a = poly[k];
    const Vec2& b = poly[j];
    if ((a.y > q.y) != (b.y > q.y)) {
      const double x = a.x + (q.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (q.x < x) in = !in;
    }
  }
  return in;
}

double polylineLength(const std::vector<Vec2>& line) {
  double len = 0;
  for (std::size_t k = 1; k < line.size(); ++k) len += glm::length(line[k] - line[k - 1]);
  return len;
}

std::vector<Vec2> fromBoost(const BLine& line) {
  std::vector<Vec2> out;
  out.reserve(line.size());
  for (const BPoint& p : line) {
    const Vec2 v(p.x(), p.y());
    if (out.empty() || v != out.back()) out.push_back(v);  // no zero-length segments
  }
  return out;
}

// The pieces of the boundary of the union of `polygons` (counter-clockwise) that lie inside
// `clip` (counter-clockwise; empty: no clip), oriented with the union on their left.
std::vector<std::vector<Vec2>> finishedContour(const std::vector<std::vector<Vec2>>& polygons,
                                               const std::vector<Vec2>& clip) {
  BMulti acc;
  for (const auto& p : polygons) {
    BMulti next;
    bg::union_(acc, toBoost(p), next);
    acc = std::move(next);
  }
  std::vector<BLine> rings;
  for (const BPolygon& p : acc) {
    rings.emplace_back(p.outer().begin(), p.outer().end());
    for (const auto& inner : p.inners()) rings.emplace_back(inner.begin(), inner.end());
  }
  std::vector<std::vector<Vec2>> out;
  if (clip.empty()) {
    for (const BLine& r : rings) {
      std::vector<Vec2> piece = fromBoost(r);
      if (piece.size() >= 2) out.push_back(std::move(piece));
    }
    return out;
  }
  const BPolygon bclip = toBoost(clip);
  double scale = 0;
  for (const Vec2& v : clip) scale = std::max({scale, std::abs(v.x), std::abs(v.y)});
  const double on_boundary = 1e-9 * std::max(1.0, 1e-3 * scale);
  for (const BLine& r : rings) {
    BMultiLine cut;
    bg::intersection(r, bclip, cut);  // keeps the ring's direction
    std::vector<std::vector<Vec2>> pieces;
    for (const BLine& l : cut) {
      // Split off the segments that run along the clip's boundary: they are the stock's face,
      // not a finished surface.
      const std::vector<Vec2> pts = fromBoost(l);
      std::vector<Vec2> cur;
      for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
        const Vec2 mid = 0.5 * (pts[k] + pts[k + 1]);
        if (boundaryDistance(mid, clip) <= on_boundary) {
          if (cur.size() >= 2) pieces.push_back(std::move(cur));
          cur.clear();
          continue;
        }
        if (cur.empty()) cur.push_back(pts[k]);
        cur.push_back(pts[k + 1]);
      }
      if (cur.size() >= 2) pieces.push_back(std::move(cur));
    }
    // Rejoin pieces the ring's start split (one piece's end is another's start).
    for (bool joined = true; joined;) {
      joined = false;
      for (std::size_t i = 0; i < pieces.size() && !joined; ++i) {
        for (std::size_t j = 0; j < pieces.size() && !joined; ++j) {
          if (i == j || pieces[i].front() == pieces[i].back()) continue;
          if (pieces[i].back() == pieces[j].front()) {
            pieces[i].insert(pieces[i].end(), pieces[j].begin() + 1, pieces[j].end());
            pieces.erase(pieces.begin() + static_cast<std::ptrdiff_t>(j));
            joined = true;
          }
        }
      }
    }
    for (auto& p : pieces) out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

BroachStockSection broachStockSection(const Stock& stock, const Pose& start) {
  BroachStockSection s;
  if (!isFinite(start.axis) || !isFinite(start.position_mm) || glm::length(start.axis) < 1e-12) {
    return s;
  }
  const Vec3 a = glm::normalize(start.axis);
  const Mat3 r = rotationFromZ(a);
  const Vec3 px = r * Vec3(1, 0, 0), py = r * Vec3(0, 1, 0);
  const Vec3& o = start.position_mm;
  if (const auto* box = std::get_if<BoxShape>(&stock.shape())) {
    double v0 = kInf, v1 = -kInf;
    Vec2 lo(kInf), hi(-kInf);
    for (int c = 0; c < 8; ++c) {
      const Vec3 corner((c & 1) ? box->max_mm.x : box->min_mm.x,
                        (c & 2) ? box->max_mm.y : box->min_mm.y,
                        (c & 4) ? box->max_mm.z : box->min_mm.z);
      const Vec3 d = corner - o;
      v0 = std::min(v0, glm::dot(d, a));
      v1 = std::max(v1, glm::dot(d, a));
      const Vec2 q(glm::dot(d, px), glm::dot(d, py));
      lo = glm::min(lo, q);
      hi = glm::max(hi, q);
    }
    s.has_extent = true;
    s.v0_mm = v0;
    s.v1_mm = v1;
    const double m = std::max({std::abs(a.x), std::abs(a.y), std::abs(a.z)});
    if (m >= 1.0 - 1e-12) s.polygon_mm = {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}};
    return s;
  }
  const auto& cyl = std::get<CylinderShape>(stock.shape());
  const double c = glm::dot(a, cyl.axis);
  const double ext = cyl.radius_mm * std::sqrt(std::max(0.0, 1.0 - c * c));
  const double e0 = glm::dot(cyl.base_center_mm - o, a);
  const double e1 = glm::dot(cyl.base_center_mm + cyl.length_mm * cyl.axis - o, a);
  s.has_extent = true;
  s.v0_mm = std::min(e0, e1) - ext;
  s.v1_mm = std::max(e0, e1) + ext;
  return s;
}

Result<BroachTopography> BroachTopography::create(const std::vector<BroachToothShape>& teeth,
                                                  const BroachMotion& motion,
                                                  const BroachStockSection& section) {
  if (teeth.empty()) return Error{"teeth: empty; a broach needs at least one tooth"};
  for (std::size_t i = 0; i < teeth.size(); ++i) {
    const BroachToothShape& t = teeth[i];
    const std::string at = "teeth[" + std::to_string(i) + "]";
    for (const Vec2& v : t.profile_mm) {
      if (!finite(v))
        return Error{at + ".profile_mm: vertex " + formatVector(v) + " is not finite"};
    }
    const std::string problem = simplePolygonProblem(t.profile_mm);
    if (!problem.empty()) return Error{at + ".profile_mm: " + problem};
    if (!std::isfinite(t.offset_along_cut_mm)) {
      return Error{at + ".offset_along_cut_mm: " + formatNumber(t.offset_along_cut_mm) +
                   " is not finite"};
    }
    if (!(std::isfinite(t.width_mm) && t.width_mm > 0)) {
      return Error{at + ".width_mm: " + formatNumber(t.width_mm) + " must be finite and > 0"};
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (teeth[j].tooth_id == t.tooth_id) {
        return Error{at + ".tooth_id: " + std::to_string(t.tooth_id) + " repeats teeth[" +
                     std::to_string(j) + "]'s"};
      }
    }
  }
  const BroachMotion& p = motion;
  if (!isFinite(p.start.position_mm)) {
    return Error{"start.position_mm: " + formatVector(p.start.position_mm) + " is not finite"};
  }
  if (!isFinite(p.start.axis) || std::abs(glm::length(p.start.axis) - 1.0) > 1e-6) {
    return Error{"start.axis: " + formatVector(p.start.axis) + " is not a unit vector"};
  }
  if (!(std::isfinite(p.stroke_mm) && p.stroke_mm > 0)) {
    return Error{"stroke_mm: " + formatNumber(p.stroke_mm) + " must be finite and > 0"};
  }
  if (!(std::isfinite(p.speed_mm_per_s) && p.speed_mm_per_s > 0)) {
    return Error{"speed_mm_per_s: " + formatNumber(p.speed_mm_per_s) + " must be finite and > 0"};
  }
  if (!std::isfinite(p.start_s))
    return Error{"start_s: " + formatNumber(p.start_s) + " is not finite"};
  std::vector<Vec2> offsets_mm(teeth.size(), Vec2(0.0));
  std::vector<bool> has_offset(teeth.size(), false);
  for (std::size_t k = 0; k < p.tooth_offsets.size(); ++k) {
    const ToothOffset& o = p.tooth_offsets[k];
    const std::string at = "tooth_offsets[" + std::to_string(k) + "]";
    std::size_t i = 0;
    while (i < teeth.size() && teeth[i].tooth_id != o.tooth_id) ++i;
    if (i == teeth.size()) {
      return Error{at + ".tooth_id: " + std::to_string(o.tooth_id) + " names no tooth"};
    }
    if (has_offset[i]) {
      return Error{at + ".tooth_id: " + std::to_string(o.tooth_id) + " has a second offset"};
    }
    if (!finite(o.offset_um)) {
      return Error{at + ".offset_um: " + formatVector(o.offset_um) + " is not finite"};
    }
    has_offset[i] = true;
    offsets_mm[i] = 1e-3 * o.offset_um;
  }
  std::vector<Vec2> clip;
  if (!section.polygon_mm.empty()) {
    for (const Vec2& v : section.polygon_mm) {
      if (!finite(v))
        return Error{"section.polygon_mm: vertex " + formatVector(v) + " is not finite"};
    }
    const std::string problem = simplePolygonProblem(section.polygon_mm);
    if (!problem.empty()) return Error{"section.polygon_mm: " + problem};
    clip = counterClockwise(section.polygon_mm);
  }
  if (section.has_extent && !(std::isfinite(section.v0_mm) && std::isfinite(section.v1_mm) &&
                              section.v1_mm > section.v0_mm)) {
    return Error{"section: the stock's extent along the stroke [" + formatNumber(section.v0_mm) +
                 ", " + formatNumber(section.v1_mm) + "] mm is empty"};
  }

  BroachTopography b;
  b.shapes_ = teeth;
  b.motion_ = motion;
  b.origin_ = p.start.position_mm;
  b.axis_ = glm::normalize(p.start.axis);
  const Mat3 r = rotationFromZ(b.axis_);
  b.px_ = r * Vec3(1, 0, 0);
  b.py_ = r * Vec3(0, 1, 0);
  b.clipped_ = !clip.empty();

  std::vector<std::vector<Vec2>> nominal;
  double max_offset = 0, w_min = kInf, w_max = -kInf;
  for (std::size_t i = 0; i < teeth.size(); ++i) {
    Tooth t;
    t.id = teeth[i].tooth_id;
    t.w_mm = teeth[i].offset_along_cut_mm;
    nominal.push_back(counterClockwise(teeth[i].profile_mm));
    t.poly = nominal.back();
    t.lo = Vec2(kInf);
    t.hi = Vec2(-kInf);
    for (Vec2& v : t.poly) {
      v += offsets_mm[i];
      t.lo = glm::min(t.lo, v);
      t.hi = glm::max(t.hi, v);
    }
    max_offset = std::max(max_offset, glm::length(offsets_mm[i]));
    w_min = std::min(w_min, t.w_mm);
    w_max = std::max(w_max, t.w_mm);
    b.teeth_.push_back(std::move(t));
  }
  // Passing order: decreasing w; equal w, the later in the list passes later.
  std::vector<std::size_t> order(teeth.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return b.teeth_[x].w_mm > b.teeth_[y].w_mm;
  });
  for (std::size_t k = 0; k < order.size(); ++k) b.teeth_[order[k]].rank = static_cast<int>(k);

  b.contours_ = finishedContour(nominal, clip);
  if (b.contours_.empty()) {
    return Error{"teeth: the teeth's profiles leave no finished contour" +
                 std::string(clip.empty() ? "" : " inside the stock's cross-section")};
  }
  std::vector<double> lengths;
  for (const auto& c : b.contours_) lengths.push_back(polylineLength(c));
  std::vector<std::size_t> by_length(b.contours_.size());
  for (std::size_t i = 0; i < by_length.size(); ++i) by_length[i] = i;
  std::stable_sort(by_length.begin(), by_length.end(),
                   [&](std::size_t x, std::size_t y) { return lengths[x] > lengths[y]; });
  std::vector<std::vector<Vec2>> sorted;
  for (std::size_t i : by_length) sorted.push_back(std::move(b.contours_[i]));
  b.contours_ = std::move(sorted);
  const std::vector<Vec2>& c = b.contours_.front();
  b.closed_ = c.size() > 2 && c.front() == c.back();
  b.cum_.assign(1, 0.0);
  for (std::size_t k = 1; k < c.size(); ++k) {
    b.cum_.push_back(b.cum_.back() + glm::length(c[k] - c[k - 1]));
  }

  // Rows: the stock's extent (else the stroke) where every tooth's face passes.
  const double base0 = section.has_extent ? section.v0_mm : 0.0;
  const double base1 = section.has_extent ? section.v1_mm : p.stroke_mm;
  b.v0_ = std::max(base0, w_max);
  b.v1_ = std::min(base1, w_min + p.stroke_mm);
  if (!(b.v1_ > b.v0_)) {
    return Error{"stroke_mm: " + formatNumber(p.stroke_mm) + " mm leaves no stroke position " +
                 (section.has_extent ? "inside the stock (v from " : "of the stroke (v from ") +
                 formatNumber(base0) + " to " + formatNumber(base1) +
                 " mm) that every tooth's face passes (v from " + formatNumber(w_max) + " to " +
                 formatNumber(w_min + p.stroke_mm) + " mm)"};
  }

  // The vibration's bound over the patch's pass times: the modes exactly, sampled records by
  // probing what the modes do not explain.
  if (!p.vibration.empty()) {
    double modes_um = 0;
    for (const VibrationMode& m : p.vibration.modes()) modes_um += std::abs(m.amplitude_um);
    const double t0 = p.start_s + (b.v0_ - w_max) / p.speed_mm_per_s;
    const double t1 = p.start_s + (b.v1_ - w_min) / p.speed_mm_per_s;
    double rest_um = 0;
    constexpr int kProbes = 8193;
    for (int k = 0; k < kProbes; ++k) {
      const double t = t0 + (t1 - t0) * k / (kProbes - 1);
      Vec3 d = p.vibration.displacementUm(t);
      for (const VibrationMode& m : p.vibration.modes()) {
        d[m.axis] -=
            m.amplitude_um * std::sin(2 * std::numbers::pi * m.frequency_hz * t + m.phase_rad);
      }
      rest_um = std::max(rest_um, glm::length(d));
    }
    b.sampled_ = rest_um > 1e-9;
    b.bound_ = 1e-3 * (modes_um + (b.sampled_ ? 2 * rest_um : 0.0));
  }
  b.delta_ = std::max(1e-3, 4 * (max_offset + b.bound_));
  return b;
}

Vec2 BroachTopography::toProfile(const Vec3& p_mm) const {
  const Vec3 d = p_mm - origin_;
  return {glm::dot(d, px_), glm::dot(d, py_)};
}

double BroachTopography::strokePosition(const Vec3& p_mm) const {
  return glm::dot(p_mm - origin_, axis_);
}

double BroachTopography::passTimeS(std::size_t tooth_index, double v_mm) const {
  return motion_.start_s + (v_mm - teeth_[tooth_index].w_mm) / motion_.speed_mm_per_s;
}

Vec2 BroachTopography::shiftMm(std::size_t tooth, double v_mm) const {
  if (motion_.vibration.empty()) return Vec2(0.0);
  const Vec3 d = motion_.vibration.displacementUm(passTimeS(tooth, v_mm));
  return 1e-3 * Vec2(glm::dot(d, px_), glm::dot(d, py_));
}

std::optional<std::uint32_t> BroachTopography::lastToothAt(Vec2 q, double tolerance_mm) const {
  if (!finite(q)) return std::nullopt;
  double best = kInf;
  std::vector<double> dist(teeth_.size(), kInf);
  for (std::size_t i = 0; i < teeth_.size(); ++i) {
    const Tooth& t = teeth_[i];
    if (q.x < t.lo.x - tolerance_mm || q.x > t.hi.x + tolerance_mm || q.y < t.lo.y - tolerance_mm ||
        q.y > t.hi.y + tolerance_mm) {
      continue;
    }
    const double d = boundaryDistance(q, t.poly);
    if (d > tolerance_mm && !inside(q, t.poly)) continue;
    dist[i] = d;
    best = std::min(best, d);
  }
  if (best == kInf) return std::nullopt;
  int rank = -1;
  std::uint32_t id = kNoTooth;
  for (std::size_t i = 0; i < teeth_.size(); ++i) {
    if (dist[i] <= best + kTieMm && teeth_[i].rank > rank) {
      rank = teeth_[i].rank;
      id = teeth_[i].id;
    }
  }
  return id;
}

BroachTopography::Column BroachTopography::column(double u_mm) const {
  const std::vector<Vec2>& c = contour();
  const std::size_t nseg = c.size() - 1;
  const double length = cum_.back();
  const double u = std::clamp(std::isfinite(u_mm) ? u_mm : 0.0, 0.0, length);
  const auto segNormal = [&](std::size_t s) {
    const Vec2 d = c[s + 1] - c[s];
    return glm::normalize(Vec2(d.y, -d.x));
  };
  const auto bisector = [](const Vec2& a, const Vec2& b) {
    const Vec2 m = a + b;
    return glm::length(m) < 1e-9 ? b : glm::normalize(m);
  };
  const std::size_t j =
      static_cast<std::size_t>(std::upper_bound(cum_.begin(), cum_.end(), u) - cum_.begin());
  const std::size_t seg = j == 0 ? 0 : std::min(j - 1, nseg - 1);
  const double snap = 1e-12 * std::max(1.0, length);
  Column col;
  std::size_t vertex = nseg + 1;  // none
  if (std::abs(u - cum_[seg]) <= snap) {
    vertex = seg;
  } else if (std::abs(u - cum_[seg + 1]) <= snap) {
    vertex = seg + 1;
  }
  if (vertex <= nseg) {
    col.p = c[vertex];
    if (vertex > 0 && vertex < nseg) {
      col.n = bisector(segNormal(vertex - 1), segNormal(vertex));
    } else if (closed_) {
      col.n = bisector(segNormal(nseg - 1), segNormal(0));
    } else {
      col.n = segNormal(vertex == 0 ? 0 : nseg - 1);
    }
  } else {
    const double t = (u - cum_[seg]) / (cum_[seg + 1] - cum_[seg]);
    col.p = c[seg] + t * (c[seg + 1] - c[seg]);
    col.n = segNormal(seg);
  }
  // Candidate edges: those that can cross the cast line within the window under any shift of
  // at most bound_ (a uniform shift changes every h by the same amount and every a by at most
  // its length).
  const double slack = bound_ + 1e-12;
  const double reach = delta_ + 2 * slack;
  for (std::size_t i = 0; i < teeth_.size(); ++i) {
    const Tooth& t = teeth_[i];
    if (col.p.x < t.lo.x - reach || col.p.x > t.hi.x + reach || col.p.y < t.lo.y - reach ||
        col.p.y > t.hi.y + reach) {
      continue;
    }
    const int begin = static_cast<int>(col.edges.size());
    for (std::size_t k = 0; k < t.poly.size(); ++k) {
      const Vec2 d1 = t.poly[k] - col.p, d2 = t.poly[(k + 1) % t.poly.size()] - col.p;
      const CastEdge e{cross(col.n, d1), cross(col.n, d2), glm::dot(col.n, d1),
                       glm::dot(col.n, d2)};
      if (std::min(e.h1, e.h2) <= slack && std::max(e.h1, e.h2) > -slack &&
          std::min(e.a1, e.a2) <= delta_ + slack && std::max(e.a1, e.a2) >= -delta_ - slack) {
        col.edges.push_back(e);
      }
    }
    const int end = static_cast<int>(col.edges.size());
    if (end > begin) col.teeth.push_back({static_cast<int>(i), begin, end});
  }
  return col;
}

BroachHeight BroachTopography::cast(const Column& c, const std::vector<Vec2>& shift_mm) const {
  constexpr int kInline = 32;
  double inline_reach[kInline];
  std::vector<double> heap;
  double* reach = inline_reach;
  if (c.teeth.size() > kInline) {
    heap.resize(c.teeth.size());
    reach = heap.data();
  }
  const double bound2 = bound_ * bound_;
  double best = -kInf;
  for (std::size_t k = 0; k < c.teeth.size(); ++k) {
    const CastTooth& ct = c.teeth[k];
    const Vec2 d = shift_mm[static_cast<std::size_t>(ct.tooth)];
    const double dh = cross(c.n, d), da = glm::dot(c.n, d);
    double exit = -kInf, entry = -kInf;
    const auto edge = [&](const CastEdge& e) {
      const double h1 = e.h1 + dh, h2 = e.h2 + dh;
      if ((h1 > 0) == (h2 > 0)) return;
      const double s = e.a1 + da + (e.a2 - e.a1) * (h1 / (h1 - h2));
      if (s < -delta_ || s > delta_) return;
      // The tooth's polygon is counter-clockwise: crossing to the cast's left leaves it.
      if (h2 > h1) {
        exit = std::max(exit, s);
      } else {
        entry = std::max(entry, s);
      }
    };
    if (glm::dot(d, d) <= bound2) {
      for (int e = ct.edge_begin; e < ct.edge_end; ++e) edge(c.edges[static_cast<std::size_t>(e)]);
    } else {  // shifted beyond the bound the candidate edges were chosen for: every edge
      const std::vector<Vec2>& poly = teeth_[static_cast<std::size_t>(ct.tooth)].poly;
      for (std::size_t j = 0; j < poly.size(); ++j) {
        const Vec2 d1 = poly[j] - c.p, d2 = poly[(j + 1) % poly.size()] - c.p;
        edge({cross(c.n, d1), cross(c.n, d2), glm::dot(c.n, d1), glm::dot(c.n, d2)});
      }
    }
    if (exit == -kInf && entry == -kInf) {
      reach[k] = -kInf;  // its boundary does not cross the window
      continue;
    }
    reach[k] = entry > exit ? delta_ : exit;  // the window's end is inside after a last entry
    best = std::max(best, reach[k]);
  }
  BroachHeight h;
  if (best == -kInf) return h;
  int rank = -1;
  for (std::size_t k = 0; k < c.teeth.size(); ++k) {
    const Tooth& t = teeth_[static_cast<std::size_t>(c.teeth[k].tooth)];
    if (reach[k] >= best - kTieMm && t.rank > rank) {
      rank = t.rank;
      h.tooth_id = t.id;
    }
  }
  h.height_um = -1000.0 * best;
  return h;
}

void BroachTopography::shiftsAt(double v_mm, const Column& c, std::vector<Vec2>& shift_mm) const {
  shift_mm.resize(teeth_.size(), Vec2(0.0));
  for (const CastTooth& ct : c.teeth) {
    shift_mm[static_cast<std::size_t>(ct.tooth)] =
        shiftMm(static_cast<std::size_t>(ct.tooth), v_mm);
  }
}

BroachHeight BroachTopography::heightAt(double u_mm, double v_mm) const {
  const Column c = column(u_mm);
  std::vector<Vec2> shifts;
  shiftsAt(v_mm, c, shifts);
  return cast(c, shifts);
}

std::vector<BroachHeight> BroachTopography::strokeProfile(double u_mm, double v0_mm,
                                                          double spacing_mm, int count) const {
  std::vector<BroachHeight> out(static_cast<std::size_t>(std::max(count, 0)));
  const Column c = column(u_mm);
  std::vector<Vec2> shifts;
  for (std::size_t k = 0; k < out.size(); ++k) {
    shiftsAt(v0_mm + static_cast<double>(k) * spacing_mm, c, shifts);
    out[k] = cast(c, shifts);
  }
  return out;
}

Result<BroachPatch> BroachTopography::patch(const std::string& name, int rows, int cols) const {
  if (rows < 2 || rows > kMaxPatchSide) {
    return Error{"patch_rows: " + std::to_string(rows) + " is out of range (2 to " +
                 std::to_string(kMaxPatchSide) + ")"};
  }
  if (cols < 2 || cols > kMaxPatchSide) {
    return Error{"patch_cols: " + std::to_string(cols) + " is out of range (2 to " +
                 std::to_string(kMaxPatchSide) + ")"};
  }
  const double cells = static_cast<double>(rows) * static_cast<double>(cols);
  if (cells > kMaxPatchCells) {
    return Error{"patch_rows x patch_cols: " + std::to_string(rows) + " x " + std::to_string(cols) +
                 " = " + formatNumber(cells) + " cells exceeds " + formatNumber(kMaxPatchCells)};
  }
  BroachPatch out;
  HeightPatch& hp = out.patch;
  hp.name = name;
  hp.kind = PatchParametrisation::Planar;
  hp.rows = rows;
  hp.cols = cols;
  hp.u0_mm = 0;
  hp.u1_mm = contourLengthMm();
  hp.v0_mm = v0_;
  hp.v1_mm = v1_;
  hp.contour_mm = contour();
  hp.origin_mm = origin_;
  hp.profile_x = px_;
  hp.profile_y = py_;
  hp.sweep_dir = axis_;
  const auto n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  hp.offsets_um.resize(n);
  out.tooth_ids.resize(n);

  std::vector<Column> columns(static_cast<std::size_t>(cols));
  for (int j = 0; j < cols; ++j) {
    columns[static_cast<std::size_t>(j)] = column(hp.u1_mm * j / (cols - 1));
  }
  std::vector<Vec2> shifts(teeth_.size(), Vec2(0.0));
  const bool still = motion_.vibration.empty();  // every row is the first
  for (int r = 0; r < rows; ++r) {
    const std::size_t row = static_cast<std::size_t>(r) * static_cast<std::size_t>(cols);
    if (still && r > 0) {
      std::copy_n(hp.offsets_um.begin(), cols,
                  hp.offsets_um.begin() + static_cast<std::ptrdiff_t>(row));
      std::copy_n(out.tooth_ids.begin(), cols,
                  out.tooth_ids.begin() + static_cast<std::ptrdiff_t>(row));
      continue;
    }
    const double v = v0_ + (v1_ - v0_) * r / (rows - 1);
    for (std::size_t i = 0; i < teeth_.size(); ++i) shifts[i] = shiftMm(i, v);
    for (std::size_t j = 0; j < columns.size(); ++j) {
      const BroachHeight h = cast(columns[j], shifts);
      hp.offsets_um[row + j] = static_cast<float>(h.height_um);
      out.tooth_ids[row + j] = h.tooth_id;
    }
  }
  out.uncut_cells = std::count(out.tooth_ids.begin(), out.tooth_ids.end(), kNoTooth);
  return out;
}

}  // namespace dextwin::sim
