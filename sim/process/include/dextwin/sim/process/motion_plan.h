// Motion planning for the dexel model: a scene's toolpaths as linear moves with a fixed tool
// orientation, consecutive collinear moves merged and turning-axis moves split, each within a
// stated tolerance.
#pragma once

#include "dextwin/sim/process/scene.h"

#include <cstdint>
#include <vector>

namespace dextwin::sim {

// One linear move of the tool reference point with a fixed tool axis, workpiece frame.
struct ToolMove {
  std::uint32_t tool_index = 0;  // into Scene::tools
  std::uint32_t process = 0;
  Vec3 from_mm{0.0};
  Vec3 to_mm{0.0};
  Vec3 axis{0, 0, 1};            // unit
  std::uint32_t first_move = 0;  // pose indices of the source moves this move stands for
  std::uint32_t last_move = 0;
};

struct MotionPlanOptions {
  // Merge consecutive moves while every pose they pass lies within this distance of the merged
  // move and the path does not turn back; negative: never merge.
  double merge_tolerance_mm = 0.005;
  // Split moves whose axis turns so that no tool point strays further than this from the path
  // it takes with the axis turning uniformly.
  double axis_tolerance_mm = 0.005;
  // At most this many sub-moves per source move; the bound reached is reported.
  std::uint32_t max_splits = 4096;
};

struct MotionPlanStats {
  std::size_t source_moves = 0;   // linear moves in the scene (poses after the first)
  std::size_t planned_moves = 0;  // moves handed to the kernel
  std::size_t merged_moves = 0;   // source moves absorbed into a neighbour
  std::size_t split_moves = 0;    // sub-moves added for turning axes
  double merge_tolerance_mm = 0;  // as asked (negative: merging off)
  double axis_deviation_mm = 0;   // the largest deviation bound of any split move
};

std::vector<ToolMove> planMoves(const Scene& scene, const MotionPlanOptions& options,
                                MotionPlanStats* stats = nullptr);

}  // namespace dextwin::sim
