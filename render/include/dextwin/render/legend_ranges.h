// LegendRanges: the values the height and roughness views' colour ramps span — the patches'
// height offsets (2 % to spare) and 0 ... 1.25 x the highest Ra (a surface's Ra, or its Ra map's
// 98th percentile) — what the frames are coloured by and a page's legend shows. No GL.
#pragma once

#include "dextwin/sim/process/patch_source.h"

#include <glm/vec2.hpp>

#include <span>
#include <vector>

namespace dextwin::render {

struct LegendRanges {
  glm::vec2 height_um{-3.0f, 3.0f};  // the defaults: no patch
  glm::vec2 ra_um{0.0f, 2.0f};       // no Ra measured
};

LegendRanges legendRanges(std::span<const sim::PatchSource> patches);

// The 98th percentile of a Ra map's finite values (0 for none): its high end, a few outliers
// aside.
float highRoughnessUm(const std::vector<float>& ra_um);

}  // namespace dextwin::render
