#include "dextwin/render/lod_select.h"

#include <algorithm>
#include <queue>

namespace dextwin::render {

LodChoice chooseLods(std::span<const LodCandidate> candidates, double max_error_px,
                     std::size_t triangle_budget) {
  LodChoice choice;
  choice.level.assign(candidates.size(), 0);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const LodCandidate& c = candidates[i];
    int best = 0;
    for (int l = 1; l < static_cast<int>(c.levels.size()); ++l) {
      if (c.levels[l].error_mm * c.pixels_per_mm <= max_error_px &&
          c.levels[l].triangles <= c.levels[best].triangles)
        best = l;
    }
    choice.level[i] = best;
    choice.triangles += c.levels.empty() ? 0 : c.levels[best].triangles;
  }
  // The next coarser level of a candidate that saves triangles, or -1.
  const auto coarser = [&](std::size_t i) {
    const LodCandidate& c = candidates[i];
    const int at = choice.level[i];
    for (int l = at + 1; l < static_cast<int>(c.levels.size()); ++l)
      if (c.levels[l].triangles < c.levels[at].triangles) return l;
    return -1;
  };
  struct Step {
    double cost;  // screen error px per triangle saved
    std::size_t candidate;
    int to;
    bool operator<(const Step& o) const { return cost > o.cost; }  // min-heap
  };
  std::priority_queue<Step> steps;
  const auto push = [&](std::size_t i) {
    const int to = coarser(i);
    if (to < 0) return;
    const LodCandidate& c = candidates[i];
    const double saved =
        static_cast<double>(c.levels[choice.level[i]].triangles - c.levels[to].triangles);
    steps.push({c.levels[to].error_mm * c.pixels_per_mm / saved, i, to});
  };
  if (choice.triangles > triangle_budget) {
    for (std::size_t i = 0; i < candidates.size(); ++i) push(i);
    while (choice.triangles > triangle_budget && !steps.empty()) {
      const Step s = steps.top();
      steps.pop();
      if (coarser(s.candidate) != s.to) continue;  // stale
      const LodCandidate& c = candidates[s.candidate];
      choice.triangles -= c.levels[choice.level[s.candidate]].triangles - c.levels[s.to].triangles;
      choice.level[s.candidate] = s.to;
      choice.budget_limited = true;
      push(s.candidate);
    }
    choice.over_budget = choice.triangles > triangle_budget;
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const LodCandidate& c = candidates[i];
    if (c.levels.empty()) continue;
    choice.max_error_px =
        std::max(choice.max_error_px, c.levels[choice.level[i]].error_mm * c.pixels_per_mm);
  }
  return choice;
}

}  // namespace dextwin::render
