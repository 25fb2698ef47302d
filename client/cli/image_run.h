// ImageRun: an offline still image of a simulated scene (`dextwin simulate --image`): the mesh
// snapshot drawn headless through EGL in one of the renderer's views, read back and encoded, with
// what the report's `render` section says about it.
#pragma once

#include "dextwin/render/error.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/process/analyses.h"
#include "dextwin/sim/process/scene.h"
#include "dextwin/sim/surface/chunk_mesh.h"

#include <boost/json/object.hpp>

#include <string>

namespace dextwin::cli {

struct ImageArgs {
  std::string path;  // .png (8-bit), .jpg/.jpeg, .exr; png16: a .png with --png16
  int width_px = 1280;
  int height_px = 720;
  std::string view = "iso";    // render::ViewPreset name
  std::string mode = "metal";  // render::ViewMode name
  int samples = 4;             // MSAA samples per pixel
  std::string device;          // render::ContextOptions::device ("" = automatic)
  std::string shaders_dir;     // "" = DEXTWIN_SHADERS, else the source tree's, else built in
  double max_error_px = 1.0;   // level of detail
  bool show_normals = false;   // overlay the normal lines (geometry shader)
  float height_exaggeration = 1.0f;
  double zoom = 1.0;             // > 1 narrows the field of view of the whole-part framing
  std::string shading = "auto";  // render::ShadingPath name
  // render::EnvironmentSource: "procedural", an installed name or an image file ("": the
  // default); its rotation about z (degrees, as Blender's Mapping node) and strength.
  std::string environment;
  std::string metal = "steel";  // render::Metal name: the workpiece's conductor
  float environment_rotation_deg = 0.0f;
  float environment_strength = 1.0f;
  float exposure = 1.0f;
  std::string tone_curve = "pbr-neutral";  // shaders/tonemap.glsl: pbr-neutral or aces
  // shaders/backdrop.frag: plain, environment or studio behind the part, and its contact shadow.
  std::string background = "plain";
  float contact_shadow = 0.5f;
  float ao_radius_mm = 5.0f;  // shaders/ambient_occlusion.glsl (deferred frames only)
};

struct ImageRun {
  std::string device, gl_version, renderer;
  std::size_t triangles_drawn = 0, triangles_full = 0, chunks = 0, chunks_culled = 0;
  std::size_t clusters_drawn = 0, chunks_in_clusters = 0;
  std::size_t draw_calls = 0, variants = 0, bytes = 0;
  bool deferred = false;  // shaded through the surface buffers
  // The colour ramps' ranges of the height and roughness views, um (what a legend shows).
  float height_range_um[2] = {0, 0};
  float ra_range_um[2] = {0, 0};
  double max_lod_error_px = 0;
  double setup_ms = 0;   // context, shaders' first build excluded, environment, patch textures
  double upload_ms = 0;  // chunk meshes to the GPU
  double render_ms = 0;  // the frame, submitted and finished (shader builds included)
  double readback_ms = 0;
  double encode_ms = 0;
  double environment_ms = 0;
  std::string environment;  // the name of the one drawn with ("" without one)
  // The camera drawn with (world mm, z up): what another renderer needs to frame the same view.
  double eye_mm[3] = {0, 0, 0}, target_mm[3] = {0, 0, 0}, up[3] = {0, 0, 1};
  double vertical_fov_deg = 0;
};

// Checks --image's file extension, --view, --mode and --shading before any work is done.
render::Status checkImageArgs(const ImageArgs& args);

// Renders and writes the image. Errors name the option at fault (--view, --mode, the file's
// extension, --shading deferred with --samples above 1) or the GL step that failed.
render::Result<ImageRun> renderImage(const ImageArgs& args, const sim::Scene& scene,
                                     const sim::TriDexel& model, const sim::MeshSnapshot& snapshot,
                                     const sim::ProcessAnalyses& analyses);

// The report's `render` section.
boost::json::object imageReport(const ImageArgs& args, const ImageRun& run);

}  // namespace dextwin::cli
