// ChordFit answers exactly what the merge rule's exact test answers (a reference copy of it here,
// visiting every point), on paths that are straight, noisy, curved, turning back and standing
// still; and on a straight run it decides without visiting the points.
#include "dextwin/sim/process/chord_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace dextwin::sim {
namespace {

// The merge rule, point by point (motion_plan.h).
bool referenceFits(const std::vector<Vec3>& points, const Vec3& p, double tol) {
  const Vec3 s = points.front();
  const Vec3 d = p - s;
  const double len = glm::length(d);
  if (!(len > 0.0)) {
    for (const Vec3& q : points)
      if (glm::length(q - s) > tol) return false;
    return true;
  }
  const Vec3 u = d / len;
  double last = -tol;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Vec3 r = points[i] - s;
    const double along = glm::dot(r, u);
    if (along < last - tol || along > len + tol) return false;
    if (glm::length(r - std::clamp(along, 0.0, len) * u) > tol) return false;
    last = std::max(last, along);
  }
  return true;
}

// Feeds `path` through a fit as the planner does (a point that does not fit starts a new chord
// at the previous one) and checks every answer against the reference; returns the exact tests.
std::size_t checkPath(const std::vector<Vec3>& path, double tol, std::size_t max_chain = 1024) {
  ChordFit fit(tol);
  fit.start(path[0]);
  fit.add(path[1]);
  std::size_t answers = 0;
  for (std::size_t i = 2; i < path.size(); ++i) {
    const bool expected = referenceFits(fit.points(), path[i], tol);
    const bool got = fit.points().size() < max_chain && fit.fits(path[i]);
    if (fit.points().size() < max_chain) {
      EXPECT_EQ(got, expected) << "point " << i << " of a chord of " << fit.points().size();
      ++answers;
    }
    if (got) {
      fit.add(path[i]);
    } else {
      const Vec3 end = fit.points().back();
      fit.start(end);
      fit.add(path[i]);
    }
  }
  EXPECT_GT(answers, 0u);
  return fit.exactTests();
}

TEST(ChordFit, StraightRunsAreDecidedWithoutVisitingThePoints) {
  std::vector<Vec3> path;
  for (int i = 0; i < 5000; ++i) path.push_back(Vec3(20.0 + 0.025 * i, 20.0 + 0.0125 * i, 40.0));
  const std::size_t exact = checkPath(path, 0.005);
  EXPECT_LT(exact, 20u) << "a straight run should not need the exact test";
}

TEST(ChordFit, AgreesWithTheExactTestOnNoisyCurvedAndBackwardPaths) {
  std::mt19937_64 random(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (const double tol : {0.0, 1e-4, 0.005, 0.05}) {
    for (int kind = 0; kind < 6; ++kind) {
      std::vector<Vec3> path;
      for (int i = 0; i < 3000; ++i) {
        const double t = 0.01 * i;
        Vec3 p(t, 0.0, 0.0);
        switch (kind) {
          case 0:  // straight with noise about the tolerance
            p += tol * Vec3(noise(random), noise(random), noise(random));
            break;
          case 1:  // an arc of radius 10 mm
            p = Vec3(10.0 * std::cos(0.01 * t), 10.0 * std::sin(0.01 * t), 0.0);
            break;
          case 2:  // a zig-zag of 1 mm legs
            p = Vec3(t, std::fmod(t, 2.0) < 1.0 ? std::fmod(t, 1.0) : 1.0 - std::fmod(t, 1.0), 0);
            break;
          case 3:  // forward and back along x
            p = Vec3(std::fmod(t, 4.0) < 2.0 ? std::fmod(t, 2.0) : 2.0 - std::fmod(t, 2.0), 0, 0);
            break;
          case 4:  // standing still now and then
            p = Vec3(std::floor(t) + std::min(1.0, 4.0 * std::fmod(t, 1.0)), 0.5 * t, 0.0);
            break;
          default:  // a helix, slowly turning
            p = Vec3(5.0 * std::cos(0.2 * t), 5.0 * std::sin(0.2 * t), 0.3 * t);
            break;
        }
        path.push_back(p);
      }
      SCOPED_TRACE("tolerance " + std::to_string(tol) + ", path kind " + std::to_string(kind));
      checkPath(path, tol);
      checkPath(path, tol, 64);
    }
  }
}

}  // namespace
}  // namespace dextwin::sim
