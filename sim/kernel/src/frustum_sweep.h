// The span of a dexel ray inside the volume a frustum of revolution sweeps along a linear move, in
// closed form, with the sweep's outward normals at the span's ends.
//
// With w(t, s) = y0 + t d - s m (the ray's point at t seen from the frustum at s along the move,
// tool frame), the sweep's points on the ray are the t of the convex set F = {(t, s): s in [0, 1],
// z0 <= w.z <= z1, |w.xy| <= r(w.z)}, r linear. The last condition is a conic, Q(t, s) <= 0 with
// r >= 0, a convex cone. F's extreme t lie where the conic's tangent runs along s (dQ/ds = 0),
// where a line (s = 0, 1; w.z = z0, z1) meets the conic, or at corners of the lines: each at most
// a quadratic's root. A feasible candidate where the end's direction lies in the cone of its
// active constraints' gradients (KKT) is F's extreme, since F is convex: the candidates are tried
// group by group, those where the row's previous ray ended first, until both ends are shown so
// (or all were seen, and the furthest feasible one is taken).
// What depends on the ray's direction and the move alone is computed once, in the constructor.
// A ray along the move gets the frustum's own span at the first pose, lengthened by the move
// (for a cylinder, a quadratic clipped to the caps' slab: spanStatic).
// A ray across the axis (the rays across a tool tilted about their lattice axis) lies at one
// height: each pose's section there is a disk, and the span's ends are a concave function's
// extremes over the poses, in closed form (spanAcross).
#pragma once

#include "dextwin/sim/kernel/convex_part.h"
#include "sweep_hit.h"

namespace dextwin::sim {

class FrustumSweep {
 public:
  // d: the rays' unit direction, m: the move, both in the tool frame.
  FrustumSweep(const Frustum& f, const Vec3& d, const Vec3& m);

  // The span of the ray y0 + t d (tool frame) inside the sweep; false when the ray misses.
  // Normals are computed only at ends inside `need` (zero elsewhere, and not an edge).
  bool span(const Vec3& y0, SweepEnd& lo, SweepEnd& hi, SpanHint* hint = nullptr,
            const Need& need = {}) const;

 private:
  enum class Kind { Lateral, Bottom, Top, BottomRim, TopRim, Edge };
  struct Best;

  Vec3 normal(Kind kind, const Vec3& w, bool& ok) const;
  // Keeps in `best` (`set`: it holds one) the further of it and `candidate` for end `end` (0 the
  // lower), a tie within `tie` on two pieces being one normal where theirs agree, else an edge.
  void keepFurther(Best& best, bool& set, int end, Best candidate, const Vec3& y0,
                   double tie) const;
  // Writes the span with ends `ends` (lower, upper; t before lengthening by along_), its
  // normals where `need` holds them.
  void putEnds(const Best (&ends)[2], const Vec3& y0, SweepEnd& lo, SweepEnd& hi,
               const Need& need) const;
  // span() for rays across the axis (d.z = 0), see there.
  bool spanAcross(const Vec3& y0, SweepEnd& lo, SweepEnd& hi, const Need& need) const;
  // span() for a cylinder seen at one pose (rays along the move, or a part at rest).
  bool spanStatic(const Vec3& y0, SweepEnd& lo, SweepEnd& hi, const Need& need) const;

  Frustum f_;
  Vec3 d_, m_;          // m_ is zero for rays along the move, which shift by along_ instead
  double along_ = 0.0;  // the move's length along the ray, for rays along the move
  Vec2 lateral_;        // the lateral surface's normal in (radial, axial) coordinates
  double beta_;         // dr/dz
  double rho_t_, rho_s_;
  double a_, b_, c_;                // Q's quadratic part: a t^2 + 2 b t s + c s^2
  bool caps_;                       // the cap lines exist (w.z varies over F)
  bool cap_s_;                      // they are written s = u (|d.z| >= |m.z|), else t = u
  double cap_vt_, cap_vs_, cap_a_;  // their direction and Q's quadratic part along it
  bool tangent_;                    // c != 0: the conic has points where dQ/ds = 0
  double tangent_a_;                // a - b^2 / c
  double scale_;                    // the part's share of the rounding tolerances' scale
  bool across_;                     // the rays run across the axis (d.z = 0)
  bool static_;                     // a cylinder with m_ zero
};

}  // namespace dextwin::sim
