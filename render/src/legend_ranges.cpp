#include "dextwin/render/legend_ranges.h"

#include <algorithm>
#include <cmath>

namespace dextwin::render {

float highRoughnessUm(const std::vector<float>& ra_um) {
  std::vector<float> sorted;
  sorted.reserve(ra_um.size());
  for (float v : ra_um) {
    if (std::isfinite(v)) sorted.push_back(v);
  }
  if (sorted.empty()) return 0.0f;
  const auto high =
      sorted.begin() + static_cast<std::ptrdiff_t>(0.98 * static_cast<double>(sorted.size() - 1));
  std::nth_element(sorted.begin(), high, sorted.end());
  return *high;
}

LegendRanges legendRanges(std::span<const sim::PatchSource> patches) {
  LegendRanges out;
  float lo = 0.0f, hi = 0.0f, ra_max = 0.0f;
  bool any = false;
  for (const sim::PatchSource& p : patches) {
    if (p.patch) {
      for (float h : p.patch->offsets_um) {
        lo = any ? std::min(lo, h) : h;
        hi = any ? std::max(hi, h) : h;
        any = true;
      }
    }
    if (p.ra_map) ra_max = std::max(ra_max, highRoughnessUm(p.ra_map->ra_um));
    ra_max = std::max(ra_max, p.ra_um);
  }
  if (any) {
    const float pad = 0.02f * std::max(hi - lo, 1e-3f);
    out.height_um = {lo - pad, hi + pad};
  }
  if (ra_max > 0.0f) out.ra_um = {0.0f, 1.25f * ra_max};
  return out;
}

}  // namespace dextwin::render
