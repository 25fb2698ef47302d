// The span of a dexel ray inside the volume a torus disk (a bull-nose corner) sweeps along a move
// within its own plane, with the sweep's outward normals at the span's ends.
//
// A torus disk is a disk D of radius a, Minkowski-summed with a ball of radius r. Moved by m in
// D's plane, it sweeps S + B(r), S the stadium D + [0, 1] m, so the sweep is where the distance to
// S is at most r. The point of S nearest to a point outside lies on one of six features, and each
// gives the ray's crossing of distance r in closed form or nearly:
//  - the stadium's two faces (the planes z = zc +- r): a division;
//  - its two straight edges (cylinders of radius r about them): a quadratic;
//  - its two round ends (the torus at either pose): Newton's method on the static part's convex
//    distance, from the ray's entry into the part's bounding sphere.
// A crossing whose nearest feature is the one assumed is on the sweep's surface; by convexity the
// ray enters the sweep there if the distance falls along the ray, else it leaves. The features
// where the row's previous ray ended are tried first.
#pragma once

#include "dextwin/sim/kernel/convex_part.h"
#include "sweep_hit.h"

#include <cstdint>

namespace dextwin::sim {

class TorusSweep {
 public:
  // Whether the move lies in the torus' plane (its axial part at most 1e-12 of its length).
  static bool applies(const Vec3& m);

  // d: the rays' unit direction, m: the move, both in the tool frame; applies(m) must hold.
  TorusSweep(const TorusDisk& torus, const Vec3& d, const Vec3& m);

  enum class Result { Hit, Miss, Unsure };

  // The span of the ray y0 + t d (tool frame). Unsure where Newton's method did not settle or no
  // feature took an end that one did take the other of: the caller then iterates.
  Result span(const Vec3& y0, SweepEnd& lo, SweepEnd& hi, SpanHint* hint = nullptr) const;

 private:
  TorusDisk torus_;
  Vec3 d_;
  Vec2 m_;          // the move in the plane
  double len_;      // its length; 0 for a part at rest
  Vec2 e_, n_;      // the move's unit direction in the plane and its normal
  double sd_, td_;  // the ray direction along e_ and n_
};

}  // namespace dextwin::sim
