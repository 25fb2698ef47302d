#version 430 core
// surface_deferred.frag: the deferred path's second pass (with fullscreen.vert): the workpiece's
// look (surface_shading.glsl) for each pixel the first pass (gbuffer.frag) left to this draw's
// material, read from the surface buffers. The same variants as the forward pass, and ambient
// occlusion from the neighbouring pixels' surfaces (ambient_occlusion.glsl), which the forward
// pass cannot see.

#include "surface_shading.glsl"

layout(binding = UNIT_GBUFFER_POSITION) uniform sampler2D u_gbuffer_position;
layout(binding = UNIT_GBUFFER_NORMAL) uniform sampler2D u_gbuffer_normal;
layout(binding = UNIT_GBUFFER_PATCH) uniform sampler2D u_gbuffer_patch;

#include "ambient_occlusion.glsl"

out vec4 o_color;

void main() {
  const ivec2 pixel = ivec2(gl_FragCoord.xy);
  const vec4 position_footprint = texelFetch(u_gbuffer_position, pixel, 0);
  const vec4 normal_u = texelFetch(u_gbuffer_normal, pixel, 0);
  SurfaceSample s;
  s.position_mm = position_footprint.xyz;
  s.footprint_mm = position_footprint.w;
  s.normal = normal_u.xyz;
  s.patch_uv_mm = vec2(0.0);
  s.patch_tangent = vec3(0.0);
#if defined(VIEW_METAL) || defined(VIEW_PBR)
  s.occlusion = ambientOcclusion(pixel, s.position_mm, normalize(s.normal), u_eye_rel_mm);
#else
  s.occlusion = 1.0;  // the analysis and tool views show the surface as it is
#endif
#ifdef HEIGHT_FIELD
  // Buffer 2 is written in frames with a planar patch in view, and only planar patches read it.
  if (u_hf_kind == HF_KIND_PLANAR) {
    const vec4 v_tangent = texelFetch(u_gbuffer_patch, pixel, 0);
    s.patch_uv_mm = vec2(normal_u.w, v_tangent.x);
    s.patch_tangent = v_tangent.yzw;
  }
#endif
  o_color = shadeSurface(s);
}
