// Stock: the raw material's shape (box, cylinder or tube) and its exact ray intersections.
#pragma once

#include "dextwin/sim/core/math.h"

#include <cstdint>
#include <map>
#include <variant>

namespace dextwin::sim {

// Surface tags of the stock's faces (tags below kFirstCutTag never name a cut).
enum StockFace : std::uint32_t {
  kNoTag = 0,
  kBoxXMin = 1,
  kBoxXMax,
  kBoxYMin,
  kBoxYMax,
  kBoxZMin,
  kBoxZMax,
  kCylinderSide,
  kCylinderBase,
  kCylinderTop,
  kTubeBore,
  kFirstCutTag = 16,
};

const char* stockFaceName(std::uint32_t tag);

struct BoxShape {
  Vec3 min_mm;
  Vec3 max_mm;
};

// A cylinder (inner_radius_mm == 0) or a tube (inner_radius_mm > 0).
struct CylinderShape {
  Vec3 base_center_mm;
  Vec3 axis;  // unit
  double radius_mm = 0;
  double length_mm = 0;
  double inner_radius_mm = 0;
};

// One solid span of a ray inside the stock, with the material's outward normals at its ends.
struct StockSpan {
  double t0 = 0, t1 = 0;
  Vec3 n0{0}, n1{0};
  std::uint32_t tag0 = kNoTag, tag1 = kNoTag;
};

class Stock {
 public:
  using Shape = std::variant<BoxShape, CylinderShape>;

  Stock() = default;
  explicit Stock(Shape shape);

  const Shape& shape() const { return shape_; }
  // For a cylinder whose axis is exactly +-x, +-y or +-z: that lattice axis (0, 1, 2); else -1.
  // Its rays' spans then depend on fewer coordinates: across the axis only on the offset from it
  // (and whether the ray crosses the slab), along it only on the distance from it.
  int latticeAxis() const { return lattice_axis_; }
  Aabb bounds() const;
  double volumeMm3() const;
  // The exact area of each face, mm^2, by tag (StockFace).
  std::map<std::uint32_t, double> faceAreasMm2() const;
  // The same stock moved by `offset_mm`.
  Stock translated(const Vec3& offset_mm) const;

  // Spans of the line through `point` along axis k, in the line's coordinate t = x[k], sorted;
  // writes at most two spans to `out` and returns how many. Boxes are half-open [min, max) across
  // the ray so that rays on a shared face are counted once. A cylinder whose axis is exactly a
  // lattice axis takes a shorter path with the same results.
  int raySpans(int k, const Vec3& point, StockSpan out[2]) const;

 private:
  Shape shape_{BoxShape{}};
  int lattice_axis_ = -1;  // a cylinder's axis when it is exactly +-x, +-y or +-z, else -1
};

}  // namespace dextwin::sim
