// What the sweep tests share: moves of tool parts, every part seen along every grid axis, and the
// check that a span found with its neighbours' (a row, a block of rows) is the ray's own.
#pragma once

#include "dextwin/sim/kernel/tool.h"
#include "part_sweep.h"

#include <gtest/gtest.h>

#include <vector>

namespace dextwin::sim::testing {

// A tool axis (normalised where used) and a move, from kSweepFrom.
struct SweepCase {
  const char* name;
  Vec3 axis;
  Vec3 move;
};

inline const Vec3 kSweepFrom(1.25, -2.5, 3.75);

// f(tool, case, sweep, k) for the sweep of each part of each tool along each case, rays along
// each grid axis k.
template <typename F>
void forEachPartSweep(const std::vector<Tool>& tools, const std::vector<SweepCase>& cases,
                      const F& f) {
  for (const Tool& tool : tools) {
    for (const SweepCase& c : cases) {
      const Mat3 rot = rotationFromZ(glm::normalize(c.axis));
      for (const ConvexPart& part : tool.parts) {
        for (int k = 0; k < 3; ++k) {
          f(tool, c, PartSweep(part, rot, kSweepFrom, kSweepFrom + c.move, k), k);
        }
      }
    }
  }
}

// A span found with its neighbours' (`got`) against the ray's own (`own`, intersect()): the
// ends to 1e-10 mm (the warm-started general method's tolerance, not the last bit), the normals
// to 1e-7 where the end lies on the ray, (0, length), and zero elsewhere (no material there).
inline void expectOwnSpan(const SweepHit& got, const SweepHit& own, double length) {
  EXPECT_NEAR(got.t0, own.t0, 1e-10);
  EXPECT_NEAR(got.t1, own.t1, 1e-10);
  const auto inside = [&](double t) { return t > 0.0 && t < length; };
  EXPECT_LT(glm::length(got.n0 - (inside(got.t0) ? own.n0 : Vec3(0.0))), 1e-7);
  EXPECT_LT(glm::length(got.n1 - (inside(got.t1) ? own.n1 : Vec3(0.0))), 1e-7);
}

}  // namespace dextwin::sim::testing
