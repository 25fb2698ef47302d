#include "environment_sources.h"

#include "equirect.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstddef>

namespace dextwin::render {

std::vector<Light> extractCompactSources(std::vector<float>& rgb, int width, int height,
                                         const CompactSourceOptions& options) {
  std::vector<Light> sources;
  if (width < 1 || height < 1 ||
      rgb.size() < static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3)
    return sources;
  const std::size_t w = static_cast<std::size_t>(width);
  constexpr double kPi = equirect::kPi;
  std::vector<double> row_sr(static_cast<std::size_t>(height));
  double total_lum = 0.0, total_sr = 0.0;
  for (int row = 0; row < height; ++row) {
    const auto r = static_cast<std::size_t>(row);
    row_sr[r] = equirect::texelSolidAngle(row, width, height);
    for (std::size_t col = 0; col < w; ++col)
      total_lum += std::max(equirect::luminance(&rgb[(r * w + col) * 3]), 0.0) * row_sr[r];
    total_sr += row_sr[r] * width;
  }
  const double mean = total_sr > 0.0 ? total_lum / total_sr : 0.0;
  if (!(mean > 0.0)) return sources;
  const double cap = options.cap_over_mean * mean;

  // The source texels (few: a lamp is a handful of a map's pixels).
  struct Texel {
    std::size_t index;
    glm::dvec3 direction;
    double sr, lum;
    bool taken = false;
  };
  std::vector<Texel> hot;
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col) {
      const std::size_t i = static_cast<std::size_t>(row) * w + static_cast<std::size_t>(col);
      const double lum = equirect::luminance(&rgb[i * 3]);
      if (!(lum > cap) || !std::isfinite(lum)) continue;  // an infinite texel is left as it is
      hot.push_back({i, equirect::texelDirection(col, row, width, height),
                     row_sr[static_cast<std::size_t>(row)], lum});
    }

  const double cos_radius = std::cos(options.radius_deg * kPi / 180.0);
  const double max_sr = 2.0 * kPi * (1.0 - std::cos(options.max_radius_deg * kPi / 180.0));
  while (static_cast<int>(sources.size()) < options.max_sources) {
    std::size_t seed = hot.size();
    for (std::size_t k = 0; k < hot.size(); ++k)
      if (!hot[k].taken && (seed == hot.size() || hot[k].lum > hot[seed].lum)) seed = k;
    if (seed == hot.size()) break;
    glm::dvec3 centre = hot[seed].direction;
    for (int pass = 0; pass < 4; ++pass) {
      glm::dvec3 weighted(0.0);
      for (const Texel& t : hot)
        if (!t.taken && glm::dot(t.direction, centre) >= cos_radius)
          weighted += t.direction * ((t.lum - cap) * t.sr);
      if (glm::length(weighted) <= 0.0) break;
      centre = glm::normalize(weighted);
    }
    double area_sr = 0.0;
    for (const Texel& t : hot)
      if (!t.taken && glm::dot(t.direction, centre) >= cos_radius) area_sr += t.sr;
    const bool compact = area_sr <= max_sr;
    glm::dvec3 removed(0.0), weighted(0.0);
    for (Texel& t : hot) {
      if (t.taken || glm::dot(t.direction, centre) < cos_radius) continue;
      t.taken = true;
      if (!compact) continue;  // left in the map, and seeds nothing more
      float* texel = &rgb[t.index * 3];
      const double keep = cap / t.lum;
      for (int c = 0; c < 3; ++c) {
        removed[c] += texel[c] * (1.0 - keep) * t.sr;
        texel[c] = static_cast<float>(texel[c] * keep);
      }
      weighted += t.direction * ((t.lum - cap) * t.sr);
    }
    hot[seed].taken = true;  // even where the centre moved off it: every pass takes one texel
    if (!compact || glm::length(weighted) <= 0.0) continue;
    Light light;
    light.direction = glm::vec3(glm::normalize(weighted));
    light.color = glm::vec3(removed);
    light.angular_radius_rad = static_cast<float>(std::acos(1.0 - area_sr / (2.0 * kPi)));
    sources.push_back(light);
  }
  return sources;
}

}  // namespace dextwin::render
