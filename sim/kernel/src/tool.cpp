#include "dextwin/sim/kernel/tool.h"

#include "dextwin/sim/kernel/polygon.h"

#include <cmath>

namespace dextwin::sim {

const char* toolKindName(ToolKind kind) {
  switch (kind) {
    case ToolKind::FlatEndMill:
      return "flat_end_mill";
    case ToolKind::BallEndMill:
      return "ball_end_mill";
    case ToolKind::BullNoseEndMill:
      return "bull_nose_end_mill";
    case ToolKind::TaperedEndMill:
      return "tapered_end_mill";
    case ToolKind::TurningInsert:
      return "turning_insert";
    case ToolKind::GrindingWheel:
      return "grinding_wheel";
    case ToolKind::Broach:
      return "broach";
  }
  return "unknown";
}

double Tool::reachMm() const {
  double reach = 0;
  for (const ConvexPart& p : parts) reach = std::max(reach, partReach(p));
  return reach;
}

Tool makeFlatEndMill(std::uint32_t id, double radius_mm, double length_mm) {
  Tool t;
  t.id = id;
  t.kind = ToolKind::FlatEndMill;
  t.parts.push_back({Frustum{0.0, length_mm, radius_mm, radius_mm}});
  return t;
}

Tool makeBallEndMill(std::uint32_t id, double radius_mm, double length_mm) {
  Tool t;
  t.id = id;
  t.kind = ToolKind::BallEndMill;
  t.parts.push_back({TorusDisk{radius_mm, 0.0, radius_mm}});
  if (length_mm > radius_mm)
    t.parts.push_back({Frustum{radius_mm, length_mm, radius_mm, radius_mm}});
  return t;
}

Tool makeBullNoseEndMill(std::uint32_t id, double radius_mm, double corner_radius_mm,
                         double length_mm) {
  Tool t;
  t.id = id;
  t.kind = ToolKind::BullNoseEndMill;
  // The shank (radius a + r from the corner's plane up) covers the corner's upper half when it
  // reaches the corner's top.
  t.parts.push_back({TorusDisk{corner_radius_mm, radius_mm - corner_radius_mm, corner_radius_mm}, 0,
                     length_mm >= 2 * corner_radius_mm});
  if (length_mm > corner_radius_mm) {
    t.parts.push_back({Frustum{corner_radius_mm, length_mm, radius_mm, radius_mm}});
  }
  return t;
}

Tool makeTaperedEndMill(std::uint32_t id, double tip_radius_mm, double half_angle_rad,
                        double length_mm) {
  Tool t;
  t.id = id;
  t.kind = ToolKind::TaperedEndMill;
  const double top = tip_radius_mm + length_mm * std::tan(half_angle_rad);
  t.parts.push_back({Frustum{0.0, length_mm, tip_radius_mm, top}});
  return t;
}

Tool makeTurningInsert(std::uint32_t id, double nose_radius_mm, double included_angle_rad,
                       double edge_length_mm, double thickness_mm, double orientation_rad) {
  Tool t;
  t.id = id;
  t.kind = ToolKind::TurningInsert;
  // The insert plane is the tool xz-plane: u = +x, v = +z, so w = u x v = -y.
  Prism p;
  p.u = Vec3(1, 0, 0);
  p.v = Vec3(0, 0, 1);
  p.w0 = -0.5 * thickness_mm;
  p.w1 = 0.5 * thickness_mm;
  p.rounding = nose_radius_mm;
  const double half = 0.5 * included_angle_rad;
  const auto dir = [](double a) { return Vec2(std::cos(a), std::sin(a)); };
  p.polygon = {Vec2(0.0), edge_length_mm * dir(orientation_rad - half),
               edge_length_mm * dir(orientation_rad + half)};
  t.parts.push_back({std::move(p)});
  return t;
}

Tool makeGrindingWheel(std::uint32_t id, double radius_mm, double width_mm, double edge_radius_mm) {
  Tool t;
  t.id = id;
  t.kind = ToolKind::GrindingWheel;
  const double hw = 0.5 * width_mm;
  if (edge_radius_mm <= 0.0) {
    t.parts.push_back({Frustum{-hw, hw, radius_mm, radius_mm}});
    return t;
  }
  const double core = radius_mm - edge_radius_mm;
  t.parts.push_back({TorusDisk{-hw + edge_radius_mm, core, edge_radius_mm}});
  t.parts.push_back({TorusDisk{hw - edge_radius_mm, core, edge_radius_mm}});
  if (hw - edge_radius_mm > 0.0) {
    t.parts.push_back({Frustum{-hw + edge_radius_mm, hw - edge_radius_mm, radius_mm, radius_mm}});
  }
  return t;
}

Tool makeBroach(std::uint32_t id, const std::vector<BroachToothShape>& teeth) {
  Tool t;
  t.id = id;
  t.kind = ToolKind::Broach;
  t.tooth_ids.clear();
  for (const BroachToothShape& tooth : teeth) {
    const auto slot = static_cast<std::uint32_t>(t.tooth_ids.size());
    t.tooth_ids.push_back(tooth.tooth_id);
    for (auto& convex : convexDecomposition(tooth.profile_mm)) {
      Prism p;
      p.polygon = std::move(convex);
      p.w0 = tooth.offset_along_cut_mm;
      p.w1 = tooth.offset_along_cut_mm + tooth.width_mm;
      t.parts.push_back({std::move(p), slot});
    }
  }
  return t;
}

}  // namespace dextwin::sim
