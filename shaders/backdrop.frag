#version 430 core
// backdrop.frag: what lies behind the part (with fullscreen.vert, drawn where no surface is):
//   u_background 0  the plain background colour (FrameSettings::background_srgb)
//                1  the environment the part reflects, blurred (a GGX lobe of roughness
//                   kBlur) so the part stands out from it; the plain colour where the look
//                   has no environment
//                2  a neutral studio sweep: light below, darker towards the top and the
//                   corners, the same in every view
// and, over any of them, the part's contact shadow: a soft dark patch on the ground plane (the
// horizontal plane through the part's lowest point) under the part's bounding box, seen where
// the eye is above that plane. The part's surfaces cover the rest.
//
// The environment goes through the surfaces' exposure and tone curve (tonemap.glsl), so it
// matches their reflections of it; the plain colour and the sweep are display colours.

#include "common.glsl"
#include "tonemap.glsl"
#ifdef ENVIRONMENT
#include "environment.glsl"
#endif

uniform int u_background = 0;  // @range(0, 2) @label("Background: 0 plain colour, 1 the environment (blurred), 2 studio sweep") @frame
uniform float u_contact_shadow = 0.5;  // @range(0, 1) @label("Contact shadow under the part (0: none)") @frame

// The renderer's.
uniform vec3 u_background_srgb = vec3(0.16, 0.17, 0.19);
uniform mat4 u_target_from_clip;  // the inverse of clip_from_target
uniform vec3 u_eye_rel_mm;        // the eye, relative to the target
uniform vec3 u_target_mm;         // world
uniform vec3 u_part_lo_mm;        // the part's bounds, world
uniform vec3 u_part_hi_mm;
uniform float u_shadow_soft_mm = 1.0;  // how far the shadow fades out beyond the bounds
uniform vec2 u_viewport_px;
uniform float u_exposure = 1.0;

out vec4 o_color;

const float kBlur = 0.35;

vec3 srgbToLinear(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(0.04045, c));
}

// 0 (open) .. 1 (under the part) of the contact shadow where the view ray `d` (unit, from the
// eye) meets the ground.
float groundShadow(vec3 d) {
  if (u_contact_shadow <= 0.0 || u_part_lo_mm.x > u_part_hi_mm.x) return 0.0;
  float ground_rel = u_part_lo_mm.z - u_target_mm.z;
  if (u_eye_rel_mm.z <= ground_rel || d.z >= -1e-6) return 0.0;
  vec2 g = (u_eye_rel_mm + d * ((ground_rel - u_eye_rel_mm.z) / d.z)).xy + u_target_mm.xy;
  vec2 half_size = 0.5 * (u_part_hi_mm.xy - u_part_lo_mm.xy);
  vec2 q = abs(g - 0.5 * (u_part_hi_mm.xy + u_part_lo_mm.xy)) - half_size;
  float outside_mm = length(max(q, 0.0)) + min(max(q.x, q.y), 0.0);
  return u_contact_shadow *
         (1.0 - smoothstep(-0.25 * u_shadow_soft_mm, u_shadow_soft_mm, outside_mm));
}

void main() {
  vec2 ndc = gl_FragCoord.xy / u_viewport_px * 2.0 - 1.0;
  vec4 far_point = u_target_from_clip * vec4(ndc, 1.0, 1.0);
  vec3 d = normalize(far_point.xyz / far_point.w - u_eye_rel_mm);
  float shadow = groundShadow(d);

#ifdef ENVIRONMENT
  if (u_background == 1) {
    o_color = vec4(displayColor(environmentRadiance(d, kBlur) * (1.0 - shadow), u_exposure), 1.0);
    return;
  }
#endif
  vec3 color = srgbToLinear(u_background_srgb);
  if (u_background == 2) {
    vec2 uv = gl_FragCoord.xy / u_viewport_px - vec2(0.5, 0.4);
    float vignette = 1.0 - 0.45 * dot(uv, uv);
    color = mix(vec3(0.34, 0.345, 0.35), vec3(0.035, 0.037, 0.04),
                smoothstep(0.0, 1.0, gl_FragCoord.y / u_viewport_px.y)) * vignette;
  }
  o_color = vec4(linearToSrgb(color * (1.0 - shadow)), 1.0);
}
