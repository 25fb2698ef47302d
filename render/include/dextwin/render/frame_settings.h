// frame_settings: what a frame shows and how it is drawn — the view, the lights, the level of
// detail, the shading path — and what drawing it took (FrameStats). Plain values: the planner
// (frame_plan.h) and the renderer (frame_renderer.h) read them, a client sets them.
#pragma once

#include "dextwin/render/error.h"
#include "dextwin/render/shader_library.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace dextwin::render {

// The views of `dextwin simulate --mode` and of the clients.
enum class ViewMode { Metal, Tool, Pbr, Height, Normals, Roughness };
std::string_view viewModeName(ViewMode mode);
Result<ViewMode> parseViewMode(std::string_view name);
// The feature that selects the view in the surface shaders ("VIEW_METAL", ...).
const char* viewModeDefine(ViewMode mode);

// A directional light: unit direction towards the light (world) and linear radiance.
struct Light {
  glm::vec3 direction{0.0f, 0.0f, 1.0f};
  glm::vec3 color{1.0f};
  float angular_radius_rad = 0.0f;  // a disc source's angular radius (0: a point)
};
// Key, fill and rim lights of a photographic studio, for a z-up part seen from the front (-y).
std::vector<Light> studioLights();

// How a frame's look is shaded.
//   Forward   each triangle runs the look as it is drawn. On llvmpipe a fragment shader runs on
//             whole 4x4 blocks of pixels, so small triangles pay for many pixels they do not
//             cover, and hidden ones may be shaded before they are covered.
//   Deferred  the triangles are drawn once with a cheap shader into surface buffers, then every
//             covered pixel runs the look once. Single-sample targets only: a multisampled frame
//             is shaded forward.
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
  // Values set for annotated @frame uniforms that no field above stands for, by parameter name
  // (the uniform's without "u_"; parameter_values.h); the others get their shader defaults.
  std::map<std::string, std::vector<float>> uniform_values;
};

// What bringing the GPU copy of the chunks up to a snapshot did.
struct ChunkSyncStats {
  std::size_t uploaded = 0;  // chunks new or changed
  std::size_t kept = 0;      // unchanged, already on the GPU
  std::size_t dropped = 0;   // no longer in the snapshot
  std::size_t bytes_uploaded = 0;
  double ms = 0;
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

}  // namespace dextwin::render
