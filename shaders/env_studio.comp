#version 430 core
// env_studio.comp: the procedural studio environment, one equirectangular image (the mapping of
// environment.glsl): a backdrop graded by elevation from u_horizon (at the horizon) to u_zenith,
// a floor of u_floor below the horizon (blended over u_horizon_blend_rad), and up to 8 soft
// boxes: rectangles on the plane one unit along u_box_centre (half extents u_box_half_tan, the
// tangents of the half angles), radiance u_box_radiance, edges softened over u_box_edge of the
// size, dimming towards the rim like a diffuser (to 0.75 in the corners). 2 x 2 samples per
// texel; no state, so the image depends on the uniforms only.
#include "common.glsl"
#include "environment.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rgba16f) uniform writeonly image2D u_image;
uniform vec3 u_zenith;
uniform vec3 u_horizon;
uniform vec3 u_floor;
uniform float u_horizon_blend_rad;
uniform int u_box_count;
uniform vec3 u_box_centre[8];  // unit directions
uniform vec3 u_box_right[8];   // unit, perpendicular to the centre
uniform vec3 u_box_up[8];      // unit, perpendicular to both
uniform vec2 u_box_half_tan[8];
uniform vec3 u_box_radiance[8];
uniform float u_box_edge;

vec3 studioRadiance(vec3 d) {
  float elevation = asin(clamp(d.z, -1.0, 1.0));
  vec3 backdrop = mix(u_horizon, u_zenith, sqrt(max(d.z, 0.0)));
  float above = smoothstep(-u_horizon_blend_rad, u_horizon_blend_rad, elevation);
  vec3 radiance = mix(u_floor, backdrop, above);
  for (int i = 0; i < u_box_count; ++i) {
    float c = dot(d, u_box_centre[i]);
    if (c <= 0.0) continue;
    vec2 q = vec2(dot(d, u_box_right[i]), dot(d, u_box_up[i])) / (c * u_box_half_tan[i]);
    vec2 inside = 1.0 - smoothstep(vec2(1.0 - u_box_edge), vec2(1.0), abs(q));
    float w = inside.x * inside.y;
    if (w <= 0.0) continue;
    float diffuser = 1.0 - 0.125 * dot(q, q);  // 1 at the centre, 0.75 in the corners
    radiance = mix(radiance, u_box_radiance[i] * diffuser, w);
  }
  return radiance;
}

void main() {
  ivec2 size = imageSize(u_image);
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= size.x || p.y >= size.y) return;
  vec3 sum = vec3(0.0);
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {
      vec2 uv = (vec2(p) + vec2(0.25 + 0.5 * float(i), 0.25 + 0.5 * float(j))) / vec2(size);
      sum += studioRadiance(environmentDirection(uv));
    }
  }
  imageStore(u_image, p, vec4(sum * 0.25, 1.0));
}
