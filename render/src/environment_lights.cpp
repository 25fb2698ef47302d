#include "environment_lights.h"

#include "equirect.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstddef>

namespace dextwin::render {

std::vector<Light> dominantLights(const std::vector<float>& rgba, int width, int height,
                                  const DominantLightOptions& options) {
  std::vector<Light> lights;
  if (width < 1 || height < 1 ||
      rgba.size() < static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4)
    return lights;
  const std::size_t count = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::vector<glm::dvec3> direction(count);
  std::vector<double> solid_angle(count), lum(count);
  double total_lum = 0.0, total_sr = 0.0;
  for (int row = 0; row < height; ++row) {
    const double sr = equirect::texelSolidAngle(row, width, height);
    for (int col = 0; col < width; ++col) {
      const std::size_t i = static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(col);
      direction[i] = equirect::texelDirection(col, row, width, height);
      solid_angle[i] = sr;
      lum[i] = std::max(equirect::luminance(&rgba[i * 4]), 0.0);
      total_lum += lum[i] * sr;
      total_sr += sr;
    }
  }
  const double mean = total_sr > 0.0 ? total_lum / total_sr : 0.0;
  if (!(mean > 0.0)) return lights;
  const double cos_radius = std::cos(options.radius_deg * equirect::kPi / 180.0);
  std::vector<bool> taken(count, false);
  double first_power = 0.0;
  while (static_cast<int>(lights.size()) < options.max_lights) {
    std::size_t seed = count;
    for (std::size_t i = 0; i < count; ++i)
      if (!taken[i] && (seed == count || lum[i] > lum[seed])) seed = i;
    if (seed == count || lum[seed] < options.threshold * mean) break;
    // The area: the texels near its centre at least a quarter as bright as the seed, the centre
    // moved to their weighted mean a few times (a seed on an area's edge finds its middle).
    const double seed_lum = lum[seed];
    glm::dvec3 centre = direction[seed];
    glm::dvec3 weighted_dir(0.0), irradiance(0.0);
    double power = 0.0;
    for (int pass = 0; pass < 4; ++pass) {
      weighted_dir = irradiance = glm::dvec3(0.0);
      power = 0.0;
      for (std::size_t i = 0; i < count; ++i) {
        if (taken[i] || lum[i] < 0.25 * seed_lum) continue;
        if (glm::dot(direction[i], centre) < cos_radius) continue;
        const double w = lum[i] * solid_angle[i];
        weighted_dir += direction[i] * w;
        power += w;
        irradiance += glm::dvec3(rgba[i * 4], rgba[i * 4 + 1], rgba[i * 4 + 2]) * solid_angle[i];
      }
      if (glm::length(weighted_dir) <= 0.0) break;
      centre = glm::normalize(weighted_dir);
    }
    // Its rim is used up too, so that it seeds no second light.
    for (std::size_t i = 0; i < count; ++i)
      if (glm::dot(direction[i], centre) >= cos_radius) taken[i] = true;
    taken[seed] = true;
    if (lights.empty()) first_power = power;
    if (power < options.min_share * first_power || !(power > 0.0)) break;
    lights.push_back({glm::vec3(centre), glm::vec3(irradiance)});
  }
  return lights;
}

}  // namespace dextwin::render
