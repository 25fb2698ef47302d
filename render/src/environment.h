// Environment: the image-based lighting of a scene: radiance prefiltered by GGX roughness, a
// diffuse irradiance (SH9) and the split-sum DFG table, made from a procedural studio or an
// equirectangular image file, and bound for shaders/environment.glsl.
//
// Representation: one equirectangular RGBA16F texture whose level k is prefiltered for
// roughness k / (levels - 1) (level 0 is the image itself). Chosen over a cube map because the
// files it loads (HDR/EXR light probes) are equirectangular already, so loading needs no
// resampling pass, and because a 2D texture's mip chain is one sampler, one textureLod and one
// image store per level. The seam where the azimuth wraps is avoided by wrapping u with
// GL_REPEAT and reading every level with an explicit LOD (implicit derivatives jump across the
// wrap); each level is filtered per texel direction on the sphere, so the poles' crowding of
// texels does not bias the lobes. The direction -> texel mapping (world z-up) is documented in
// shaders/environment.glsl: u = 0.5 - atan(y, x) / 2pi (0.5 along +x, 0.25 along +y, Blender's
// and Poly Haven's layout), v = acos(z) / pi (0 up).
//
// Radiance is linear and relative (scene-referred: the exposure of the frame scales it);
// `intensity` multiplies every read. Roughness is perceptual: GGX's alpha = roughness^2.
//
// Needs an OpenGL 4.3 context current (egl_context.h); the textures belong to it. Building one
// runs compute passes (the current program is restored), leaves texture unit kRadianceUnit and
// image unit 0 unbound, and waits for the GPU (glFinish) after each step to time it.
#pragma once

#include "dextwin/render/environment_settings.h"
#include "dextwin/render/error.h"
#include "dextwin/render/frame_settings.h"
#include "gl_object.h"

#include <glm/vec3.hpp>

#include <array>
#include <filesystem>
#include <vector>

namespace dextwin::render {

// An equirectangular image in memory: linear RGB floats, rows top-first (row 0 looks up, the
// centre column along +x; the mapping of shaders/environment.glsl).
struct EquirectImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<float> rgb;  // width_px * height_px * 3
};

// How long each step of building an Environment took (GPU work waited for), ms.
struct EnvironmentTimings {
  double generate_ms = 0;    // studio pass, or upload (and file read) of an image
  double mipmap_ms = 0;      // the source's box-filtered mip chain
  double prefilter_ms = 0;   // every radiance level
  double dfg_ms = 0;         // the DFG table
  double irradiance_ms = 0;  // readback and SH9 projection
};

class Environment {
 public:
  // Texture units (shaders/common.glsl's UNIT_ENVIRONMENT and UNIT_DFG).
  static constexpr GLuint kRadianceUnit = 0;
  static constexpr GLuint kDfgUnit = 1;

  // The procedural studio, generated on the GPU (env_studio.comp). Errors name the setting and
  // its value (width_px under 64, a box's size out of range, more than 8 boxes, ...).
  static Result<Environment> studio(const StudioSettings& settings = {});
  // An equirectangular image file OpenImageIO reads (HDR, EXR, ...; 1 channel is grey, the first
  // 3 are used otherwise). Errors name the path and the problem (missing, unreadable, not 2:1).
  static Result<Environment> fromFile(const std::filesystem::path& path,
                                      const FilterSettings& filter = {});
  // An image in memory. Errors name the size at fault (not 2:1 within 5 %, under 64 px wide,
  // rgb of the wrong length).
  static Result<Environment> fromImage(const EquirectImage& image,
                                       const FilterSettings& filter = {});

  Environment(Environment&&) noexcept = default;
  Environment& operator=(Environment&&) noexcept = default;

  // Binds the radiance to kRadianceUnit and the DFG table to kDfgUnit and sets u_env_max_lod,
  // u_env_intensity and u_env_sh on `program` (uniforms it lacks are skipped).
  void bind(GLuint program) const;

  float intensity() const { return intensity_; }
  void setIntensity(float intensity) { intensity_ = intensity; }

  // The cosine-weighted mean radiance about the unit normal (irradiance / pi, intensity
  // included), from the SH9 coefficients: what environmentIrradiance returns.
  glm::vec3 irradiance(const glm::vec3& normal) const;
  // The 9 coefficients of environmentIrradiance (real SH, order (0,0), (1,-1), (1,0), (1,1),
  // (2,-2), (2,-1), (2,0), (2,1), (2,2)), already convolved with the cosine lobe and divided by pi;
  // without the intensity.
  const std::array<glm::vec3, 9>& irradianceSh() const { return sh_; }

  // The environment's few bright areas as directional lights (environment_lights.h), in the
  // map's frame (before any rotation of the frame's u_env_rotation_deg), intensity not applied.
  const std::vector<Light>& lights() const { return lights_; }
  // The compact sources taken out of the map (FilterSettings::compact_sources), as disc lights in
  // the map's frame, intensity not applied: the PBR view adds them to what the map reflects.
  const std::vector<Light>& sources() const { return sources_; }

  GLuint radianceTexture() const { return radiance_.get(); }
  int radianceLevels() const { return levels_; }
  int radianceWidth() const { return width_px_; }  // level 0, px
  int radianceHeight() const { return height_px_; }
  // The roughness level k is prefiltered for: k / (levels - 1).
  float levelRoughness(int level) const;
  GLuint dfgTexture() const { return dfg_.get(); }
  int dfgSize() const { return dfg_size_px_; }
  const EnvironmentTimings& timings() const { return timings_; }

 private:
  Environment() = default;
  // Prefilters `source` (RGBA16F, full mip chain, level 0 filled) into the radiance map and
  // makes the DFG table and the SH9; `timings` carries the source's steps in.
  static Result<Environment> fromSource(Texture source, int width_px, int height_px,
                                        const FilterSettings& filter, EnvironmentTimings timings);
  // Takes the sources extractCompactSources removed from the map: into the SH, into the metal
  // view's lights, and as sources().
  void addSources(std::vector<Light> sources);

  Texture radiance_;
  Texture dfg_;
  int levels_ = 0;
  int width_px_ = 0;
  int height_px_ = 0;
  int dfg_size_px_ = 0;
  float intensity_ = 1.0f;
  std::array<glm::vec3, 9> sh_{};
  std::vector<Light> lights_;
  std::vector<Light> sources_;
  EnvironmentTimings timings_;
};

}  // namespace dextwin::render
