// colormap.glsl: value-to-colour ramps of the analysis views (linear RGB out).
#ifndef DEXTWIN_COLORMAP_GLSL
#define DEXTWIN_COLORMAP_GLSL

// The paper's height map: black through red to pale yellow as t goes 0 ... 1.
vec3 heightRamp(float t) {
  t = clamp(t, 0.0, 1.0);
  vec3 c = vec3(smoothstep(0.0, 0.55, t), smoothstep(0.45, 1.0, t), smoothstep(0.8, 1.0, t) * 0.6);
  return c * c;  // to linear light
}

// A perceptual blue-green-yellow-red heat ramp (polynomial fit of "turbo", Mikhailov 2019).
vec3 heatRamp(float t) {
  t = clamp(t, 0.0, 1.0);
  const vec4 kr = vec4(0.13572138, 4.61539260, -42.66032258, 132.13108234);
  const vec4 kg = vec4(0.09140261, 2.19418839, 4.84296658, -14.18503333);
  const vec4 kb = vec4(0.10667330, 12.64194608, -60.58204836, 110.36276771);
  const vec2 kr2 = vec2(-152.94239396, 59.28637943);
  const vec2 kg2 = vec2(4.27729857, 2.82956604);
  const vec2 kb2 = vec2(-89.90310912, 27.34824973);
  vec4 v4 = vec4(1.0, t, t * t, t * t * t);
  vec2 v2 = v4.zw * v4.z;
  vec3 srgb = vec3(dot(v4, kr) + dot(v2, kr2), dot(v4, kg) + dot(v2, kg2), dot(v4, kb) + dot(v2, kb2));
  srgb = clamp(srgb, 0.0, 1.0);
  return srgb * srgb;
}

#endif
