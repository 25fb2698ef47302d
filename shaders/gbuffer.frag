#version 430 core
// gbuffer.frag: the deferred path's first pass (with surface.vert): what each pixel sees of the
// surface, written to RGBA32F buffers (render/gbuffer.h) and read back per pixel by
// surface_deferred.frag. The material is the stencil value the renderer sets per draw. Only the
// footprint needs the triangle (screen derivatives), so it is taken here, as the forward pass
// does.
//   0: position (mm, relative to the camera target), footprint (mm)
//   1: normal (towards the viewer's side, not unit), planar patch u (mm)
//   2: planar patch v (mm), planar patch tangent (not unit); only in the variant
//      PATCH_COORDINATES, which frames with a planar height patch in view use (each buffer
//      written costs about 2 ms of a 720p frame on llvmpipe here)

in vec3 v_position_mm;
in vec3 v_normal;
in vec2 v_patch_uv_mm;
in vec3 v_patch_tangent;

layout(location = 0) out vec4 o_position_footprint;
layout(location = 1) out vec4 o_normal_u;
#ifdef PATCH_COORDINATES
layout(location = 2) out vec4 o_v_tangent;
#endif

void main() {
  const float footprint_mm = max(length(dFdx(v_position_mm)), length(dFdy(v_position_mm)));
  o_position_footprint = vec4(v_position_mm, footprint_mm);
  o_normal_u = vec4(gl_FrontFacing ? v_normal : -v_normal, v_patch_uv_mm.x);
#ifdef PATCH_COORDINATES
  o_v_tangent = vec4(v_patch_uv_mm.y, v_patch_tangent);
#endif
}
