#version 430 core
// surface.vert: the workpiece's chunk meshes. Positions arrive relative to their chunk's origin
// (mm) and leave relative to the camera target, so no large coordinate ever meets float.

layout(location = 0) in vec3 a_position_mm;     // relative to the chunk origin
layout(location = 1) in vec4 a_normal;          // unit, from GL_INT_2_10_10_10_REV
layout(location = 2) in vec2 a_patch_uv_mm;     // planar height patches only (else 0)
layout(location = 3) in vec4 a_patch_tangent;   // planar height patches only

uniform mat4 u_clip_from_chunk;   // projection * view (target at the origin) * chunk offset
uniform vec3 u_chunk_offset_mm;   // chunk origin - camera target

out vec3 v_position_mm;  // relative to the camera target
out vec3 v_normal;
out vec2 v_patch_uv_mm;
out vec3 v_patch_tangent;

void main() {
  v_position_mm = a_position_mm + u_chunk_offset_mm;
  v_normal = a_normal.xyz;
  v_patch_uv_mm = a_patch_uv_mm;
  v_patch_tangent = a_patch_tangent.xyz;
  gl_Position = u_clip_from_chunk * vec4(a_position_mm, 1.0);
}
