// SceneResources: everything a frame of one scene draws with besides its mesh — the materials of
// its tags, its micro-topography patches as textures, the studio environment and lights, and the
// legends of the analysis views — made once per scene and shared by every frame and viewer.
//
// Needs the context current; the textures belong to it (and are hidden here: render/src/'s
// environment.h and height_texture.h). The scene's patches must outlive it (planar patch
// coordinates read them when chunks upload).
#pragma once

#include "dextwin/render/environment_settings.h"
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/material.h"
#include "dextwin/sim/process/patch_source.h"

#include <memory>
#include <span>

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
  // The same from the model's cut records (a live session's renderer holds a copy of them, not
  // the model its writer changes).
  static Result<SceneResources> create(const sim::Scene& scene,
                                       std::span<const sim::CutRecord> records,
                                       std::span<const sim::PatchSource> patches,
                                       const SceneResourcesOptions& options = {});
  // Gives the cut records added since creation (or the last call) their materials; `records` are
  // all of the model's, in tag order.
  void addCutRecords(const sim::Scene& scene, std::span<const sim::CutRecord> records);

  SceneResources(SceneResources&&) noexcept;
  SceneResources& operator=(SceneResources&&) noexcept;
  ~SceneResources();

  // What FrameRenderer::render takes; valid while this object lives.
  SceneLook look() const;
  // Planar patch coordinates for the chunk upload (FrameRenderer::render's last argument); valid
  // while this object lives.
  PatchCoordinatesFn patchCoordinates() const;
  // Sets the height and roughness legends of `settings` from the patches and their Ra.
  void applyLegends(FrameSettings& settings) const;

  MaterialTable& materials();
  const MaterialTable& materials() const;
  // The studio environment (null where SceneResourcesOptions::environment is false).
  const Environment* environment() const;
  double environmentMs() const;

 private:
  struct Impl;  // scene_resources.cpp: the materials, the textures and the environment
  explicit SceneResources(std::unique_ptr<Impl> impl);

  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::render
