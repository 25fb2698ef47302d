// SweepHit: where a dexel ray runs inside a swept volume — the span and the volume's outward unit
// normals at its ends (what every ray/sweep method returns) — and what the closed forms pass
// along a row.
#pragma once

#include "dextwin/sim/core/math.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace dextwin::sim {

struct SweepHit {
  double t0 = 0, t1 = 0;
  Vec3 n0{0}, n1{0};

  friend bool operator==(const SweepHit&, const SweepHit&) = default;
};

// Whether the ends of two parallel rays, `dx` apart (from the first end to the second), lie on one
// plane with their outward normals na and nb equal, to rounding. Both then lie on the plane
// that supports the convex sweep there, so the segment between them lies in the sweep's surface
// and every parallel ray between them ends on that plane (interpolated, not searched).
inline bool onOnePlane(const Vec3& na, const Vec3& nb, const Vec3& dx) {
  constexpr double kSame = 1e-12;
  const Vec3 dn = glm::abs(na - nb);
  if (!(glm::dot(na, na) > 0.5) || std::max({dn.x, dn.y, dn.z}) > kSame) return false;
  const Vec3 adx = glm::abs(dx);
  return std::abs(glm::dot(na, dx)) <= kSame * (adx.x + adx.y + adx.z);
}

// One end of a span as a closed form gives it, in the part's tool frame.
struct SweepEnd {
  double t = 0;
  Vec3 n{0.0};        // the sweep's outward unit normal; not set on an edge
  bool edge = false;  // on an edge or corner of the sweep, where the caller picks the normal
};

// Where a closed form found the previous ray's ends (which piece of the sweep's surface, and t),
// tried first on the next ray of a row. Spans do not depend on it.
struct SpanHint {
  std::int8_t piece[2] = {0, 0};
  double t[2] = {0.0, 0.0};
  double step[2] = {0.0, 0.0};       // how t moved from the ray before (0: not on one piece)
  double next_step[2] = {0.0, 0.0};  // how it may move to the next ray (closed forms' guess)
  bool has_t = false;
};

// The part of a ray where a span's ends need normals: where material may lie.
struct Need {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
};

// The roots lo <= hi of A u^2 + 2 B u + C = 0 (A > 0), in the stable form (one from the sum,
// the other from the product); false where there are none.
inline bool orderedRoots(double A, double B, double C, double& lo, double& hi) {
  const double disc = B * B - A * C;
  if (disc < 0.0) return false;
  const double q = -(B + std::copysign(std::sqrt(disc), B));
  lo = q / A;
  hi = q != 0.0 ? C / q : lo;
  if (hi < lo) std::swap(lo, hi);
  return true;
}

// Runs `tryPiece(i)` for the pieces i in [0, count) of a closed form, those in `hint` first,
// until `done()`; then records in `hint` the pieces `found` gives for each end (-1: none).
template <typename TryPiece, typename Done>
void tryPieces(int count, SpanHint* hint, const TryPiece& tryPiece, const Done& done,
               const int (&found)[2]) {
  unsigned tried = 0;
  const auto once = [&](int piece) {
    if (piece < 0 || piece >= count || (tried >> piece & 1u) != 0) return;
    tried |= 1u << piece;
    tryPiece(piece);
  };
  if (hint != nullptr) {
    once(hint->piece[0]);
    if (!done()) once(hint->piece[1]);
  }
  for (int piece = 0; piece < count && !done(); ++piece) once(piece);
  if (hint != nullptr) {
    for (int end = 0; end < 2; ++end) {
      if (found[end] >= 0) hint->piece[end] = static_cast<std::int8_t>(found[end]);
    }
  }
}

}  // namespace dextwin::sim
