// Tool: a cutter's geometry as a union of convex parts in its tool frame, with its ids.
//
// The tool frame's origin is the reference point the moves are given for, +z the tool axis
// from the tip toward the spindle. Builders assume validated dimensions (see scene_load.h).
#pragma once

#include "dextwin/sim/kernel/convex_part.h"

#include <cstdint>
#include <string>
#include <vector>

namespace dextwin::sim {

enum class ToolKind {
  FlatEndMill,
  BallEndMill,
  BullNoseEndMill,
  TaperedEndMill,
  TurningInsert,
  GrindingWheel,
  Broach,
};

const char* toolKindName(ToolKind kind);

struct Tool {
  std::uint32_t id = 0;
  std::string name;
  ToolKind kind = ToolKind::FlatEndMill;
  std::vector<ConvexPart> parts;
  // Tooth ids; parts refer to them by slot. Single-edged tools have one tooth, id 0.
  std::vector<std::uint32_t> tooth_ids{0};

  // The largest distance of a tool point from the reference point, mm.
  double reachMm() const;
};

Tool makeFlatEndMill(std::uint32_t id, double radius_mm, double length_mm);
Tool makeBallEndMill(std::uint32_t id, double radius_mm, double length_mm);
Tool makeBullNoseEndMill(std::uint32_t id, double radius_mm, double corner_radius_mm,
                         double length_mm);
Tool makeTaperedEndMill(std::uint32_t id, double tip_radius_mm, double half_angle_rad,
                        double length_mm);
Tool makeTurningInsert(std::uint32_t id, double nose_radius_mm, double included_angle_rad,
                       double edge_length_mm, double thickness_mm, double orientation_rad);
Tool makeGrindingWheel(std::uint32_t id, double radius_mm, double width_mm, double edge_radius_mm);

struct BroachToothShape {
  std::uint32_t tooth_id = 0;
  std::vector<Vec2> profile_mm;  // simple polygon, any winding
  double offset_along_cut_mm = 0;
  double width_mm = 0;
};
// Each tooth's profile is split into convex prisms (see polygon.h).
Tool makeBroach(std::uint32_t id, const std::vector<BroachToothShape>& teeth);

}  // namespace dextwin::sim
