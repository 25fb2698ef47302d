// FrameRenderer: draws one frame of the workpiece — the visible chunks of a mesh snapshot at the
// level of detail the screen needs, grouped by material, with the shader variant each material
// needs for the chosen view — into an offscreen target.
//
// render() brings the GPU copy of the chunks up to the snapshot, plans the frame without GL
// (frame_plan.h: culling, clusters, levels of detail, variants, the shading path), then runs the
// passes that draw the plan: forward, or deferred (surface buffers, then each material shaded
// once per covered pixel), and the normals overlay. The GL state it keeps between frames (the
// chunks' buffers, the surface buffers, uniform locations) is hidden here.
//
// Needs the context current; belongs to its thread, as do the shader library, height textures and
// environment it is given.
#pragma once

#include "dextwin/render/camera.h"
#include "dextwin/render/frame_settings.h"
#include "dextwin/render/material.h"
#include "dextwin/render/offscreen_target.h"
#include "dextwin/render/parameter_schema.h"
#include "dextwin/render/shader_library.h"
#include "dextwin/sim/surface/chunk_mesh.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>

namespace dextwin::render {

class Environment;    // made by SceneResources (scene_resources.h)
class HeightTexture;  // made by SceneResources

// What a frame shows besides the geometry. Spans and pointers must outlive render().
struct SceneLook {
  const MaterialTable* materials = nullptr;
  std::span<const HeightTexture* const> patches;  // by Material::patch
  const Environment* environment = nullptr;       // null: the shaders' built-in sky
  std::span<const Light> lights;
  // The lights are the environment's (in its map's frame): the frame turns them with it
  // (u_env_rotation_deg) and scales them with its strength (u_env_strength).
  bool lights_in_environment_frame = false;
  // The tool view's (a false-colour view, lit the same whatever the environment); empty: `lights`.
  std::span<const Light> tool_lights{};
};

// Planar patch coordinates of a vertex made by `tag` at `world_mm`: (u, v) in mm and the unit
// tangent of increasing u; nullopt where the tag has no planar patch.
struct PatchCoordinates {
  glm::vec2 uv_mm{0.0f};
  glm::vec3 tangent_u{1.0f, 0.0f, 0.0f};
};
using PatchCoordinatesFn =
    std::function<std::optional<PatchCoordinates>(std::uint32_t tag, const sim::Vec3& world_mm)>;

class FrameRenderer {
 public:
  explicit FrameRenderer(ShaderLibrary& shaders);
  ~FrameRenderer();
  FrameRenderer(FrameRenderer&&) noexcept;
  FrameRenderer& operator=(FrameRenderer&&) noexcept;

  // Uploads what changed in `snapshot` (asking `patch_coordinates`, which may be empty, for the
  // vertices of uploaded chunks), plans the frame and draws it into `target` (which it binds).
  // Errors: a shader variant failed to build (the log names file and line), and planFrame's.
  Result<FrameStats> render(const sim::MeshSnapshot& snapshot, const SceneLook& look,
                            const Camera& camera, const FrameSettings& settings,
                            OffscreenTarget& target,
                            const PatchCoordinatesFn& patch_coordinates = {});

  // Waits until the GL work issued so far on this thread's context (the frames rendered) has
  // completed (glFinish): for timing a frame, or before handing its pixels on by other means.
  void finish() const;

  // Hot reload: the shader library's reloadChanged(), forgetting the uniform locations of rebuilt
  // programs. Call it between frames (the server does once per frame, or on a timer).
  ReloadReport reloadShaders();
  // Forgets what it knows of the programs (uniform locations): call it when the library it
  // draws with was reloaded by someone else (reloadChanged() rebuilt programs), as a server
  // whose renderers share one library does.
  void shadersReloaded();

  // What a client may set on its frames: every annotated uniform of programs() (parameter
  // names, types, ranges, labels, defaults; per material or @frame). A Material (FrameSettings)
  // field of a parameter's name holds its value; for the others, Material::uniform_values
  // (FrameSettings::uniform_values) do, and a uniform without a value gets its shader default
  // on every draw. Reads the shader files, no GL (ShaderLibrary::declaredParameters).
  static Result<ParameterSchema> parameterSchema(ShaderLibrary& shaders);
  // The programs it draws with: surface, deferred shading, surface buffers, normals, backdrop.
  static std::span<const ProgramSpec> programs();

  static const ProgramSpec& surfaceProgram();
  static const ProgramSpec& normalsProgram();
  // The deferred path's two passes (surface buffers, then shading).
  static const ProgramSpec& surfaceBuffersProgram();
  static const ProgramSpec& deferredProgram();
  // What lies behind the part: the background and its contact shadow (shaders/backdrop.frag).
  static const ProgramSpec& backdropProgram();

 private:
  struct Impl;  // frame_renderer.cpp: the chunks' buffers, surface buffers, uniform locations
  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::render
