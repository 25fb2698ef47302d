// Scene: what one simulation cuts, with which tools, along which moves (the kernel's own types;
// scene_load.h makes one from the dextwin.v1.Scene schema).
#pragma once

#include "dextwin/sim/math.h"
#include "dextwin/sim/stock.h"
#include "dextwin/sim/tool.h"
#include "dextwin/sim/vibration.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dextwin::sim {

struct Pose {
  Vec3 position_mm{0.0};
  Vec3 axis{0, 0, 1};  // unit
};

// The tool starts at poses[0] and moves linearly from pose to pose.
struct Toolpath {
  std::uint32_t tool_id = 0;
  std::vector<Pose> poses;
};

// A turning pass (the schema's dextwin.v1.Turning, validated).
struct TurningProcess {
  std::uint32_t tool_id = 0;
  double nose_radius_mm = 0;  // the insert's
  int axis = 2;               // the spindle axis' lattice axis
  Vec3 axis_point_mm{0.0};
  double spindle_rpm = 0;
  double feed_mm_per_rev = 0;
  double finished_radius_mm = 0;
  double start_mm = 0, end_mm = 0;
  double start_s = 0;
  Vibration vibration;
  std::string patch_name;
  int patch_angles = 359;
  int patch_axial_points = 1000;
};

// A toolpath, or (when `turning` is set, toolpath empty) a turning pass.
struct Process {
  std::string name;
  Toolpath toolpath;
  std::optional<TurningProcess> turning;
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
