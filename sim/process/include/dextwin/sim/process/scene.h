// Scene: what one simulation cuts, with which tools, along which moves and processes (the
// engine's own types; sim/scene's scene_load.h makes one from the dextwin.v1.Scene schema).
#pragma once

#include "dextwin/sim/core/math.h"
#include "dextwin/sim/kernel/pose.h"
#include "dextwin/sim/kernel/stock.h"
#include "dextwin/sim/kernel/tool.h"
#include "dextwin/sim/process/revolving_pass.h"
#include "dextwin/sim/topography/broach_motion.h"
#include "dextwin/sim/topography/grit_field.h"
#include "dextwin/sim/topography/vibration.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dextwin::sim {

// The tool starts at poses[0] and moves linearly from pose to pose.
struct Toolpath {
  std::uint32_t tool_id = 0;
  std::vector<Pose> poses;
};

// A turning pass (the schema's dextwin.v1.Turning, validated).
struct TurningProcess {
  std::uint32_t tool_id = 0;
  double nose_radius_mm = 0;  // the insert's
  RevolvingPass pass;

  RevolvingProfile profile() const { return {nose_radius_mm, 0.0}; }
};

// A broaching stroke (the schema's dextwin.v1.Broaching, validated). Each tooth cuts as a tool
// of its own, on the stroke shifted by its offset (the scene gives one offset per tooth, in the
// broach's tooth order); the vibration shapes only the micro-topography (it is far below h).
struct BroachingProcess {
  std::uint32_t tool_id = 0;            // a broach
  std::vector<BroachToothShape> teeth;  // the broach's, as given
  BroachMotion motion;
  std::string patch_name;
  int patch_rows = 200;   // along the stroke
  int patch_cols = 1000;  // along the finished contour
};

// A traverse of cylindrical grinding (the schema's dextwin.v1.Grinding, validated): the wheel's
// centre travels along the spindle axis (pass.feed_mm_per_rev: the traverse per revolution), its
// rim on the finished radius.
struct GrindingProcess {
  std::uint32_t tool_id = 0;  // a grinding wheel
  double wheel_width_mm = 0;
  double edge_radius_mm = 0;
  GritTopography grit;
  RevolvingPass pass;

  RevolvingProfile profile() const { return {edge_radius_mm, wheel_width_mm - 2 * edge_radius_mm}; }
};

// A toolpath, or (when one of the others is set, toolpath empty) a turning pass, a broaching
// stroke or a grinding traverse.
struct Process {
  std::string name;
  Toolpath toolpath;
  std::optional<TurningProcess> turning;
  std::optional<BroachingProcess> broaching;
  std::optional<GrindingProcess> grinding;
};

struct SceneSettings {
  double resolution_mm = 0.1;
  Vec3 grid_offset_cells{0.0};
  double merge_tolerance_mm = 0.0;  // 0: h / 20; negative: never merge
  double axis_tolerance_mm = 0.0;   // 0: h / 20
};

struct Scene {
  std::string name;
  std::string description;
  Stock stock;
  std::vector<Tool> tools;
  std::vector<Process> processes;
  SceneSettings settings;

  // Index into tools of the tool with this id.
  std::optional<std::size_t> toolIndex(std::uint32_t id) const {
    for (std::size_t i = 0; i < tools.size(); ++i) {
      if (tools[i].id == id) return i;
    }
    return std::nullopt;
  }
  std::size_t moveCount() const {
    std::size_t n = 0;
    for (const Process& p : processes) {
      n += p.toolpath.poses.empty() ? 0 : p.toolpath.poses.size() - 1;
    }
    return n;
  }
};

}  // namespace dextwin::sim
