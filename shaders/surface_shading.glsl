// surface_shading.glsl: the workpiece's look, shared by the forward pass (surface.frag) and the
// deferred one (surface_deferred.frag), which differ only in where a pixel's surface comes from.
// One view per variant (exactly one VIEW_* is defined):
//   VIEW_METAL      the paper's look: Blinn-Phong highlights of directional lights (the
//                   environment's bright areas) plus the environment's reflection, both tinted
//                   by the metal's Fresnel; a bare metal has no diffuse lobe (u_ambient and
//                   u_diffuse are 0 on cut metal), oxides and scale may have one (default)
//   VIEW_PBR        Cook-Torrance: anisotropic GGX distribution, height-correlated Smith
//                   visibility, Schlick Fresnel with the metal's F0. With an environment it is
//                   the only light (its bright areas are lit by the map itself), by a split sum
//                   whose map is read through the lobe's own shape (environment_lobe.glsl)
//                   and the compact sources as disc lights; without one, the lights and a sky
//   VIEW_TOOL       each (tool, tooth) in its own colour, simply lit
//   VIEW_HEIGHT     the micro-topography height as colour (the paper's red map)
//   VIEW_NORMALS    the shading normal as RGB (world axes, n * 0.5 + 0.5)
//   VIEW_ROUGHNESS  Ra of the surface as a heat map over a legend range: the local Ra of the
//                   patch's roughness map where it has one, else the material's Ra
// and optional features, compiled in only where a scene needs them:
//   ENVIRONMENT     a prefiltered environment map (environment.glsl) and the compact sources
//                   taken out of it (a lamp, the sun) as disc lights; else a built-in sky
//   NOISE           gradient-noise normal perturbation (noise.glsl)
//   HEIGHT_FIELD    normals from the micro-topography patch (height_field.glsl)
// Sub-pixel normal variation (noise octaves and height-field slopes finer than a pixel) is
// folded into the roughness instead of being sampled, so the frame does not sparkle or moire:
// a slope variance s2 along a direction adds 2 s2 to alpha^2 along it (Beckmann's relation, as
// LEAN mapping uses it). Height fields know the direction: the variance across feed marks and
// grooves is far larger than along them, so turned and ground faces get an anisotropic lobe
// whose tangent follows the patch, and the filtered look tends to the resolved one's mean.
//
// Entry point: vec4 shadeSurface(SurfaceSample s), the pixel's display colour (sRGB, alpha 1).
// Included (no #version of its own).
#ifndef DEXTWIN_SURFACE_SHADING_GLSL
#define DEXTWIN_SURFACE_SHADING_GLSL

#include "common.glsl"
#include "tonemap.glsl"
#include "colormap.glsl"
#ifdef ENVIRONMENT
#include "environment.glsl"
#include "environment_lobe.glsl"
#endif
#ifdef NOISE
#include "noise.glsl"
#endif
#ifdef HEIGHT_FIELD
#include "height_field.glsl"
#endif

// What a pixel sees of the surface.
struct SurfaceSample {
  vec3 position_mm;    // relative to the camera target
  vec3 normal;         // towards the viewer's side (flipped on back faces), need not be unit
  vec2 patch_uv_mm;    // planar height patches only
  vec3 patch_tangent;  // planar height patches only, need not be unit (else 0)
  float footprint_mm;  // the pixel's width on the surface: what finer detail is filtered against
  float occlusion;     // of the ambient light, 0..1 (1: open; ambient_occlusion.glsl)
};

// The part of a lobe's environment light that an ambient occlusion leaves (Lagarde & de
// Rousiers 2014, "Moving Frostbite to PBR", listing 26): near the normal the specular lobe sees
// what the diffuse would; at grazing views and for smooth lobes less of it is blocked.
float specularOcclusion(float n_dot_v, float occlusion, float alpha) {
  return clamp(pow(n_dot_v + occlusion, exp2(-16.0 * alpha - 1.0)) - 1.0 + occlusion, 0.0, 1.0);
}

// Frame.
uniform vec3 u_target_mm;    // the camera target, world
uniform vec3 u_eye_rel_mm;   // the eye, relative to the target
uniform float u_exposure = 1.0;  // @range(0.05, 8) @label("Exposure") @frame
const int kMaxLights = 4;
uniform int u_light_count = 0;
uniform vec3 u_light_dir[kMaxLights];    // towards the light, unit, world
uniform vec3 u_light_color[kMaxLights];  // linear radiance
#ifdef ENVIRONMENT
// The environment's compact sources (a lamp, the sun), taken out of its map as disc lights:
// direction (unit, world), irradiance at normal incidence, angular radius (rad).
const int kMaxSources = 2;
uniform int u_source_count = 0;
uniform vec3 u_source_dir[kMaxSources];
uniform vec3 u_source_color[kMaxSources];
uniform float u_source_radius[kMaxSources];
#endif

// Material (material.h). Every annotated uniform without @frame is a material parameter: the
// service lists and sets it per material (its name without "u_"); the renderer sets it from the
// Material field of that name where there is one, else from what was set, else this default.
uniform vec3 u_base_color = vec3(0.5);  // @color @label("Base colour (Phong diffuse, tool view), linear RGB")
uniform vec3 u_tag_color = vec3(0.5);   // @color @label("Colour in the by-tool view, linear RGB")
uniform float u_ambient = 0.0;          // @range(0, 1) @label("Ambient factor (metal view: oxide or scale; 0 on bare metal)")
uniform float u_diffuse = 0.0;          // @range(0, 1) @label("Diffuse factor (metal view: oxide or scale; 0 on bare metal)")
uniform float u_specular = 1.0;         // @range(0, 4) @label("Highlight factor (metal view)")
uniform float u_shininess = 60.0;       // @range(1, 2000) @label("Blinn-Phong exponent (metal view)")
uniform float u_reflection = 1.0;       // @range(0, 1) @label("Environment reflection (metal view)")
uniform vec3 u_f0 = vec3(0.56, 0.57, 0.58);  // @color @label("Reflectance at normal incidence F0 (pbr view), linear RGB")
uniform float u_roughness = 0.3;        // @range(0.02, 1) @label("GGX roughness (pbr view; alpha = r^2)")
uniform vec3 u_noise_wavelength_mm = vec3(0.5);  // @range(0.001, 100) @label("Noise wavelength along x, y, z, mm (first octave)")
uniform float u_noise_amplitude = 0.0;  // @range(0, 2) @label("Noise normal slope amplitude (0: none)")
uniform int u_noise_octaves = 2;        // @range(0, 8) @label("Noise octaves")
uniform int u_noise_seed = 0;
// Analysis views.
uniform vec2 u_height_range_um = vec2(-3.0, 3.0);  // @label("Height legend, um") @frame
uniform float u_ra_um = 0.0;                        // Ra of this material's surface
uniform vec2 u_ra_range_um = vec2(0.0, 2.0);        // @label("Ra legend, um") @frame

// GGX alpha^2 from a Blinn-Phong exponent and back (alpha^2 = 2 / (s + 2)).
float alpha2FromShininess(float s) { return 2.0 / (s + 2.0); }
float shininessFromAlpha2(float a2) { return max(2.0 / max(a2, 1e-4) - 2.0, 1.0); }

#ifndef ENVIRONMENT
// Without an environment map: a soft studio gradient, brighter above.
vec3 skyRadiance(vec3 d) {
  float up = clamp(d.z * 0.5 + 0.5, 0.0, 1.0);
  return mix(vec3(0.05, 0.05, 0.055), vec3(0.9, 0.92, 0.95), up * up);
}
#endif

vec3 reflectionRadiance(vec3 r, float roughness) {
#ifdef ENVIRONMENT
  return environmentRadiance(r, roughness);
#else
  return skyRadiance(r);
#endif
}

// Anisotropic GGX (Burley 2012) in the orthonormal frame (t, b, n), alpha = (along t, along b);
// with alpha.x == alpha.y it is the isotropic GGX of alpha^2 = alpha.x^2.
float ggxD(vec3 h, vec3 t, vec3 b, vec3 n, vec2 alpha) {
  vec3 m = vec3(dot(t, h) / alpha.x, dot(b, h) / alpha.y, dot(n, h));
  float d = dot(m, m);
  return 1.0 / (kPi * alpha.x * alpha.y * d * d);
}
// Height-correlated Smith visibility G2 / (4 n.l n.v) of the same lobe (Heitz 2014).
float smithVisibility(vec3 v, vec3 l, vec3 t, vec3 b, vec3 n, vec2 alpha) {
  float n_dot_v = max(dot(n, v), 1e-4), n_dot_l = max(dot(n, l), 1e-4);
  float gv = n_dot_l * length(vec3(alpha.x * dot(t, v), alpha.y * dot(b, v), n_dot_v));
  float gl = n_dot_v * length(vec3(alpha.x * dot(t, l), alpha.y * dot(b, l), n_dot_l));
  return 0.5 / max(gv + gl, 1e-6);
}
// A unit tangent frame about the unit n: t from `tangent` (need not be unit or in the plane; 0:
// any), b = n x t.
void tangentFrame(vec3 n, vec3 tangent, out vec3 t, out vec3 b) {
  t = tangent - n * dot(n, tangent);
  if (dot(t, t) < 1e-8) t = abs(n.z) < 0.9 ? cross(vec3(0.0, 0.0, 1.0), n) : vec3(1.0, 0.0, 0.0);
  t = normalize(t - n * dot(n, t));
  b = cross(n, t);
}
vec3 schlick(vec3 f0, float v_dot_h) {
  float f = pow(1.0 - clamp(v_dot_h, 0.0, 1.0), 5.0);
  return f0 + (1.0 - f0) * f;
}

vec4 shadeSurface(SurfaceSample s) {
  vec3 world_mm = s.position_mm + u_target_mm;
  vec3 n = normalize(s.normal);
  vec3 v = normalize(u_eye_rel_mm - s.position_mm);
  float footprint_mm = s.footprint_mm;
  float occlusion = clamp(s.occlusion, 0.0, 1.0);
  // Of the sub-pixel normal variation, folded into roughness: slope variance along `tangent` (x)
  // and across it (y); tangent 0 where nothing knows a direction.
  vec2 slope_variance = vec2(0.0);
  vec3 tangent = vec3(0.0);
  float height_um = 0.0;
  bool has_height = false;

#ifdef HEIGHT_FIELD
  if (u_hf_kind != HF_KIND_NONE) {
    vec3 t = normalize(s.patch_tangent);
    vec2 hf_variance;
    n = heightFieldNormalAnisotropic(world_mm, n, s.patch_uv_mm, t, footprint_mm, hf_variance,
                                     tangent);
    slope_variance += hf_variance;
#ifdef VIEW_HEIGHT
    height_um = heightFieldHeight(world_mm, s.patch_uv_mm, footprint_mm);
#endif
    has_height = true;
  }
#endif
#ifdef NOISE
  if (u_noise_amplitude > 0.0) {
    // Noise units: first-octave cells, stretched per world axis by the wavelengths.
    float shortest_mm = min(u_noise_wavelength_mm.x, min(u_noise_wavelength_mm.y, u_noise_wavelength_mm.z));
    float gradient_variance;
    vec4 nz = fbmNoiseFiltered(world_mm / u_noise_wavelength_mm, ivec3(4096), uint(u_noise_seed),
                               u_noise_octaves, 2.0, 0.5, footprint_mm / shortest_mm,
                               gradient_variance);
    // The gradient per mm times the shortest wavelength: dimensionless, so the amplitude is a slope.
    n = perturbNormal(n, nz.yzw / u_noise_wavelength_mm * shortest_mm, u_noise_amplitude);
    // gradient_variance is per axis; the slope's is the amplitude squared times it.
    slope_variance += vec2(u_noise_amplitude * u_noise_amplitude * gradient_variance);
  }
#endif

  vec3 color;
#if defined(VIEW_NORMALS)
  return vec4(n * 0.5 + 0.5, 1.0);
#elif defined(VIEW_HEIGHT)
  if (has_height) {
    float t = (height_um - u_height_range_um.x) / max(u_height_range_um.y - u_height_range_um.x, 1e-6);
    color = heightRamp(t);
  } else {
    color = vec3(0.08) * (0.4 + 0.6 * max(dot(n, normalize(vec3(0.3, -0.5, 0.8))), 0.0));
  }
  return vec4(linearToSrgb(color), 1.0);
#elif defined(VIEW_ROUGHNESS)
  {
    float lit = 0.45 + 0.55 * max(dot(n, normalize(vec3(0.3, -0.5, 0.8))), 0.0);
    // The local Ra where the patch has a map, else the material's one figure.
    float ra = u_ra_um;
#ifdef HEIGHT_FIELD
    if (u_hf_kind != HF_KIND_NONE) {
      float local_ra = heightFieldRa(world_mm, footprint_mm);
      if (local_ra >= 0.0) ra = local_ra;
    }
#endif
    float t = (ra - u_ra_range_um.x) / max(u_ra_range_um.y - u_ra_range_um.x, 1e-6);
    color = (ra > 0.0 ? heatRamp(t) : vec3(0.12)) * lit;
    return vec4(linearToSrgb(color), 1.0);
  }
#elif defined(VIEW_TOOL)
  // A false-colour view: each tag's colour simply lit and clamped, not tone-mapped (a tone
  // curve's shoulder would desaturate it and bring tags' colours together).
  color = u_tag_color * 0.16;  // a fixed ambient: the materials' is the metal view's
  for (int i = 0; i < u_light_count; ++i)
    color += u_tag_color * u_light_color[i] * max(dot(n, u_light_dir[i]), 0.0) * 0.8;
  return vec4(linearToSrgb(color * u_exposure), 1.0);
#elif defined(VIEW_PBR)
  {
    float rough = max(u_roughness, 0.02);
    float base_a2 = rough * rough * rough * rough;
    vec2 alpha = sqrt(clamp(base_a2 + 2.0 * slope_variance, 1e-4, 1.0));
    vec3 t, b;
    tangentFrame(n, tangent, t, b);
    float n_dot_v = max(dot(n, v), 1e-4);
    // The DFG table is isotropic: read it with the lobe's mean width.
    float rough_eff = sqrt(0.5 * (alpha.x + alpha.y));
    color = vec3(0.0);
#ifdef ENVIRONMENT
    // Anisotropy by a bent normal (McAuley 2015, as Filament does): the reflection turns
    // towards the plane across the grooves (the smooth direction), which stretches the
    // environment's reflection across them as a brushed or turned surface does.
    float anisotropy = (alpha.x - alpha.y) / (alpha.x + alpha.y);  // > 0: rough along t
    vec3 groove = anisotropy >= 0.0 ? b : t;
    vec3 across = cross(groove, v);
    vec3 n_aniso = cross(across, groove);
    float bend = abs(anisotropy) * clamp(5.0 * rough_eff, 0.0, 1.0);
    vec3 n_bent = dot(n_aniso, n_aniso) > 1e-8 ? normalize(mix(n, normalize(n_aniso), bend)) : n;
    // The map through the lobe's shape about that normal (environment_lobe.glsl): narrower
    // across the plane of incidence than along it, cut by the horizon.
    vec2 dfg = environmentDfg(n_dot_v, rough_eff);
    color += environmentLobeRadiance(v, n_bent, rough_eff) * (u_f0 * dfg.x + dfg.y) *
             specularOcclusion(n_dot_v, occlusion, rough_eff * rough_eff);
    // The sources through the same lobe, widened by each disc: its half-vectors spread over
    // half its angular radius, which adds (radius / 2)^2 to alpha^2 in each direction.
    for (int i = 0; i < u_source_count; ++i) {
      vec3 l = u_source_dir[i];
      float n_dot_l = dot(n, l);
      if (n_dot_l <= 0.0) continue;
      vec3 h = normalize(l + v);
      float spread = 0.5 * u_source_radius[i];
      vec2 a = sqrt(min(alpha * alpha + spread * spread, vec2(1.0)));
      color += ggxD(h, t, b, n, a) * smithVisibility(v, l, t, b, n, a) *
               schlick(u_f0, dot(v, h)) * u_source_color[i] * n_dot_l;
    }
#else
    for (int i = 0; i < u_light_count; ++i) {
      vec3 l = u_light_dir[i];
      float n_dot_l = dot(n, l);
      if (n_dot_l <= 0.0) continue;
      vec3 h = normalize(l + v);
      vec3 spec = ggxD(h, t, b, n, alpha) * smithVisibility(v, l, t, b, n, alpha) *
                  schlick(u_f0, dot(v, h));
      color += spec * u_light_color[i] * n_dot_l;
    }
    color += skyRadiance(reflect(-v, n)) * schlick(u_f0, n_dot_v) *
             specularOcclusion(n_dot_v, occlusion, rough * rough);
#endif
  }
#else  // VIEW_METAL
  {
    // The isotropic equivalent of the filtered lobe: alpha^2 plus the mean of the two variances
    // twice over.
    float shininess = shininessFromAlpha2(alpha2FromShininess(u_shininess) + slope_variance.x +
                                          slope_variance.y);
    // Normalised so that a filtered (wider) highlight keeps its energy.
    float s_norm = (shininess + 8.0) / (u_shininess + 8.0);
#ifdef ENVIRONMENT
    vec3 ambient = environmentIrradiance(n);
#else
    vec3 ambient = vec3(1.0);
#endif
    color = u_base_color * u_ambient * ambient * occlusion;
    for (int i = 0; i < u_light_count; ++i) {
      vec3 l = u_light_dir[i];
      float n_dot_l = dot(n, l);
      if (n_dot_l <= 0.0) continue;
      vec3 h = normalize(l + v);
      color += u_light_color[i] *
               (u_base_color * u_diffuse * n_dot_l +
                schlick(u_f0, dot(v, h)) *
                    (u_specular * s_norm * pow(max(dot(n, h), 0.0), shininess)));
    }
    float alpha = sqrt(alpha2FromShininess(shininess));
    float n_dot_v = max(dot(n, v), 0.0);
    color += u_reflection * reflectionRadiance(reflect(-v, n), sqrt(alpha)) *
             schlick(u_f0, n_dot_v) * specularOcclusion(n_dot_v, occlusion, alpha);
  }
#endif
  return vec4(displayColor(color, u_exposure), 1.0);
}

#endif
