// PartSweep: the volume one convex tool part sweeps along one linear move, and where a dexel ray
// runs inside it.
//
// The swept volume of a convex part C along the segment [from, to] is the Minkowski sum C + [0, m]
// (m = to - from), itself convex, so a ray meets it in one interval. The interval is computed
//  - in closed form from cross-sections when the tool axis lies along a grid axis and the move
//    is perpendicular to it (planar) or along it (plunge), for parts of revolution;
//  - by clipping against the half-spaces of the sum for prisms without rounding;
//  - otherwise by convex root finding on the part's distance function (sweep_root_finding.h).
#pragma once

#include "dextwin/sim/convex_part.h"
#include "dextwin/sim/sweep_root_finding.h"

#include <vector>

namespace dextwin::sim {

// A ray's span inside a swept volume and the volume's outward unit normals at the span's ends.
struct SweepHit {
  double t0 = 0, t1 = 0;
  Vec3 n0{0}, n1{0};
};

class PartSweep {
 public:
  enum class Method {
    kAxialPlanar,
    kRadialPlanar,
    kAxialPlunge,
    kRadialPlunge,
    kPolytope,
    kGeneral
  };

  // `rotation` turns the tool frame into the frame of `from`/`to` and of the rays, which run along
  // grid axis `ray_axis` (t = the point's coordinate on that axis).
  PartSweep(const ConvexPart& part, const Mat3& rotation, const Vec3& from, const Vec3& to,
            int ray_axis);

  Method method() const { return method_; }
  const Aabb& bounds() const { return bounds_; }

  // The span of the ray through `point` (its ray_axis coordinate is ignored) inside the sweep.
  bool intersect(const Vec3& point, SweepHit& hit) const;

 private:
  struct HalfSpace {
    Vec3 n;  // unit outward normal
    double h;
  };

  bool intersectAxial(const Vec3& point, SweepHit& hit) const;
  bool intersectRadial(const Vec3& point, SweepHit& hit) const;
  bool intersectPolytope(const Vec3& point, SweepHit& hit) const;
  bool intersectGeneral(const Vec3& point, SweepHit& hit) const;

  const ConvexPart* part_;
  Method method_ = Method::kGeneral;
  int ray_axis_;
  Aabb bounds_;
  Vec3 from_, to_;
  // Fast paths: the tool axis is grid axis k_ with sign sigma_; (i_, j_) are the other two axes.
  int k_ = 2, i_ = 0, j_ = 1;
  double sigma_ = 1;
  Vec2 a2_{0}, b2_{0};  // the move's ends projected on the (i, j) plane
  double mu_ = 0;       // plunge depth along the tool axis
  std::vector<HalfSpace> planes_;
  SweepRootFinder general_;
};

}  // namespace dextwin::sim
