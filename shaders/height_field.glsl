// height_field.glsl: per-fragment normals from a micro-topography patch (sim::HeightPatch drawn
// by render::HeightTexture): bicubic heights with analytic partial derivatives, a TBN from the
// patch parametrisation, and a filtered path (slope-moment mips, LEAN/Toksvig style) for pixels
// larger than the patch's cells. Included (no #version of its own).
//
// Units: positions mm (workpiece frame), heights um (outward positive), slopes dimensionless
// (mm of height per mm along the surface), angles rad.
//
// Set by HeightTexture::bind (uniforms) and bound to UNIT_HEIGHT / UNIT_SLOPE_MOMENTS:
//   u_hf_kind            HF_KIND_NONE (no patch: normals pass through), HF_KIND_CYLINDRICAL,
//                        HF_KIND_PLANAR
//   u_hf_size            (cols, rows) of the patch; texel (col, row) holds offsets_um[row][col]
//   u_hf_u_range_mm      (u0, u1): columns sample u0 ... u1, both included. Cylindrical: the
//                        axial position dot(world, axis) (the world coordinate along a lattice
//                        axis, as sim's turning patches use it). Planar: arc length on the contour
//   u_hf_v_range_mm      (v0, v1): planar rows sample v0 ... v1 along the sweep direction
//   u_hf_axis_point_mm, u_hf_axis, u_hf_angle0_dir, u_hf_radius_mm
//                        cylindrical: the axis, the direction of angle 0 (unit, normal to the
//                        axis) and the nominal radius. Row r lies at angle r * 2 pi / rows,
//                        right-handed about the axis from angle0_dir, which is sim's convention
//                        (revolved_cut.h): the next lattice axis after the spindle's, so angle =
//                        atan2(y, x) about z, atan2(z, y) about x, atan2(x, z) about y.
//   u_hf_sweep_dir       planar: the unit sweep direction (rows run along it)
//   u_hf_exaggeration    display factor on every slope (1: true topography)
//   u_hf_moment_lod_max  the slope-moment texture's last mip level
//
// Entry point:
//   vec3 heightFieldNormal(vec3 world_pos_mm, vec3 geometric_normal, vec2 planar_uv_mm,
//                          vec3 planar_tangent, float footprint_mm, out float slope_variance)
//     world_pos_mm / geometric_normal: the fragment on the nominal surface and its outward unit
//     normal. planar_uv_mm / planar_tangent: for planar patches, the (u, v) and unit tangent along
//     increasing u the renderer put on the vertices (HeightTexture's planarCoordinates); ignored
//     for cylindrical patches. footprint_mm: the pixel's size on the surface (e.g.
//     max(length(dFdx(world_pos_mm)), length(dFdy(world_pos_mm)))). Returns the perturbed unit
//     normal; slope_variance receives the slope variance (dimensionless, summed over both
//     tangent directions, times exaggeration^2) of the detail the pixel averages over: add it to
//     the GGX/Beckmann alpha^2. While the footprint is under half the finer cell spacing the
//     bicubic normal alone is used (variance 0); from one cell per pixel up, the mean slope and
//     E[s^2] - E[s]^2 of the slope-moment mip at that footprint; linearly blended between.
//     E[s]^2 + variance (the mean square slope) is kept at every footprint.
//   vec3 heightFieldNormalAnisotropic(..., footprint_mm, out vec2 slope_variance, out vec3 tangent)
//     the same, with the variance per direction: x along `tangent` (the unit direction of
//     increasing column in the tangent plane: the axis on cylinders, across the feed marks; the
//     planar patch's u), y along the rows (around the axis; the planar sweep). tangent is 0
//     where the patch draws nothing (no patch, the axis).
//   The cylindrical detail fades out where |dot(geometric_normal, axis)| goes from 0.7 to 0.95:
//   end faces and the axis, where the angular parametrisation is singular, keep their normal.
//
// Pieces, usable on their own:
//   vec2 hfCylindricalCoords(vec3 world_pos_mm)     (angle_rad in [0, 2 pi), axial u_mm)
//   vec2 hfTexelCoords(vec2 patch_coords)           fractional (col, row) index of (u, angle|v)
//   vec2 hfCellSizeMm()                             (column spacing, row spacing; arc for rows
//                                                   of a cylinder at the nominal radius)
//   vec3 hfBicubic(vec2 texel)                      (height um, d/dcol, d/drow per index step):
//                                                   Catmull-Rom (sim's cubic_convolution.h),
//                                                   periodic rows on cylinders, ends held
//   float heightFieldHeight(vec3 world_pos_mm, vec2 planar_uv_mm, float footprint_mm)
//                                                   the height (um) a pixel sees: bicubic while
//                                                   cells are over two pixels, the mean of the
//                                                   heights under the pixel (the mip levels) from
//                                                   one cell per pixel up, blended between
//   vec3 hfPerturb(vec3 n, vec3 t, vec3 b, vec2 slopes)
//                                                   normal of height slopes (along t, along b)
//   float heightFieldRa(vec3 world_pos_mm, float footprint_mm)
//                                                   the local Ra (um) of a cylindrical patch's
//                                                   roughness map (HeightTexture::setRoughnessMap)
//                                                   averaged over the pixel (its mip levels);
//                                                   -1 where the patch has no map
#ifndef DEXTWIN_HEIGHT_FIELD_GLSL
#define DEXTWIN_HEIGHT_FIELD_GLSL

#include "common.glsl"

#define HF_KIND_NONE 0
#define HF_KIND_CYLINDRICAL 1
#define HF_KIND_PLANAR 2

uniform int u_hf_kind;
uniform ivec2 u_hf_size;
uniform vec2 u_hf_u_range_mm;
uniform vec2 u_hf_v_range_mm;
uniform vec3 u_hf_axis_point_mm;
uniform vec3 u_hf_axis;
uniform vec3 u_hf_angle0_dir;
uniform float u_hf_radius_mm;
uniform vec3 u_hf_sweep_dir;
uniform float u_hf_exaggeration;
uniform float u_hf_moment_lod_max;
// R32F offsets in um, (cols x rows); level 0 read with texelFetch (bicubic), the box-filtered
// mip levels by heightFieldHeight.
layout(binding = UNIT_HEIGHT) uniform sampler2D u_hf_heights;
// RGBA32F (E[s_col], E[s_row], E[s_col^2], E[s_row^2]) of the dimensionless slopes along columns
// and rows, with a full box-filtered mip chain (trilinear).
layout(binding = UNIT_SLOPE_MOMENTS) uniform sampler2D u_hf_slope_moments;
// The local Ra map: (cols, rows) over the axial range u_ra_map_u_range_mm (both ends sampled)
// and all angles (row r at r * 2 pi / rows, as the patch's rows); R32F um with box mips.
uniform int u_ra_map_present;
uniform ivec2 u_ra_map_size;
uniform vec2 u_ra_map_u_range_mm;
layout(binding = UNIT_RA_MAP) uniform sampler2D u_ra_map;

vec2 hfCylindricalCoords(vec3 world_pos_mm) {
  const vec3 r = world_pos_mm - u_hf_axis_point_mm;
  const vec3 side = cross(u_hf_axis, u_hf_angle0_dir);
  float angle = atan(dot(r, side), dot(r, u_hf_angle0_dir));
  if (angle < 0.0) angle += kTwoPi;
  return vec2(angle, dot(world_pos_mm, u_hf_axis));
}

vec2 hfCellSizeMm() {
  const float du = (u_hf_u_range_mm.y - u_hf_u_range_mm.x) / float(max(u_hf_size.x - 1, 1));
  if (u_hf_kind == HF_KIND_CYLINDRICAL) {
    return vec2(du, kTwoPi * u_hf_radius_mm / float(u_hf_size.y));
  }
  return vec2(du, (u_hf_v_range_mm.y - u_hf_v_range_mm.x) / float(max(u_hf_size.y - 1, 1)));
}

// patch_coords: (u_mm, angle_rad) for cylinders, (u_mm, v_mm) for planar patches.
vec2 hfTexelCoords(vec2 patch_coords) {
  const float col = (patch_coords.x - u_hf_u_range_mm.x) / (u_hf_u_range_mm.y - u_hf_u_range_mm.x) *
                    float(u_hf_size.x - 1);
  float row;
  if (u_hf_kind == HF_KIND_CYLINDRICAL) {
    row = patch_coords.y / kTwoPi * float(u_hf_size.y);
  } else {
    row = (patch_coords.y - u_hf_v_range_mm.x) / (u_hf_v_range_mm.y - u_hf_v_range_mm.x) *
          float(u_hf_size.y - 1);
  }
  return vec2(col, row);
}

// Catmull-Rom weights (Keys, a = -1/2) at fraction s, and their derivatives.
void hfCubicWeights(float s, out vec4 w, out vec4 dw) {
  const float s2 = s * s, s3 = s2 * s;
  w = vec4(-0.5 * s3 + s2 - 0.5 * s, 1.5 * s3 - 2.5 * s2 + 1.0, -1.5 * s3 + 2.0 * s2 + 0.5 * s,
           0.5 * s3 - 0.5 * s2);
  dw = vec4(-1.5 * s2 + 2.0 * s - 0.5, 4.5 * s2 - 5.0 * s, -4.5 * s2 + 4.0 * s + 0.5,
            1.5 * s2 - s);
}

vec3 hfBicubic(vec2 texel) {
  const int cols = u_hf_size.x, rows = u_hf_size.y;
  const bool periodic_rows = u_hf_kind == HF_KIND_CYLINDRICAL;
  // Outside the sampled range the end sample is held (as sim's cubicConvolution): no slope.
  const vec2 hi = vec2(float(cols - 1), periodic_rows ? 1e30 : float(rows - 1));
  const vec2 clamped = clamp(texel, vec2(0.0), hi);
  const vec2 inside = vec2(equal(clamped, texel));
  const vec2 base = floor(clamped);
  const vec2 s = clamped - base;
  vec4 wx, dwx, wy, dwy;
  hfCubicWeights(s.x, wx, dwx);
  hfCubicWeights(s.y, wy, dwy);
  const int c0 = int(base.x), r0 = int(base.y);
  vec3 result = vec3(0.0);
  for (int j = 0; j < 4; ++j) {
    int row = r0 - 1 + j;
    row = periodic_rows ? (row + rows) % rows : clamp(row, 0, rows - 1);
    vec4 h;
    for (int i = 0; i < 4; ++i) {
      h[i] = texelFetch(u_hf_heights, ivec2(clamp(c0 - 1 + i, 0, cols - 1), row), 0).r;
    }
    result += vec3(wy[j] * dot(wx, h), wy[j] * dot(dwx, h), dwy[j] * dot(wx, h));
  }
  return vec3(result.x, result.yz * inside);
}

vec3 hfPerturb(vec3 n, vec3 t, vec3 b, vec2 slopes) {
  // The surface gradient g in the tangent plane with dot(g, t) = slopes.x, dot(g, b) = slopes.y
  // (t and b unit, need not be orthogonal): g = c.x t + c.y b with Gram matrix G c = slopes.
  const float tb = dot(t, b);
  const float det = 1.0 - tb * tb;
  if (det < 1e-6) return n;
  const vec2 c = vec2(slopes.x - tb * slopes.y, slopes.y - tb * slopes.x) / det;
  return normalize(n - c.x * t - c.y * b);
}

float heightFieldHeight(vec3 world_pos_mm, vec2 planar_uv_mm, float footprint_mm) {
  if (u_hf_kind == HF_KIND_NONE) return 0.0;
  const vec2 coords =
      u_hf_kind == HF_KIND_CYLINDRICAL ? hfCylindricalCoords(world_pos_mm).yx : planar_uv_mm;
  const vec2 texel = hfTexelCoords(coords);
  const vec2 cell_mm = hfCellSizeMm();
  const float lod = log2(max(footprint_mm / cell_mm.x, footprint_mm / cell_mm.y));
  const float blend = clamp(lod + 1.0, 0.0, 1.0);
  float h = 0.0;
  if (blend < 1.0) h = hfBicubic(texel).x;
  if (blend > 0.0) {
    const float filtered =
        textureLod(u_hf_heights, (texel + 0.5) / vec2(u_hf_size), max(lod, 0.0)).r;
    h = mix(h, filtered, blend);
  }
  return h;
}

float heightFieldRa(vec3 world_pos_mm, float footprint_mm) {
  if (u_hf_kind != HF_KIND_CYLINDRICAL || u_ra_map_present == 0) return -1.0;
  const vec2 angle_u = hfCylindricalCoords(world_pos_mm);
  const vec2 size = vec2(u_ra_map_size);
  const float span = u_ra_map_u_range_mm.y - u_ra_map_u_range_mm.x;
  const float col = (angle_u.y - u_ra_map_u_range_mm.x) / span * (size.x - 1.0);
  const float row = angle_u.x / kTwoPi * size.y;
  const vec2 cell_mm = vec2(span / (size.x - 1.0), kTwoPi * u_hf_radius_mm / size.y);
  const float lod = max(log2(max(footprint_mm / cell_mm.x, footprint_mm / cell_mm.y)), 0.0);
  return textureLod(u_ra_map, (vec2(col, row) + 0.5) / size, lod).r;
}

vec3 heightFieldNormalAnisotropic(vec3 world_pos_mm, vec3 geometric_normal, vec2 planar_uv_mm,
                                  vec3 planar_tangent, float footprint_mm,
                                  out vec2 slope_variance, out vec3 tangent) {
  slope_variance = vec2(0.0);
  const vec3 n = normalize(geometric_normal);
  tangent = vec3(0.0);
  if (u_hf_kind == HF_KIND_NONE) return n;

  vec2 patch_coords;
  vec3 t_col, t_row;  // unit surface directions of increasing column and row index
  float fade = 1.0;
  if (u_hf_kind == HF_KIND_CYLINDRICAL) {
    const vec2 angle_u = hfCylindricalCoords(world_pos_mm);
    patch_coords = vec2(angle_u.y, angle_u.x);
    const vec3 r = world_pos_mm - u_hf_axis_point_mm;
    const vec3 radial = r - u_hf_axis * dot(r, u_hf_axis);
    const float radial_len = length(radial);
    if (radial_len < 1e-6) return n;
    t_col = u_hf_axis;
    t_row = cross(u_hf_axis, radial / radial_len);
    fade = 1.0 - smoothstep(0.7, 0.95, abs(dot(n, u_hf_axis)));
  } else {
    patch_coords = planar_uv_mm;
    t_col = planar_tangent;
    t_row = u_hf_sweep_dir;
  }
  if (fade <= 0.0) return n;
  // Into the tangent plane of the shaded normal.
  t_col = t_col - n * dot(n, t_col);
  t_row = t_row - n * dot(n, t_row);
  if (dot(t_col, t_col) < 1e-12 || dot(t_row, t_row) < 1e-12) return n;
  t_col = normalize(t_col);
  t_row = normalize(t_row);
  tangent = t_col;

  const vec2 texel = hfTexelCoords(patch_coords);
  const vec2 cell_mm = hfCellSizeMm();
  // Mip level whose cells match the footprint, by the coarser of the two directions.
  const float lod = log2(max(footprint_mm / cell_mm.x, footprint_mm / cell_mm.y));
  const float blend = clamp(lod + 1.0, 0.0, 1.0);

  vec2 slopes = vec2(0.0);
  if (blend < 1.0) {
    const vec3 h = hfBicubic(texel);
    slopes = 1e-3 * h.yz / cell_mm;  // um per index step -> mm per mm
  }
  if (blend > 0.0) {
    const vec2 st = (texel + 0.5) / vec2(u_hf_size);
    const vec4 m = textureLod(u_hf_slope_moments, st, clamp(lod, 0.0, u_hf_moment_lod_max));
    const vec2 variance = max(m.zw - m.xy * m.xy, vec2(0.0));
    slopes = mix(slopes, m.xy, blend);
    slope_variance = blend * variance;
  }
  const float scale = fade * u_hf_exaggeration;
  slope_variance *= scale * scale;
  return hfPerturb(n, t_col, t_row, scale * slopes);
}

vec3 heightFieldNormal(vec3 world_pos_mm, vec3 geometric_normal, vec2 planar_uv_mm,
                       vec3 planar_tangent, float footprint_mm, out float slope_variance) {
  vec2 variance;
  vec3 tangent;
  const vec3 n = heightFieldNormalAnisotropic(world_pos_mm, geometric_normal, planar_uv_mm,
                                              planar_tangent, footprint_mm, variance, tangent);
  slope_variance = variance.x + variance.y;
  return n;
}

#endif
