#include "dextwin/sim/kernel/revolved_cut.h"

#include "dexel_editor.h"
#include "dextwin/sim/core/format.h"
#include "dextwin/sim/kernel/normal_codec.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <variant>
#include <vector>

namespace dextwin::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string bad(const char* field, double v, const char* why) {
  return std::string(field) + ": " + formatNumber(v) + " " + why;
}

// The cut in lattice-local coordinates: ρ measured from the axis, a along it.
struct Local {
  int axis;
  Vec3 point;                                      // on the axis, local
  double radius, nose, a0, a1;                     // a0 <= a1
  double centre() const { return radius + nose; }  // the nose centre's distance from the axis

  // Whether axial position a lies in the pass, where the finished radius bounds the cut (closed
  // with a nose; open for a sharp corner, whose end faces bound what stays).
  bool inPass(double a) const { return nose > 0 ? a >= a0 && a <= a1 : a > a0 && a < a1; }
  // The radius beyond which material goes at axial position a (infinite: none removed).
  double limit(double a) const {
    if (inPass(a)) return radius;
    if (!(nose > 0)) return kInf;
    const double d = a < a0 ? a0 - a : a - a1;
    if (d >= nose) return kInf;
    return centre() - std::sqrt(nose * nose - d * d);
  }
  // The material's outward normal (into the removed region) at a boundary point with axial
  // position a and unit radial direction rho_hat at radius rho = limit(a).
  Vec3 normal(double a, double rho, const Vec3& rho_hat) const {
    Vec3 e(0.0);
    e[axis] = 1.0;
    if (inPass(a)) return rho_hat;
    const double end = a < a0 ? a0 : a1;
    const Vec3 n = (centre() - rho) * rho_hat + (end - a) * e;  // towards the nose centre
    const double len = glm::length(n);
    return len > 0 ? n / len : rho_hat;
  }
};

// The wedge of a partial turn in the plane across the spindle, in its (U, V) coordinates (U, V the
// lattice axes after the spindle's in cyclic order): the closed set of angles [angle0, angle1]
// from U towards V. Spans up to pi are the intersection of the half-planes on the wedge's side of
// the two boundary rays, larger spans their union.
struct Wedge {
  Vec2 b0{0.0}, b1{0.0};  // unit directions of the boundary rays at angle0 and angle1
  bool convex = true;

  // >= 0 on the wedge's side of each boundary line (linear in x).
  double side0(const Vec2& x) const { return b0.x * x.y - b0.y * x.x; }
  double side1(const Vec2& x) const { return x.x * b1.y - x.y * b1.x; }
  bool contains(const Vec2& x) const {
    const bool in0 = side0(x) >= 0.0, in1 = side1(x) >= 0.0;
    return convex ? in0 && in1 : in0 || in1;
  }
  // The material's outward normals on the side faces: the planes' normals into the wedge.
  Vec2 normal0() const { return {-b0.y, b0.x}; }
  Vec2 normal1() const { return {b1.y, -b1.x}; }
};

// What bounds an end of a removed piece of a ray.
enum class Bound : std::uint8_t { None, Radial, Face0, Face1 };

struct Range {
  double lo, hi;
  Bound blo, bhi;
};

// The part of a line t -> P0 + (t - tc) D in a half-plane side(x) >= 0 (side linear): empty,
// the whole line, or a half-line bounded by `face`.
bool halfLine(double alpha, double beta, double tc, Bound face, Range& r) {
  r = {-kInf, kInf, Bound::None, Bound::None};
  if (beta > 0) {
    r.lo = tc - alpha / beta;
    r.blo = face;
  } else if (beta < 0) {
    r.hi = tc - alpha / beta;
    r.bhi = face;
  } else {
    return alpha >= 0.0;
  }
  return true;
}

// The part of the line t -> p0 + (t - tc) dir in the wedge: at most two ranges, sorted and
// disjoint, each end bounded by a face or unbounded; returns how many.
int wedgeOnLine(const Wedge& wedge, const Vec2& p0, const Vec2& dir, double tc, Range out[2]) {
  Range h0, h1;
  const bool in0 = halfLine(wedge.side0(p0), wedge.side0(dir), tc, Bound::Face0, h0);
  const bool in1 = halfLine(wedge.side1(p0), wedge.side1(dir), tc, Bound::Face1, h1);
  int wn = 0;
  if (wedge.convex) {
    if (in0 && in1) {
      Range x = h0;
      if (h1.lo > x.lo) {
        x.lo = h1.lo;
        x.blo = h1.blo;
      }
      if (h1.hi < x.hi) {
        x.hi = h1.hi;
        x.bhi = h1.bhi;
      }
      if (x.lo < x.hi) out[wn++] = x;
    }
  } else if (in0 && in1) {
    // Two half-lines (or whole lines): their union.
    const bool all0 = h0.lo == -kInf && h0.hi == kInf, all1 = h1.lo == -kInf && h1.hi == kInf;
    if (all0 || all1) {
      out[wn++] = {-kInf, kInf, Bound::None, Bound::None};
    } else if (h0.hi == kInf && h1.hi == kInf) {  // both upwards
      out[wn++] = h0.lo < h1.lo ? h0 : h1;
    } else if (h0.lo == -kInf && h1.lo == -kInf) {  // both downwards
      out[wn++] = h0.hi > h1.hi ? h0 : h1;
    } else {
      const Range& down = h0.lo == -kInf ? h0 : h1;
      const Range& up = h0.lo == -kInf ? h1 : h0;
      if (up.lo <= down.hi) {
        out[wn++] = {-kInf, kInf, Bound::None, Bound::None};
      } else {
        out[wn++] = down;
        out[wn++] = up;
      }
    }
  } else if (in0 || in1) {
    out[wn++] = in0 ? h0 : h1;
  }
  return wn;
}

// The part of a ray's line in the wedge (it depends only on the ray's offset from the axis).
struct LineInWedge {
  int n = 0;
  Range range[2];
};

// One piece of a ray the cut removes, quantised, with its ends' encoded normals.
struct Piece {
  std::uint32_t q0, q1, n0, n1;
};

// What the cut removes from one ray: up to three pieces in order along it, and the span they
// cover (for the chunk flags).
struct RayCut {
  int count = 0;
  Piece piece[3];
  double lo = 0, hi = 0;
};

// Where a piece's ends lie and what bounds them, before their normals are encoded (kNone: an
// end of the ray, where no material stays).
struct PieceEnds {
  double t0, t1;
  Bound b0, b1;
};

// The pieces of r (bit i: piece i) that overlap the span from ray (iu, iv)'s first material end
// to its last: subtracting any other changes nothing (subtract changes a ray iff a piece
// overlaps one of its intervals, and never adds material).
unsigned materialPieces(const DexelGrid& grid, int iu, int iv, const RayCut& r) {
  DexelGrid::Scratch scratch;
  const auto m = grid.ray(iu, iv, scratch);
  if (m.empty()) return 0;
  const std::uint32_t m0 = m.front().lo.pos, m1 = m.back().hi.pos;
  unsigned mask = 0;
  for (int i = 0; i < r.count; ++i) {
    const Piece& p = r.piece[i];
    if (p.q0 < p.q1 && p.q1 > m0 && p.q0 < m1) mask |= 1u << i;
  }
  return mask;
}

// Up to four disjoint index ranges [lo, hi] of a row.
struct IndexRanges {
  int n = 0;
  int lo[4], hi[4];
  void add(int a, int b) {
    if (a <= b) {
      lo[n] = a;
      hi[n] = b;
      ++n;
    }
  }
};

// The encoded normal of a wedge's side face of in-plane normal n2 (U, V) about spindle `axis`.
std::uint32_t faceNormal(int axis, const Vec2& n2) {
  Vec3 n(0.0);
  n[axisU(axis)] = n2.x;
  n[axisV(axis)] = n2.y;
  return encodeNormal(n);
}

// Everything one grid's rays share.
struct GridCut {
  const Local* c = nullptr;
  const Wedge* wedge = nullptr;  // null: the full turn
  const GridFrame* f = nullptr;
  int k = 0;
  double length = 0;
  std::uint32_t q_end = 0;
  std::uint32_t enc_zero = 0;  // encodeNormal(0): at the ray's ends, where no material stays
  std::uint32_t enc_face0 = 0, enc_face1 = 0;  // the wedge's side faces' (faceNormal)

  // Across the axis, a partial turn: the part in the wedge of the line of the rays at offset w
  // from the axis across both.
  LineInWedge lineInWedge(double w) const {
    Vec2 p0(0.0), dir(0.0);  // the line in (U, V): p0 at t = tc, unit direction
    if (k == axisU(c->axis)) {
      p0 = Vec2(0.0, w);
      dir = Vec2(1.0, 0.0);
    } else {
      p0 = Vec2(w, 0.0);
      dir = Vec2(0.0, 1.0);
    }
    LineInWedge l;
    l.n = wedgeOnLine(*wedge, p0, dir, c->point[k], l.range);
    return l;
  }

  // Across the axis: the ray at offset w from the axis across both, where the limit radius is g
  // (finite), its line's part in the wedge `in` (a partial turn; else null): its pieces
  // quantised, their ends in `ends` for encode().
  void acrossPieces(double g, double w, const LineInWedge* in, RayCut& r, PieceEnds ends[3]) const {
    const double tc = c->point[k];
    const double s2 = g * g - w * w;
    const double s = s2 > 0 ? std::sqrt(s2) : 0.0;
    r.count = 0;
    if (wedge == nullptr) {
      // The full turn. Below the axis' crossing: (0, tc - s); above: (tc + s, length).
      const double below = std::min(tc - s, length), above = std::max(tc + s, 0.0);
      if (s2 <= 0) {  // the whole ray lies beyond the limit
        ends[r.count] = {0, 0, Bound::None, Bound::None};
        r.piece[r.count++] = {0, q_end, 0, 0};
        r.lo = 0;
        r.hi = length;
      } else {
        if (below > 0) {
          ends[r.count] = {0, below, Bound::None, Bound::Radial};
          r.piece[r.count++] = {0, f->quantize(k, below), 0, 0};
        }
        if (above < length) {
          ends[r.count] = {above, 0, Bound::Radial, Bound::None};
          r.piece[r.count++] = {f->quantize(k, above), q_end, 0, 0};
        }
        r.lo = below > 0 ? 0 : above;
        r.hi = above < length ? length : below;
      }
      return;
    }
    // A partial turn: the line's part in the wedge (at most two ranges) meets its part beyond
    // the limit (at most two ranges) in at most three pieces.
    const int wn = in->n;
    const Range* in_wedge = in->range;
    Range beyond[2];
    int bn = 0;
    if (s2 <= 0) {
      beyond[bn++] = {-kInf, kInf, Bound::None, Bound::None};
    } else {
      beyond[bn++] = {-kInf, tc - s, Bound::None, Bound::Radial};
      beyond[bn++] = {tc + s, kInf, Bound::Radial, Bound::None};
    }
    // Both lists are sorted and disjoint: so are their pairwise intersections, in this order.
    for (int i = 0; i < wn; ++i) {
      for (int j = 0; j < bn; ++j) {
        Range x = in_wedge[i];
        if (beyond[j].lo > x.lo) {
          x.lo = beyond[j].lo;
          x.blo = beyond[j].blo;
        }
        if (beyond[j].hi < x.hi) {
          x.hi = beyond[j].hi;
          x.bhi = beyond[j].bhi;
        }
        if (!(x.lo < x.hi) || x.hi <= 0 || x.lo >= length) continue;
        Piece p{0, 0, 0, 0};
        PieceEnds e{0, 0, Bound::None, Bound::None};
        if (x.lo <= 0) {
          x.lo = 0;
          p.q0 = 0;
        } else {
          p.q0 = f->quantize(k, x.lo);
          e.t0 = x.lo;
          e.b0 = x.blo;
        }
        if (x.hi >= length) {
          x.hi = length;
          p.q1 = q_end;
        } else {
          p.q1 = f->quantize(k, x.hi);
          e.t1 = x.hi;
          e.b1 = x.bhi;
        }
        if (r.count == 0) r.lo = x.lo;
        r.hi = x.hi;
        ends[r.count] = e;
        r.piece[r.count++] = p;
      }
    }
  }

  // The encoded normals of acrossPieces' pieces (the same a, g and w) in `mask`; the others are
  // dropped (emptied).
  void encode(double a, double w, unsigned mask, RayCut& r, const PieceEnds ends[3]) const {
    const int w_axis = 3 - k - c->axis;
    const double tc = c->point[k];
    const auto encodeAt = [&](Bound b, double t) {
      switch (b) {
        case Bound::Radial: {
          Vec3 d(0.0);
          d[k] = t - tc;
          d[w_axis] = w;
          const double rho = glm::length(d);
          return encodeNormal(c->normal(a, rho, rho > 0 ? d / rho : Vec3(0.0)));
        }
        case Bound::Face0:
          return enc_face0;
        case Bound::Face1:
          return enc_face1;
        case Bound::None:
          break;
      }
      return enc_zero;
    };
    for (int i = 0; i < r.count; ++i) {
      if ((mask >> i & 1u) == 0) {
        r.piece[i].q1 = r.piece[i].q0;
        continue;
      }
      r.piece[i].n0 = encodeAt(ends[i].b0, ends[i].t0);
      r.piece[i].n1 = encodeAt(ends[i].b1, ends[i].t1);
    }
  }

  RayCut across(double a, double g, double w, const LineInWedge* in) const {
    RayCut r;
    PieceEnds ends[3];
    acrossPieces(g, w, in, r, ends);
    encode(a, w, ~0u, r, ends);
    return r;
  }
};

// The largest distance from the spindle axis (lattice axis `axis` through `point`, local) of any
// point of the stock, local: no ray beyond it holds material, now or after any cut.
double stockReach(const Stock& stock, int axis, const Vec3& point) {
  const int u = axisU(axis), v = axisV(axis);
  if (const auto* cyl = std::get_if<CylinderShape>(&stock.shape());
      cyl != nullptr && stock.latticeAxis() == axis) {
    return std::hypot(cyl->base_center_mm[u] - point[u], cyl->base_center_mm[v] - point[v]) +
           cyl->radius_mm;
  }
  const Aabb b = stock.bounds();
  const double du = std::max(std::abs(b.lo[u] - point[u]), std::abs(b.hi[u] - point[u]));
  const double dv = std::max(std::abs(b.lo[v] - point[v]), std::abs(b.hi[v] - point[v]));
  return std::hypot(du, dv);
}

}  // namespace

std::string RevolvedCut::problem() const {
  if (axis < 0 || axis > 2) return bad("axis", axis, "is not 0, 1 or 2 (x, y, z)");
  if (!isFinite(axis_point_mm)) return "axis_point_mm: not finite";
  if (!(radius_mm > 0) || !std::isfinite(radius_mm)) {
    return bad("radius_mm", radius_mm, "must be a finite number > 0");
  }
  if (!(nose_radius_mm >= 0) || !std::isfinite(nose_radius_mm)) {
    return bad("nose_radius_mm", nose_radius_mm, "must be a finite number >= 0");
  }
  if (!std::isfinite(start_mm)) return bad("start_mm", start_mm, "is not finite");
  if (!std::isfinite(end_mm)) return bad("end_mm", end_mm, "is not finite");
  if (!std::isfinite(angle0_rad)) return bad("angle0_rad", angle0_rad, "is not finite");
  if (!std::isfinite(angle1_rad)) return bad("angle1_rad", angle1_rad, "is not finite");
  if (!(angle1_rad >= angle0_rad)) {
    return bad("angle1_rad", angle1_rad, "must not be below angle0_rad");
  }
  return {};
}

Result<RevolvedCutStats> cutRevolved(TriDexel& model, const RevolvedCut& cut, int threads) {
  if (const std::string p = cut.problem(); !p.empty()) return Error{p};
  const GridFrame& f = model.frame();
  Local c;
  c.axis = cut.axis;
  c.point = model.toLocal(cut.axis_point_mm);
  c.radius = cut.radius_mm;
  c.nose = cut.nose_radius_mm;
  const double o = f.origin_mm[cut.axis];
  c.a0 = std::min(cut.start_mm, cut.end_mm) - o;
  c.a1 = std::max(cut.start_mm, cut.end_mm) - o;
  RevolvedCutStats stats;
  if (cut.angle1_rad == cut.angle0_rad) {  // an empty sector: nothing
    for (int k = 0; k < 3; ++k) stats.ray_tests += f.rays(k);
    return stats;
  }
  Wedge wedge;
  if (!cut.fullTurn()) {
    wedge.b0 = Vec2(std::cos(cut.angle0_rad), std::sin(cut.angle0_rad));
    wedge.b1 = Vec2(std::cos(cut.angle1_rad), std::sin(cut.angle1_rad));
    wedge.convex = cut.angle1_rad - cut.angle0_rad <= std::numbers::pi;
  }
  // Where the cut reaches along the axis at all (the pass widened by the nose).
  const double reach0 = c.a0 - c.nose, reach1 = c.a1 + c.nose;
  // No ray farther than this from the spindle axis holds material (with a margin far above
  // rounding, far below a cell).
  const double margin = 1e-3 * f.h_mm;
  const double reach = stockReach(model.localStock(), c.axis, c.point) + margin;
  const std::uint32_t enc_zero = encodeNormal(Vec3(0.0));
  const std::uint32_t enc_face0 = cut.fullTurn() ? 0 : faceNormal(c.axis, wedge.normal0());
  const std::uint32_t enc_face1 = cut.fullTurn() ? 0 : faceNormal(c.axis, wedge.normal1());
  // Nodes along lattice axis j with coordinates in [lo, hi] (clamped first: no overflow).
  const auto nodes = [&](int j, double lo, double hi, int& i0, int& i1) {
    const double top = f.rayLength(j) + f.h_mm;
    f.nodeRange(j, std::clamp(lo, -f.h_mm, top), std::clamp(hi, -f.h_mm, top), i0, i1);
  };
  // Whether any node along the axis lies in the pass (else no ray gets the pass' pieces).
  bool pass_nodes = false;
  {
    int i0 = 0, i1 = -1;
    nodes(c.axis, c.a0, c.a1, i0, i1);
    for (int i = std::max(0, i0 - 1); i <= std::min(f.cells[c.axis] - 1, i1 + 1); ++i) {
      pass_nodes = pass_nodes || c.inPass(f.node(i));
    }
  }
  // One thread cuts inline; more in the caller's arena when it has that many (setting up an
  // arena costs about 0.1 ms), else in one arena for the three grids.
  const bool parallel = threads > 1;
  std::optional<tbb::task_arena> arena;
  if (parallel && tbb::this_task_arena::max_concurrency() != threads) arena.emplace(threads);
  const DexelEditor edit(model);
  for (int k = 0; k < 3; ++k) {
    DexelGrid& grid = edit.grid(k);
    GridCut gc;
    gc.c = &c;
    gc.wedge = cut.fullTurn() ? nullptr : &wedge;
    gc.f = &f;
    gc.k = k;
    gc.length = f.rayLength(k);
    gc.q_end = f.quantize(k, gc.length);
    gc.enc_zero = enc_zero;
    gc.enc_face0 = enc_face0;
    gc.enc_face1 = enc_face1;
    const double length = gc.length;
    const int u = axisU(k), v = axisV(k);
    const int nu = grid.countU(), rows = grid.countV();
    stats.ray_tests += f.rays(k);  // every ray is tested, most of them by their row's bounds

    const bool a_along_u = k != c.axis && u == c.axis;  // else along v (rows of one a)
    const int w_lattice_axis = 3 - k - c.axis;
    // The rows the cut can reach: within the stock's reach of the axis, or (rows of one a) the
    // pass widened by the nose, a node more each side for rounding.
    int row_lo = 0, row_hi = -1;
    if (k == c.axis || a_along_u) {
      nodes(v, c.point[v] - reach, c.point[v] + reach, row_lo, row_hi);
    } else {
      nodes(v, reach0, reach1, row_lo, row_hi);
      row_lo = std::max(0, row_lo - 1);
      row_hi = std::min(rows - 1, row_hi + 1);
    }
    if (row_lo > row_hi) continue;
    // Across the axis, the offsets from it within the stock's reach.
    int w_lo = 0, w_hi = -1;
    if (k != c.axis) {
      nodes(w_lattice_axis, c.point[w_lattice_axis] - reach, c.point[w_lattice_axis] + reach, w_lo,
            w_hi);
    }

    // Across the axis, a partial turn: the part in the wedge of each offset's line.
    std::vector<LineInWedge> lines;
    if (k != c.axis && gc.wedge != nullptr) {
      lines.resize(static_cast<std::size_t>(f.cells[w_lattice_axis]));
      for (int i = w_lo; i <= w_hi; ++i) {
        lines[static_cast<std::size_t>(i)] = gc.lineInWedge(f.node(i) - c.point[w_lattice_axis]);
      }
    }
    const auto lineAt = [&](int i) {
      return lines.empty() ? nullptr : &lines[static_cast<std::size_t>(i)];
    };
    // Across the axis, every ray in the pass at the same offset w from the axis loses the same
    // pieces: those are computed once per offset, before the rows.
    std::vector<RayCut> pass_cuts;
    if (k != c.axis && pass_nodes) {
      pass_cuts.resize(static_cast<std::size_t>(f.cells[w_lattice_axis]));
      const double a_in = c.nose > 0 ? c.a0 : 0.5 * (c.a0 + c.a1);  // in the pass if any is
      if (c.inPass(a_in)) {
        for (int i = w_lo; i <= w_hi; ++i) {
          const double w = f.node(i) - c.point[w_lattice_axis];
          pass_cuts[static_cast<std::size_t>(i)] = gc.across(a_in, c.radius, w, lineAt(i));
        }
      }
    }
    // Rays along the axis within the pass' reach (a_along_u: the same for every row): each
    // node's limit radius (infinite: none removed), and whether it lies in the pass.
    int a_lo = 0, a_hi = -1;
    std::vector<double> limits;
    std::vector<std::uint8_t> in_pass;
    if (a_along_u) {
      nodes(u, reach0, reach1, a_lo, a_hi);
      a_lo = std::max(0, a_lo - 1);
      a_hi = std::min(nu - 1, a_hi + 1);
      for (int iu = a_lo; iu <= a_hi; ++iu) {
        const double a = f.node(iu);
        in_pass.push_back(c.inPass(a) ? 1 : 0);
        limits.push_back(in_pass.back() ? c.radius : c.limit(a));
      }
    }
    // Along the axis: the normals of rays beyond the nose centre's radius (flat ends).
    Vec3 e(0.0);
    e[k] = 1.0;
    const std::uint32_t enc_e = encodeNormal(e), enc_minus_e = encodeNormal(-e);

    // One row of rays; rows of different pool blocks may be cut from different threads. Returns
    // how many rays changed.
    const auto cutRow = [&](int iv) {
      std::uint64_t updates = 0;
      int changed_lo = std::numeric_limits<int>::max(), changed_hi = -1;
      double t_lo = kInf, t_hi = -kInf;
      const auto apply = [&](int iu, const RayCut& r) {
        bool changed = false;
        for (int i = 0; i < r.count; ++i) {
          const Piece& p = r.piece[i];
          if (p.q0 < p.q1) changed |= grid.subtract(iu, iv, p.q0, p.q1, p.n0, p.n1, cut.tag);
        }
        if (changed) {
          ++updates;
          changed_lo = std::min(changed_lo, iu);
          changed_hi = std::max(changed_hi, iu);
          t_lo = std::min(t_lo, std::max(r.lo, 0.0));
          t_hi = std::max(t_hi, std::min(r.hi, length));
        }
      };
      // Across the axis, off the pass: the pieces, with normals only those that can meet
      // material (the others change nothing: dropped).
      const auto acrossRay = [&](int iu, double a, double g, double w, const LineInWedge* in) {
        RayCut r;
        PieceEnds ends[3];
        gc.acrossPieces(g, w, in, r, ends);
        if (r.count == 0) return;
        const unsigned mask = materialPieces(grid, iu, iv, r);
        if (mask == 0) return;
        gc.encode(a, w, mask, r, ends);
        apply(iu, r);
      };
      if (k == c.axis) {
        // Along the axis: the radius is constant; the removed span is the pass widened by the
        // nose at this radius. The row's rays that can be cut: within the stock's reach, not
        // well inside the finished radius, and in the wedge (a cell's margin each).
        const double dv = f.node(iv) - c.point[v];
        const double out2 = reach * reach - dv * dv;
        if (!(out2 >= 0.0)) return updates;
        const double out = std::sqrt(out2) + margin;
        int o_lo = 0, o_hi = -1;
        nodes(u, c.point[u] - out, c.point[u] + out, o_lo, o_hi);
        int skip_lo = 0, skip_hi = -1;
        if (dv * dv < c.radius * c.radius) {
          const double chord = std::sqrt(c.radius * c.radius - dv * dv) - f.h_mm;
          if (chord > f.h_mm) {
            nodes(u, c.point[u] - chord, c.point[u] + chord, skip_lo, skip_hi);
            ++skip_lo;
            --skip_hi;
          }
        }
        IndexRanges ring, in_wedge;
        if (skip_lo <= skip_hi) {
          ring.add(o_lo, std::min(o_hi, skip_lo - 1));
          ring.add(std::max(o_lo, skip_hi + 1), o_hi);
        } else {
          ring.add(o_lo, o_hi);
        }
        if (gc.wedge == nullptr) {
          in_wedge.add(0, nu - 1);
        } else {
          Range w[2];
          const int wn = wedgeOnLine(wedge, Vec2(0.0, dv), Vec2(1.0, 0.0), c.point[u], w);
          for (int i = 0; i < wn; ++i) {
            int lo = 0, hi = -1;
            nodes(u, w[i].lo - f.h_mm, w[i].hi + f.h_mm, lo, hi);
            if (in_wedge.n > 0 && lo <= in_wedge.hi[in_wedge.n - 1]) {  // widened into one
              in_wedge.hi[in_wedge.n - 1] = std::max(in_wedge.hi[in_wedge.n - 1], hi);
            } else {
              in_wedge.add(lo, hi);
            }
          }
        }
        for (int i = 0; i < ring.n; ++i) {
          for (int j = 0; j < in_wedge.n; ++j) {
            const int lo = std::max(ring.lo[i], in_wedge.lo[j]);
            const int hi = std::min(ring.hi[i], in_wedge.hi[j]);
            for (int iu = lo; iu <= hi; ++iu) {
              Vec3 d(0.0);
              d[u] = f.node(iu) - c.point[u];
              d[v] = dv;
              const double rho = glm::length(d);
              if (!(rho > c.radius)) continue;
              if (gc.wedge != nullptr && !wedge.contains(Vec2(d[u], d[v]))) continue;
              const double off =
                  rho >= c.centre()
                      ? c.nose
                      : std::sqrt(c.nose * c.nose - (c.centre() - rho) * (c.centre() - rho));
              const double t0 = std::max(c.a0 - off, 0.0);
              const double t1 = std::min(c.a1 + off, length);
              if (!(t0 < t1)) continue;
              RayCut r;
              r.count = 1;
              r.lo = t0;
              r.hi = t1;
              Piece& p = r.piece[0];
              p.q0 = f.quantize(k, t0);
              p.q1 = f.quantize(k, t1);
              if (materialPieces(grid, iu, iv, r) == 0) continue;  // changes nothing
              if (rho >= c.centre()) {
                p.n0 = enc_e;
                p.n1 = enc_minus_e;
              } else {
                const Vec3 rho_hat = d / rho;
                p.n0 = encodeNormal(c.normal(c.a0 - off, rho, rho_hat));
                p.n1 = encodeNormal(c.normal(c.a1 + off, rho, rho_hat));
              }
              apply(iu, r);
            }
          }
        }
      } else if (a_along_u) {
        // Across the axis, the axial position along the row: the rays the pass reaches.
        const double w = f.node(iv) - c.point[w_lattice_axis];
        const LineInWedge* in = lineAt(iv);
        if (in != nullptr && in->n == 0) return updates;  // the line misses the wedge
        for (int iu = a_lo; iu <= a_hi; ++iu) {
          const std::size_t i = static_cast<std::size_t>(iu - a_lo);
          if (in_pass[i]) {
            apply(iu, pass_cuts[static_cast<std::size_t>(iv)]);
            continue;
          }
          const double g = limits[i];
          if (!std::isfinite(g)) continue;
          acrossRay(iu, f.node(iu), g, w, in);
        }
      } else {
        // Across the axis, one axial position for the row: the offsets within reach.
        const double a = f.node(iv);
        if (c.inPass(a)) {
          for (int iu = w_lo; iu <= w_hi; ++iu) {
            apply(iu, pass_cuts[static_cast<std::size_t>(iu)]);
          }
        } else if (const double g = c.limit(a); std::isfinite(g)) {
          for (int iu = w_lo; iu <= w_hi; ++iu) {
            acrossRay(iu, a, g, f.node(iu) - c.point[w_lattice_axis], lineAt(iu));
          }
        }
      }
      if (changed_hi >= 0) {
        edit.chunks().markSpan(k, changed_lo, changed_hi, iv, t_lo, t_hi, f.h_mm);
      }
      return updates;
    };
    const int block = DexelGrid::kRowsPerPool;
    // The rows of pool blocks [b0, b1) within [row_lo, row_hi].
    const auto cutBlocks = [&](int b0, int b1) {
      std::uint64_t updates = 0;
      for (int b = b0; b < b1; ++b) {
        const int iv1 = std::min(row_hi, (b + 1) * block - 1);
        for (int iv = std::max(row_lo, b * block); iv <= iv1; ++iv) updates += cutRow(iv);
      }
      return updates;
    };
    const int blocks0 = row_lo / block, blocks1 = row_hi / block + 1;
    if (!parallel) {
      stats.interval_updates += cutBlocks(blocks0, blocks1);
      continue;
    }
    std::atomic<std::uint64_t> updates{0};
    const auto run = [&] {
      tbb::parallel_for(tbb::blocked_range<int>(blocks0, blocks1, 1),
                        [&](const auto& r) { updates += cutBlocks(r.begin(), r.end()); });
    };
    if (arena) {
      arena->execute(run);
    } else {
      run();
    }
    stats.interval_updates += updates;
  }
  return stats;
}

}  // namespace dextwin::sim
