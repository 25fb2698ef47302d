// SceneResources: everything a frame of one scene draws with besides its mesh — the materials of
// its tags, its micro-topography patches as textures, the environment and the lights it gives,
// and the legends of the analysis views — made once per scene and shared by every frame and
// viewer.
//
// Lights: with an environment, its bright areas (Environment::lights, in the map's frame: the
// renderer turns them with the frame's u_env_rotation_deg); without one, studioLights().
//
// Needs the context current; the textures belong to it (and are hidden here: render/src/'s
// environment.h and height_texture.h). The scene's patches must outlive it (planar patch
// coordinates read them when chunks upload).
#pragma once

#include "dextwin/render/environment_settings.h"
#include "dextwin/render/environment_source.h"
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/material.h"
#include "dextwin/sim/process/patch_source.h"

#include <memory>
#include <span>

namespace dextwin::render {

struct SceneResourcesOptions {
  Metal metal = Metal::Steel;
  bool environment = true;  // false: the shaders' built-in sky (no prefiltered map to build)
  // Which environment (environment_source.h): kProceduralEnvironment, an installed name, or an
  // image file; empty: defaultEnvironment(environment_directories).
  std::string environment_name;
  std::vector<std::filesystem::path> environment_directories = defaultEnvironmentDirectories();
  StudioSettings studio = productStudio();  // the procedural one's
  FilterSettings image_filter;              // how an image environment is filtered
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
  // The environment (null where SceneResourcesOptions::environment is false), where it came
  // from, and how long making it took.
  const Environment* environment() const;
  const EnvironmentSource& environmentSource() const;
  double environmentMs() const;
  // Replaces the environment by `value` (as SceneResourcesOptions::environment_name; empty: the
  // default), made on the current context. Where it cannot be made the one there stays, and the
  // error names the value. The lights follow the new one.
  Status setEnvironment(std::string_view value);

 private:
  struct Impl;  // scene_resources.cpp: the materials, the textures and the environment
  explicit SceneResources(std::unique_ptr<Impl> impl);

  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::render
