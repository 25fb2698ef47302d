// Motion planning: merging collinear moves within the tolerance (never across corners, never
// losing an overshoot), zero-length moves, splitting moves whose axis turns into the number of
// sub-moves the deviation bound needs, the split cap, and hand-made scenes with odd toolpaths.
#include "dextwin/sim/process/motion_plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace dextwin::sim {
namespace {

constexpr std::uint32_t kToolId = 7;
constexpr double kRadiusMm = 3.0, kLengthMm = 20.0;

// The flat end mill's farthest point from the reference point (tip centre): its top rim.
double reachMm() {
  return std::hypot(kRadiusMm, kLengthMm);
}

Pose pose(double x, double y, double z, const Vec3& axis = Vec3(0, 0, 1)) {
  return {Vec3(x, y, z), axis};
}

Scene sceneWith(std::vector<std::vector<Pose>> paths, std::uint32_t tool_id = kToolId) {
  Scene s;
  s.name = "hand-made";
  s.stock = Stock{BoxShape{Vec3(0), Vec3(100)}};
  s.tools.push_back(makeFlatEndMill(kToolId, kRadiusMm, kLengthMm));
  s.tools.push_back(makeBallEndMill(kToolId + 1, 2.0, 10.0));
  for (std::size_t i = 0; i < paths.size(); ++i) {
    Process p;
    p.name = "process " + std::to_string(i);
    p.toolpath.tool_id = tool_id;
    p.toolpath.poses = std::move(paths[i]);
    s.processes.push_back(std::move(p));
  }
  return s;
}

MotionPlanOptions withMerge(double tol_mm) {
  MotionPlanOptions o;
  o.merge_tolerance_mm = tol_mm;
  return o;
}

// Invariants of any plan of a single process without turning axes: the moves chain from the
// first pose to the last, their source ranges tile 1 ... n - 1 in order, and every move's ends
// are poses of the path.
void checkChain(const std::vector<Pose>& poses, const std::vector<ToolMove>& moves) {
  ASSERT_FALSE(moves.empty());
  EXPECT_EQ(moves.front().from_mm, poses.front().position_mm);
  EXPECT_EQ(moves.back().to_mm, poses.back().position_mm);
  std::uint32_t next = 1;
  for (std::size_t i = 0; i < moves.size(); ++i) {
    const ToolMove& m = moves[i];
    if (i > 0) {
      EXPECT_EQ(m.from_mm, moves[i - 1].to_mm) << "move " << i;
    }
    EXPECT_EQ(m.first_move, next) << "move " << i;
    EXPECT_LE(m.first_move, m.last_move) << "move " << i;
    EXPECT_EQ(m.from_mm, poses[m.first_move - 1].position_mm) << "move " << i;
    EXPECT_EQ(m.to_mm, poses[m.last_move].position_mm) << "move " << i;
    next = m.last_move + 1;
  }
  EXPECT_EQ(next, poses.size());
}

// Every pose a merged move stands for lies within tol of it.
void checkWithinTolerance(const std::vector<Pose>& poses, const std::vector<ToolMove>& moves,
                          double tol) {
  for (const ToolMove& m : moves) {
    const Vec3 d = m.to_mm - m.from_mm;
    const double len2 = glm::dot(d, d);
    for (std::uint32_t i = m.first_move; i < m.last_move; ++i) {
      const Vec3 p = poses[i].position_mm;
      const double t = len2 > 0 ? std::clamp(glm::dot(p - m.from_mm, d) / len2, 0.0, 1.0) : 0.0;
      EXPECT_LE(glm::length(p - (m.from_mm + t * d)), tol + 1e-12) << "pose " << i;
    }
  }
}

void checkStatsBalance(const MotionPlanStats& st) {
  // Every source move is either planned (possibly split) or merged into a neighbour.
  EXPECT_EQ(st.planned_moves, st.source_moves - st.merged_moves + st.split_moves);
}

// ---------------------------------------------------------------------------------------------
// Merging

TEST(MotionPlanMerge, StraightLineOfHundredPosesIsOneMove) {
  std::vector<Pose> poses;
  for (int i = 0; i < 100; ++i) poses.push_back(pose(0.5 * i, 2.0 + 0.25 * i, -1.0));
  MotionPlanStats st;
  const auto moves = planMoves(sceneWith({poses}), withMerge(0.005), &st);
  ASSERT_EQ(moves.size(), 1u);
  EXPECT_EQ(moves[0].from_mm, poses.front().position_mm);
  EXPECT_EQ(moves[0].to_mm, poses.back().position_mm);
  EXPECT_EQ(moves[0].first_move, 1u);
  EXPECT_EQ(moves[0].last_move, 99u);
  EXPECT_EQ(moves[0].axis, Vec3(0, 0, 1));
  EXPECT_EQ(moves[0].tool_index, 0u);
  EXPECT_EQ(moves[0].process, 0u);
  EXPECT_EQ(st.source_moves, 99u);
  EXPECT_EQ(st.planned_moves, 1u);
  EXPECT_EQ(st.merged_moves, 98u);
  EXPECT_EQ(st.split_moves, 0u);
  EXPECT_EQ(st.merge_tolerance_mm, 0.005);
  checkStatsBalance(st);
  checkChain(poses, moves);
}

TEST(MotionPlanMerge, NegativeToleranceMergesNothing) {
  std::vector<Pose> poses;
  for (int i = 0; i < 100; ++i) poses.push_back(pose(i, 0, 0));
  poses.push_back(pose(99, 0, 0));  // a zero-length move too
  MotionPlanStats st;
  const auto moves = planMoves(sceneWith({poses}), withMerge(-1.0), &st);
  ASSERT_EQ(moves.size(), 100u);
  for (std::size_t i = 0; i < moves.size(); ++i) {
    EXPECT_EQ(moves[i].first_move, i + 1);
    EXPECT_EQ(moves[i].last_move, i + 1);
    EXPECT_EQ(moves[i].from_mm, poses[i].position_mm);
    EXPECT_EQ(moves[i].to_mm, poses[i + 1].position_mm);
  }
  EXPECT_EQ(st.merged_moves, 0u);
  EXPECT_EQ(st.merge_tolerance_mm, -1.0);
  checkStatsBalance(st);
  checkChain(poses, moves);
}

TEST(MotionPlanMerge, ZigZagNeverMergesAcrossCorners) {
  // Corners 1 mm off the chord, far beyond even a generous tolerance.
  std::vector<Pose> poses;
  for (int i = 0; i < 50; ++i) poses.push_back(pose(i, i % 2, 0));
  MotionPlanStats st;
  const auto moves = planMoves(sceneWith({poses}), withMerge(0.3), &st);
  ASSERT_EQ(moves.size(), 49u);
  EXPECT_EQ(st.merged_moves, 0u);
  checkChain(poses, moves);
  // A zig-zag of straight runs: each run merges, corners stay.
  std::vector<Pose> runs;
  for (int leg = 0; leg < 6; ++leg) {
    for (int i = 0; i < 10; ++i) runs.push_back(pose(leg * 10 + i, leg % 2 == 0 ? i : 10 - i, 0));
  }
  runs.push_back(pose(60, 0, 0));
  const auto run_moves = planMoves(sceneWith({runs}), withMerge(0.005), &st);
  ASSERT_EQ(run_moves.size(), 6u);
  checkChain(runs, run_moves);
  for (int i = 0; i < static_cast<int>(run_moves.size()); ++i) {
    EXPECT_EQ(run_moves[i].from_mm, Vec3(10.0 * i, i % 2 == 0 ? 0 : 10, 0));
    EXPECT_EQ(run_moves[i].to_mm, Vec3(10.0 * (i + 1), i % 2 == 0 ? 10 : 0, 0));
  }
  checkStatsBalance(st);
}

TEST(MotionPlanMerge, PosesWithinToleranceOfTheChordMergeOneBeyondDoesNot) {
  const double tol = 0.005;
  // The middle pose is d off the chord (0,0,0)-(2,0,0).
  for (double d : {0.0, 0.001, 0.0049, -0.0049}) {
    const std::vector<Pose> poses = {pose(0, 0, 0), pose(1, d, 0), pose(2, 0, 0)};
    const auto moves = planMoves(sceneWith({poses}), withMerge(tol));
    ASSERT_EQ(moves.size(), 1u) << d;
    EXPECT_EQ(moves[0].first_move, 1u);
    EXPECT_EQ(moves[0].last_move, 2u);
    checkWithinTolerance(poses, moves, tol);
  }
  for (double d : {0.0051, -0.0051, 0.1}) {
    const std::vector<Pose> poses = {pose(0, 0, 0), pose(1, 0, d), pose(2, 0, 0)};
    const auto moves = planMoves(sceneWith({poses}), withMerge(tol));
    ASSERT_EQ(moves.size(), 2u) << d;
    checkChain(poses, moves);
  }
  // A gentle arc: greedy chords, each within tolerance of every pose it replaces.
  std::vector<Pose> arc;
  for (int i = 0; i <= 200; ++i) {
    const double a = 0.5 * std::numbers::pi * i / 200;
    arc.push_back(pose(50 * std::cos(a), 50 * std::sin(a), 3));
  }
  MotionPlanStats st;
  const auto moves = planMoves(sceneWith({arc}), withMerge(tol), &st);
  checkChain(arc, moves);
  checkWithinTolerance(arc, moves, tol);
  checkStatsBalance(st);
  // Sagitta of a chord c on radius R is c^2 / (8R): chords of up to sqrt(8 R tol) = 1.41 mm, so
  // at least 78.5 / 1.41 ~ 56 moves; with poses 0.39 mm apart, at most a few poses per move.
  EXPECT_GE(moves.size(), 56u);
  EXPECT_LT(moves.size(), 200u);
}

TEST(MotionPlanMerge, TurningBackAlongTheLineDoesNotMerge) {
  // Out to 10 and back to 5: a merged 0 -> 5 would lose the stretch to 10.
  {
    const std::vector<Pose> poses = {pose(0, 0, 0), pose(10, 0, 0), pose(5, 0, 0)};
    const auto moves = planMoves(sceneWith({poses}), withMerge(0.005));
    ASSERT_EQ(moves.size(), 2u);
    checkChain(poses, moves);
  }
  // Out, back, and on past the turn: the chord 0 -> 20 covers every pose but not the order.
  {
    const std::vector<Pose> poses = {pose(0, 0, 0), pose(10, 0, 0), pose(5, 0, 0), pose(20, 0, 0)};
    const auto moves = planMoves(sceneWith({poses}), withMerge(0.005));
    checkChain(poses, moves);
    bool visits_10 = false, visits_5 = false;
    for (const ToolMove& m : moves) {
      visits_10 = visits_10 || m.to_mm == Vec3(10, 0, 0);
      visits_5 = visits_5 || m.to_mm == Vec3(5, 0, 0);
    }
    EXPECT_TRUE(visits_10);
    EXPECT_TRUE(visits_5);
  }
  // Out and back to the start: a zero-length chord must not swallow the trip.
  {
    const std::vector<Pose> poses = {pose(0, 0, 0), pose(3, 0, 0), pose(0, 0, 0)};
    const auto moves = planMoves(sceneWith({poses}), withMerge(0.005));
    ASSERT_EQ(moves.size(), 2u);
    checkChain(poses, moves);
  }
}

TEST(MotionPlanMerge, ZeroLengthAndTinyMovesMergeAway) {
  const std::vector<Pose> poses = {pose(0, 0, 0),  pose(0, 0, 0), pose(1e-9, 0, 0),
                                   pose(5, 0, 0),  pose(5, 0, 0), pose(5, 1e-9, 0),
                                   pose(10, 0, 0), pose(10, 0, 0)};
  MotionPlanStats st;
  const auto moves = planMoves(sceneWith({poses}), withMerge(0.005), &st);
  ASSERT_EQ(moves.size(), 1u);
  EXPECT_EQ(moves[0].from_mm, Vec3(0, 0, 0));
  EXPECT_EQ(moves[0].to_mm, Vec3(10, 0, 0));
  EXPECT_EQ(moves[0].first_move, 1u);
  EXPECT_EQ(moves[0].last_move, 7u);
  checkStatsBalance(st);
  // A path that never moves is one zero-length move.
  const std::vector<Pose> still(5, pose(1, 2, 3));
  const auto still_moves = planMoves(sceneWith({still}), withMerge(0.005), &st);
  ASSERT_EQ(still_moves.size(), 1u);
  EXPECT_EQ(still_moves[0].from_mm, Vec3(1, 2, 3));
  EXPECT_EQ(still_moves[0].to_mm, Vec3(1, 2, 3));
  EXPECT_EQ(still_moves[0].first_move, 1u);
  EXPECT_EQ(still_moves[0].last_move, 4u);
  checkStatsBalance(st);
}

TEST(MotionPlanMerge, LongCollinearRunsStayContiguous) {
  // More poses than one merged move checks: the plan is a few moves, still chained end to end.
  std::vector<Pose> poses;
  for (int i = 0; i < 3000; ++i) poses.push_back(pose(0.01 * i, 0, 0));
  MotionPlanStats st;
  const auto moves = planMoves(sceneWith({poses}), withMerge(0.005), &st);
  EXPECT_LT(moves.size(), 10u);
  checkChain(poses, moves);
  checkStatsBalance(st);
}

// ---------------------------------------------------------------------------------------------
// Turning axes

// The axis turning uniformly from +z to +x over the move, at fraction s.
Vec3 turningAxis(double theta, double s) {
  return Vec3(std::sin(theta * s), 0.0, std::cos(theta * s));
}

TEST(MotionPlanSplit, NinetyDegreeTurnSplitsIntoTheBoundsNumberOfMoves) {
  const double tol = 0.005;
  const double theta = 0.5 * std::numbers::pi;
  const std::vector<Pose> poses = {pose(0, 0, 0, Vec3(0, 0, 1)), pose(10, 4, -2, Vec3(1, 0, 0))};
  MotionPlanOptions o;
  o.axis_tolerance_mm = tol;
  MotionPlanStats st;
  const auto moves = planMoves(sceneWith({poses}), o, &st);
  // Each sub-move holds one axis for a turn of theta / N: a tool point at distance `reach`
  // strays at most reach * theta / (2 N) from the uniformly turning tool.
  const auto n = static_cast<std::size_t>(std::ceil(reachMm() * theta / (2 * tol)));
  ASSERT_GT(n, 1000u);
  ASSERT_LT(n, o.max_splits);
  ASSERT_EQ(moves.size(), n);
  EXPECT_EQ(st.split_moves, n - 1);
  EXPECT_EQ(st.planned_moves, n);
  EXPECT_EQ(st.source_moves, 1u);
  checkStatsBalance(st);
  EXPECT_LE(st.axis_deviation_mm, tol);
  EXPECT_NEAR(st.axis_deviation_mm, reachMm() * theta / (2.0 * static_cast<double>(n)), 1e-12);
  const Vec3 a = poses[0].position_mm, b = poses[1].position_mm;
  double last_angle = -1;
  double worst_deviation = 0;
  for (std::size_t j = 0; j < moves.size(); ++j) {
    const ToolMove& m = moves[j];
    const double s0 = static_cast<double>(j) / static_cast<double>(n);
    const double s1 = static_cast<double>(j + 1) / static_cast<double>(n);
    EXPECT_EQ(m.first_move, 1u);
    EXPECT_EQ(m.last_move, 1u);
    EXPECT_LT(glm::length(m.from_mm - (a + s0 * (b - a))), 1e-12) << j;
    EXPECT_LT(glm::length(m.to_mm - (a + s1 * (b - a))), 1e-12) << j;
    EXPECT_NEAR(glm::length(m.axis), 1.0, 1e-12) << j;
    // The axis of the sub-move's middle, in the plane of the turn, turning one way only.
    EXPECT_LT(glm::length(m.axis - turningAxis(theta, 0.5 * (s0 + s1))), 1e-9) << j;
    const double angle = std::atan2(m.axis.x, m.axis.z);
    EXPECT_GT(angle, last_angle) << j;
    last_angle = angle;
    // How far the top rim strays from where the uniformly turning tool has it, at the ends of
    // the sub-move (the worst places): reach * angle between the axes.
    for (double s : {s0, s1}) {
      const Vec3 u = turningAxis(theta, s);
      const double off = std::atan2(glm::length(glm::cross(u, m.axis)), glm::dot(u, m.axis));
      worst_deviation = std::max(worst_deviation, reachMm() * off);
    }
  }
  EXPECT_LE(worst_deviation, tol + 1e-9);
  EXPECT_GT(last_angle, 0.0);
  EXPECT_LT(last_angle, theta);
}

TEST(MotionPlanSplit, MaxSplitsClampsAndReportsTheLargerBound) {
  const double tol = 0.005;
  const double theta = 0.5 * std::numbers::pi;
  const std::vector<Pose> poses = {pose(0, 0, 0, Vec3(0, 0, 1)), pose(10, 0, 0, Vec3(1, 0, 0))};
  MotionPlanOptions o;
  o.axis_tolerance_mm = tol;
  o.max_splits = 100;
  MotionPlanStats st;
  const auto moves = planMoves(sceneWith({poses}), o, &st);
  ASSERT_EQ(moves.size(), 100u);
  EXPECT_EQ(st.split_moves, 99u);
  const double bound = reachMm() * theta / (2.0 * 100.0);
  EXPECT_GT(bound, tol);
  EXPECT_NEAR(st.axis_deviation_mm, bound, 1e-12);
  for (std::size_t j = 0; j < moves.size(); ++j) {
    EXPECT_LT(
        glm::length(moves[j].axis - turningAxis(theta, (static_cast<double>(j) + 0.5) / 100.0)),
        1e-9)
        << j;
  }
}

TEST(MotionPlanSplit, TurnInsideAPathMergesAroundIt) {
  const Vec3 z(0, 0, 1);
  // Three straight poses along +z axis, a 30-degree turn, then two straight poses.
  const Vec3 tilted =
      glm::normalize(Vec3(std::sin(std::numbers::pi / 6), 0, std::cos(std::numbers::pi / 6)));
  const std::vector<Pose> poses = {pose(0, 0, 0, z),      pose(1, 0, 0, z),
                                   pose(2, 0, 0, z),      pose(3, 0, 0, tilted),
                                   pose(4, 0, 0, tilted), pose(5, 0, 0, tilted)};
  MotionPlanOptions o;
  o.axis_tolerance_mm = 0.05;
  MotionPlanStats st;
  const auto moves = planMoves(sceneWith({poses}), o, &st);
  const auto n = static_cast<std::size_t>(
      std::ceil(reachMm() * (std::numbers::pi / 6) / (2 * o.axis_tolerance_mm)));
  ASSERT_EQ(moves.size(), 1 + n + 1);
  EXPECT_EQ(moves.front().from_mm, Vec3(0, 0, 0));
  EXPECT_EQ(moves.front().to_mm, Vec3(2, 0, 0));
  EXPECT_EQ(moves.front().axis, z);
  EXPECT_EQ(moves.front().first_move, 1u);
  EXPECT_EQ(moves.front().last_move, 2u);
  for (std::size_t j = 1; j <= n; ++j) {
    EXPECT_EQ(moves[j].first_move, 3u);
    EXPECT_EQ(moves[j].last_move, 3u);
  }
  EXPECT_LT(glm::length(moves[n].to_mm - Vec3(3, 0, 0)), 1e-12);
  EXPECT_EQ(moves.back().from_mm, Vec3(3, 0, 0));
  EXPECT_EQ(moves.back().to_mm, Vec3(5, 0, 0));
  EXPECT_LT(glm::length(moves.back().axis - tilted), 1e-15);
  EXPECT_EQ(moves.back().first_move, 4u);
  EXPECT_EQ(moves.back().last_move, 5u);
  EXPECT_EQ(st.split_moves, n - 1);
  checkStatsBalance(st);
}

// ---------------------------------------------------------------------------------------------
// Scenes

TEST(MotionPlanScene, SinglePoseToolpathIsOneZeroLengthMove) {
  MotionPlanStats st;
  const auto moves = planMoves(sceneWith({{pose(4, 5, 6)}}), withMerge(0.005), &st);
  ASSERT_EQ(moves.size(), 1u);
  EXPECT_EQ(moves[0].from_mm, Vec3(4, 5, 6));
  EXPECT_EQ(moves[0].to_mm, Vec3(4, 5, 6));
  EXPECT_EQ(moves[0].first_move, 0u);
  EXPECT_EQ(moves[0].last_move, 0u);
  EXPECT_EQ(st.source_moves, 0u);
  EXPECT_EQ(st.planned_moves, 1u);
}

TEST(MotionPlanScene, UnknownToolIsSkippedAndEmptyPathsIgnored) {
  Scene s = sceneWith({{pose(0, 0, 0), pose(1, 0, 0)}, {pose(0, 0, 0), pose(2, 0, 0)}, {}});
  s.processes[0].toolpath.tool_id = 99;           // no such tool
  s.processes[1].toolpath.tool_id = kToolId + 1;  // the second tool
  MotionPlanStats st;
  const auto moves = planMoves(s, withMerge(0.005), &st);
  ASSERT_EQ(moves.size(), 1u);
  EXPECT_EQ(moves[0].process, 1u);
  EXPECT_EQ(moves[0].tool_index, 1u);
  EXPECT_EQ(moves[0].to_mm, Vec3(2, 0, 0));
  EXPECT_EQ(st.source_moves, 1u);
  EXPECT_EQ(st.planned_moves, 1u);
  EXPECT_TRUE(planMoves(sceneWith({{pose(0, 0, 0), pose(1, 0, 0)}}, 42), withMerge(0.005)).empty());
}

TEST(MotionPlanScene, ProcessesArePlannedInOrderAndNeverMergedAcross) {
  // Two processes on one line: each gets its own move.
  const auto moves = planMoves(sceneWith({{pose(0, 0, 0), pose(1, 0, 0), pose(2, 0, 0)},
                                          {pose(2, 0, 0), pose(3, 0, 0), pose(4, 0, 0)}}),
                               withMerge(0.005));
  ASSERT_EQ(moves.size(), 2u);
  EXPECT_EQ(moves[0].process, 0u);
  EXPECT_EQ(moves[1].process, 1u);
  EXPECT_EQ(moves[1].from_mm, Vec3(2, 0, 0));
  EXPECT_EQ(moves[1].first_move, 1u);
  EXPECT_EQ(moves[1].last_move, 2u);
}

}  // namespace
}  // namespace dextwin::sim
