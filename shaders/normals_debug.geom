#version 430 core
// normals_debug.geom: one line per triangle corner, from the vertex along its normal, and one from
// the triangle's centre along its face normal (dimmer), so split and smoothed normals can be told apart.
layout(triangles) in;
layout(line_strip, max_vertices = 8) out;

in vec3 g_position_mm[];
in vec3 g_normal[];
out vec3 f_color;

uniform mat4 u_clip_from_chunk;
uniform float u_normal_length_mm = 0.5;  // @range(0.01, 20) @label("Normal length, mm") @frame

void emitLine(vec3 a, vec3 b, vec3 color) {
  f_color = color;
  gl_Position = u_clip_from_chunk * vec4(a, 1.0);
  EmitVertex();
  f_color = color;
  gl_Position = u_clip_from_chunk * vec4(b, 1.0);
  EmitVertex();
  EndPrimitive();
}

void main() {
  for (int i = 0; i < 3; ++i) {
    vec3 n = normalize(g_normal[i]);
    emitLine(g_position_mm[i], g_position_mm[i] + n * u_normal_length_mm, n * 0.5 + 0.5);
  }
  vec3 c = (g_position_mm[0] + g_position_mm[1] + g_position_mm[2]) / 3.0;
  vec3 f = normalize(cross(g_position_mm[1] - g_position_mm[0], g_position_mm[2] - g_position_mm[0]));
  emitLine(c, c + f * u_normal_length_mm * 0.5, vec3(0.25));
}
