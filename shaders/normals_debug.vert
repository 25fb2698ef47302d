#version 430 core
// normals_debug.vert: passes chunk vertices to normals_debug.geom, which draws each normal as a line.
layout(location = 0) in vec3 a_position_mm;  // relative to the chunk origin
layout(location = 1) in vec4 a_normal;
out vec3 g_position_mm;
out vec3 g_normal;
void main() {
  g_position_mm = a_position_mm;
  g_normal = a_normal.xyz;
  gl_Position = vec4(a_position_mm, 1.0);
}
