// lod_select: which level of detail each visible chunk draws — the coarsest whose geometric error,
// projected to the screen, stays within a pixel budget — and, where the frame's triangles would
// exceed its budget, the coarsenings that cost the least screen error per triangle saved.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace dextwin::render {

struct LodLevel {
  double error_mm = 0;  // the level's checked geometric error bound (0 for full resolution)
  std::size_t triangles = 0;
};

// One visible chunk: its levels from full resolution (levels[0]) by increasing error, and how
// many pixels one mm spans where it sits (Camera::pixelsPerMm at its nearest point).
struct LodCandidate {
  std::span<const LodLevel> levels;
  double pixels_per_mm = 0;
};

struct LodChoice {
  std::vector<int> level;  // per candidate, index into its levels
  std::size_t triangles = 0;
  double max_error_px = 0;      // the largest projected error among the choices
  bool over_budget = false;     // even the coarsest levels exceed the triangle budget
  bool budget_limited = false;  // the budget, not the pixel error, decided some choice
};

// Each chunk takes its coarsest level whose error * pixels_per_mm <= max_error_px. If the sum
// exceeds triangle_budget, chunks are coarsened one level at a time, smallest added screen error
// per saved triangle first, until it fits (or nothing is left to coarsen: over_budget).
LodChoice chooseLods(std::span<const LodCandidate> candidates, double max_error_px,
                     std::size_t triangle_budget);

}  // namespace dextwin::render
