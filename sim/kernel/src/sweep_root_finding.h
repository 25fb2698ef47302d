// The general ray/sweep method: convex root finding on the part's distance function.
//
// For a convex part with convex distance function phi (part_distance.h) swept along m, the sweep is
// where G(x) = min over s in [0, 1] of phi(x - s m) <= 0, and G is convex. Along a ray G is a
// convex function of t, so Newton's method started outside the sweep approaches each end
// monotonically without overshooting; the inner minimum over s is found by bisection on the sign
// of its derivative. The envelope theorem gives G's gradient: phi's gradient at the minimising s,
// which is also the sweep's outward normal at the end found. Frusta's spans are in closed form
// (frustum_sweep.h), and so are tori's (torus_sweep.h) but for grazes and moves nearly in their
// plane; G (in closed form for frusta too) still gives normals on edges.
#pragma once

#include "dextwin/sim/kernel/convex_part.h"
#include "frustum_sweep.h"
#include "sweep_hit.h"
#include "torus_sweep.h"

#include <optional>

namespace dextwin::sim {

class SweepRootFinder {
 public:
  // `rotation` turns the tool frame into the frame of `from`, `move` and the rays, which run along
  // axis `ray_axis`.
  SweepRootFinder(const ConvexPart& part, const Mat3& rotation, const Vec3& from, const Vec3& move,
                  int ray_axis);

  // Whether the part's spans are a covered torus corner's lower half's (torus_sweep.h).
  bool lowerHalfOnly() const { return torus_ && torus_->lowerHalf(); }

  // G at x and its gradient (in the rays' frame).
  // s_hint, when given, carries the minimising s between calls at nearby points: a bracket of
  // +-1e-3 about it is tried first (falling back to [0, 1]), and the new minimiser is left in it.
  double value(const Vec3& x, Vec3& gradient, double* s_hint = nullptr) const;

  // What a row carries from ray to ray, and what its rays need.
  struct Row {
    const SweepHit* near = nullptr;  // the previous ray's span, when it hit
    double margin = 0.0;
    SpanHint hint;
    Need need;  // normals are left zero at ends outside it
  };

  // The span of the ray through `point` inside the sweep, searched within [lo, hi],
  // both outside the sweep. With `row.near` (a neighbouring ray's span) each end's search starts
  // `row.margin` beyond that span's end instead, moved further out until it is outside on the
  // right side (G > 0 and falling toward the sweep), so Newton's method takes a few steps instead
  // of many; the ends found are the same to the method's tolerance (1e-13 mm in G). The closed
  // forms take `row.hint` instead.
  bool intersect(const Vec3& point, double lo, double hi, SweepHit& hit, Row* row = nullptr) const;

 private:
  bool end(Vec3 point, int k, double start, double stop, double dir, double& t, Vec3& n) const;
  // A start for end(): `guess` moved by dir * margin away from the sweep, farther while it is
  // not outside below the end searched (`bound` if that is never found).
  double outsideStart(Vec3 point, int k, double guess, double bound, double dir,
                      double margin) const;

  const ConvexPart* part_;
  Mat3 rotation_;
  Mat3 inverse_;
  Vec3 from_;
  Vec3 move_tool_;  // the move in the tool frame
  int ray_axis_;
  std::optional<FrustumSweep> frustum_;  // a frustum's closed form for these rays
  std::optional<TorusSweep> torus_;      // a torus disk's, where it is well conditioned
};

}  // namespace dextwin::sim
