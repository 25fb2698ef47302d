// noise.glsl: periodic 3-D gradient noise (Perlin, quintic fade) with its analytic gradient, an
// fBm of it, a footprint-filtered fBm for specular anti-aliasing, and a normal perturbation.
// Included (no #version of its own).
//
// Every function returns vec4(value, gradient): .x the value, .yzw its exact partial derivatives
// with respect to p (no finite differences). p is in noise units: the caller scales world mm by
// the material's frequency (features per mm), so a world-space gradient is frequency * .yzw.
//
//   vec4 gradientNoise(vec3 p, ivec3 period, uint seed)
//     One octave. Zero at every lattice point; |value| < 1 (rms 0.27); periodic with
//     `period` lattice cells per axis (each >= 1): gradientNoise(p + period) == gradientNoise(p)
//     exactly where p + period is exact in float. The lattice hash is integer (PCG3D), so it
//     has none of the precision trouble of sin-based hashes on GPUs. For noise that does not
//     visibly repeat, pass a large period (4096).
//   vec4 fbmNoise(vec3 p, ivec3 period, uint seed, int octaves, float lacunarity, float gain)
//     Sum over octaves i of gain^i * gradientNoise(lacunarity^i * p, period * lacunarity^i,
//     seed + i). Periodic with `period` when lacunarity is an integer (2.0, 3.0).
//   vec4 fbmNoiseFiltered(vec3 p, ivec3 period, uint seed, int octaves, float lacunarity,
//                         float gain, float footprint, out float gradient_variance)
//     The same, with the octaves whose cells are finer than ~2 pixels faded out: footprint is
//     the pixel's size in noise units (world mm per pixel, from the caller's dFdx/dFdy, times
//     the frequency per mm). An octave of frequency f keeps weight 1 for footprint * f <= 0.25
//     and 0 from 0.5 (cells under two pixels). gradient_variance is what the removed part would
//     have added to the variance of ONE component of the gradient (noise units^-2): the octave's
//     (1 - weight^2) * (gain^i f)^2 * kNoiseGradientVariance.
//   float noiseSlopeVariance(float gradient_variance, float amplitude_mm, float frequency_per_mm)
//     Turns that into the slope variance (dimensionless, summed over the two tangent directions)
//     of the height amplitude_mm * noise: the amount to add to a GGX/Beckmann alpha^2 (Toksvig),
//     so that rough metal does not sparkle where its noise is below a pixel.
//   vec3 perturbNormal(vec3 n, vec3 gradient, float amplitude)
//     Tilts the unit normal n by the tangential part of `gradient` scaled by `amplitude`: the
//     normal of the surface displaced by amplitude * noise along n (first order). With a world
//     gradient in 1/mm (frequency * .yzw) amplitude is the bump height in mm.
#ifndef DEXTWIN_NOISE_GLSL
#define DEXTWIN_NOISE_GLSL

#include "common.glsl"

// E[(d noise / d p_x)^2] of gradientNoise (the same for every axis): the expectation over the
// twelve equally likely gradients, (2/3) sum_corners (dW dot(d,d) dW + 2 dW W d_x + W W), averaged
// over the cell (surface_detail_test integrates it on the CPU and measures it on the GPU).
const float kNoiseGradientVariance = 0.4962;

// PCG3D (Jarzynski and Olano, "Hash Functions for GPU Rendering", 2020): full 32-bit avalanche
// in integer arithmetic only.
uvec3 noiseHash(uvec3 v) {
  v = v * 1664525u + 1013904223u;
  v.x += v.y * v.z;
  v.y += v.z * v.x;
  v.z += v.x * v.y;
  v ^= v >> 16u;
  v.x += v.y * v.z;
  v.y += v.z * v.x;
  v.z += v.x * v.y;
  return v;
}

// One of Perlin's twelve cube-edge gradients (length sqrt 2) for a lattice point, already wrapped
// into [0, period).
vec3 noiseGradient(ivec3 cell, uint seed) {
  const uint h = noiseHash(uvec3(cell) + uvec3(seed * 0x9E3779B9u, seed, 0u)).x % 12u;
  const float a = (h & 1u) != 0u ? -1.0 : 1.0;
  const float b = (h & 2u) != 0u ? -1.0 : 1.0;
  if (h < 4u) return vec3(a, b, 0.0);
  if (h < 8u) return vec3(a, 0.0, b);
  return vec3(0.0, a, b);
}

// i mod period for any sign of i (GLSL leaves % of negative operands undefined).
ivec3 noiseWrap(ivec3 i, ivec3 period) {
  const ivec3 bias = (ivec3(1 << 24) / period + 1) * period;  // a positive multiple of period
  return ivec3(uvec3(i + bias) % uvec3(period));
}

vec4 gradientNoise(vec3 p, ivec3 period, uint seed) {
  const vec3 cell = floor(p);
  const vec3 f = p - cell;
  const ivec3 i0 = noiseWrap(ivec3(cell), period);
  const ivec3 i1 = noiseWrap(i0 + 1, period);
  // Quintic fade and its derivative.
  const vec3 u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
  const vec3 du = 30.0 * f * f * (f * (f - 2.0) + 1.0);

  const vec3 ga = noiseGradient(ivec3(i0.x, i0.y, i0.z), seed);
  const vec3 gb = noiseGradient(ivec3(i1.x, i0.y, i0.z), seed);
  const vec3 gc = noiseGradient(ivec3(i0.x, i1.y, i0.z), seed);
  const vec3 gd = noiseGradient(ivec3(i1.x, i1.y, i0.z), seed);
  const vec3 ge = noiseGradient(ivec3(i0.x, i0.y, i1.z), seed);
  const vec3 gf = noiseGradient(ivec3(i1.x, i0.y, i1.z), seed);
  const vec3 gg = noiseGradient(ivec3(i0.x, i1.y, i1.z), seed);
  const vec3 gh = noiseGradient(ivec3(i1.x, i1.y, i1.z), seed);

  const float va = dot(ga, f);
  const float vb = dot(gb, f - vec3(1.0, 0.0, 0.0));
  const float vc = dot(gc, f - vec3(0.0, 1.0, 0.0));
  const float vd = dot(gd, f - vec3(1.0, 1.0, 0.0));
  const float ve = dot(ge, f - vec3(0.0, 0.0, 1.0));
  const float vf = dot(gf, f - vec3(1.0, 0.0, 1.0));
  const float vg = dot(gg, f - vec3(0.0, 1.0, 1.0));
  const float vh = dot(gh, f - vec3(1.0, 1.0, 1.0));

  // value = trilinear blend of the corner values with weights u; its gradient is the blend of
  // the corner gradients plus du times the partial derivatives of the blend in u.
  const float k1 = vb - va, k2 = vc - va, k3 = ve - va;
  const float k4 = va - vb - vc + vd, k5 = va - vc - ve + vg, k6 = va - vb - ve + vf;
  const float k7 = -va + vb + vc - vd + ve - vf - vg + vh;
  const float value = va + u.x * k1 + u.y * k2 + u.z * k3 + u.x * u.y * k4 + u.y * u.z * k5 +
                      u.z * u.x * k6 + u.x * u.y * u.z * k7;
  const vec3 blended = ga + u.x * (gb - ga) + u.y * (gc - ga) + u.z * (ge - ga) +
                       u.x * u.y * (ga - gb - gc + gd) + u.y * u.z * (ga - gc - ge + gg) +
                       u.z * u.x * (ga - gb - ge + gf) +
                       u.x * u.y * u.z * (-ga + gb + gc - gd + ge - gf - gg + gh);
  const vec3 dblend = vec3(k1 + u.y * k4 + u.z * k6 + u.y * u.z * k7,
                           k2 + u.x * k4 + u.z * k5 + u.x * u.z * k7,
                           k3 + u.y * k5 + u.x * k6 + u.x * u.y * k7);
  return vec4(value, blended + du * dblend);
}

vec4 fbmNoise(vec3 p, ivec3 period, uint seed, int octaves, float lacunarity, float gain) {
  vec4 sum = vec4(0.0);
  float frequency = 1.0, amplitude = 1.0;
  for (int i = 0; i < octaves; ++i) {
    const ivec3 octave_period = max(ivec3(round(vec3(period) * frequency)), ivec3(1));
    const vec4 n = gradientNoise(p * frequency, octave_period, seed + uint(i));
    sum += amplitude * vec4(n.x, n.yzw * frequency);
    frequency *= lacunarity;
    amplitude *= gain;
  }
  return sum;
}

vec4 fbmNoiseFiltered(vec3 p, ivec3 period, uint seed, int octaves, float lacunarity, float gain,
                      float footprint, out float gradient_variance) {
  vec4 sum = vec4(0.0);
  gradient_variance = 0.0;
  float frequency = 1.0, amplitude = 1.0;
  for (int i = 0; i < octaves; ++i) {
    const float weight = 1.0 - smoothstep(0.25, 0.5, footprint * frequency);
    const float slope_scale = amplitude * frequency;
    gradient_variance += (1.0 - weight * weight) * slope_scale * slope_scale *
                         kNoiseGradientVariance;
    if (weight > 0.0) {
      const ivec3 octave_period = max(ivec3(round(vec3(period) * frequency)), ivec3(1));
      const vec4 n = gradientNoise(p * frequency, octave_period, seed + uint(i));
      sum += weight * amplitude * vec4(n.x, n.yzw * frequency);
    }
    frequency *= lacunarity;
    amplitude *= gain;
  }
  return sum;
}

float noiseSlopeVariance(float gradient_variance, float amplitude_mm, float frequency_per_mm) {
  const float s = amplitude_mm * frequency_per_mm;
  return 2.0 * s * s * gradient_variance;
}

vec3 perturbNormal(vec3 n, vec3 gradient, float amplitude) {
  const vec3 tangential = gradient - n * dot(n, gradient);
  return normalize(n - amplitude * tangential);
}

#endif
