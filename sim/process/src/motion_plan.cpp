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

// Greedy merging of a run of poses with one axis into chords that stay within tol.
class Chain {
 public:
  Chain(std::vector<ToolMove>& out, const ToolMove& proto, double tol)
      : out_(out), proto_(proto), tol_(tol) {}

  void start(const Vec3& p, std::uint32_t pose) {
    points_.assign(1, p);
    first_pose_ = last_pose_ = pose;
  }
  bool empty() const { return points_.empty(); }
  void setAxis(const Vec3& axis) { proto_.axis = axis; }

  void add(const Vec3& p, std::uint32_t pose, MotionPlanStats& stats) {
    if (points_.size() == 1) {  // the start point alone: the first move always extends it
      points_.push_back(p);
      last_pose_ = pose;
      return;
    }
    if (tol_ >= 0.0 && points_.size() < kMaxChain && fits(p)) {
      ++stats.merged_moves;
      points_.push_back(p);
      last_pose_ = pose;
      return;
    }
    const Vec3 end = points_.back();
    const std::uint32_t end_pose = last_pose_;
    flush();
    start(end, end_pose);
    points_.push_back(p);
    last_pose_ = pose;
  }

  // Emits the chain as one move; a chain holding only its start point emits nothing.
  void flush() {
    if (points_.size() < 2) {
      points_.clear();
      return;
    }
    ToolMove m = proto_;
    m.from_mm = points_.front();
    m.to_mm = points_.back();
    m.first_move = first_pose_ + 1;
    m.last_move = last_pose_;
    out_.push_back(m);
    points_.clear();
  }

 private:
  // Can the chord from the first point to p replace the path through all points so far?
  bool fits(const Vec3& p) const {
    const Vec3 s = points_.front();
    const Vec3 d = p - s;
    const double len = glm::length(d);
    if (!(len > 0.0)) {
      for (const Vec3& q : points_) {
        if (glm::length(q - s) > tol_) return false;
      }
      return true;
    }
    const Vec3 u = d / len;
    double last = -tol_;
    for (std::size_t i = 1; i < points_.size(); ++i) {
      const Vec3 r = points_[i] - s;
      const double along = glm::dot(r, u);
      if (along < last - tol_ || along > len + tol_) return false;  // turns back or overshoots
      const double c = std::clamp(along, 0.0, len);
      if (glm::length(r - c * u) > tol_) return false;
      last = std::max(last, along);
    }
    return true;
  }

  std::vector<ToolMove>& out_;
  ToolMove proto_;
  double tol_;
  std::vector<Vec3> points_;
  std::uint32_t first_pose_ = 0, last_pose_ = 0;
};

}  // namespace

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
    const double reach = scene.tools[*tool_index].reachMm();
    ToolMove proto;
    proto.tool_index = static_cast<std::uint32_t>(*tool_index);
    proto.process = static_cast<std::uint32_t>(pi);
    stats.source_moves += path.poses.size() - 1;

    proto.axis = path.poses[0].axis;
    Chain chain(out, proto, options.merge_tolerance_mm);
    chain.start(path.poses[0].position_mm, 0);
    for (std::size_t i = 1; i < path.poses.size(); ++i) {
      const Pose& a = path.poses[i - 1];
      const Pose& b = path.poses[i];
      const auto pose = static_cast<std::uint32_t>(i);
      const double theta = std::acos(std::clamp(glm::dot(a.axis, b.axis), -1.0, 1.0));
      if (theta < 1e-12) {
        if (chain.empty()) {
          chain.setAxis(a.axis);
          chain.start(a.position_mm, pose - 1);
        }
        chain.add(b.position_mm, pose, stats);
        continue;
      }
      chain.flush();
      proto.axis = b.axis;
      // Each sub-move holds the axis of its middle; a tool point at distance reach then strays
      // at most reach * (turn per sub-move) / 2 from where the uniformly turning tool has it.
      const double want = std::ceil(reach * theta / (2.0 * options.axis_tolerance_mm));
      const auto n = static_cast<std::uint32_t>(
          std::clamp(std::isfinite(want) ? want : static_cast<double>(options.max_splits), 1.0,
                     static_cast<double>(options.max_splits)));
      stats.split_moves += n - 1;
      stats.axis_deviation_mm = std::max(stats.axis_deviation_mm, reach * theta / (2.0 * n));
      for (std::uint32_t s = 0; s < n; ++s) {
        ToolMove m = proto;
        const double s0 = static_cast<double>(s) / n, s1 = static_cast<double>(s + 1) / n;
        m.from_mm = glm::mix(a.position_mm, b.position_mm, s0);
        m.to_mm = glm::mix(a.position_mm, b.position_mm, s1);
        m.axis = slerp(a.axis, b.axis, 0.5 * (s0 + s1));
        m.first_move = m.last_move = pose;
        out.push_back(m);
      }
    }
    chain.flush();
    if (path.poses.size() == 1) {  // the tool only stands there: cut it in place
      ToolMove m = proto;
      m.from_mm = m.to_mm = path.poses[0].position_mm;
      m.axis = path.poses[0].axis;
      out.push_back(m);
    }
  }
  stats.planned_moves = out.size();
  if (stats_out != nullptr) *stats_out = stats;
  return out;
}

}  // namespace dextwin::sim
