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

// The vector with component a along lattice axis i, b along axis j (i != j) and 0 along the
// third, formed by selection: built by run-time index, a vector read back whole right after its
// components were stored one by one stalls the load (no store-to-load forwarding), and these are
// formed for every ray the cut changes.
Vec3 planeVector(int i, double a, int j, double b) {
  return Vec3(i == 0   ? a
              : j == 0 ? b
                       : 0.0,
              i == 1   ? a
              : j == 1 ? b
                       : 0.0,
              i == 2   ? a
              : j == 2 ? b
                       : 0.0);
}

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
    const Vec3 e = planeVector(axis, 1.0, (axis + 1) % 3, 0.0);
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

// The geometry of one grid's rays: the pieces the cut removes from a ray across the axis, with
// their ends' normals.
struct GridCut {
  const Local* cut = nullptr;
  const Wedge* wedge = nullptr;  // null: the full turn
  const GridFrame* frame = nullptr;
  int k = 0;
  double length = 0;
  std::uint32_t q_end = 0;
  std::uint32_t enc_zero = 0;  // encodeNormal(0): at the ray's ends, where no material stays
  std::uint32_t enc_face0 = 0, enc_face1 = 0;  // the wedge's side faces' (faceNormal)

  // Across the axis, a partial turn: the part in the wedge of the line of the rays at offset w
  // from the axis across both.
  LineInWedge lineInWedge(double w) const {
    Vec2 p0(0.0), dir(0.0);  // the line in (U, V): p0 at t = tc, unit direction
    if (k == axisU(cut->axis)) {
      p0 = Vec2(0.0, w);
      dir = Vec2(1.0, 0.0);
    } else {
      p0 = Vec2(w, 0.0);
      dir = Vec2(0.0, 1.0);
    }
    LineInWedge l;
    l.n = wedgeOnLine(*wedge, p0, dir, cut->point[k], l.range);
    return l;
  }

  // Across the axis: the ray at offset w from the axis across both, where the limit radius is g
  // (finite), its line's part in the wedge `in` (a partial turn; else null): its pieces
  // quantised, their ends in `ends` for encode().
  void acrossPieces(double g, double w, const LineInWedge* in, RayCut& r, PieceEnds ends[3]) const {
    const double tc = cut->point[k];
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
          r.piece[r.count++] = {0, frame->quantize(k, below), 0, 0};
        }
        if (above < length) {
          ends[r.count] = {above, 0, Bound::Radial, Bound::None};
          r.piece[r.count++] = {frame->quantize(k, above), q_end, 0, 0};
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
          p.q0 = frame->quantize(k, x.lo);
          e.t0 = x.lo;
          e.b0 = x.blo;
        }
        if (x.hi >= length) {
          x.hi = length;
          p.q1 = q_end;
        } else {
          p.q1 = frame->quantize(k, x.hi);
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
    const int w_axis = 3 - k - cut->axis;
    const double tc = cut->point[k];
    const auto encodeAt = [&](Bound b, double t) {
      switch (b) {
        case Bound::Radial: {
          const Vec3 d = planeVector(k, t - tc, w_axis, w);
          const double rho = glm::length(d);
          return encodeNormal(cut->normal(a, rho, rho > 0 ? d / rho : Vec3(0.0)));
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

// Nodes along lattice axis j with coordinates in [lo, hi], clamped first (no overflow).
void nodesWithin(const GridFrame& frame, int j, double lo, double hi, int& i0, int& i1) {
  const double top = frame.rayLength(j) + frame.h_mm;
  frame.nodeRange(j, std::clamp(lo, -frame.h_mm, top), std::clamp(hi, -frame.h_mm, top), i0, i1);
}

// Step 1, for the whole cut: the cut in lattice-local coordinates, its wedge, how far it reaches
// along and away from the spindle axis, and the encoded normals of its flat faces.
struct CutSetup {
  const GridFrame* frame = nullptr;
  Local cut;
  Wedge wedge;  // a partial turn's (full_turn: unused)
  bool full_turn = true;
  std::uint32_t tag = 0;
  // Where the cut reaches along the axis at all: the pass widened by the nose.
  double axial_reach0 = 0, axial_reach1 = 0;
  // No ray farther than radial_reach from the axis holds material; margin (far above rounding,
  // far below a cell) is added to every such bound.
  double margin = 0;
  double radial_reach = 0;
  std::uint32_t enc_zero = 0;                  // at a ray's ends, where no material stays
  std::uint32_t enc_face0 = 0, enc_face1 = 0;  // the wedge's side faces
  bool pass_has_nodes = false;                 // some node along the axis lies in the pass

  void nodes(int j, double lo, double hi, int& i0, int& i1) const {
    nodesWithin(*frame, j, lo, hi, i0, i1);
  }
};

CutSetup setUpCut(const TriDexel& model, const RevolvedCut& cut) {
  const GridFrame& frame = model.frame();
  CutSetup s;
  s.frame = &frame;
  s.tag = cut.tag;
  Local& local = s.cut;
  local.axis = cut.axis;
  local.point = model.toLocal(cut.axis_point_mm);
  local.radius = cut.radius_mm;
  local.nose = cut.nose_radius_mm;
  const double axis_origin = frame.origin_mm[cut.axis];
  local.a0 = std::min(cut.start_mm, cut.end_mm) - axis_origin;
  local.a1 = std::max(cut.start_mm, cut.end_mm) - axis_origin;
  s.full_turn = cut.fullTurn();
  if (!s.full_turn) {
    s.wedge.b0 = Vec2(std::cos(cut.angle0_rad), std::sin(cut.angle0_rad));
    s.wedge.b1 = Vec2(std::cos(cut.angle1_rad), std::sin(cut.angle1_rad));
    s.wedge.convex = cut.angle1_rad - cut.angle0_rad <= std::numbers::pi;
  }
  s.axial_reach0 = local.a0 - local.nose;
  s.axial_reach1 = local.a1 + local.nose;
  s.margin = 1e-3 * frame.h_mm;
  s.radial_reach = stockReach(model.localStock(), local.axis, local.point) + s.margin;
  s.enc_zero = encodeNormal(Vec3(0.0));
  s.enc_face0 = s.full_turn ? 0 : faceNormal(local.axis, s.wedge.normal0());
  s.enc_face1 = s.full_turn ? 0 : faceNormal(local.axis, s.wedge.normal1());
  int i0 = 0, i1 = -1;
  s.nodes(local.axis, local.a0, local.a1, i0, i1);
  for (int i = std::max(0, i0 - 1); i <= std::min(frame.cells[local.axis] - 1, i1 + 1); ++i) {
    s.pass_has_nodes = s.pass_has_nodes || local.inPass(frame.node(i));
  }
  return s;
}

// How a grid's rays lie against the spindle axis, which decides how a row is cut.
enum class RowKind {
  AlongAxis,            // rays along the spindle axis
  AcrossAxialAlongRow,  // rays across it, the axial position changing along a row
  AcrossAxialPerRow,    // rays across it, one axial position per row
};

// Step 2, per grid: which rows and offsets the cut can reach, and what many of its rays share,
// computed once before the rows.
struct GridPlan {
  GridCut rays;
  RowKind kind = RowKind::AlongAxis;
  int u = 0, v = 0;                   // the lattice axes of the grid's rows (u along a row)
  int offset_axis = 0;                // across the axis: the lattice axis of a ray's offset from it
  int row_lo = 0, row_hi = -1;        // the rows the cut can reach
  int offset_lo = 0, offset_hi = -1;  // across: the offsets within the stock's reach
  // Across, a partial turn: the part of each offset's line in the wedge (by node index).
  std::vector<LineInWedge> lines;
  // Across: every ray in the pass at the same offset loses the same pieces (by node index).
  std::vector<RayCut> pass_cuts;
  // AcrossAxialAlongRow: the axial nodes the pass reaches, each one's limit radius (infinite:
  // none removed) and whether it lies in the pass.
  int axial_lo = 0, axial_hi = -1;
  std::vector<double> limits;
  std::vector<std::uint8_t> in_pass;
  // AlongAxis: the normals of the flat ends of rays beyond the nose centre's radius.
  std::uint32_t enc_end_plus = 0, enc_end_minus = 0;

  const LineInWedge* lineAt(int i) const {
    return lines.empty() ? nullptr : &lines[static_cast<std::size_t>(i)];
  }
};

GridPlan planGrid(const CutSetup& s, const DexelGrid& grid, int k) {
  const GridFrame& frame = *s.frame;
  const Local& cut = s.cut;
  GridPlan plan;
  GridCut& rays = plan.rays;
  rays.cut = &cut;
  rays.wedge = s.full_turn ? nullptr : &s.wedge;
  rays.frame = &frame;
  rays.k = k;
  rays.length = frame.rayLength(k);
  rays.q_end = frame.quantize(k, rays.length);
  rays.enc_zero = s.enc_zero;
  rays.enc_face0 = s.enc_face0;
  rays.enc_face1 = s.enc_face1;
  plan.u = axisU(k);
  plan.v = axisV(k);
  plan.offset_axis = 3 - k - cut.axis;
  plan.kind = k == cut.axis        ? RowKind::AlongAxis
              : plan.u == cut.axis ? RowKind::AcrossAxialAlongRow
                                   : RowKind::AcrossAxialPerRow;
  const int v = plan.v, w_axis = plan.offset_axis;

  // The rows the cut can reach: within the stock's reach of the axis, or (one axial position a
  // row) the pass widened by the nose, a node more each side for rounding.
  if (plan.kind != RowKind::AcrossAxialPerRow) {
    s.nodes(v, cut.point[v] - s.radial_reach, cut.point[v] + s.radial_reach, plan.row_lo,
            plan.row_hi);
  } else {
    s.nodes(v, s.axial_reach0, s.axial_reach1, plan.row_lo, plan.row_hi);
    plan.row_lo = std::max(0, plan.row_lo - 1);
    plan.row_hi = std::min(grid.countV() - 1, plan.row_hi + 1);
  }
  if (plan.row_lo > plan.row_hi) return plan;
  if (plan.kind != RowKind::AlongAxis) {
    s.nodes(w_axis, cut.point[w_axis] - s.radial_reach, cut.point[w_axis] + s.radial_reach,
            plan.offset_lo, plan.offset_hi);
  }

  if (plan.kind != RowKind::AlongAxis && rays.wedge != nullptr) {
    plan.lines.resize(static_cast<std::size_t>(frame.cells[w_axis]));
    for (int i = plan.offset_lo; i <= plan.offset_hi; ++i) {
      plan.lines[static_cast<std::size_t>(i)] = rays.lineInWedge(frame.node(i) - cut.point[w_axis]);
    }
  }
  if (plan.kind != RowKind::AlongAxis && s.pass_has_nodes) {
    plan.pass_cuts.resize(static_cast<std::size_t>(frame.cells[w_axis]));
    const double a_in = cut.nose > 0 ? cut.a0 : 0.5 * (cut.a0 + cut.a1);  // in the pass if any is
    if (cut.inPass(a_in)) {
      for (int i = plan.offset_lo; i <= plan.offset_hi; ++i) {
        const double w = frame.node(i) - cut.point[w_axis];
        plan.pass_cuts[static_cast<std::size_t>(i)] =
            rays.across(a_in, cut.radius, w, plan.lineAt(i));
      }
    }
  }
  if (plan.kind == RowKind::AcrossAxialAlongRow) {
    s.nodes(plan.u, s.axial_reach0, s.axial_reach1, plan.axial_lo, plan.axial_hi);
    plan.axial_lo = std::max(0, plan.axial_lo - 1);
    plan.axial_hi = std::min(grid.countU() - 1, plan.axial_hi + 1);
    for (int iu = plan.axial_lo; iu <= plan.axial_hi; ++iu) {
      const double a = frame.node(iu);
      plan.in_pass.push_back(cut.inPass(a) ? 1 : 0);
      plan.limits.push_back(plan.in_pass.back() ? cut.radius : cut.limit(a));
    }
  }
  Vec3 e(0.0);
  e[k] = 1.0;
  plan.enc_end_plus = encodeNormal(e);
  plan.enc_end_minus = encodeNormal(-e);
  return plan;
}

// Step 3, per row: subtracts the pieces the cut removes from each ray of row iv that can meet
// material, and marks the chunks the changed rays reach. Rows of different pool blocks may be
// cut from different threads.
// The rays of a row a cut changed and the span they changed along the ray. Each way of cutting a
// row keeps its own as a local value, so that it stays in registers across the subtractions.
struct RowChange {
  std::uint64_t rays = 0;
  int lo = std::numeric_limits<int>::max(), hi = -1;
  double t_lo = kInf, t_hi = -kInf;
};

class RowCutter {
 public:
  RowCutter(const CutSetup& setup, const GridPlan& plan, DexelGrid& grid, ChunkFlags& chunks,
            int iv)
      : s_(setup), plan_(plan), grid_(grid), chunks_(chunks), iv_(iv) {}

  // Cuts the row; returns how many rays changed.
  std::uint64_t cut() const {
    RowChange change;
    switch (plan_.kind) {
      case RowKind::AlongAxis:
        change = cutAlongAxis();
        break;
      case RowKind::AcrossAxialAlongRow:
        change = cutAcrossAxialAlongRow();
        break;
      case RowKind::AcrossAxialPerRow:
        change = cutAcrossAxialPerRow();
        break;
    }
    if (change.hi >= 0) {
      chunks_.markSpan(plan_.rays.k, change.lo, change.hi, iv_, change.t_lo, change.t_hi,
                       s_.frame->h_mm);
    }
    return change.rays;
  }

 private:
  // Subtracts r's pieces from ray iu, noting the ray and span in `change` when it changed.
  void apply(int iu, const RayCut& r, RowChange& change) const {
    bool changed = false;
    for (int i = 0; i < r.count; ++i) {
      const Piece& p = r.piece[i];
      if (p.q0 < p.q1) changed |= grid_.subtract(iu, iv_, p.q0, p.q1, p.n0, p.n1, s_.tag);
    }
    if (changed) {
      ++change.rays;
      change.lo = std::min(change.lo, iu);
      change.hi = std::max(change.hi, iu);
      change.t_lo = std::min(change.t_lo, std::max(r.lo, 0.0));
      change.t_hi = std::max(change.t_hi, std::min(r.hi, plan_.rays.length));
    }
  }

  // Across the axis, off the pass: ray iu at axial position a with limit radius g and offset w
  // from the axis; only the pieces that can meet material get normals (the others change
  // nothing: dropped).
  void cutAcrossRay(int iu, double a, double g, double w, const LineInWedge* in,
                    RowChange& change) const {
    RayCut r;
    PieceEnds ends[3];
    plan_.rays.acrossPieces(g, w, in, r, ends);
    if (r.count == 0) return;
    const unsigned mask = materialPieces(grid_, iu, iv_, r);
    if (mask == 0) return;
    plan_.rays.encode(a, w, mask, r, ends);
    apply(iu, r, change);
  }

  // Rays along the axis: the radius is constant along each; the removed span is the pass widened
  // by the nose at that radius.
  RowChange cutAlongAxis() const {
    RowChange change;
    const GridFrame& frame = *s_.frame;
    const Local& cut = s_.cut;
    const int u = plan_.u, v = plan_.v;
    const double dv = frame.node(iv_) - cut.point[v];
    const IndexRanges ranges = alongAxisCandidates(dv);
    for (int i = 0; i < ranges.n; ++i) {
      for (int iu = ranges.lo[i]; iu <= ranges.hi[i]; ++iu) {
        // The ray's distance from the axis, as glm::length of its offset (the axis component 0:
        // the same sum), without building the offset vector on this hot path.
        const double du = frame.node(iu) - cut.point[u];
        const double rho = std::sqrt(du * du + dv * dv);
        if (!(rho > cut.radius)) continue;
        if (plan_.rays.wedge != nullptr && !s_.wedge.contains(Vec2(du, dv))) continue;
        cutAlongAxisRay(iu, du, dv, rho, change);
      }
    }
    return change;
  }

  // The rays of the row that can be cut: within the stock's reach, not well inside the finished
  // radius, and in the wedge (a cell's margin each); dv is the row's offset from the axis.
  IndexRanges alongAxisCandidates(double dv) const {
    const GridFrame& frame = *s_.frame;
    const Local& cut = s_.cut;
    const int u = plan_.u;
    IndexRanges out;
    const double out2 = s_.radial_reach * s_.radial_reach - dv * dv;
    if (!(out2 >= 0.0)) return out;
    const double reach = std::sqrt(out2) + s_.margin;
    int o_lo = 0, o_hi = -1;
    s_.nodes(u, cut.point[u] - reach, cut.point[u] + reach, o_lo, o_hi);
    int skip_lo = 0, skip_hi = -1;
    if (dv * dv < cut.radius * cut.radius) {
      const double chord = std::sqrt(cut.radius * cut.radius - dv * dv) - frame.h_mm;
      if (chord > frame.h_mm) {
        s_.nodes(u, cut.point[u] - chord, cut.point[u] + chord, skip_lo, skip_hi);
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
    if (plan_.rays.wedge == nullptr) {
      in_wedge.add(0, grid_.countU() - 1);
    } else {
      Range w[2];
      const int wn = wedgeOnLine(s_.wedge, Vec2(0.0, dv), Vec2(1.0, 0.0), cut.point[u], w);
      for (int i = 0; i < wn; ++i) {
        int lo = 0, hi = -1;
        s_.nodes(u, w[i].lo - frame.h_mm, w[i].hi + frame.h_mm, lo, hi);
        if (in_wedge.n > 0 && lo <= in_wedge.hi[in_wedge.n - 1]) {  // widened into one
          in_wedge.hi[in_wedge.n - 1] = std::max(in_wedge.hi[in_wedge.n - 1], hi);
        } else {
          in_wedge.add(lo, hi);
        }
      }
    }
    for (int i = 0; i < ring.n; ++i) {
      for (int j = 0; j < in_wedge.n; ++j) {
        out.add(std::max(ring.lo[i], in_wedge.lo[j]), std::min(ring.hi[i], in_wedge.hi[j]));
      }
    }
    return out;
  }

  // One ray along the axis at offset (du, dv) (distance rho) from it, beyond the finished radius.
  void cutAlongAxisRay(int iu, double du, double dv, double rho, RowChange& change) const {
    const Local& cut = s_.cut;
    const GridFrame& frame = *s_.frame;
    const int k = plan_.rays.k;
    const double off =
        rho >= cut.centre()
            ? cut.nose
            : std::sqrt(cut.nose * cut.nose - (cut.centre() - rho) * (cut.centre() - rho));
    const double t0 = std::max(cut.a0 - off, 0.0);
    const double t1 = std::min(cut.a1 + off, plan_.rays.length);
    if (!(t0 < t1)) return;
    RayCut r;
    r.count = 1;
    r.lo = t0;
    r.hi = t1;
    Piece& p = r.piece[0];
    p.q0 = frame.quantize(k, t0);
    p.q1 = frame.quantize(k, t1);
    if (materialPieces(grid_, iu, iv_, r) == 0) return;  // changes nothing
    if (rho >= cut.centre()) {
      p.n0 = plan_.enc_end_plus;
      p.n1 = plan_.enc_end_minus;
    } else {
      const Vec3 rho_hat = planeVector(plan_.u, du, plan_.v, dv) / rho;
      p.n0 = encodeNormal(cut.normal(cut.a0 - off, rho, rho_hat));
      p.n1 = encodeNormal(cut.normal(cut.a1 + off, rho, rho_hat));
    }
    apply(iu, r, change);
  }

  // Rays across the axis, the axial position along the row: the rays the pass reaches.
  RowChange cutAcrossAxialAlongRow() const {
    RowChange change;
    const double w = s_.frame->node(iv_) - s_.cut.point[plan_.offset_axis];
    const LineInWedge* in = plan_.lineAt(iv_);
    if (in != nullptr && in->n == 0) return change;  // the line misses the wedge
    for (int iu = plan_.axial_lo; iu <= plan_.axial_hi; ++iu) {
      const std::size_t i = static_cast<std::size_t>(iu - plan_.axial_lo);
      if (plan_.in_pass[i]) {
        apply(iu, plan_.pass_cuts[static_cast<std::size_t>(iv_)], change);
        continue;
      }
      const double g = plan_.limits[i];
      if (!std::isfinite(g)) continue;
      cutAcrossRay(iu, s_.frame->node(iu), g, w, in, change);
    }
    return change;
  }

  // Rays across the axis, one axial position for the row: the offsets within reach.
  RowChange cutAcrossAxialPerRow() const {
    RowChange change;
    const double a = s_.frame->node(iv_);
    if (s_.cut.inPass(a)) {
      for (int iu = plan_.offset_lo; iu <= plan_.offset_hi; ++iu) {
        apply(iu, plan_.pass_cuts[static_cast<std::size_t>(iu)], change);
      }
    } else if (const double g = s_.cut.limit(a); std::isfinite(g)) {
      for (int iu = plan_.offset_lo; iu <= plan_.offset_hi; ++iu) {
        cutAcrossRay(iu, a, g, s_.frame->node(iu) - s_.cut.point[plan_.offset_axis],
                     plan_.lineAt(iu), change);
      }
    }
    return change;
  }

  const CutSetup& s_;
  const GridPlan& plan_;
  DexelGrid& grid_;
  ChunkFlags& chunks_;
  const int iv_;
};

// Step 4, per grid: the rows the plan reaches, block of pool rows by block, inline on one thread
// or in parallel over blocks (in `arena` when given). Returns how many rays changed.
std::uint64_t cutGrid(const CutSetup& setup, const GridPlan& plan, DexelGrid& grid,
                      ChunkFlags& chunks, bool parallel, tbb::task_arena* arena) {
  const int block = DexelGrid::kRowsPerPool;
  // The rows of pool blocks [b0, b1) within [row_lo, row_hi].
  const auto cutBlocks = [&](int b0, int b1) {
    std::uint64_t updates = 0;
    for (int b = b0; b < b1; ++b) {
      const int iv1 = std::min(plan.row_hi, (b + 1) * block - 1);
      for (int iv = std::max(plan.row_lo, b * block); iv <= iv1; ++iv) {
        updates += RowCutter(setup, plan, grid, chunks, iv).cut();
      }
    }
    return updates;
  };
  const int blocks0 = plan.row_lo / block, blocks1 = plan.row_hi / block + 1;
  if (!parallel) return cutBlocks(blocks0, blocks1);
  std::atomic<std::uint64_t> updates{0};
  const auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(blocks0, blocks1, 1),
                      [&](const auto& r) { updates += cutBlocks(r.begin(), r.end()); });
  };
  if (arena != nullptr) {
    arena->execute(run);
  } else {
    run();
  }
  return updates;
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
  RevolvedCutStats stats;
  // Every ray is tested, most of them by their row's bounds.
  for (int k = 0; k < 3; ++k) stats.ray_tests += model.frame().rays(k);
  if (cut.angle1_rad == cut.angle0_rad) return stats;  // an empty sector: nothing
  const CutSetup setup = setUpCut(model, cut);
  // One thread cuts inline; more in the caller's arena when it has that many (setting up an
  // arena costs about 0.1 ms), else in one arena for the three grids.
  const bool parallel = threads > 1;
  std::optional<tbb::task_arena> arena;
  if (parallel && tbb::this_task_arena::max_concurrency() != threads) arena.emplace(threads);
  const DexelEditor edit(model);
  for (int k = 0; k < 3; ++k) {
    DexelGrid& grid = edit.grid(k);
    const GridPlan plan = planGrid(setup, grid, k);
    if (plan.row_lo > plan.row_hi) continue;
    stats.interval_updates +=
        cutGrid(setup, plan, grid, edit.chunks(), parallel, arena ? &*arena : nullptr);
  }
  return stats;
}

}  // namespace dextwin::sim
