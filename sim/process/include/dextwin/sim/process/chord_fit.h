// ChordFit: the open chord of a path being merged — its points, the first one its start — and the
// test whether the chord from the start to a new point may replace the path through all of them:
// every point within the tolerance of that chord, and the path not turning back along it (the
// motion planner's merge rule, motion_plan.h).
//
// The exact test visits every point. A straight or gently curving run is decided in O(1) a point
// instead: for the chord last accepted the fit keeps upper bounds on how far its points stray
// (their largest distance from its line, how far any lies behind the start or beyond the newest
// point, the least forward step between them), and a new chord's direction, turned by e from the
// last, moves a point at distance r from the start by at most r e along it and 2 r e across it.
// When these bounds prove the fit, it is accepted without the visit; when they cannot, the exact
// test decides (and renews the bounds). The answers are the exact test's: the bounds only ever
// accept what it accepts (with a margin of 1e-9 of the tolerance plus 1e-12 mm for rounding, so
// that a tolerance of 0 always takes the exact test).
#pragma once

#include "dextwin/sim/core/math.h"

#include <cstddef>
#include <vector>

namespace dextwin::sim {

class ChordFit {
 public:
  // `bounded` false: always the exact test (for benchmarks that compare the two).
  explicit ChordFit(double tolerance_mm, bool bounded = true)
      : tol_(tolerance_mm), bounded_(bounded) {}

  void start(const Vec3& first);  // the chord holds `first` alone
  void clear() { points_.clear(); }
  // Whether the chord from the first point to `p` fits every point so far (at least two).
  bool fits(const Vec3& p);
  // Appends `p`; after a fits(p) that said true, or as the chord's second point.
  void add(const Vec3& p);
  const std::vector<Vec3>& points() const { return points_; }

  std::size_t exactTests() const { return exact_tests_; }  // fits() that visited every point

 private:
  // Bounds over points_[1 ...] for the chord from points_.front() along `dir` of length `len`.
  struct Bounds {
    bool valid = false;
    Vec3 dir{0.0};
    double len = 0;
    double reach = 0;   // the largest distance of a point from the start
    double perp = 0;    // the largest distance of a point from the chord's line
    double behind = 0;  // the most any point lies behind the start (>= 0)
    double ahead = 0;   // the largest position along the chord
    double step = 0;    // the least of (a point's position - the largest before it, or -tol)
  };
  bool exactFits(const Vec3& p, Bounds& found) const;
  // The bounds once `p` ends the chord, from `b` (bounds of the points before it for its
  // direction).
  Bounds withEnd(const Bounds& b, const Vec3& p) const;

  double tol_;
  bool bounded_;
  std::vector<Vec3> points_;
  Bounds bounds_;
  Bounds pending_;  // what fits(p) found, for add(p)
  std::size_t exact_tests_ = 0;
};

}  // namespace dextwin::sim
