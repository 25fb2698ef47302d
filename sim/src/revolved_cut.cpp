#include "dextwin/sim/revolved_cut.h"

#include "dextwin/sim/normal_codec.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace dextwin::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string bad(const char* field, double v, const char* why) {
  std::ostringstream s;
  s << field << ": " << v << " " << why;
  return s.str();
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
enum class Bound : std::uint8_t { kNone, kRadial, kFace0, kFace1 };

struct Range {
  double lo, hi;
  Bound blo, bhi;
};

// The part of a line t -> P0 + (t - tc) D in a half-plane side(x) >= 0 (side linear): empty,
// the whole line, or a half-line bounded by `face`.
bool halfLine(double alpha, double beta, double tc, Bound face, Range& r) {
  r = {-kInf, kInf, Bound::kNone, Bound::kNone};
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

// Everything one grid's rays share.
struct GridCut {
  const Local* c = nullptr;
  const Wedge* wedge = nullptr;  // null: the full turn
  const GridFrame* f = nullptr;
  int k = 0;
  double length = 0;
  std::uint32_t q_end = 0;
  std::uint32_t enc_zero = 0;  // encodeNormal(0): at the ray's ends, where no material stays

  // Across the axis: the ray at axial position a and offset w from the axis across both, where
  // the limit radius is g (finite).
  RayCut across(double a, double g, double w) const {
    const int w_axis = 3 - k - c->axis;
    const double tc = c->point[k];
    const double s2 = g * g - w * w;
    const double s = s2 > 0 ? std::sqrt(s2) : 0.0;
    const auto normalAt = [&](double t) {
      Vec3 d(0.0);
      d[k] = t - tc;
      d[w_axis] = w;
      const double rho = glm::length(d);
      return c->normal(a, rho, rho > 0 ? d / rho : Vec3(0.0));
    };
    RayCut r;
    if (wedge == nullptr) {
      // The full turn. Below the axis' crossing: (0, tc - s); above: (tc + s, length).
      const double below = std::min(tc - s, length), above = std::max(tc + s, 0.0);
      if (s2 <= 0) {  // the whole ray lies beyond the limit
        r.piece[r.count++] = {0, q_end, enc_zero, enc_zero};
        r.lo = 0;
        r.hi = length;
      } else {
        if (below > 0) {
          r.piece[r.count++] = {0, f->quantize(k, below), enc_zero, encodeNormal(normalAt(below))};
        }
        if (above < length) {
          r.piece[r.count++] = {f->quantize(k, above), q_end, encodeNormal(normalAt(above)),
                                enc_zero};
        }
        r.lo = below > 0 ? 0 : above;
        r.hi = above < length ? length : below;
      }
      return r;
    }
    // A partial turn: the line's part in the wedge (at most two ranges) meets its part beyond
    // the limit (at most two ranges) in at most three pieces.
    const int u_axis = axisU(c->axis);
    Vec2 p0(0.0), dir(0.0);  // the line in (U, V): p0 at t = tc, unit direction
    if (k == u_axis) {
      p0 = Vec2(0.0, w);
      dir = Vec2(1.0, 0.0);
    } else {
      p0 = Vec2(w, 0.0);
      dir = Vec2(0.0, 1.0);
    }
    Range h0, h1;
    const bool in0 = halfLine(wedge->side0(p0), wedge->side0(dir), tc, Bound::kFace0, h0);
    const bool in1 = halfLine(wedge->side1(p0), wedge->side1(dir), tc, Bound::kFace1, h1);
    Range in_wedge[2];
    int wn = 0;
    if (wedge->convex) {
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
        if (x.lo < x.hi) in_wedge[wn++] = x;
      }
    } else if (in0 && in1) {
      // Two half-lines (or whole lines): their union.
      const bool all0 = h0.lo == -kInf && h0.hi == kInf, all1 = h1.lo == -kInf && h1.hi == kInf;
      if (all0 || all1) {
        in_wedge[wn++] = {-kInf, kInf, Bound::kNone, Bound::kNone};
      } else if (h0.hi == kInf && h1.hi == kInf) {  // both upwards
        in_wedge[wn++] = h0.lo < h1.lo ? h0 : h1;
      } else if (h0.lo == -kInf && h1.lo == -kInf) {  // both downwards
        in_wedge[wn++] = h0.hi > h1.hi ? h0 : h1;
      } else {
        const Range& down = h0.lo == -kInf ? h0 : h1;
        const Range& up = h0.lo == -kInf ? h1 : h0;
        if (up.lo <= down.hi) {
          in_wedge[wn++] = {-kInf, kInf, Bound::kNone, Bound::kNone};
        } else {
          in_wedge[wn++] = down;
          in_wedge[wn++] = up;
        }
      }
    } else if (in0 || in1) {
      in_wedge[wn++] = in0 ? h0 : h1;
    }
    Range beyond[2];
    int bn = 0;
    if (s2 <= 0) {
      beyond[bn++] = {-kInf, kInf, Bound::kNone, Bound::kNone};
    } else {
      beyond[bn++] = {-kInf, tc - s, Bound::kNone, Bound::kRadial};
      beyond[bn++] = {tc + s, kInf, Bound::kRadial, Bound::kNone};
    }
    const auto encodeAt = [&](Bound b, double t) {
      const Vec2 n2 = b == Bound::kFace0 ? wedge->normal0() : wedge->normal1();
      Vec3 n(0.0);
      switch (b) {
        case Bound::kRadial:
          return encodeNormal(normalAt(t));
        case Bound::kFace0:
        case Bound::kFace1:
          n[u_axis] = n2.x;
          n[axisV(c->axis)] = n2.y;
          return encodeNormal(n);
        case Bound::kNone:
          break;
      }
      return enc_zero;
    };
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
        Piece p;
        if (x.lo <= 0) {
          x.lo = 0;
          p.q0 = 0;
          p.n0 = enc_zero;
        } else {
          p.q0 = f->quantize(k, x.lo);
          p.n0 = encodeAt(x.blo, x.lo);
        }
        if (x.hi >= length) {
          x.hi = length;
          p.q1 = q_end;
          p.n1 = enc_zero;
        } else {
          p.q1 = f->quantize(k, x.hi);
          p.n1 = encodeAt(x.bhi, x.hi);
        }
        if (r.count == 0) r.lo = x.lo;
        r.hi = x.hi;
        r.piece[r.count++] = p;
      }
    }
    return r;
  }
};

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
  const std::uint32_t enc_zero = encodeNormal(Vec3(0.0));
  // Nodes along lattice axis j with coordinates in [lo, hi] (clamped first: no overflow).
  const auto nodes = [&](int j, double lo, double hi, int& i0, int& i1) {
    const double top = f.rayLength(j) + f.h_mm;
    f.nodeRange(j, std::clamp(lo, -f.h_mm, top), std::clamp(hi, -f.h_mm, top), i0, i1);
  };
  tbb::task_arena arena(std::max(1, threads));
  for (int k = 0; k < 3; ++k) {
    DexelGrid& grid = model.grid(k);
    GridCut gc;
    gc.c = &c;
    gc.wedge = cut.fullTurn() ? nullptr : &wedge;
    gc.f = &f;
    gc.k = k;
    gc.length = f.rayLength(k);
    gc.q_end = f.quantize(k, gc.length);
    gc.enc_zero = enc_zero;
    const double length = gc.length;
    const int u = axisU(k), v = axisV(k);
    const int nu = grid.countU();

    // Across the axis, every ray in the pass at the same offset w from the axis loses the same
    // pieces: those are computed once per offset, before the rows.
    const bool a_along_u = k != c.axis && u == c.axis;  // else along v (rows of one a)
    const int w_lattice_axis = 3 - k - c.axis;
    std::vector<RayCut> pass_cuts;
    if (k != c.axis) {
      pass_cuts.resize(static_cast<std::size_t>(f.cells[w_lattice_axis]));
      const double a_in = c.nose > 0 ? c.a0 : 0.5 * (c.a0 + c.a1);  // in the pass if any is
      if (c.inPass(a_in)) {
        for (std::size_t i = 0; i < pass_cuts.size(); ++i) {
          const double w = f.node(static_cast<int>(i)) - c.point[w_lattice_axis];
          pass_cuts[i] = gc.across(a_in, c.radius, w);
        }
      }
    }
    // Along the axis: the normals of rays beyond the nose centre's radius (flat ends).
    Vec3 e(0.0);
    e[k] = 1.0;
    const std::uint32_t enc_e = encodeNormal(e), enc_minus_e = encodeNormal(-e);

    // One row of rays; rows of different pool blocks may be cut from different threads.
    const auto cutRow = [&](int iv, RevolvedCutStats& row_stats) {
      row_stats.ray_tests += static_cast<std::uint64_t>(nu);
      int changed_lo = std::numeric_limits<int>::max(), changed_hi = -1;
      double t_lo = kInf, t_hi = -kInf;
      const auto apply = [&](int iu, const RayCut& r) {
        bool changed = false;
        for (int i = 0; i < r.count; ++i) {
          const Piece& p = r.piece[i];
          if (p.q0 < p.q1) changed |= grid.subtract(iu, iv, p.q0, p.q1, p.n0, p.n1, cut.tag);
        }
        if (changed) {
          ++row_stats.interval_updates;
          changed_lo = std::min(changed_lo, iu);
          changed_hi = std::max(changed_hi, iu);
          t_lo = std::min(t_lo, std::max(r.lo, 0.0));
          t_hi = std::max(t_hi, std::min(r.hi, length));
        }
      };
      if (k == c.axis) {
        // Along the axis: the radius is constant; the removed span is the pass widened by the
        // nose at this radius. Rays well inside the finished radius are skipped by the row.
        const double dv = f.node(iv) - c.point[v];
        int skip_lo = 0, skip_hi = -1;
        if (dv * dv < c.radius * c.radius) {
          const double chord = std::sqrt(c.radius * c.radius - dv * dv) - f.h_mm;
          if (chord > f.h_mm) {
            nodes(u, c.point[u] - chord, c.point[u] + chord, skip_lo, skip_hi);
            ++skip_lo;
            --skip_hi;
          }
        }
        for (int iu = 0; iu < nu; ++iu) {
          if (iu == skip_lo && skip_lo <= skip_hi) {
            iu = skip_hi;
            continue;
          }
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
          const double lo = std::max(c.a0 - off, 0.0);
          const double hi = std::min(c.a1 + off, length);
          if (!(lo < hi)) continue;
          RayCut r;
          r.count = 1;
          r.lo = lo;
          r.hi = hi;
          Piece& p = r.piece[0];
          p.q0 = f.quantize(k, lo);
          p.q1 = f.quantize(k, hi);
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
      } else if (a_along_u) {
        // Across the axis, the axial position along the row: the rays the pass reaches.
        const double w = f.node(iv) - c.point[w_lattice_axis];
        int lo = 0, hi = -1;
        nodes(u, reach0, reach1, lo, hi);
        lo = std::max(0, lo - 1);
        hi = std::min(nu - 1, hi + 1);
        for (int iu = lo; iu <= hi; ++iu) {
          const double a = f.node(iu);
          if (c.inPass(a)) {
            apply(iu, pass_cuts[static_cast<std::size_t>(iv)]);
            continue;
          }
          const double g = c.limit(a);
          if (!std::isfinite(g)) continue;
          apply(iu, gc.across(a, g, w));
        }
      } else {
        // Across the axis, one axial position for the row.
        const double a = f.node(iv);
        if (c.inPass(a)) {
          for (int iu = 0; iu < nu; ++iu) apply(iu, pass_cuts[static_cast<std::size_t>(iu)]);
        } else if (const double g = c.limit(a); std::isfinite(g)) {
          for (int iu = 0; iu < nu; ++iu) {
            apply(iu, gc.across(a, g, f.node(iu) - c.point[w_lattice_axis]));
          }
        }
      }
      if (changed_hi >= 0) {
        model.chunks().markSpan(k, changed_lo, changed_hi, iv, t_lo, t_hi, f.h_mm);
      }
    };
    const int rows = grid.countV(), block = DexelGrid::kRowsPerPool;
    const int blocks = (rows + block - 1) / block;
    std::atomic<std::uint64_t> tests{0}, updates{0};
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, blocks, 1), [&](const auto& r) {
        RevolvedCutStats local;
        for (int b = r.begin(); b != r.end(); ++b) {
          for (int iv = b * block; iv < std::min(rows, (b + 1) * block); ++iv) cutRow(iv, local);
        }
        tests += local.ray_tests;
        updates += local.interval_updates;
      });
    });
    stats.ray_tests += tests;
    stats.interval_updates += updates;
  }
  return stats;
}

}  // namespace dextwin::sim
