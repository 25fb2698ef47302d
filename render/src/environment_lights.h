// dominantLights: the few bright areas of an environment (a sun, windows, soft boxes) as
// directional lights, so that the looks that need lights (the paper's Blinn-Phong metal view,
// the tool view) are lit from where the environment's reflections show the light coming from.
//
// From an equirectangular RGBA float image (rows top-first, environment.glsl's mapping): the
// brightest texel above `threshold` times the image's mean luminance seeds a light; the texels
// within `radius_deg` of its centre at least a quarter as bright as the seed make its area, the
// centre moved to their luminance-and-solid-angle-weighted mean a few times. The light lies
// along that centre; its colour is what the area delivers at normal incidence (radiance times
// solid angle, summed: irradiance). Everything within the radius is then used up. A light
// weaker than `min_share` of the first ends the list. Internal to dextwin_render.
#pragma once

#include "dextwin/render/frame_settings.h"

#include <vector>

namespace dextwin::render {

struct DominantLightOptions {
  int max_lights = 2;
  double threshold = 4.0;    // seed: luminance over this many times the mean
  double radius_deg = 25.0;  // how far a light's area reaches from its seed
  double min_share = 0.25;   // of the first light's luminous irradiance
};

std::vector<Light> dominantLights(const std::vector<float>& rgba, int width, int height,
                                  const DominantLightOptions& options = {});

}  // namespace dextwin::render
