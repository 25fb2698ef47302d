// Motion planning for the dexel model: a scene's toolpaths as linear moves with a fixed tool
// orientation, consecutive collinear moves merged and turning-axis moves split, each within a
// stated tolerance — for a whole scene (planMoves) or pose by pose as a path arrives
// (PathPlanner), with the same moves either way.
#pragma once

#include "dextwin/sim/process/chord_fit.h"
#include "dextwin/sim/process/scene.h"

#include <cstdint>
#include <optional>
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

// Plans one tool's path as its poses arrive: add() hands out the moves that became final, finish()
// the rest. The moves of a path are those planMoves makes of it whole, in the same order.
//
// Merging: consecutive poses with one axis join a chord while every pose it passes lies within
// merge_tolerance_mm of it and the path does not turn back; a pose that does not fit ends the
// chord (it becomes final) and starts the next. A turn of the axis between two poses ends the
// chord and is split into sub-moves of uniformly turning axis.
class PathPlanner {
 public:
  // `tool_reach_mm`: the largest distance of a tool point from its reference point (Tool::reachMm),
  // which bounds how far a turning axis moves it.
  PathPlanner(std::uint32_t tool_index, std::uint32_t process, double tool_reach_mm,
              const MotionPlanOptions& options);

  // The next pose of the path (the first one only starts it); appends the moves that became
  // final to `out`.
  void add(const Pose& pose, std::vector<ToolMove>& out);
  // The path ends: appends the open chord, or for a path of one pose the tool standing there.
  void finish(std::vector<ToolMove>& out);
  // The move the open chord would be if the path ended now (nullopt: none open), for showing a
  // path's progress before its chord is final.
  std::optional<ToolMove> pending() const;

  std::uint32_t poses() const { return poses_; }
  // source_moves, merged_moves, split_moves and axis_deviation_mm so far (planned_moves: the
  // moves handed out).
  const MotionPlanStats& stats() const { return stats_; }

 private:
  void startChord(const Vec3& p, std::uint32_t pose);
  void addToChord(const Vec3& p, std::uint32_t pose, std::vector<ToolMove>& out);
  void flushChord(std::vector<ToolMove>& out);
  ToolMove chordMove() const;

  ToolMove proto_;
  MotionPlanOptions options_;
  double reach_mm_ = 0;
  MotionPlanStats stats_;
  std::uint32_t poses_ = 0;
  Pose last_;
  // The open chord: its points (start first) and the poses it spans.
  ChordFit chord_;
  std::uint32_t first_pose_ = 0, last_pose_ = 0;
};

std::vector<ToolMove> planMoves(const Scene& scene, const MotionPlanOptions& options,
                                MotionPlanStats* stats = nullptr);

}  // namespace dextwin::sim
