// PartSweep: the volume one convex tool part sweeps along one linear move, and where a dexel ray
// runs inside it.
//
// The swept volume of a convex part C along the segment [from, to] is the Minkowski sum C + [0, m]
// (m = to - from), itself convex, so a ray meets it in one interval. The interval is computed
//  - in closed form from cross-sections when the tool axis lies along a grid axis and the move
//    is perpendicular to it (planar) or along it (plunge), for parts of revolution; for cylinders
//    with such an axis also on any other move (ramps); for spheres in any orientation (capsules);
//  - by clipping against the half-spaces of the sum for prisms without rounding;
//  - otherwise by convex root finding on the part's distance function (sweep_root_finding.h).
#pragma once

#include "dextwin/sim/kernel/convex_part.h"
#include "dextwin/sim/kernel/grid_frame.h"
#include "sweep_hit.h"
#include "sweep_root_finding.h"

#include <vector>

namespace dextwin::sim {

// Where a row's stretches on planes begin: the rays whose planes are not the ray before's. Rows
// that interpolate take the row before's as guesses (neighbouring rows' stretches end near
// each other) and leave their own.
struct RowBreaks {
  std::vector<int> before, now;
};

// Neighbouring rays iu0 .. iu1 of a row that meet the sweep in the same span.
struct RowRun {
  int iu0 = 0, iu1 = 0;
  SweepHit hit;
};

class PartSweep {
 public:
  enum class Method {
    AxialPlanar,
    RadialPlanar,
    AxialPlunge,
    RadialPlunge,
    AxialRamp,
    RadialRamp,
    Capsule,
    Polytope,
    General
  };

  // `rotation` turns the tool frame into the frame of `from`/`to` and of the rays, which run along
  // grid axis `ray_axis` (t = the point's coordinate on that axis).
  PartSweep(const ConvexPart& part, const Mat3& rotation, const Vec3& from, const Vec3& to,
            int ray_axis);

  Method method() const { return method_; }
  // Whether rows interpolate rays that end on planes with their neighbours' (the general
  // method, capsules and polytopes), so that blocks of rows may go by columns (block_rows.h).
  bool interpolates() const {
    return method_ == Method::General || method_ == Method::Capsule || method_ == Method::Polytope;
  }
  const Aabb& bounds() const { return bounds_; }

  // The span of the ray through `point` (its ray_axis coordinate is ignored) inside the sweep.
  bool intersect(const Vec3& point, SweepHit& hit) const;

  // The rays iu in [u0, u1] of row iv of the lattice's grid along ray_axis (points in lattice-local
  // coordinates) that meet the sweep, written to `out` (room for u1 - u0 + 1) in runs of
  // neighbours with the same span, in order; returns the runs' count. Gives the same spans as
  // intersect() on each ray (to 1e-10 mm where it interpolates()); row invariants are computed
  // once, and a flat floor's rays are one run found at its ends. Where it interpolates(), it
  // leaves normals zero at ends outside the ray, [0, its length], where no material lies, and
  // adds to `searched` the rays it searched (the others end on planes with their neighbours').
  int intersectRow(const GridFrame& frame, int iv, int u0, int u1, RowRun* out,
                   int* searched = nullptr, RowBreaks* breaks = nullptr) const;

 private:
  struct HalfSpace {
    Vec3 n;  // unit outward normal
    double h;
  };

  // Kernels of the closed forms. axialAt: f is the ray's foot in the (i, j) plane. radialAt: the
  // ray runs along x' at y' = w in ray-aligned 2-D coordinates, the cross-section radius is rho and
  // the rim's profile normal pn.
  // The offset in the (i, j) plane of point f from the nearest point of the moving axis, and its
  // square length.
  Vec2 axialOffset(const Vec2& f) const;
  double axialDelta2(const Vec2& f) const;
  bool axialAt(const Vec2& f, SweepHit& hit) const;
  bool axialSpanHit(double delta, const Vec2& u, SweepHit& hit) const;
  bool radialProfile(double zeta, double& rho, Vec2& pn) const;
  bool radialAt(double w, double rho, const Vec2& pn, SweepHit& hit) const;
  bool polytopeAt(const Vec3& point, SweepHit& hit) const;
  bool axialRampAt(const Vec2& f, SweepHit& hit) const;
  bool radialRampAt(double w, double zeta, SweepHit& hit) const;
  bool capsuleAt(const Vec3& point, SweepHit& hit) const;
  // The outward normal of the swept rim of a cylinder's cap where the rim point lies in radial
  // direction u (the (i, j) plane).
  Vec3 rimNormal(const Vec2& u) const;

  const ConvexPart* part_;
  Method method_ = Method::General;
  int ray_axis_;
  Aabb bounds_;
  Vec3 from_;
  // Fast paths: the tool axis is grid axis k_ with sign sigma_; (i_, j_) are the other two axes.
  int k_ = 2, i_ = 0, j_ = 1;
  double sigma_ = 1;
  Vec2 a2_{0}, b2_{0};                // the move's ends projected on the (i, j) plane
  Vec2 d2_{0};                        // b2_ - a2_
  double len2_ = 0;                   // |d2_|^2
  double mu_ = 0;                     // the move along the tool axis (plunges and ramps)
  double rho_max_ = 0;                // the part's largest cross-section radius
  double zeta_lo_ = 0, zeta_hi_ = 0;  // the part's extent along the tool axis
  // Axial rays within this squared distance of the moving axis meet only flat caps: one span.
  double flat_r2_ = -1;
  bool cylinder_ = false;  // a frustum of one radius
  SweepHit flat_hit_;
  // Radial rays: the move in ray-aligned 2-D coordinates (x' along the ray), its unit direction,
  // normal and length.
  bool swap_ = false;
  Vec2 ra_{0}, rb_{0}, rs_{1, 0}, rn_{0, 1};
  double rlen_ = 0;
  std::vector<HalfSpace> planes_;
  // Capsules: the sphere's centre at the move's ends, its radius.
  Vec3 c0_{0}, c1_{0};
  double radius_ = 0;
  SweepRootFinder general_;
  // The general method's row bounds: the part lies within core_rho_ (negative: not known) of the
  // segment [core0_, core1_] at the move's start, and moves by move_.
  Vec3 core0_{0}, core1_{0}, move_{0};
  double core_rho_ = -1;
  // Where the rays run across a frustum's or torus disk's axis, each at one height along it:
  // the heights (axis . (x - from)) of the slab the sweep lies in (slab_lo_ > slab_hi_: none).
  Vec3 axis_{0};
  double slab_lo_ = 1, slab_hi_ = 0;
};

}  // namespace dextwin::sim
