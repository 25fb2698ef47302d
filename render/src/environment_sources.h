// extractCompactSources: an environment's small, very bright sources (a bare lamp, the sun) taken
// out of the map and returned as analytic lights of the size they had.
//
// Why: a prefiltered map spreads each texel over the whole GGX lobe with a few dozen samples, so a
// lamp of a few texels carrying half the map's energy comes out as a blotchy glow on every smooth
// face, and the highlight a path tracer draws (the lamp's small reflection) is lost. With the
// lamp's excess above a cap removed from the map, the map prefilters smoothly, and the surface
// shader adds the lamp back as a disc light of its angular radius through the same GGX lobe.
//
// From an equirectangular RGB float image (rows top-first, environment.glsl's mapping): texels
// whose luminance exceeds `cap_over_mean` times the map's mean are source texels. The brightest
// seeds a source; the source texels within `radius_deg` of its centre make its area (the centre
// moved to their weighted mean a few times). Each of its texels is scaled down to the cap, and
// what was removed — radiance over the cap times solid angle, summed — is the light's colour
// (irradiance at normal incidence); its direction is the removed energy's weighted mean and its
// angular radius that of a disc of the area's solid angle. An area wider than `max_radius_deg`
// is not compact (a bright sky): it stays in the map. At most `max_sources`. Internal to
// dextwin_render.
#pragma once

#include "dextwin/render/frame_settings.h"

#include <vector>

namespace dextwin::render {

struct CompactSourceOptions {
  int max_sources = 2;
  double cap_over_mean = 64.0;  // the cap: this many times the map's mean luminance
  double radius_deg = 10.0;     // how far a source's area reaches from its seed
  double max_radius_deg = 6.0;  // the widest source taken out (equivalent disc)
};

// Modifies `rgb` (width * height * 3 floats) in place; returns the sources found, in the map's
// frame, brightest first (none for an image without such texels).
std::vector<Light> extractCompactSources(std::vector<float>& rgb, int width, int height,
                                         const CompactSourceOptions& options = {});

}  // namespace dextwin::render
