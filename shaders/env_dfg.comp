#version 430 core
// env_dfg.comp: the split-sum DFG table. Texel (i, j) of an S x S table holds, for
// N.V = max(i / (S-1), 1/1024) and roughness j / (S-1) (alpha = roughness^2),
//   scale = integral of D Vis (1 - Fc) n.l dl,  bias = integral of D Vis Fc n.l dl,
// Fc = (1 - v.h)^5, Vis the height-correlated Smith term: specular albedo = F0 scale + bias.
// Estimated with u_samples visible-normal GGX half-vectors (Hammersley); alpha is at least 1e-4.
#include "common.glsl"
#include "env_sampling.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rg16f) uniform writeonly image2D u_dfg;
uniform int u_samples;

void main() {
  ivec2 size = imageSize(u_dfg);
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= size.x || p.y >= size.y) return;
  float n_dot_v = max(float(p.x) / float(size.x - 1), 1.0 / 1024.0);
  float roughness = float(p.y) / float(size.y - 1);
  float alpha = roughness * roughness;
  vec3 v = vec3(sqrt(1.0 - n_dot_v * n_dot_v), 0.0, n_dot_v);
  uint n = uint(u_samples);
  vec2 sum = vec2(0.0);
  // Visible-normal sampling: the estimator D Vis n.l / pdf(l) = 4 Vis n.l n.v / G1(v) = G2 / G1(v)
  // is bounded by 1, so grazing N.V converges as fast as normal incidence (sampling by D alone
  // was 0.03 off at N.V = 0.05 with 512 samples).
  float alpha_s = max(alpha, 1e-4);
  float g1 = envSmithG1(n_dot_v, alpha_s);
  for (uint i = 0u; i < n; ++i) {
    vec3 h = envSampleGgxVisible(envHammersley(i, n), v, alpha_s);
    float v_dot_h = dot(v, h);
    vec3 l = 2.0 * v_dot_h * h - v;
    if (l.z <= 0.0 || v_dot_h <= 0.0) continue;
    float g = 4.0 * envSmithVisibility(n_dot_v, l.z, alpha_s) * l.z * n_dot_v / g1;
    float fc = pow(1.0 - v_dot_h, 5.0);
    sum += vec2(1.0 - fc, fc) * g;
  }
  imageStore(u_dfg, p, vec4(sum / float(n), 0.0, 0.0));
}
