#version 430 core
// normals_debug.frag: the colour normals_debug.geom chose (already display-encoded).
in vec3 f_color;
out vec4 o_color;
void main() { o_color = vec4(f_color, 1.0); }
