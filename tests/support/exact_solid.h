// Exact answers of the standard scenes (DESIGN.md) for tests and benchmarks: the machined solid
// of a box stock cut by one flat or ball end mill along the scene's poses, as a signed distance,
// and the removed volumes and scallop height.
#pragma once

#include "dextwin/sim/process/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <variant>
#include <vector>

namespace dextwin::sim {

inline constexpr double kPocketRemovedMm3 = 48655.232595869005;  // DESIGN.md, pocket
inline const double kScallopHeightMm =
    5 - std::sqrt(25.0 - 1.0);  // R - sqrt(R^2 - (s/2)^2), 0.10102

// 100 x the scallops cross-section under z = 50 above the envelope of the R5 circles 2 mm apart.
inline double scallopsRemovedMm3() {
  const auto F = [](double u) { return u / 2 * std::sqrt(25 - u * u) + 12.5 * std::asin(u / 5); };
  return 100 * (40 * F(1) + 2 * F(5));
}

// Distance from p to the segment [a, b].
inline double segmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

// The exact machined solid of a scene: its stock box less the sweeps of its one tool (a flat end
// mill moving horizontally, or a ball end mill), as a signed distance (negative inside).
class ExactSolid {
 public:
  enum class Kind { Flat, Ball };

  // radius_mm, length_mm: the tool's (the scene files' values); moves: the scene's poses.
  ExactSolid(const Scene& scene, Kind kind, double radius_mm, double length_mm)
      : kind_(kind), radius_(radius_mm), length_(length_mm) {
    const BoxShape& box = std::get<BoxShape>(scene.stock.shape());
    lo_ = box.min_mm;
    hi_ = box.max_mm;
    const auto& poses = scene.processes.at(0).toolpath.poses;
    for (std::size_t i = 1; i < poses.size(); ++i) {
      Vec3 a = poses[i - 1].position_mm, b = poses[i].position_mm;
      if (kind_ == Kind::Ball) {  // the poses are the tip; the ball's centre is R above it
        a.z += radius_;
        b.z += radius_;
      }
      moves_.emplace_back(a, b);
    }
  }

  const Vec3& lo() const { return lo_; }
  const Vec3& hi() const { return hi_; }

  double boxSdf(const Vec3& p) const {
    const Vec3 q = glm::abs(p - 0.5 * (lo_ + hi_)) - 0.5 * (hi_ - lo_);
    return glm::length(glm::max(q, Vec3(0.0))) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
  }

  // The union of the sweeps (negative inside the removed material).
  double cutSdf(const Vec3& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& [a, b] : moves_) {
      if (kind_ == Kind::Ball) {
        d = std::min(d, segmentDistance(p, a, b) - radius_);
      } else {
        // A flat end mill swept along a horizontal segment at its tip height a.z: the 2D capsule
        // (distance to the segment in xy minus R) extruded over z in [a.z, a.z + length].
        const double d2 =
            segmentDistance(Vec3(p.x, p.y, 0), Vec3(a.x, a.y, 0), Vec3(b.x, b.y, 0)) - radius_;
        const double dz = std::abs(p.z - (a.z + 0.5 * length_)) - 0.5 * length_;
        const Vec2 w(d2, dz);
        d = std::min(d, std::min(std::max(w.x, w.y), 0.0) + glm::length(glm::max(w, Vec2(0.0))));
      }
    }
    return d;
  }

  // Flat end mill only: the pocket's outline in xy, the 2D capsules' union (negative inside).
  double wallSdf(const Vec3& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& [a, b] : moves_) {
      d = std::min(
          d, segmentDistance(Vec3(p.x, p.y, 0), Vec3(a.x, a.y, 0), Vec3(b.x, b.y, 0)) - radius_);
    }
    return d;
  }

  double sdf(const Vec3& p) const { return std::max(boxSdf(p), -cutSdf(p)); }

 private:
  Kind kind_;
  double radius_, length_;
  Vec3 lo_, hi_;
  std::vector<std::pair<Vec3, Vec3>> moves_;
};

}  // namespace dextwin::sim
