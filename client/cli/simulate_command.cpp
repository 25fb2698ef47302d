#include "simulate_command.h"

#include "patch_output.h"
#include "progress_bar.h"

#include "dextwin/sim/surface/mesh_export.h"

#include "dextwin/sim/process/analyses.h"
#include "dextwin/sim/process/figures.h"
#include "dextwin/sim/process/mesh_figures.h"
#include "dextwin/sim/process/session.h"
#include "dextwin/sim/scene/scene_load.h"

#include <boost/json/serialize.hpp>

#include <chrono>
#include <fstream>
#include <iostream>

namespace dextwin::cli {
namespace {

// The mesher of `dextwin simulate`: one level of detail at lod_error_mm if given, and then the
// cluster tiers (ascending, zeros dropped).
sim::MesherSettings meshSettings(std::optional<double> lod_error_mm,
                                 std::vector<int> cluster_chunks) {
  sim::MesherSettings settings;
  if (lod_error_mm) {
    settings.lod_errors_mm = {*lod_error_mm};
    // Tiers ascending, zeros (none) dropped.
    std::erase(cluster_chunks, 0);
    std::sort(cluster_chunks.begin(), cluster_chunks.end());
    cluster_chunks.erase(std::unique(cluster_chunks.begin(), cluster_chunks.end()),
                         cluster_chunks.end());
    settings.cluster_chunks = std::move(cluster_chunks);
  }
  return settings;
}

}  // namespace

void addSimulateCommand(CLI::App& app, SimulateArgs& args, int& exit_code) {
  CLI::App* cmd = app.add_subcommand("simulate", "Run a scene offline and write its report");
  cmd->add_option("scene", args.scene_path, "Scene file (dextwin.v1.Scene as JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--report", args.report_path, "Where to write the JSON report (- for stdout)");
  cmd->add_option("--resolution", args.resolution_mm,
                  "Dexel spacing h in mm (default: the scene's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--grid-offset", args.grid_offset_cells,
                  "Shift of the lattice in cells, on all three axes, in [0, 1)")
      ->check(CLI::Range(0.0, 0.999999));
  cmd->add_option("--merge-tolerance", args.merge_tolerance_mm,
                  "Merge collinear moves within this many mm (default h/20; negative: never)");
  cmd->add_option("--mesh", args.mesh_path,
                  "Write the surface mesh: binary STL (.stl) or PLY with a tag per face (.ply)");
  cmd->add_flag("--mesh-report", args.mesh_report,
                "Mesh the surface and measure it in the report (watertightness, volume, area) "
                "without writing it; --mesh, --lod and --image mesh it too");
  cmd->add_option("--lod", args.lod_error_mm,
                  "Simplify the mesh within this geometric error in mm (default: full resolution)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--patches", args.patches_dir,
                  "Write each analysed surface's height patch (32-bit float image) and "
                  "roughness profiles (CSV) into this directory, creating it");
  cmd->add_option("--patch-format", args.patch_format, "Image format of --patches: exr or tiff")
      ->check(CLI::IsMember({"exr", "tiff"}));
  cmd->add_option("--image", args.image.path,
                  "Render the result headless (EGL) into an image: .png, .jpg or .exr");
  cmd->add_option("--width", args.image.width_px, "Image width in pixels")
      ->check(CLI::Range(16, 16384));
  cmd->add_option("--height", args.image.height_px, "Image height in pixels")
      ->check(CLI::Range(16, 16384));
  cmd->add_option("--view", args.image.view,
                  "Framing of --image: iso, front, back, left, right, top, bottom");
  cmd->add_option("--mode", args.image.mode,
                  "Look of --image: metal, tool, pbr, height, normals, roughness");
  cmd->add_option("--samples", args.image.samples, "Multisamples per pixel of --image")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--device", args.image.device,
                  "EGL device for --image: an index, a DRM path, surfaceless, or a name");
  cmd->add_option("--shaders", args.image.shaders_dir,
                  "Shader directory (default: $DEXTWIN_SHADERS, the source tree's, or built in)");
  cmd->add_option("--pixel-error", args.image.max_error_px,
                  "Level of detail: geometric error allowed on screen, in pixels")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--exaggerate", args.image.height_exaggeration,
                  "Display factor on micro-topography slopes")
      ->check(CLI::PositiveNumber);
  cmd->add_option(
         "--zoom", args.image.zoom,
         "Magnify --image this many times over the whole-part framing (narrower field of view)")
      ->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--shading", args.image.shading,
                  "How --image is shaded: auto, forward, or deferred (surface buffers, then each "
                  "covered pixel once; --samples 1 only). Auto defers metal and pbr at 1 sample")
      ->check(CLI::IsMember({"auto", "forward", "deferred"}));
  cmd->add_option("--environment", args.image.environment,
                  "Environment of the metal and pbr looks: procedural (built in), a name of "
                  "Blender's HDRIs (interior, studio, city, ...; blender-data), or an .exr/.hdr "
                  "file (default: interior where installed, else procedural)");
  cmd->add_option("--metal", args.image.metal,
                  "Workpiece metal of --image (its measured F0): steel, aluminium, titanium, "
                  "brass, carbide")
      ->check(CLI::IsMember({"steel", "aluminium", "titanium", "brass", "carbide"}));
  cmd->add_option("--environment-rotation", args.image.environment_rotation_deg,
                  "Turn the environment about z by this many degrees (Blender's Mapping Z)")
      ->check(CLI::Range(-180.0, 180.0));
  cmd->add_option("--environment-strength", args.image.environment_strength,
                  "Scale on the environment's light")
      ->check(CLI::Range(0.0, 16.0));
  cmd->add_option("--exposure", args.image.exposure, "Exposure of --image (linear factor)")
      ->check(CLI::Range(0.05, 8.0));
  cmd->add_option("--tone-curve", args.image.tone_curve,
                  "Tone curve of the metal and pbr looks: pbr-neutral (Khronos PBR Neutral) or "
                  "aces (Narkowicz's ACES fit)")
      ->check(CLI::IsMember({"pbr-neutral", "aces"}));
  cmd->add_option("--background", args.image.background,
                  "Behind the part in --image: plain (the background colour), environment (the "
                  "environment, blurred) or studio (a neutral sweep)")
      ->check(CLI::IsMember({"plain", "environment", "studio"}));
  cmd->add_option("--contact-shadow", args.image.contact_shadow,
                  "Darkness of the soft shadow on the ground under the part (0: none)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--ao-radius", args.image.ao_radius_mm,
                  "Ambient occlusion radius, mm, of deferred frames (--samples 1; 0: none)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_flag("--show-normals", args.image.show_normals,
                "Overlay each vertex normal as a line (geometry shader)");
  cmd->add_option("--chunk-cells", args.chunk_cells,
                  "Lattice cells per mesh chunk edge (re-meshing and level-of-detail unit)")
      ->check(CLI::Range(4, 62));
  cmd->add_option("--cluster-chunks", args.cluster_chunks,
                  "With --lod: simplify blocks of K chunks per side as one, across their seams, "
                  "for far views; one tier per K (default 4 16; 0: no clusters)")
      ->check(CLI::Range(0, 32));
  cmd->add_option("--threads", args.threads, "Worker threads for cutting and meshing")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--print", args.print, "Also print the report to stdout");
  cmd->callback([&args, &exit_code] { exit_code = runSimulate(args); });
}

int runSimulate(const SimulateArgs& args) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  if (!args.mesh_path.empty()) {  // refuse a bad name before the work
    if (auto format = sim::meshFormatOf(args.mesh_path); !format) {
      std::cerr << "dextwin simulate: --mesh: " << format.error().message << "\n";
      return 2;
    }
  }
  if (!args.image.path.empty()) {
    if (auto checked = checkImageArgs(args.image); !checked) {
      std::cerr << "dextwin simulate: " << checked.error().message << "\n";
      return 2;
    }
  }
  // The run's stages on a terminal, redrawn as the time passes.
  const bool want_mesh =
      !args.mesh_path.empty() || args.mesh_report || args.lod_error_mm || !args.image.path.empty();
  const int stages = 3 + (args.patches_dir.empty() ? 0 : 1) + (want_mesh ? 1 : 0) +
                     (args.mesh_path.empty() ? 0 : 1) + (args.image.path.empty() ? 0 : 1);
  ProgressBar bar = ProgressBar::onStderr("simulate", stages, "");
  bar.tick();
  int stage = 0;
  const auto next = [&](std::string_view what) { bar.update(stage++, what); };
  // A message after the bar's line, not inside it.
  const auto failed = [&bar](int code, const std::string& message) {
    bar.finish();
    std::cerr << "dextwin simulate: " << message << "\n";
    return code;
  };
  next("loading the scene");
  auto scene = sim::loadSceneFile(args.scene_path);
  if (!scene) {
    return failed(2, scene.error().message);
  }
  const double load_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  sim::SessionOptions options;
  options.resolution_mm = args.resolution_mm;
  if (args.grid_offset_cells) options.grid_offset_cells = sim::Vec3(*args.grid_offset_cells);
  options.merge_tolerance_mm = args.merge_tolerance_mm;
  options.threads = args.threads;
  options.chunk_cells = args.chunk_cells;
  options.mesher = meshSettings(args.lod_error_mm, args.cluster_chunks);
  auto session = sim::Session::create(*scene, options);
  if (!session) {
    return failed(2, args.scene_path + ": " + session.error().message);
  }
  next("cutting");
  if (auto cut = session->runProcesses(); !cut) {
    return failed(2, args.scene_path + ": " + cut.error().message);
  }
  const sim::Simulation* run = &session->simulation();
  sim::FigureTimings timings;
  timings.load_ms = load_ms;
  next("analysing");
  auto analyzed = sim::analyzeProcesses(*scene);
  if (!analyzed) {
    return failed(2, args.scene_path + ": " + analyzed.error().message);
  }
  const sim::ProcessAnalyses analyses = std::move(analyzed).value();
  std::vector<PatchFiles> patch_files;
  double patches_ms = 0;
  if (!args.patches_dir.empty()) {
    next("writing the patches");
    const auto tp = Clock::now();
    const std::vector<sim::PatchSource> sources = sim::patchSources(analyses);
    const sim::PatchImageFormat format =
        args.patch_format == "tiff" ? sim::PatchImageFormat::Tiff : sim::PatchImageFormat::Exr;
    auto files = writePatchFiles(sources, args.patches_dir, format);
    if (!files) {
      return failed(1, "--patches: " + files.error().message);
    }
    patch_files = std::move(files).value();
    patches_ms = std::chrono::duration<double, std::milli>(Clock::now() - tp).count();
  }
  // The surface only where something asks for it.
  std::optional<sim::MeshFigures> mesh;
  if (want_mesh) {
    next("meshing");
    mesh.emplace(sim::measureMesh(*session, args.lod_error_mm));
  }
  if (!args.mesh_path.empty()) {
    next("writing the mesh");
    const auto te = Clock::now();
    const sim::TriangleMesh& out = mesh->lod ? mesh->lod->mesh : mesh->full.mesh;
    if (auto written = sim::writeMeshFile(out, args.mesh_path); !written) {
      return failed(1, "--mesh: " + written.error().message);
    }
    timings.export_ms = std::chrono::duration<double, std::milli>(Clock::now() - te).count();
  }
  std::optional<ImageRun> image;
  if (!args.image.path.empty()) {
    next("rendering");
    auto rendered = renderImage(args.image, *scene, run->model, *mesh->snapshot, analyses);
    if (!rendered) {
      return failed(1, "--image: " + rendered.error().message);
    }
    image = std::move(rendered).value();
  }
  timings.total_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  boost::json::object report =
      sim::figures(*scene, *run, mesh ? &*mesh : nullptr, analyses, args.threads, timings);
  if (!patch_files.empty()) {
    report["patch_files"] = patchFilesReport(patch_files);
    report["timings_ms"].as_object()["patch_export"] = patches_ms;
  }
  // What ran, so a reader knows which sections to expect.
  report["parts"] = boost::json::object{
      {"cut", true},
      {"topography", !analyses.revolving.empty() || !analyses.broaching.empty()},
      {"patches", !args.patches_dir.empty()},
      {"mesh", mesh.has_value()},
      {"render", image.has_value()}};
  if (image) report["render"] = imageReport(args.image, *image);
  const std::string text = boost::json::serialize(report);

  bar.update(stages);
  bar.finish();
  if (args.report_path == "-") {
    std::cout << text << "\n";
  } else if (!args.report_path.empty()) {
    std::ofstream out(args.report_path);
    out << text << "\n";
    if (!out) {
      std::cerr << "dextwin simulate: cannot write the report to " << args.report_path << "\n";
      return 1;
    }
  }
  if (args.print && args.report_path != "-") std::cout << text << "\n";
  return 0;
}

}  // namespace dextwin::cli
