// tonemap.glsl: linear radiance to the 8-bit display value: exposure, a tone curve and the sRGB
// transfer function (the frame buffers are plain RGBA8, so the encoding happens here). The same
// for the frame stream and for snapshots: both are these shaders' output.
//
// Tone curves (u_tone_curve):
//   0  Khronos PBR Neutral (Khronos 3D Commerce, 2024): linear and hue-true up to 0.76, then a
//      smooth shoulder to 1 with a little desaturation of what it compresses; base colours
//      show as themselves under unit light (default)
//   1  ACES filmic, Narkowicz's fit (2015): an S curve with more contrast, darker mid-tones
#ifndef DEXTWIN_TONEMAP_GLSL
#define DEXTWIN_TONEMAP_GLSL

uniform int u_tone_curve = 0;  // @range(0, 1) @label("Tone curve: 0 Khronos PBR Neutral, 1 ACES fit") @frame

vec3 acesNarkowicz(vec3 x) {
  return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// github.com/KhronosGroup/ToneMapping, PBR Neutral's reference formulation.
vec3 pbrNeutral(vec3 color) {
  const float start_compression = 0.8 - 0.04;
  const float desaturation = 0.15;
  float x = min(color.r, min(color.g, color.b));
  float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
  color -= offset;
  float peak = max(color.r, max(color.g, color.b));
  if (peak < start_compression) return color;
  const float d = 1.0 - start_compression;
  float new_peak = 1.0 - d * d / (peak + d - start_compression);
  color *= new_peak / peak;
  float g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
  return mix(color, vec3(new_peak), g);
}

vec3 linearToSrgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

vec3 displayColor(vec3 radiance, float exposure) {
  vec3 x = max(radiance * exposure, vec3(0.0));
  return linearToSrgb(u_tone_curve == 1 ? acesNarkowicz(x) : pbrNeutral(x));
}

#endif
