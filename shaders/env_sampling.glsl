// env_sampling.glsl: GGX importance sampling for the environment passes (env_*.comp): the
// Hammersley set, GGX half-vectors (by D, and by the visible normals), GGX's distribution,
// Smith's G1 and the height-correlated Smith visibility (the same terms as the direct
// lighting). Included (no #version of its own).
#ifndef DEXTWIN_ENV_SAMPLING_GLSL
#define DEXTWIN_ENV_SAMPLING_GLSL

#include "common.glsl"

// Point i of n of the Hammersley set in [0, 1)^2 (x on cell centres, so never 0 or 1).
vec2 envHammersley(uint i, uint n) {
  return vec2((float(i) + 0.5) / float(n), float(bitfieldReverse(i)) * 2.3283064365386963e-10);
}

// A GGX half-vector about +z for alpha = roughness^2, with density D(h) (n.h) over solid angle.
vec3 envSampleGgx(vec2 xi, float alpha) {
  float a2 = alpha * alpha;
  float cos_theta = sqrt((1.0 - xi.x) / (1.0 + (a2 - 1.0) * xi.x));
  float sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
  float phi = kTwoPi * xi.y;
  return vec3(sin_theta * cos(phi), sin_theta * sin(phi), cos_theta);
}

// A GGX half-vector about +z seen from the unit direction v (v.z > 0), drawn from the visible
// normals (Heitz 2018): density G1(v) max(v.h, 0) D(h) / v.z. For alpha > 0.
vec3 envSampleGgxVisible(vec2 xi, vec3 v, float alpha) {
  vec3 vh = normalize(vec3(alpha * v.xy, v.z));
  float len2 = dot(vh.xy, vh.xy);
  vec3 t1 = len2 > 0.0 ? vec3(-vh.y, vh.x, 0.0) * inversesqrt(len2) : vec3(1.0, 0.0, 0.0);
  vec3 t2 = cross(vh, t1);
  float r = sqrt(xi.x);
  float phi = kTwoPi * xi.y;
  float p1 = r * cos(phi);
  float p2 = r * sin(phi);
  float s = 0.5 * (1.0 + vh.z);
  p2 = (1.0 - s) * sqrt(max(1.0 - p1 * p1, 0.0)) + s * p2;
  vec3 nh = p1 * t1 + p2 * t2 + sqrt(max(1.0 - p1 * p1 - p2 * p2, 0.0)) * vh;
  return normalize(vec3(alpha * nh.xy, max(nh.z, 0.0)));
}

// Smith's masking G1 for GGX, alpha = roughness^2 (the single-direction factor of G2).
float envSmithG1(float n_dot_v, float alpha) {
  float a2 = alpha * alpha;
  return 2.0 * n_dot_v / (n_dot_v + sqrt(a2 + (1.0 - a2) * n_dot_v * n_dot_v));
}

// GGX normal distribution D(n.h) for alpha = roughness^2.
float envGgxD(float n_dot_h, float alpha) {
  float a2 = alpha * alpha;
  float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
  return a2 / (kPi * d * d);
}

// Height-correlated Smith visibility G2 / (4 n.l n.v) for alpha = roughness^2.
float envSmithVisibility(float n_dot_v, float n_dot_l, float alpha) {
  float a2 = alpha * alpha;
  float gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
  float gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
  return 0.5 / (gv + gl);
}

// `t` (about +z) turned into the frame whose z is the unit vector n (Duff et al. 2017).
vec3 envToFrame(vec3 t, vec3 n) {
  float s = n.z >= 0.0 ? 1.0 : -1.0;
  float a = -1.0 / (s + n.z);
  float b = n.x * n.y * a;
  vec3 x = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
  vec3 y = vec3(b, s + n.y * n.y * a, -n.y);
  return t.x * x + t.y * y + t.z * n;
}

#endif
