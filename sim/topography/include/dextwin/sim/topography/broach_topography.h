// BroachTopography: the finished contour a broach leaves and its micro-topography — which tooth
// cut each point last, and how far the tooth's constant path offset and the vibration moved the
// surface from the nominal contour.
//
// Frame (fixed by the kernel): the tool frame maps to the workpiece by R = rotationFromZ(axis),
// profile_x = R (1, 0, 0), profile_y = R (0, 1, 0), the stroke axis = R (0, 0, 1). A workpiece
// point P has profile coordinates q = ((P - o) . profile_x, (P - o) . profile_y) and stroke
// position v = (P - o) . axis, o = start.position_mm. Tooth i (profile polygon P_i, its face at
// offset_along_cut w_i) removes the prism P_i + o_i along the axis, o_i its constant offset
// (ToothOffset, µm in profile x / y); its face passes stroke position v at
// t_i(v) = start_s + (v - w_i) / speed, so the teeth pass a point in order of decreasing w_i.
// The vibration D(t) (machine axes, µm) moves tooth i, as it passes v, by
// d_i(v) = (D(t_i(v)) . profile_x, D(t_i(v)) . profile_y).
//
// Nominal contour: the boundary of the union of the un-offset tooth polygons, restricted to the
// inside of the stock's cross-section when one is known (the removed region is inside the union,
// material outside; boundary pieces that run along the cross-section's own boundary are not
// finished surface and are dropped). Its pieces are oriented with the union on their left, so
// the normal n = (dy, -dx) / |d| points out of the union, into the material.
//
// Height at a contour point p and stroke position v: tooth i reaches
// s_i = max{ s in [-delta, delta] : p + s n in P_i + o_i + d_i(v) } (teeth whose boundary does
// not cross that window do not count), the surface is at s* = max_i s_i, the height is
// -1000 s* µm (outward positive: more material), and the tooth that left it is the one reaching
// within kTieMm of s* that passed last (smallest w_i; equal w_i: the later in the tooth list).
// delta = max(1 µm, 4 (max_i |o_i| + H)), H the bound on |d_i| below. A point where no tooth
// counts (the exact corner of a shifted polygon, where the cast runs along an edge) reads as
// height 0 and tooth kNoTooth. At a contour vertex the cast runs along the bisector of the two
// edges' normals.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/core/math.h"
#include "dextwin/sim/kernel/pose.h"
#include "dextwin/sim/kernel/stock.h"
#include "dextwin/sim/kernel/tool.h"
#include "dextwin/sim/topography/broach_motion.h"
#include "dextwin/sim/topography/height_patch.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dextwin::sim {

// The tooth id of a point no tooth reached.
inline constexpr std::uint32_t kNoTooth = 0xffffffffu;

// What is known of the stock in the broach's frame: its cross-section in profile coordinates
// (a simple polygon, any winding; empty: unknown, no clip) and its extent along the stroke axis
// (v measured from start.position_mm).
struct BroachStockSection {
  std::vector<Vec2> polygon_mm;
  bool has_extent = false;
  double v0_mm = 0, v1_mm = 0;
};

// The stock as broachStockSection sees it: a box whose stroke axis is a lattice axis (within
// 1e-12) has a rectangle cross-section (exact); any other box or a cylinder or tube has none
// (the contour is the union's whole boundary). The extent along the axis is exact for every
// stock (a box's support is at a corner; a cylinder's at its end discs).
BroachStockSection broachStockSection(const Stock& stock, const Pose& start);

struct BroachHeight {
  double height_um = 0;
  std::uint32_t tooth_id = kNoTooth;
};

// A display patch and the tooth that left each of its cells.
struct BroachPatch {
  HeightPatch patch;                     // kPlanar over the patch contour x [v0, v1]
  std::vector<std::uint32_t> tooth_ids;  // rows x cols, row-major, as patch.offsets_um
  std::int64_t uncut_cells = 0;          // cells with tooth kNoTooth (height 0)
};

class BroachTopography {
 public:
  // Reaches within this of the furthest count as ties (mm).
  static constexpr double kTieMm = 1e-9;
  // lastToothAt's default tolerance: how far a dexel surface point may lie from the tooth
  // boundary that left it (mm). The kernel's ray positions are fixed point of 3e-8 mm on a
  // 100 mm part; 1e-6 mm leaves room for parts 30 times larger and is far below any offset.
  static constexpr double kSurfaceToleranceMm = 1e-6;
  // Patch bounds: rows and columns each in [2, kMaxPatchSide], rows x cols <= kMaxPatchCells.
  static constexpr int kMaxPatchSide = 1'000'000;
  static constexpr double kMaxPatchCells = 5e7;

  // `teeth`: the broach's tooth shapes (makeBroach's input; sim::Tool keeps only their convex
  // parts). `motion.tooth_offsets` name teeth by id (a tooth without one has no offset).
  // `section`: the stock in the broach's frame (broachStockSection), or {} for none.
  //
  // The patch rows span the stock's extent along the axis (else [0, stroke_mm]) intersected
  // with the stroke positions every tooth's face passes, [max_i w_i, min_i w_i + stroke_mm].
  //
  // Errors (field and value named): no teeth; a tooth's profile not a simple polygon; a repeated
  // tooth id; a non-finite offset_along_cut_mm or a width_mm not > 0; start.position_mm not
  // finite; start.axis not a unit vector (within 1e-6); stroke_mm or speed_mm_per_s not finite
  // and > 0; start_s not finite; a tooth offset naming no tooth, repeated, or not finite; the
  // section's polygon not simple or its extent empty; no finished contour inside the section;
  // no stroke position inside the stock that every tooth passes.
  static Result<BroachTopography> create(const std::vector<BroachToothShape>& teeth,
                                         const BroachMotion& motion,
                                         const BroachStockSection& section = {});

  // The frame.
  const Vec3& originMm() const { return origin_; }
  const Vec3& profileX() const { return px_; }
  const Vec3& profileY() const { return py_; }
  const Vec3& sweepDir() const { return axis_; }
  Vec2 toProfile(const Vec3& p_mm) const;
  double strokePosition(const Vec3& p_mm) const;

  // All pieces of the finished contour (profile coordinates, mm), longest first; a closed piece
  // repeats its first point at its end. contour() is the longest: the patch's.
  const std::vector<std::vector<Vec2>>& contours() const { return contours_; }
  const std::vector<Vec2>& contour() const { return contours_.front(); }
  double contourLengthMm() const { return cum_.back(); }
  // The patch rows' range of stroke positions, mm from start.position_mm.
  double v0Mm() const { return v0_; }
  double v1Mm() const { return v1_; }
  bool clipped() const { return clipped_; }
  // delta, and H: the bound on the vibration's shift |d_i| (mm) that the per-column candidate
  // edges are chosen for — the modes' amplitudes summed, plus twice the largest of 8193 probes
  // of the whole displacement over the patch's pass times (sampled records: a spike between
  // probes is missed). A candidate tooth shifted further is cast against all its edges.
  double windowMm() const { return delta_; }
  double vibrationBoundMm() const { return bound_; }
  // Whether the vibration holds a sampled record (displacement the modes do not explain).
  bool sampledVibration() const { return sampled_; }
  // When the face of tooth `tooth_index` (in the teeth list) passes stroke position v_mm.
  double passTimeS(std::size_t tooth_index, double v_mm) const;

  // For a point q on the finished surface of the dexel model (constant offsets, no vibration):
  // the tooth whose shifted boundary P_i + o_i passes nearest to q among the teeth whose shifted
  // polygon contains q or passes within tolerance_mm of it; distances within kTieMm go to the
  // tooth that passed later. Empty when no tooth comes within tolerance_mm. Every tooth is taken
  // to have passed q's stroke position (true in [v0Mm(), v1Mm()]); teeth whose shifted
  // boundaries pass closer to each other than the dexels' position quantum cannot be told apart.
  std::optional<std::uint32_t> lastToothAt(Vec2 q_profile_mm,
                                           double tolerance_mm = kSurfaceToleranceMm) const;

  // Height and tooth at arc length u_mm along contour() (clamped to [0, length]) and stroke
  // position v_mm, vibration included. Outside [v0Mm(), v1Mm()] the pass times extend the
  // formula (every tooth still counts).
  BroachHeight heightAt(double u_mm, double v_mm) const;
  // `count` heights along the stroke at arc length u_mm, from v0_mm every spacing_mm (the same
  // values heightAt gives, one column's set-up shared).
  std::vector<BroachHeight> strokeProfile(double u_mm, double v0_mm, double spacing_mm,
                                          int count) const;

  // The display patch: `cols` columns over u in [0, contourLengthMm()] and `rows` rows over
  // [v0Mm(), v1Mm()] (both ends included), origin start.position_mm, the tool frame's profile
  // axes and the stroke axis. Each column's candidate teeth and edges are set up once, so a cell
  // costs a few edge casts. Errors: rows or cols out of [2, kMaxPatchSide], rows x cols above
  // kMaxPatchCells.
  Result<BroachPatch> patch(const std::string& name, int rows, int cols) const;

  const std::vector<BroachToothShape>& teeth() const { return shapes_; }

 private:
  struct Tooth {
    std::uint32_t id = 0;
    double w_mm = 0;
    int rank = 0;            // order of passing: 0 first
    std::vector<Vec2> poly;  // counter-clockwise, shifted by the constant offset, mm
    Vec2 lo{0.0}, hi{0.0};   // its bounding box
  };
  // One edge of a candidate tooth in a column's cast frame: h = cross(n, x - p), a = n . (x - p)
  // of its two ends.
  struct CastEdge {
    double h1, h2, a1, a2;
  };
  struct CastTooth {
    int tooth;
    int edge_begin, edge_end;  // into Column::edges
  };
  struct Column {
    Vec2 p{0.0}, n{0.0};
    std::vector<CastTooth> teeth;
    std::vector<CastEdge> edges;
  };

  BroachTopography() = default;
  Column column(double u_mm) const;
  // The height with tooth shifts shift_mm[tooth index] (only the column's candidates are read).
  BroachHeight cast(const Column& c, const std::vector<Vec2>& shift_mm) const;
  void shiftsAt(double v_mm, const Column& c, std::vector<Vec2>& shift_mm) const;
  Vec2 shiftMm(std::size_t tooth, double v_mm) const;

  std::vector<BroachToothShape> shapes_;
  std::vector<Tooth> teeth_;
  BroachMotion motion_;
  Vec3 origin_{0.0}, px_{1, 0, 0}, py_{0, 1, 0}, axis_{0, 0, 1};
  std::vector<std::vector<Vec2>> contours_;
  std::vector<double> cum_;  // arc length at contour()'s vertices
  bool closed_ = false;      // contour() is a closed loop
  bool clipped_ = false;
  double v0_ = 0, v1_ = 0;
  double delta_ = 1e-3, bound_ = 0;
  bool sampled_ = false;
};

}  // namespace dextwin::sim
