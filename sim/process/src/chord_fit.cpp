#include "dextwin/sim/process/chord_fit.h"

#include <algorithm>
#include <cmath>

namespace dextwin::sim {

void ChordFit::start(const Vec3& first) {
  points_.assign(1, first);
  bounds_ = Bounds{};
  pending_ = Bounds{};
}

ChordFit::Bounds ChordFit::withEnd(const Bounds& b, const Vec3& p) const {
  // The end itself: at distance len along the chord, on its line.
  Bounds out = b;
  const double len = glm::length(p - points_.front());
  out.valid = len > 0.0;
  if (!out.valid) return out;
  out.dir = (p - points_.front()) / len;
  out.len = len;
  out.step = std::min(b.step, len - std::max(-tol_, b.ahead));
  out.ahead = std::max(b.ahead, len);
  out.reach = std::max(b.reach, len);
  return out;
}

bool ChordFit::exactFits(const Vec3& p, Bounds& found) const {
  const Vec3 s = points_.front();
  const Vec3 d = p - s;
  const double len = glm::length(d);
  found = Bounds{};
  if (!(len > 0.0)) {
    for (const Vec3& q : points_) {
      if (glm::length(q - s) > tol_) return false;
    }
    return true;  // (no direction: found stays invalid)
  }
  const Vec3 u = d / len;
  double last = -tol_;
  found.valid = true;
  found.dir = u;
  found.len = len;
  found.step = INFINITY;
  found.ahead = -INFINITY;
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const Vec3 r = points_[i] - s;
    const double along = glm::dot(r, u);
    if (along < last - tol_ || along > len + tol_) return false;  // turns back or overshoots
    const double c = std::clamp(along, 0.0, len);
    if (glm::length(r - c * u) > tol_) return false;
    found.step = std::min(found.step, along - last);
    found.ahead = std::max(found.ahead, along);
    found.behind = std::max(found.behind, -along);
    found.perp = std::max(found.perp, glm::length(r - along * u));
    found.reach = std::max(found.reach, glm::length(r));
    last = std::max(last, along);
  }
  return true;
}

bool ChordFit::fits(const Vec3& p) {
  const Vec3 d = p - points_.front();
  const double len = glm::length(d);
  if (bounded_ && bounds_.valid && len > 0.0) {
    // The last chord's bounds, turned to this one's direction.
    const Vec3 u = d / len;
    const double turn = bounds_.reach * glm::length(u - bounds_.dir);
    Bounds b = bounds_;
    b.dir = u;
    b.len = len;
    b.perp += 2 * turn;
    b.behind += turn;
    b.ahead += turn;
    b.step -= 2 * turn;
    const double safe = tol_ - 1e-9 * tol_ - 1e-12;  // (tolerance 0: always the exact test)
    const double overhang = std::max(b.behind, b.ahead - len);
    if (b.step >= -safe && b.ahead <= len + safe &&
        std::sqrt(b.perp * b.perp + std::max(0.0, overhang) * std::max(0.0, overhang)) <= safe) {
      pending_ = withEnd(b, p);
      return true;
    }
  }
  ++exact_tests_;
  Bounds found;
  if (!exactFits(p, found)) return false;
  pending_ = found.valid ? withEnd(found, p) : Bounds{};
  return true;
}

void ChordFit::add(const Vec3& p) {
  if (points_.size() == 1) {  // the second point: the bounds of a chord holding only its end
    Bounds b;
    b.step = INFINITY;
    b.ahead = -tol_;
    points_.push_back(p);
    bounds_ = withEnd(b, p);
    return;
  }
  points_.push_back(p);
  bounds_ = pending_;
}

}  // namespace dextwin::sim
