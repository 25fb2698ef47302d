// environment_settings: how a scene's image-based lighting is made — the procedural studio (its
// backdrop and soft boxes) and the filtering of the radiance map and the DFG table — as plain
// values, so that options (SceneResourcesOptions) can carry them without GL.
//
// The Environment itself (render/src/environment.h) is made from these on the render thread.
#pragma once

#include <glm/vec3.hpp>

#include <vector>

namespace dextwin::render {

// How the radiance map and the DFG table are made, for every way of making an Environment.
struct FilterSettings {
  int max_width_px = 1024;     // radiance level 0 is the image halved until at most this wide
  int levels = 6;              // roughness levels: level k is roughness k / (levels - 1)
  int prefilter_samples = 64;  // GGX samples per texel and level (filtered importance sampling)
  int dfg_size_px = 64;        // the DFG table is dfg_size_px x dfg_size_px texels
  int dfg_samples = 512;       // GGX samples per DFG texel
  float intensity = 1.0f;      // scale on every radiance read
  // An image's small, very bright sources (a bare lamp, the sun: over 64 times the mean
  // luminance, at most 6 degrees across) leave the map for analytic disc lights of their size,
  // which the PBR view draws through its GGX lobe (render/src/environment_sources.h says why).
  bool compact_sources = true;
};

// A rectangular soft box of the studio, seen from the origin.
struct Softbox {
  float azimuth_deg = 0.0f;    // of its centre, about +z from +x towards +y
  float elevation_deg = 0.0f;  // of its centre, above the horizon
  float width_deg = 30.0f;     // angular size along the horizontal (0, 170)
  float height_deg = 20.0f;    // angular size along its vertical (0, 170)
  glm::vec3 radiance{8.0f};    // linear, relative to the backdrop's
};

// The procedural studio: a backdrop graded from dark grey at the horizon to light grey at the
// zenith, a dark floor, and soft boxes — broad lights whose reflections run along machined
// surfaces as bright bands with soft edges.
struct StudioSettings {
  int width_px = 512;  // equirectangular width; the height is half of it
  glm::vec3 zenith{0.55f};
  glm::vec3 horizon{0.12f};
  glm::vec3 floor{0.04f};
  float horizon_blend_deg = 3.0f;  // the floor fades into the backdrop over +- this elevation
  float edge_softness = 0.15f;  // fraction of a box's half size over which its edge fades, (0, 1]
  std::vector<Softbox> softboxes{
      {35.0f, 40.0f, 50.0f, 30.0f, glm::vec3(10.0f)},   // key, front left, above
      {-140.0f, 25.0f, 70.0f, 20.0f, glm::vec3(4.0f)},  // fill, behind right, low and wide
      {-60.0f, 60.0f, 16.0f, 50.0f, glm::vec3(6.0f)},   // tall strip, high behind left
      {120.0f, 5.0f, 30.0f, 12.0f, glm::vec3(2.0f)}};   // kicker near the horizon
  FilterSettings filter;
};

}  // namespace dextwin::render
