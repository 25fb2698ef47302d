#version 430 core
// fullscreen.vert: one triangle that covers the viewport (draw 3 vertices, no attributes);
// passes cut it down with the scissor and the stencil.

void main() {
  const vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
