#version 430 core
// env_prefilter.comp: one level of the radiance map, prefiltered for a GGX lobe of u_roughness
// (alpha = roughness^2) about each texel's direction, with n = v = r (split-sum). Filtered
// importance sampling (Colbert & Krivanek 2007): each of u_samples GGX samples reads the source's
// box-filtered level whose texel solid angle matches the sample's share of the lobe, so a few
// dozen samples give a smooth result. Weights n.l; the sum is normalised by them, so a constant
// environment stays that constant. The source is bound to UNIT_ENVIRONMENT (u_env_radiance).
#include "common.glsl"
#include "environment.glsl"
#include "env_sampling.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rgba16f) uniform writeonly image2D u_level;
uniform float u_roughness;
uniform int u_samples;
uniform vec2 u_source_size_px;  // the source's level 0
uniform float u_source_lod;     // the source level as wide as the radiance map's level 0
uniform float u_source_max_lod;

void main() {
  ivec2 size = imageSize(u_level);
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= size.x || p.y >= size.y) return;
  vec2 uv = (vec2(p) + 0.5) / vec2(size);
  if (u_roughness <= 0.0) {
    imageStore(u_level, p, vec4(textureLod(u_env_radiance, uv, u_source_lod).rgb, 1.0));
    return;
  }
  vec3 n = environmentDirection(uv);
  float alpha = u_roughness * u_roughness;
  // Solid angle of a level-0 source texel at the equator (times sin(theta) elsewhere), sr.
  float texel_sr = (kTwoPi / u_source_size_px.x) * (kPi / u_source_size_px.y);
  uint count = uint(u_samples);
  vec3 sum = vec3(0.0);
  float weight = 0.0;
  for (uint i = 0u; i < count; ++i) {
    vec3 h = envToFrame(envSampleGgx(envHammersley(i, count), alpha), n);
    float n_dot_h = dot(n, h);
    vec3 l = 2.0 * n_dot_h * h - n;
    float n_dot_l = dot(n, l);
    if (n_dot_l <= 0.0) continue;
    float pdf = envGgxD(n_dot_h, alpha) * 0.25;  // pdf(l) = D n.h / (4 v.h) with v = n
    float sample_sr = 1.0 / (float(count) * pdf);
    float pixel_sr = texel_sr * max(sqrt(max(1.0 - l.z * l.z, 0.0)), 1e-3);
    float lod = clamp(0.5 * log2(sample_sr / pixel_sr) + 1.0, u_source_lod, u_source_max_lod);
    sum += textureLod(u_env_radiance, environmentUv(l), lod).rgb * n_dot_l;
    weight += n_dot_l;
  }
  imageStore(u_level, p, vec4(sum / max(weight, 1e-6), 1.0));
}
