// HeightTexture: a micro-topography patch (sim::HeightPatch) on the GPU for per-fragment normals
// (shaders/height_field.glsl): its heights as an R32F texture and the mip chain of its slope
// moments, with the uniforms that describe the patch.
//
// - Cylindrical patches: row r at angle r * 2 pi / rows right-handed about `axis` from
//   cylinderAngleZero(axis) (sim's convention); columns at the axial position dot(world, axis).
// - Heights: width = cols, height = rows, the float offsets in um as they are (no clamping,
//   no normalisation); level 0 read with texelFetch (bicubic), a box-filtered mip chain
//   (glGenerateTextureMipmap) for the mean height under a pixel; GL_REPEAT along rows (angles) for
//   a cylindrical patch, clamped along columns and along planar rows.
// - Slope moments: RGBA32F (E[s_col], E[s_row], E[s_col^2], E[s_row^2]) of the dimensionless
//   slopes (mm of height per mm) along columns and rows, level 0 from central differences (the
//   Catmull-Rom derivative at the samples; arc length at the nominal radius along angles), each
//   further level the 2x2 box mean of the one before (an odd last row or column joins the last
//   box), computed on the CPU in double. The shader takes E[s^2] - E[s]^2 at the pixel's level as
//   the slope variance the pixel averages over (LEAN/Toksvig), so coarse framings do not alias.
//   Cost (release, llvmpipe, this 2-core machine under load, one thread, including upload and
//   glFinish): 48-68 ms for 359 x 1000 cells, 1.0-1.9 s for 4000 x 2000 (of which ~0.45 s is
//   llvmpipe allocating the 12-level storage). GPU memory: 4 bytes per cell
//   for heights plus 16 x 4/3 bytes per cell for the moments (4000 x 2000: 32 + 171 MB).
//   Mips are square-box: cells much longer along one direction (a 359-row cylinder of 25 mm
//   radius has 0.44 mm arcs against 0.014 mm axial steps) are averaged at the level of the finer
//   direction's footprint in both, so detail along the coarse one is folded into variance early.
// - Roughness map (optional, setRoughnessMap): a cylindrical patch's local Ra (sim::RoughnessMap)
//   as an R32F texture with box mips, for the roughness view: the mean local Ra a pixel covers.
//
// Needs the context current (egl_context.h); the textures belong to it (gl_object.h).
#pragma once

#include "dextwin/render/error.h"
#include "dextwin/sim/topography/height_patch.h"
#include "dextwin/sim/topography/local_roughness.h"
#include "gl_object.h"

namespace dextwin::render {

// Where a world point lies on a planar patch: the coordinates the renderer puts on the vertices
// of a planar face for height_field.glsl (planar_uv_mm, planar_tangent).
struct PlanarCoordinates {
  double u_mm = 0;  // arc length along the contour of its closest point
  double v_mm = 0;  // position along sweep_dir (world = origin + contour(u) + v sweep_dir)
  sim::Vec3 tangent{1, 0, 0};  // unit, workpiece frame: along increasing u at that point
  double distance_mm = 0;      // from the point's profile-plane position to the contour
};

// The closest point on the contour polyline of a planar patch (the profile-plane position found
// along sweep_dir, which need not be normal to the plane). `patch` must be planar with at least
// two contour points and a non-degenerate frame (what HeightTexture::create checks).
PlanarCoordinates planarCoordinates(const sim::HeightPatch& patch, const sim::Vec3& world_mm);

// The direction of angle 0 of a cylindrical patch about its unit axis, sim's convention: the
// lattice axis after the axis' largest component (x for z, y for x, z for y), made normal to it.
sim::Vec3 cylinderAngleZero(const sim::Vec3& axis);

class HeightTexture {
 public:
  // Texture units, as fixed in shaders/common.glsl.
  static constexpr GLuint kHeightUnit = 2;        // UNIT_HEIGHT
  static constexpr GLuint kSlopeMomentsUnit = 3;  // UNIT_SLOPE_MOMENTS
  static constexpr GLuint kRoughnessMapUnit = 7;  // UNIT_RA_MAP

  // Uploads `patch`. Errors name the field and value: rows / cols (too few, beyond the context's
  // texture size), offsets_um (size mismatch, a non-finite value and its index), u0_mm / u1_mm,
  // v0_mm / v1_mm, nominal_radius_mm, axis, contour_mm, profile_x / profile_y, sweep_dir.
  static Result<HeightTexture> create(const sim::HeightPatch& patch);

  HeightTexture(HeightTexture&&) noexcept = default;
  HeightTexture& operator=(HeightTexture&&) noexcept = default;

  // Binds the textures to kHeightUnit / kSlopeMomentsUnit and sets the u_hf_* uniforms of
  // height_field.glsl on `program` (glProgramUniform*; uniforms the program lacks are skipped).
  void bind(GLuint program) const;

  // Uploads the local Ra over this (cylindrical) patch, which the roughness view then shows per
  // region instead of the material's one figure. Errors name the field and value: a planar
  // patch, rows / cols (fewer than 2 columns or 1 row, beyond the texture size, a size mismatch
  // with ra_um), u0_mm / u1_mm (not finite, not increasing), a negative or non-finite value and
  // its index.
  Status setRoughnessMap(const sim::RoughnessMap& map);
  bool hasRoughnessMap() const { return static_cast<bool>(ra_map_); }
  // The display factor on every slope (and on slope variance, squared). Default 1.
  void setExaggeration(float factor) { exaggeration_ = factor; }
  float exaggeration() const { return exaggeration_; }

  bool planar() const { return kind_ == 2; }  // else cylindrical
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  int momentLevels() const { return levels_; }
  GLuint heightTexture() const { return heights_.get(); }
  GLuint slopeMomentsTexture() const { return moments_.get(); }

 private:
  HeightTexture() = default;

  Texture heights_;
  Texture moments_;
  Texture ra_map_;
  int ra_map_rows_ = 0, ra_map_cols_ = 0;
  float ra_map_u_range_mm_[2] = {0, 0};
  int rows_ = 0, cols_ = 0, levels_ = 0;
  float exaggeration_ = 1.0f;
  // Uniform values (float, as the shader takes them).
  int kind_ = 0;
  float u_range_mm_[2] = {0, 0}, v_range_mm_[2] = {0, 0};
  float axis_point_mm_[3] = {0, 0, 0}, axis_[3] = {0, 0, 1}, angle0_[3] = {1, 0, 0};
  float radius_mm_ = 0;
  float sweep_dir_[3] = {0, 0, 1};
};

}  // namespace dextwin::render
