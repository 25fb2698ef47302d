// tonemap.glsl: linear radiance to the 8-bit display value: exposure, a filmic curve and the
// sRGB transfer function (the frame buffers are plain RGBA8, so the encoding happens here).
#ifndef DEXTWIN_TONEMAP_GLSL
#define DEXTWIN_TONEMAP_GLSL

// Narkowicz's fit of the ACES filmic curve (2015): maps [0, inf) to [0, 1), slope ~1 in the mids.
vec3 filmic(vec3 x) {
  return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

vec3 linearToSrgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

vec3 displayColor(vec3 radiance, float exposure) {
  return linearToSrgb(filmic(radiance * exposure));
}

#endif
