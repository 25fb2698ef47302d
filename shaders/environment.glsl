// environment.glsl: image-based lighting from an Environment (render/environment.h): radiance
// prefiltered by roughness, diffuse irradiance (SH9) and the split-sum DFG table.
//
// Included (no #version of its own; includes common.glsl). Environment::bind(program) binds the
// textures to UNIT_ENVIRONMENT / UNIT_DFG and sets the u_env_* uniforms. Roughness is
// perceptual: GGX's alpha is roughness^2, as in the surface shader.
//
// Direction -> texel (world z-up, the machine frame), the convention of Blender and of Poly
// Haven's HDRIs. A unit direction d has the azimuth phi = atan(d.y, d.x) in [-pi, pi] and the
// polar angle theta = acos(d.z) in [0, pi]:
//   u = 0.5 - phi / (2 pi)  u = 0.5 looks along +x, 0.25 along +y, 0.75 along -y; u = 0 and 1
//                           both look along -x: the wrap, seam-free through GL_REPEAT in u
//   v = theta / pi          v = 0 is the zenith (+z, the image's top row), v = 1 the nadir (-z)
// so an equirectangular image's centre column looks along +x, its top row straight up, and the
// image reads left to right as the view turns to the left (from +y towards -y through +x seen
// from inside, as a photograph of the room would).
// Every read uses an explicit LOD (textureLod): implicit derivatives jump where u wraps from 1
// to 0 and would pick the coarsest level along a seam.
#ifndef DEXTWIN_ENVIRONMENT_GLSL
#define DEXTWIN_ENVIRONMENT_GLSL

// kPi, kTwoPi, UNIT_ENVIRONMENT, UNIT_DFG:
#include "common.glsl"

// Level k of u_env_radiance is prefiltered for roughness k / u_env_max_lod.
layout(binding = UNIT_ENVIRONMENT) uniform sampler2D u_env_radiance;
// RG: the split-sum scale (x) and bias (y) of F0 over (N.V, roughness), texel centres on 0 and 1.
layout(binding = UNIT_DFG) uniform sampler2D u_env_dfg;
uniform float u_env_max_lod;    // radiance levels - 1
uniform float u_env_intensity;  // scale on every radiance and irradiance read
uniform vec3 u_env_sh[9];       // irradiance SH9 (cosine-convolved, / pi), before u_env_intensity
// The frame's choices. The rotation turns the map about world +z as Blender's Mapping node (type
// Point) does with the same Z angle: the world direction d reads the map at Rz(angle) d.
uniform float u_env_rotation_deg = 0.0;  // @range(-180, 180) @label("Environment rotation about z, degrees") @frame
uniform float u_env_strength = 1.0;      // @range(0, 16) @label("Environment strength") @frame

// A world direction in the map's frame (u_env_rotation_deg applied).
vec3 environmentMapDirection(vec3 world) {
  float a = radians(u_env_rotation_deg);
  float c = cos(a), s = sin(a);
  return vec3(c * world.x - s * world.y, s * world.x + c * world.y, world.z);
}

// The (u, v) of a direction (need not be unit length; the poles read u = 0.5).
vec2 environmentUv(vec3 direction) {
  vec3 d = normalize(direction);
  float phi = (abs(d.x) + abs(d.y) > 0.0) ? atan(d.y, d.x) : 0.0;
  return vec2(0.5 - phi / kTwoPi, acos(clamp(d.z, -1.0, 1.0)) / kPi);
}

// The unit direction of (u, v): the inverse of environmentUv.
vec3 environmentDirection(vec2 uv) {
  float phi = (0.5 - uv.x) * kTwoPi;
  float theta = uv.y * kPi;
  return vec3(sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta));
}

// Radiance arriving from the world `direction`, prefiltered for a GGX lobe of `roughness` (0 = mirror).
vec3 environmentRadiance(vec3 direction, float roughness) {
  float lod = clamp(roughness, 0.0, 1.0) * u_env_max_lod;
  return textureLod(u_env_radiance, environmentUv(environmentMapDirection(direction)), lod).rgb *
         (u_env_intensity * u_env_strength);
}

// The cosine-weighted mean radiance over the hemisphere around the unit world normal (irradiance / pi):
// a Lambertian surface of albedo a reflects a * environmentIrradiance(n).
vec3 environmentIrradiance(vec3 world_n) {
  vec3 n = environmentMapDirection(world_n);
  vec3 e = u_env_sh[0] * 0.282095;
  e += u_env_sh[1] * (0.488603 * n.y) + u_env_sh[2] * (0.488603 * n.z) +
       u_env_sh[3] * (0.488603 * n.x);
  e += u_env_sh[4] * (1.092548 * n.x * n.y) + u_env_sh[5] * (1.092548 * n.y * n.z) +
       u_env_sh[6] * (0.315392 * (3.0 * n.z * n.z - 1.0)) +
       u_env_sh[7] * (1.092548 * n.x * n.z) + u_env_sh[8] * (0.546274 * (n.x * n.x - n.y * n.y));
  return max(e, vec3(0.0)) * (u_env_intensity * u_env_strength);
}

// The split-sum DFG term: (scale, bias) with specular albedo = f0 * scale + bias (F90 = 1),
// for GGX with height-correlated Smith visibility and Schlick Fresnel.
vec2 environmentDfg(float n_dot_v, float roughness) {
  float size = float(textureSize(u_env_dfg, 0).x);
  vec2 uv = (clamp(vec2(n_dot_v, roughness), 0.0, 1.0) * (size - 1.0) + 0.5) / size;
  return textureLod(u_env_dfg, uv, 0.0).rg;
}

// Split-sum specular reflection of the environment: prefiltered radiance along the mirror
// direction times the DFG term. n, v: unit normal and unit direction towards the eye.
vec3 environmentSpecular(vec3 n, vec3 v, vec3 f0, float roughness) {
  float n_dot_v = clamp(dot(n, v), 1e-4, 1.0);
  vec2 dfg = environmentDfg(n_dot_v, roughness);
  return environmentRadiance(reflect(-v, n), roughness) * (f0 * dfg.x + dfg.y);
}

#endif
