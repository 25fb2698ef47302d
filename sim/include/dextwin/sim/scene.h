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

// A tooth's constant path offset in the broach's profile plane (tool x, y), µm.
struct ToothOffset {
  std::uint32_t tooth_id = 0;
  Vec2 offset_um{0.0};
};

// A broaching stroke (the schema's dextwin.v1.Broaching, validated). The broach's reference
// point moves from start.position_mm by stroke_mm along start.axis (its tool +z, the cut
// direction), so the teeth pass a point in order of decreasing offset_along_cut_mm. Each tooth
// cuts as a tool of its own, on the stroke shifted by its offset; the vibration shapes only the
// micro-topography (it is far below h).
struct BroachingProcess {
  std::uint32_t tool_id = 0;            // a broach
  std::vector<BroachToothShape> teeth;  // the broach's, as given
  Pose start;
  double stroke_mm = 0;
  double speed_mm_per_s = 0;
  double start_s = 0;
  std::vector<ToothOffset> tooth_offsets;  // one per tooth, in the broach's tooth order
  Vibration vibration;
  std::string patch_name;
  int patch_rows = 200;   // along the stroke
  int patch_cols = 1000;  // along the finished contour
};

// The random topography a grinding wheel's grits leave (a wheel's own statistics): a Gaussian
// field of rms_um with Gaussian autocorrelation lengths along the axis and around it.
struct GritTopography {
  std::uint64_t seed = 1;
  double rms_um = 0;
  double axial_correlation_mm = 0.05;
  double circumferential_correlation_mm = 0.5;
};

// A traverse of cylindrical grinding (the schema's dextwin.v1.Grinding, validated): the
// workpiece turns about the spindle axis while the wheel's centre travels from start_mm to
// end_mm along it by traverse_mm_per_rev per revolution, its rim on finished_radius_mm.
struct GrindingProcess {
  std::uint32_t tool_id = 0;  // a grinding wheel
  double wheel_width_mm = 0;
  double edge_radius_mm = 0;
  GritTopography grit;
  int axis = 2;  // the spindle axis' lattice axis
  Vec3 axis_point_mm{0.0};
  double spindle_rpm = 0;
  double traverse_mm_per_rev = 0;
  double finished_radius_mm = 0;
  double start_mm = 0, end_mm = 0;
  double start_s = 0;
  Vibration vibration;
  std::string patch_name;
  int patch_angles = 359;
  int patch_axial_points = 1000;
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
