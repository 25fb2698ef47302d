// Convex parts: the pieces a tool is made of, in the tool frame (+z = tool axis).
//
// Every tool is a union of convex parts; the swept volume of a tool is the union of the swept
// volumes of its parts, and each part's sweep meets a ray in one interval.
#pragma once

#include "dextwin/sim/core/math.h"

#include <cstdint>
#include <optional>
#include <variant>
#include <vector>

namespace dextwin::sim {

// A solid frustum of revolution about the tool axis: radius r0 at z0 to r1 at z1 (z0 < z1).
// A cylinder when r0 == r1.
struct Frustum {
  double z0 = 0, z1 = 0;
  double r0 = 0, r1 = 0;
};

// A disk of radius a in the plane z = zc, Minkowski-summed with a ball of radius r: the filled
// torus of a bull-nose corner or a wheel rim; a sphere when a == 0.
struct TorusDisk {
  double zc = 0;
  double a = 0;
  double r = 0;
};

// A convex polygon (counter-clockwise in its (u, v) plane) extruded along w = u x v from w0 to
// w1, with its outline rounded by `rounding` (the polygon Minkowski-summed with a disk of that
// radius in the (u, v) plane). Broach teeth are prisms; a turning insert is a rounded triangle.
struct Prism {
  std::vector<Vec2> polygon;
  Vec3 u{1, 0, 0};
  Vec3 v{0, 1, 0};
  double w0 = 0, w1 = 0;
  double rounding = 0;

  Vec3 w() const { return glm::cross(u, v); }
};

struct ConvexPart {
  std::variant<Frustum, TorusDisk, Prism> shape;
  // Index into Tool::tooth_ids of the tooth this part belongs to.
  std::uint32_t tooth_slot = 0;
  // A torus disk whose half above its disk's plane lies inside the tool's other parts of the same
  // tooth (a bull-nose corner under the shank): the cutter may then cut the part's spans to what
  // the union with theirs needs (torus_sweep.h).
  bool covered_above = false;
};

// The part's bounding box in the workpiece frame when the tool frame is turned by `rotation` and
// its origin sits at `position`.
Aabb partBounds(const ConvexPart& part, const Mat3& rotation, const Vec3& position);

// A frustum as far as it can reach `box` while the tool frame, turned by `rotation`, moves from
// `from` to `to`: cut back along the tool axis to the sections that may reach the box from some
// pose (its cut ends then lie outside the box), so within the box its sweep is the whole
// frustum's. Nullopt when no section can reach the box.
std::optional<Frustum> frustumWithin(const Frustum& f, const Mat3& rotation, const Vec3& from,
                                     const Vec3& to, const Aabb& box);

// The largest distance of a point of the part from the tool reference point.
double partReach(const ConvexPart& part);

}  // namespace dextwin::sim
