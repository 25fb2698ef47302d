#include "dextwin/sim/process/motion_plan.h"

#include <cmath>

namespace dextwin::sim {
namespace {

constexpr std::size_t kMaxChain = 1024;  // poses checked per merged move (bounds the cost)

Vec3 slerp(const Vec3& a, const Vec3& b, double s) {
  const double c = std::clamp(glm::dot(a, b), -1.0, 1.0);
  const double theta = std::acos(c);
  if (theta < 1e-12) return a;
  const double sn = std::sin(theta);
  if (sn < 1e-12) {  // opposite axes: turn about any perpendicular
    const Vec3 p = glm::normalize(std::abs(a.x) < 0.9 ? glm::cross(a, Vec3(1, 0, 0))
                                                      : glm::cross(a, Vec3(0, 1, 0)));
    return std::cos(theta * s) * a + std::sin(theta * s) * p;
  }
  return glm::normalize((std::sin((1 - s) * theta) * a + std::sin(s * theta) * b) / sn);
}

}  // namespace

PathPlanner::PathPlanner(std::uint32_t tool_index, std::uint32_t process, double tool_reach_mm,
                         const MotionPlanOptions& options)
    : options_(options), reach_mm_(tool_reach_mm), chord_(options.merge_tolerance_mm) {
  proto_.tool_index = tool_index;
  proto_.process = process;
  stats_.merge_tolerance_mm = options.merge_tolerance_mm;
}

void PathPlanner::add(const Pose& pose, std::vector<ToolMove>& out) {
  const std::size_t emitted = out.size();
  if (poses_ == 0) {
    proto_.axis = pose.axis;
    startChord(pose.position_mm, 0);
    last_ = pose;
    poses_ = 1;
    return;
  }
  const Pose a = last_;
  const Pose& b = pose;
  const std::uint32_t index = poses_++;
  ++stats_.source_moves;
  last_ = pose;
  const double theta = std::acos(std::clamp(glm::dot(a.axis, b.axis), -1.0, 1.0));
  if (theta < 1e-12) {
    if (chord_.points().empty()) {
      proto_.axis = a.axis;
      startChord(a.position_mm, index - 1);
    }
    addToChord(b.position_mm, index, out);
    stats_.planned_moves += out.size() - emitted;
    return;
  }
  flushChord(out);
  // Each sub-move holds the axis of its middle; a tool point at distance reach then strays at
  // most reach * (turn per sub-move) / 2 from where the uniformly turning tool has it.
  const double want = std::ceil(reach_mm_ * theta / (2.0 * options_.axis_tolerance_mm));
  const auto n = static_cast<std::uint32_t>(
      std::clamp(std::isfinite(want) ? want : static_cast<double>(options_.max_splits), 1.0,
                 static_cast<double>(options_.max_splits)));
  stats_.split_moves += n - 1;
  stats_.axis_deviation_mm = std::max(stats_.axis_deviation_mm, reach_mm_ * theta / (2.0 * n));
  for (std::uint32_t s = 0; s < n; ++s) {
    ToolMove m = proto_;
    const double s0 = static_cast<double>(s) / n, s1 = static_cast<double>(s + 1) / n;
    m.from_mm = glm::mix(a.position_mm, b.position_mm, s0);
    m.to_mm = glm::mix(a.position_mm, b.position_mm, s1);
    m.axis = slerp(a.axis, b.axis, 0.5 * (s0 + s1));
    m.first_move = m.last_move = index;
    out.push_back(m);
  }
  stats_.planned_moves += out.size() - emitted;
}

void PathPlanner::finish(std::vector<ToolMove>& out) {
  const std::size_t emitted = out.size();
  flushChord(out);
  if (poses_ == 1) {  // the tool only stands there: cut it in place
    ToolMove m = proto_;
    m.from_mm = m.to_mm = last_.position_mm;
    m.axis = last_.axis;
    out.push_back(m);
  }
  stats_.planned_moves += out.size() - emitted;
}

std::optional<ToolMove> PathPlanner::pending() const {
  if (chord_.points().size() >= 2) return chordMove();
  if (poses_ == 1) {
    ToolMove m = proto_;
    m.from_mm = m.to_mm = last_.position_mm;
    m.axis = last_.axis;
    return m;
  }
  return std::nullopt;
}

void PathPlanner::startChord(const Vec3& p, std::uint32_t pose) {
  chord_.start(p);
  first_pose_ = last_pose_ = pose;
}

void PathPlanner::addToChord(const Vec3& p, std::uint32_t pose, std::vector<ToolMove>& out) {
  if (chord_.points().size() == 1) {  // the start point alone: the first move always extends it
    chord_.add(p);
    last_pose_ = pose;
    return;
  }
  if (options_.merge_tolerance_mm >= 0.0 && chord_.points().size() < kMaxChain && chord_.fits(p)) {
    ++stats_.merged_moves;
    chord_.add(p);
    last_pose_ = pose;
    return;
  }
  const Vec3 end = chord_.points().back();
  const std::uint32_t end_pose = last_pose_;
  flushChord(out);
  startChord(end, end_pose);
  chord_.add(p);
  last_pose_ = pose;
}

ToolMove PathPlanner::chordMove() const {
  ToolMove m = proto_;
  m.from_mm = chord_.points().front();
  m.to_mm = chord_.points().back();
  m.first_move = first_pose_ + 1;
  m.last_move = last_pose_;
  return m;
}

// Emits the chord as one move; a chord holding only its start point emits nothing.
void PathPlanner::flushChord(std::vector<ToolMove>& out) {
  if (chord_.points().size() >= 2) out.push_back(chordMove());
  chord_.clear();
}

std::vector<ToolMove> planMoves(const Scene& scene, const MotionPlanOptions& options,
                                MotionPlanStats* stats_out) {
  MotionPlanStats stats;
  stats.merge_tolerance_mm = options.merge_tolerance_mm;
  std::vector<ToolMove> out;
  for (std::size_t pi = 0; pi < scene.processes.size(); ++pi) {
    const Toolpath& path = scene.processes[pi].toolpath;
    if (path.poses.empty()) continue;
    const auto tool_index = scene.toolIndex(path.tool_id);
    if (!tool_index) continue;  // scene_load rejects this; a hand-made scene just skips it
    PathPlanner planner(static_cast<std::uint32_t>(*tool_index), static_cast<std::uint32_t>(pi),
                        scene.tools[*tool_index].reachMm(), options);
    for (const Pose& pose : path.poses) planner.add(pose, out);
    planner.finish(out);
    const MotionPlanStats& s = planner.stats();
    stats.source_moves += s.source_moves;
    stats.merged_moves += s.merged_moves;
    stats.split_moves += s.split_moves;
    stats.axis_deviation_mm = std::max(stats.axis_deviation_mm, s.axis_deviation_mm);
  }
  stats.planned_moves = out.size();
  if (stats_out != nullptr) *stats_out = stats;
  return out;
}

}  // namespace dextwin::sim
