#include "image_run.h"

#include "dextwin/render/environment_source.h"

#include "dextwin/render/camera.h"
#include "dextwin/render/driver_pin.h"
#include "dextwin/render/egl_context.h"
#include "dextwin/render/frame_encode.h"
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/offscreen_target.h"
#include "dextwin/render/scene_resources.h"
#include "dextwin/render/shader_library.h"
#include "dextwin/sim/core/stopwatch.h"

#include <spdlog/logger.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

namespace dextwin::cli {

namespace {

using Clock = std::chrono::steady_clock;

// The image format from the file name's extension.
render::Result<render::ImageFormat> formatOfPath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") return render::ImageFormat::Png8;
  if (ext == ".jpg" || ext == ".jpeg") return render::ImageFormat::Jpeg;
  if (ext == ".exr") return render::ImageFormat::Exr;
  return render::Error{"--image " + path + ": the extension \"" + ext +
                       "\" is not one of .png, .jpg, .jpeg, .exr"};
}

std::filesystem::path shaderDirectory(const ImageArgs& args) {
  if (!args.shaders_dir.empty()) return args.shaders_dir;
  if (const char* env = std::getenv("DEXTWIN_SHADERS"); env && *env) return env;
  const auto tree = render::ShaderLibrary::sourceTreeDirectory();
  std::error_code ec;
  return std::filesystem::is_directory(tree, ec) ? tree : std::filesystem::path{};
}

sim::Aabb snapshotBounds(const sim::MeshSnapshot& snapshot) {
  sim::Aabb box;
  for (const auto& c : snapshot.chunks)
    for (const glm::vec3& p : c->positions) box.extend(c->origin_mm + sim::Vec3(p));
  return box;
}

}  // namespace

render::Status checkImageArgs(const ImageArgs& args) {
  if (auto f = formatOfPath(args.path); !f) return f.error();
  if (auto v = render::parseViewPreset(args.view); !v)
    return render::Error{"--view: " + v.error().message};
  if (auto m = render::parseViewMode(args.mode); !m)
    return render::Error{"--mode: " + m.error().message};
  if (auto sp = render::parseShadingPath(args.shading); !sp)
    return render::Error{"--shading: " + sp.error().message};
  if (args.shading == "deferred" && args.samples != 1)
    return render::Error{"--shading deferred needs --samples 1 (got " +
                         std::to_string(args.samples) + "): it shades one sample per pixel"};
  if (auto m = render::parseMetal(args.metal); !m)
    return render::Error{"--metal: " + m.error().message};
  if (!args.environment.empty()) {
    const std::vector<std::filesystem::path> dirs = render::defaultEnvironmentDirectories();
    if (auto e = render::resolveEnvironment(args.environment, dirs); !e)
      return render::Error{"--environment: " + e.error().message};
  }
  return {};
}

render::Result<ImageRun> renderImage(const ImageArgs& args, const sim::Scene& scene,
                                     const sim::TriDexel& model, const sim::MeshSnapshot& snapshot,
                                     const sim::ProcessAnalyses& analyses) {
  auto format = formatOfPath(args.path);
  if (!format) return format.error();
  auto preset = render::parseViewPreset(args.view);
  if (!preset) return render::Error{"--view: " + preset.error().message};
  auto mode = render::parseViewMode(args.mode);
  if (!mode) return render::Error{"--mode: " + mode.error().message};
  auto shading = render::parseShadingPath(args.shading);
  if (!shading) return render::Error{"--shading: " + shading.error().message};
  if (snapshot.chunks.empty()) return render::Error{"--image: the scene has no surface to draw"};

  const auto t0 = Clock::now();
  // Warnings and errors of the renderer go to stderr (a logger of its own, not registered).
  auto logger = std::make_shared<spdlog::logger>(
      "render", std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  logger->set_level(spdlog::level::warn);

  render::ContextOptions context_options;
  context_options.device = args.device;
  auto context = render::EglContext::create(context_options, logger);
  if (!context) return context.error();
  render::keepGlDriversLoaded();  // so a leak check at exit sees the driver's caches as reachable
  ImageRun run;
  run.device = context->device().name;
  run.gl_version = context->gl().version;
  run.renderer = context->gl().renderer;

  render::ShaderLibrary shaders({shaderDirectory(args)}, logger);

  const std::vector<sim::PatchSource> patches = sim::patchSources(analyses);
  render::SceneResourcesOptions resource_options;
  resource_options.height_exaggeration = args.height_exaggeration;
  resource_options.environment = *mode == render::ViewMode::Metal || *mode == render::ViewMode::Pbr;
  resource_options.environment_name = args.environment;
  auto metal = render::parseMetal(args.metal);
  if (!metal) return render::Error{"--metal: " + metal.error().message};
  resource_options.metal = *metal;
  auto resources = render::SceneResources::create(scene, model, patches, resource_options);
  if (!resources) return render::Error{"--environment: " + resources.error().message};
  run.environment_ms = resources->environmentMs();
  if (resources->environment()) run.environment = resources->environmentSource().name;

  render::TargetSettings target_settings;
  target_settings.width_px = args.width_px;
  target_settings.height_px = args.height_px;
  target_settings.samples = args.samples;
  auto target = render::OffscreenTarget::create(target_settings);
  if (!target) return target.error();

  render::FrameSettings settings;
  settings.mode = *mode;
  settings.max_error_px = args.max_error_px;
  settings.show_normals = args.show_normals;
  settings.shading = *shading;
  settings.exposure = args.exposure;
  settings.uniform_values["env_rotation_deg"] = {args.environment_rotation_deg};
  settings.uniform_values["env_strength"] = {args.environment_strength};
  settings.uniform_values["tone_curve"] = {args.tone_curve == "aces" ? 1.0f : 0.0f};
  settings.uniform_values["background"] = {args.background == "environment" ? 1.0f
                                           : args.background == "studio"    ? 2.0f
                                                                            : 0.0f};
  settings.uniform_values["contact_shadow"] = {args.contact_shadow};
  settings.uniform_values["ao_radius_mm"] = {args.ao_radius_mm};
  resources->applyLegends(settings);
  const render::Camera camera = render::zoomed(
      render::frameBox(snapshotBounds(snapshot), *preset, args.width_px, args.height_px),
      args.zoom);
  for (int i = 0; i < 3; ++i) {
    run.eye_mm[i] = camera.eye_mm[i];
    run.target_mm[i] = camera.target_mm[i];
    run.up[i] = camera.up[i];
  }
  run.vertical_fov_deg = camera.vertical_fov_rad * 180.0 / 3.14159265358979323846;

  run.setup_ms = sim::msSince(t0);

  const auto tr = Clock::now();
  render::FrameRenderer renderer(shaders);
  auto stats = renderer.render(snapshot, resources->look(), camera, settings, *target,
                               resources->patchCoordinates());
  if (!stats) return stats.error();
  renderer.finish();
  run.render_ms = sim::msSince(tr);
  run.upload_ms = stats->upload.ms;
  run.triangles_drawn = stats->triangles_drawn;
  run.triangles_full = stats->triangles_full;
  run.chunks = stats->chunks;
  run.chunks_culled = stats->chunks_culled;
  run.clusters_drawn = stats->clusters_drawn;
  run.chunks_in_clusters = stats->chunks_in_clusters;
  run.draw_calls = stats->draw_calls;
  run.variants = stats->variants.size();
  run.deferred = stats->deferred;
  run.height_range_um[0] = settings.height_range_um.x;
  run.height_range_um[1] = settings.height_range_um.y;
  run.ra_range_um[0] = settings.ra_range_um.x;
  run.ra_range_um[1] = settings.ra_range_um.y;
  run.max_lod_error_px = stats->max_lod_error_px;

  const auto tb = Clock::now();
  render::Frame frame;
  frame.width_px = args.width_px;
  frame.height_px = args.height_px;
  frame.type = render::PixelType::Rgba8;
  target->readRgba8(frame.rgba8);
  run.readback_ms = sim::msSince(tb);

  const auto tc = Clock::now();
  render::EncodeOptions encode;
  encode.format = *format;
  encode.jpeg_quality = 92;
  encode.png_compression = 6;
  auto bytes = render::encodeImage(frame, encode);
  if (!bytes) return render::Error{"--image: " + bytes.error().message};
  run.encode_ms = sim::msSince(tc);
  run.bytes = bytes->size();
  std::ofstream out(args.path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes->data()),
            static_cast<std::streamsize>(bytes->size()));
  if (!out) return render::Error{"--image: cannot write " + args.path};
  return run;
}

boost::json::object imageReport(const ImageArgs& args, const ImageRun& run) {
  boost::json::object o;
  o["image"] = args.path;
  o["width_px"] = args.width_px;
  o["height_px"] = args.height_px;
  o["samples"] = args.samples;
  o["view"] = args.view;
  o["mode"] = args.mode;
  o["zoom"] = args.zoom;
  o["metal"] = args.metal;
  o["environment"] = run.environment;
  o["environment_rotation_deg"] = args.environment_rotation_deg;
  o["environment_strength"] = args.environment_strength;
  o["exposure"] = args.exposure;
  o["tone_curve"] = args.tone_curve;
  o["background"] = args.background;
  o["contact_shadow"] = args.contact_shadow;
  o["ao_radius_mm"] = args.ao_radius_mm;
  boost::json::object camera;
  camera["eye_mm"] = {run.eye_mm[0], run.eye_mm[1], run.eye_mm[2]};
  camera["target_mm"] = {run.target_mm[0], run.target_mm[1], run.target_mm[2]};
  camera["up"] = {run.up[0], run.up[1], run.up[2]};
  camera["vertical_fov_deg"] = run.vertical_fov_deg;
  o["camera"] = std::move(camera);
  o["device"] = run.device;
  o["gl_version"] = run.gl_version;
  o["renderer"] = run.renderer;
  o["triangles_drawn"] = run.triangles_drawn;
  o["triangles_full_resolution"] = run.triangles_full;
  o["chunks"] = run.chunks;
  o["chunks_culled"] = run.chunks_culled;
  o["clusters_drawn"] = run.clusters_drawn;
  o["chunks_in_clusters"] = run.chunks_in_clusters;
  o["draw_calls"] = run.draw_calls;
  o["shader_variants"] = run.variants;
  o["shading"] = run.deferred ? "deferred" : "forward";
  o["max_lod_error_px"] = run.max_lod_error_px;
  o["bytes"] = run.bytes;
  // The colour ramp of the analysis views, for a legend beside the image.
  if (args.mode == "height" || args.mode == "roughness") {
    const bool height = args.mode == "height";
    const float* range = height ? run.height_range_um : run.ra_range_um;
    boost::json::object legend;
    legend["quantity"] = height ? "height offset from the nominal surface" : "Ra";
    legend["min_um"] = range[0];
    legend["max_um"] = range[1];
    o["legend"] = std::move(legend);
  }
  boost::json::object t;
  t["setup"] = run.setup_ms;
  t["environment"] = run.environment_ms;
  t["upload"] = run.upload_ms;
  t["render"] = run.render_ms;
  t["readback"] = run.readback_ms;
  t["encode"] = run.encode_ms;
  o["timings_ms"] = std::move(t);
  return o;
}

}  // namespace dextwin::cli
