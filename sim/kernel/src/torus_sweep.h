// The span of a dexel ray inside the volume a torus disk (a bull-nose corner, a wheel's rim)
// sweeps along a linear move, with the sweep's outward normals at the span's ends.
//
// A torus disk is a disk D of radius a, Minkowski-summed with a ball of radius r. Moved by m, it
// sweeps S + B(r), S = D + [0, 1] m, so the sweep is where the distance to S is at most r. The
// point of S nearest to a point outside lies on one feature of S, and each feature gives the
// ray's crossing of distance r in closed form or nearly:
//  - m in D's plane (S a stadium): its two faces (planes z = zc +- r: a division), its two
//    straight edges (cylinders about them: a quadratic), its round ends (the torus at either pose);
//  - m with an axial part (S an oblique cylinder): the lower pose's face below and the upper's
//    above (divisions), their rims (the torus at that pose), and the lateral surface: seen along
//    m the rim is an ellipse, the sweep's edge that ellipse offset by r, and the ray a line, whose
//    two crossings lie one on each arc between the angles where the line runs along the ellipse
//    (closed form), each found by Newton's method kept inside its arc, from a start interpolated
//    between the angles sampled per sweep that bracket it.
// A ray along a move with an axial part meets the sweep where it meets the part at pose 0, moved
// on by the move (spanAlong): two static crossings, or one and the equator's for a covered
// corner.
// A torus at a pose is crossed by Newton's method on the static part's convex distance, from the
// ray's entry into the part's bounding sphere or the row's previous end (a ray across the axis,
// at one height, as a chord of the disk there). A crossing whose nearest
// point of S lies on the feature assumed (its offset in that feature's normal cone) is on the
// sweep's surface; by convexity the ray enters the sweep there if the distance falls along the
// ray, else it leaves. The features where the row's previous ray ended are tried first.
//
// Where the half above the disk's plane lies inside another part of the tool (a bull-nose corner
// under its shank, whose section there is the equator's disk E), only the union of the two parts'
// sweeps matters, and for moves with an axial part the span is cut to what the union needs. Each
// end is the whole sweep's or, where the ray meets the lower half's sweep's boundary on the sweep
// of E (E's top, or the equator's swept circle where its normal points up: closed forms, tried
// first), that point, which lies inside the other part's sweep; a span with both ends inside that
// sweep is dropped as a miss. What is cut off lies between two points of the covering sweep, so
// the union is the same; it saves the Newton solves on the upper half, about half the ends of
// rays over such a corner.
#pragma once

#include "dextwin/sim/kernel/convex_part.h"
#include "sweep_hit.h"

#include <cstdint>
#include <vector>

namespace dextwin::sim {

class TorusSweep {
 public:
  // Whether the closed forms are well conditioned for the move m (tool frame): its axial part
  // is at most 1e-12 of its length (taken as in the plane: positions then err by under 1e-11 of
  // it) or at least 1e-5 (seen along such a move the rim is an ellipse flat enough that the
  // lateral crossings' angles lose about 4e-16 over that fraction, here under 4e-11 mm).
  static bool conditioned(const Vec3& m);

  // d: the rays' unit direction, m: the move, both in the tool frame; the torus' a > 0 and
  // conditioned(m). lower_half: the half above the disk's plane lies inside the tool's other
  // parts (ConvexPart::covered_above), so spans are cut to what the union needs (see above).
  TorusSweep(const TorusDisk& torus, const Vec3& d, const Vec3& m, bool lower_half = false);

  enum class Result { Hit, Miss, Unsure };

  // The span of the ray y0 + t d (tool frame). Unsure where Newton's method did not settle or no
  // feature took an end that one did take the other of: the caller then iterates.
  Result span(const Vec3& y0, SweepEnd& lo, SweepEnd& hi, SpanHint* hint = nullptr) const;

  // Whether spans are cut to the lower half's (covered above, on a move with an axial part).
  bool lowerHalf() const { return lower_half_; }

 private:
  // span() for rays along a move with an axial part (see there).
  Result spanAlong(const Vec3& y0, SweepEnd& lo, SweepEnd& hi, SpanHint* hint) const;

  TorusDisk torus_;
  bool lower_half_;
  Vec3 d_, m3_;
  double move_length_ = 0;
  bool oblique_;  // the move has an axial part (more than 1e-12 of its length)
  // Moves in the plane:
  Vec2 m_;          // the move in the plane
  double len_;      // its length; 0 for a part at rest
  Vec2 e_, n_;      // the move's unit direction in the plane and its normal
  double sd_, td_;  // the ray direction along e_ and n_
  // Moves with an axial part: the lower and upper poses' centres; the plane across the move
  // (e1_, e2_) and the images in it of the x and y axes, of the rim's centre at pose 0 and of
  // the rays' direction; orient_ turns the ellipse's normals outward.
  Vec3 low_{0.0}, high_{0.0}, e1_{0.0}, e2_{0.0};
  Vec2 px_{0.0}, py_{0.0}, pc_{0.0}, pd_{0.0};
  double orient_ = 1.0;
  // The lateral surface's constants for these rays (lateral_: the rays cross the move): where
  // the rays' images run along the offset ellipse, phi_a (cos, sin) and phi_a + pi, the offset
  // ellipse's points there across the rays' direction, and which arc the rays enter by.
  bool lateral_ = false;
  double pd2_ = 0, phi_a_ = 0, cos_a_ = 0, sin_a_ = 0, across_a_ = 0, across_b_ = 0;
  int entering_arc_ = 0;
  // Along each arc (from phi_a + arc pi), kArcSamples + 1 evenly spaced angles, their cos and
  // sin, and cross(P'd, O) there: monotone along the arc, they bracket a ray's crossing to a
  // 64th of the arc, and its start for Newton's method is interpolated between them. Kept apart
  // (only moves with an axial part have them), arc by arc.
  static constexpr int kArcSamples = 64;  // a power of two (the search halves it)
  struct ArcSample {
    double cs, sn, across;
  };
  std::vector<ArcSample> samples_;
  struct Curve {
    Vec2 o, o1;  // the offset ellipse O(phi) and dO/dphi
  };
  Curve curveAt(double cs, double sn) const;
  // d^2 O / dphi^2 there.
  Vec2 curvatureAt(double cs, double sn) const;
};

}  // namespace dextwin::sim
