#version 430 core
// surface.frag: the forward pass: the workpiece's look (surface_shading.glsl) on the chunk
// meshes as they are drawn, one variant per view and feature set (see there).

#include "surface_shading.glsl"

in vec3 v_position_mm;  // relative to the camera target
in vec3 v_normal;
in vec2 v_patch_uv_mm;
in vec3 v_patch_tangent;

out vec4 o_color;

void main() {
  SurfaceSample s;
  s.position_mm = v_position_mm;
  s.normal = gl_FrontFacing ? v_normal : -v_normal;
  s.patch_uv_mm = v_patch_uv_mm;
  s.patch_tangent = v_patch_tangent;
  // Width of this pixel on the surface, mm: what finer detail has to be filtered against.
  s.footprint_mm = max(length(dFdx(v_position_mm)), length(dFdy(v_position_mm)));
  s.occlusion = 1.0;  // ambient occlusion needs the neighbours: the deferred pass's
  o_color = shadeSurface(s);
}
