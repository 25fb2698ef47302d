// ambient_occlusion.glsl: screen-space ambient occlusion from the deferred pass's position buffer
// (gbuffer.frag), after McGuire et al.'s Alchemy AO (HPG 2011) with SAO's spiral of samples
// (HPG 2012): around each pixel, positions read within the disc that a sphere of
// u_ao_radius_mm projects to; each surface point v above the pixel's tangent plane occludes by
// the cosine of its elevation, fading to nothing at the radius. A pocket's inside corner sees
// half its disc on the wall and darkens; a flat face or a convex rim sees nothing above it and
// keeps 1. Empty pixels (footprint 0: the buffer is cleared where AO is on) occlude nothing.
//
// The disc turns per pixel by interleaved gradient noise (Jimenez 2014), so a few samples give a
// fine grain instead of banding; it is tied to the screen, not to the surface.
//
// Included by surface_deferred.frag after common.glsl; needs u_gbuffer_position declared.
#ifndef DEXTWIN_AMBIENT_OCCLUSION_GLSL
#define DEXTWIN_AMBIENT_OCCLUSION_GLSL

uniform float u_ao_radius_mm = 5.0;  // @range(0, 100) @label("Ambient occlusion radius, mm (0: none; live frames only)") @frame
uniform float u_ao_strength = 1.0;   // @range(0, 4) @label("Ambient occlusion strength") @frame
// The renderer's: pixels per mm at unit distance from the eye along the view axis (a perspective
// camera: height_px / (2 tan(fov_y / 2))), and the view axis (unit, from the eye).
uniform float u_ao_pixels_per_mm = 600.0;
uniform vec3 u_ao_view_axis = vec3(0.0, 1.0, 0.0);

const int kAoSamples = 8;
const float kAoTurns = 5.0;        // coprime with the sample count, so the spiral does not repeat
const float kAoMaxRadiusPx = 80.0;  // wider discs read far apart pixels for little gain

// The ambient light a pixel's surface point p (mm, relative to the target, as the buffer holds
// it) with unit normal n receives, 0..1; `eye_rel_mm` the eye relative to the target.
float ambientOcclusion(ivec2 pixel, vec3 p, vec3 n, vec3 eye_rel_mm) {
  if (u_ao_radius_mm <= 0.0 || u_ao_strength <= 0.0) return 1.0;
  float depth_mm = max(dot(p - eye_rel_mm, u_ao_view_axis), 1e-3);
  float radius_px = min(u_ao_radius_mm * u_ao_pixels_per_mm / depth_mm, kAoMaxRadiusPx);
  if (radius_px < 1.0) return 1.0;  // the whole sphere within the pixel: nothing to resolve
  float r2 = u_ao_radius_mm * u_ao_radius_mm;
  // A small bias against self-occlusion of curved faces: 1 % of the radius.
  float bias_mm = 0.01 * u_ao_radius_mm;
  float spin = kTwoPi * fract(52.9829189 * fract(dot(vec2(pixel), vec2(0.06711056, 0.00583715))));
  ivec2 size = textureSize(u_gbuffer_position, 0);
  float occlusion = 0.0;
  for (int i = 0; i < kAoSamples; ++i) {
    float a = (float(i) + 0.5) / float(kAoSamples);
    float angle = a * kAoTurns * kTwoPi + spin;
    ivec2 q = pixel + ivec2(round(radius_px * a * vec2(cos(angle), sin(angle))));
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
    vec4 other = texelFetch(u_gbuffer_position, q, 0);
    if (other.w <= 0.0) continue;  // no surface there
    vec3 v = other.xyz - p;
    float vv = dot(v, v);
    if (vv >= r2 || vv < 1e-12) continue;
    float elevation = (dot(v, n) - bias_mm) * inversesqrt(vv);
    occlusion += max(elevation, 0.0) * (1.0 - vv / r2);
  }
  return clamp(1.0 - u_ao_strength * occlusion * (2.0 / float(kAoSamples)), 0.0, 1.0);
}

#endif
