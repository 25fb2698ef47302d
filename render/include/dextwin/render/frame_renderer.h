// FrameRenderer: draws one frame of the workpiece — the visible chunks of a mesh snapshot at the
// level of detail the screen needs, grouped by material, with the shader variant each material
// needs for the chosen view — into an offscreen target.
//
// Needs the context current; belongs to its thread, as do the shader library, height textures and
// environment it is given.
#pragma once

#include "dextwin/render/camera.h"
#include "dextwin/render/chunk_buffers.h"
#include "dextwin/render/gbuffer.h"
#include "dextwin/render/material.h"
#include "dextwin/render/offscreen_target.h"
#include "dextwin/render/shader_library.h"

#include <glm/vec3.hpp>

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace dextwin::render {

class Environment;
class HeightTexture;

// The views of `dextwin simulate --mode` and of the clients.
enum class ViewMode { Metal, Tool, Pbr, Height, Normals, Roughness };
std::string_view viewModeName(ViewMode mode);
Result<ViewMode> parseViewMode(std::string_view name);

// A directional light: unit direction towards the light (world) and linear radiance.
struct Light {
  glm::vec3 direction{0.0f, 0.0f, 1.0f};
  glm::vec3 color{1.0f};
};
// Key, fill and rim lights of a photographic studio, for a z-up part seen from the front (-y).
std::vector<Light> studioLights();

// What a frame shows besides the geometry. Spans and pointers must outlive render().
struct SceneLook {
  const MaterialTable* materials = nullptr;
  std::span<const HeightTexture* const> patches;  // by Material::patch
  const Environment* environment = nullptr;       // null: the shaders' built-in sky
  std::span<const Light> lights;
};

// How a frame's look is shaded.
//   Forward   each triangle runs the look as it is drawn. On llvmpipe a fragment shader runs on
//             whole 4x4 blocks of pixels, so small triangles pay for many pixels they do not
//             cover, and hidden ones may be shaded before they are covered.
//   Deferred  the triangles are drawn once with a cheap shader into surface buffers
//             (gbuffer.h), then every covered pixel runs the look once. Single-sample targets
//             only: a multisampled frame is shaded forward.
//   Auto      deferred where it measured faster here: on a 1-sample target, the metal and PBR
//             looks, and any view that samples a height field or noise (height, normals,
//             roughness on a patch); the tool view, and the others without a patch or noise,
//             forward (bench_render: the turning scene at 720p, whole part, metal 59 -> 36 ms,
//             tool 24 -> 32 ms).
// Both give the same image within rounding (FrameRenderer tests compare them).
enum class ShadingPath { Auto, Forward, Deferred };
std::string_view shadingPathName(ShadingPath path);
Result<ShadingPath> parseShadingPath(std::string_view name);

struct FrameSettings {
  ViewMode mode = ViewMode::Metal;
  double max_error_px = 1.0;              // level of detail: projected error allowed
  std::size_t triangle_budget = 1500000;  // per frame (llvmpipe: ~140 ms per million at 720p)
  float exposure = 1.0f;
  glm::vec3 background_srgb{0.16f, 0.17f, 0.19f};
  glm::vec2 height_range_um{-3.0f, 3.0f};  // the height view's legend
  glm::vec2 ra_range_um{0.0f, 2.0f};       // the roughness view's legend
  bool show_normals = false;               // overlay the geometry-shader normal lines
  float normal_length_mm = 0.5f;
  ShadingPath shading = ShadingPath::Auto;
};

struct FrameStats {
  std::size_t chunks = 0;  // in the snapshot
  std::size_t chunks_culled = 0;
  std::size_t chunks_drawn = 0;        // drawn on their own (not through a cluster)
  std::size_t clusters_drawn = 0;      // clusters standing in for their members
  std::size_t chunks_in_clusters = 0;  // the members those clusters drew
  std::size_t triangles_drawn = 0;
  std::size_t triangles_full = 0;  // what was drawn, at full resolution
  std::size_t draw_calls = 0;
  double max_lod_error_px = 0;
  bool budget_limited = false;
  ChunkSyncStats upload;
  bool deferred = false;             // shaded through the surface buffers (ShadingPath)
  std::vector<FeatureSet> variants;  // the shader variants the frame used
  double submit_ms = 0;              // CPU time issuing the frame (GL work may still run)
};

class FrameRenderer {
 public:
  explicit FrameRenderer(ShaderLibrary& shaders) : shaders_(&shaders) {}

  // Uploads what changed in `snapshot`, culls, chooses levels of detail, and draws into `target`
  // (which it binds). Errors: a shader variant failed to build (the log names file and line).
  Result<FrameStats> render(const sim::MeshSnapshot& snapshot, const SceneLook& look,
                            const Camera& camera, const FrameSettings& settings,
                            OffscreenTarget& target,
                            const PatchCoordinatesFn& patch_coordinates = {});

  // Hot reload: the shader library's reloadChanged(), forgetting the uniform locations of rebuilt
  // programs. Call it between frames (the server does once per frame, or on a timer).
  ReloadReport reloadShaders();

  const ChunkBuffers& chunkBuffers() const { return chunks_; }
  // The feature set the given material gets in the given view.
  static FeatureSet featuresFor(ViewMode mode, const Material& material, bool has_environment);

  static const ProgramSpec& surfaceProgram();
  static const ProgramSpec& normalsProgram();
  // The deferred path's two passes (gbuffer.h).
  static const ProgramSpec& surfaceBuffersProgram();
  static const ProgramSpec& deferredProgram();

 private:
  ShaderLibrary* shaders_;
  ChunkBuffers chunks_;
  std::optional<GBuffer> gbuffer_;  // sized to the last deferred frame's target
  VertexArray empty_vertex_array_;  // the full-screen pass's (core profile draws need one)
  std::unordered_map<GLuint, std::unordered_map<std::string, GLint>> uniform_cache_;
  GLint uniform(GLuint program, const char* name);
};

}  // namespace dextwin::render
