// SceneResources: everything a frame of one scene draws with besides its mesh — the materials of
// its tags, its micro-topography patches as textures, the studio environment and lights, and the
// legends of the analysis views — made once per scene and shared by every frame and viewer.
//
// Needs the context current; the textures belong to it. The scene's patches must outlive it
// (planar patch coordinates read them when chunks upload).
#pragma once

#include "dextwin/render/environment.h"
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/height_texture.h"
#include "dextwin/render/material.h"
#include "dextwin/sim/process/patch_source.h"

#include <optional>
#include <span>
#include <vector>

namespace dextwin::render {

struct SceneResourcesOptions {
  Metal metal = Metal::Steel;
  bool environment = true;  // false: the shaders' built-in sky (no prefiltered map to build)
  StudioSettings studio = productStudio();
  float height_exaggeration = 1.0f;

  // The studio dextwin shows machined parts in: a bright sweep below and broad soft boxes at
  // and below the horizon, so that walls seen from above reflect light, not a dark floor.
  static StudioSettings productStudio();
};

class SceneResources {
 public:
  // Errors name the patch (its process) or the environment setting at fault.
  static Result<SceneResources> create(const sim::Scene& scene, const sim::TriDexel& model,
                                       std::span<const sim::PatchSource> patches,
                                       const SceneResourcesOptions& options = {});

  SceneResources(SceneResources&&) noexcept = default;
  SceneResources& operator=(SceneResources&&) noexcept = default;

  // What FrameRenderer::render takes; valid while this object lives and is not moved.
  SceneLook look() const;
  // Planar patch coordinates for the chunk upload (FrameRenderer::render's last argument).
  PatchCoordinatesFn patchCoordinates() const;
  // Sets the height and roughness legends of `settings` from the patches and their Ra.
  void applyLegends(FrameSettings& settings) const;

  MaterialTable& materials() { return materials_; }
  const MaterialTable& materials() const { return materials_; }
  const Environment* environment() const { return environment_ ? &*environment_ : nullptr; }
  const std::vector<HeightTexture>& patches() const { return textures_; }
  double environmentMs() const { return environment_ms_; }

 private:
  explicit SceneResources(MaterialTable materials) : materials_(std::move(materials)) {}

  MaterialTable materials_;
  std::vector<HeightTexture> textures_;
  std::vector<const HeightTexture*> texture_ptrs_;
  std::vector<const sim::HeightPatch*> sources_;  // per texture
  std::optional<Environment> environment_;
  std::vector<Light> lights_;
  glm::vec2 height_range_um_{-3.0f, 3.0f};
  glm::vec2 ra_range_um_{0.0f, 2.0f};
  double environment_ms_ = 0;
};

}  // namespace dextwin::render
