// environment_lobe.glsl: the environment's light through a GGX lobe of the shape the view gives
// it, for the pbr view's split sum.
//
// The split sum reads the prefiltered map once, along one direction, with a lobe made for
// n = v = r: round, and centred on the mirror direction. Seen away from the normal a real lobe
// is neither: it narrows across the plane of incidence, the horizon cuts it, and on a turned or
// ground face it stretches across the grooves. In a room whose light changes fast with
// elevation that is tens of levels (interior.exr: a milled floor seen 27 degrees above its
// plane reads 33 levels too bright, the part's vertical walls 15 to 20 too dark).
//
// So the lobe is sampled, sparsely (filtered importance sampling, Colbert & Krivanek 2007, GPU
// Gems 3 ch. 20): a few fixed directions drawn from the distribution of visible normals of the
// GGX (Heitz 2018, "Sampling the GGX Distribution of Visible Normals"), each a read of the
// prefiltered map (a round lobe of its own about that direction), weighted by G2 / G1(v)
// (height-correlated Smith), the rest of the estimator when directions are drawn that way. The mean is normalised by the
// weights: the result is the lobe's mean radiance, which the DFG term then scales exactly as
// before, so a uniform map is still reflected exactly. The taps are the same for every pixel: no
// noise, and nothing to flicker.
//
// Included after environment.glsl (no #version of its own).
#ifndef DEXTWIN_ENVIRONMENT_LOBE_GLSL
#define DEXTWIN_ENVIRONMENT_LOBE_GLSL

// Two reads along the plane of incidence, kEnvLobeTapOffset either side of the centre of the
// visible normals' disc, each of the surface's own roughness: the round prefiltered lobes then
// cover one as wide across the plane as the surface's and longer along it, cut where it meets
// the horizon. Seen along the normal the lobe is round, so the two close up into one read of
// the whole lobe as the view comes within 60 degrees of the normal. Measured against a
// 400 000-sample integral of the lobe on 15 faces (a milled floor, vertical walls, tilted faces
// at roughness 0.15 to 0.55, seen as the iso view sees them; tests/bench/cycles/lobe_fit.py):
// under interior.exr the mean error falls from 9.2 to 6.2 levels of 255, under the procedural
// studio it goes from 2.9 to 3.2. Three taps (the centre too, each 0.75 as wide) reach 4.8 and
// 3.7, but each read costs about 2 ms of a 720p frame on llvmpipe.
const float kEnvLobeTapOffset = 0.35;

// Smith's Lambda of the isotropic GGX for a direction (sin, cos) from the normal.
float ggxLambda(vec2 w, float alpha) {
  float a = alpha * w.x / max(w.y, 1e-4);
  return 0.5 * (sqrt(1.0 + a * a) - 1.0);
}

// The mean radiance of the environment over the GGX lobe of perceptual `roughness` (alpha =
// roughness^2) about the unit normal n, seen from the unit direction v.
vec3 environmentLobeRadiance(vec3 v, vec3 n, float roughness) {
  float alpha = roughness * roughness;
  float n_dot_v = clamp(dot(n, v), 1e-4, 1.0);
  // The plane of incidence: (tv, n), with v on the tv side.
  vec3 tv = v - n * dot(n, v);
  float len2 = dot(tv, tv);
  if (len2 > 1e-10)
    tv *= inversesqrt(len2);
  else
    tv = abs(n.z) < 0.9 ? normalize(cross(n, vec3(0.0, 0.0, 1.0))) : vec3(1.0, 0.0, 0.0);
  vec2 vl = vec2(sqrt(max(0.0, 1.0 - n_dot_v * n_dot_v)), n_dot_v);
  // Visible normals (Heitz 2018) in that plane: the hemisphere stretched to a unit one, its
  // disc's axis in the plane, and the warp of the disc's far half.
  vec2 vh = normalize(vec2(alpha * vl.x, vl.y));
  vec2 t2 = vec2(-vh.y, vh.x);
  float s = 0.5 * (1.0 + vh.y);
  float lambda_v = ggxLambda(vl, alpha);
  // 1 from 60 degrees off the normal on, 0 along it.
  float spread = min(vl.x / 0.8660254, 1.0);
  float offset = spread * kEnvLobeTapOffset;
  vec3 sum = vec3(0.0);
  float weight = 0.0;
  for (int side = -1; side <= 1; side += 2) {
    float p2 = mix(1.0, float(side) * offset, s);
    vec2 nh = p2 * t2 + sqrt(max(0.0, 1.0 - p2 * p2)) * vh;
    vec2 h = normalize(vec2(alpha * nh.x, max(nh.y, 1e-6)));
    vec2 l = 2.0 * dot(vl, h) * h - vl;
    if (l.y <= 0.0) continue;
    // G2 / G1(v), height-correlated: the rest of the estimator for directions drawn this way.
    float w = (1.0 + lambda_v) / (1.0 + lambda_v + ggxLambda(l, alpha));
    sum += w * environmentRadiance(l.x * tv + l.y * n, roughness);
    weight += w;
  }
  if (weight > 0.0) return sum / weight;
  return environmentRadiance(reflect(-v, n), roughness);
}

#endif
