// Frame benchmarks of the renderer on the standard turning scene (h = 0.1 mm, the scene's own),
// meshed with levels of detail 0.2 and 0.8 mm and clusters of 4 and 16 chunks per side, on
// whatever EGL device the machine has (llvmpipe here). Each frame is timed from
// FrameRenderer::render to glFinish, after a warm-up frame (shader builds, chunk upload) outside
// the timing.
//
//   Frame/<mode>/<framing>/<width>/<pixel error>/<samples>/<clusters>/<shading>/<look>
//     mode: ViewMode (0 metal, 1 tool, 2 pbr, 3 height, 4 normals, 5 roughness).
//     framing 0: whole part (iso), 1: close-up (front, 16x zoom) of the turned surface.
//     samples: 1, or 4 (MSAA, which costs about 3x the fragment work on llvmpipe here).
//     clusters: 1 draws clusters where they fit the pixel error; 0 the chunks' own levels only
//     (whole part at 720p, for the comparison in one process).
//     shading: ShadingPath (0 auto, 1 forward, 2 deferred); 1-sample frames run both paths.
//     look: 2 the full look (the defaults); for the metal and PBR live frames (whole part, 720p,
//     deferred) also 0 without ambient occlusion and contact shadow, 1 with ambient occlusion
//     only (lookValues).
//     counters: triangles drawn, clusters drawn, chunks culled, the largest projected LOD error
//     (px), deferred (1 when shaded through the surface buffers), fs_lanes_per_pixel (fragment
//     shader invocations of all passes per covered pixel, where GL_ARB_pipeline_statistics_query
//     is there; llvmpipe counts 16 per 4x4 block it runs a shader on, so in the forward path this
//     is how many times the look runs per visible pixel), and the error of the frame: PSNR (dB)
//     and mean |diff| (8-bit levels) against a 4x
//     supersampled reference of the same frame (4x the width and height, 1 sample, box-filtered
//     down; the same geometric error in mm), which is what moire, sparkle or jagged edges lower.
//   EncodeJpeg/<width>: the metal frame (whole part, 4x MSAA) to JPEG q85 through OpenImageIO,
//     with the JPEG's PSNR against the frame as its error.
// Targets (issue 5, this machine's llvmpipe): metal view at 1280x720 under 45 ms; its JPEG under
// 4 ms.
//
//   build/release/tests/bench/bench_render [--benchmark_filter=Frame/0/]
#include "dextwin/render/egl_context.h"
#include "dextwin/render/frame_encode.h"
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/scene_resources.h"
#include "gl_object.h"
#include "image_compare.h"
#include "render_scene.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace dextwin::render {
namespace {

// What every benchmark shares: one context, the scene, its resources and one renderer (so the
// chunks upload once).
struct Bench {
  EglContext context;
  std::optional<ShaderLibrary> shaders;
  test::RenderScene scene;
  std::optional<SceneResources> resources;
  std::optional<FrameRenderer> renderer;
};

Bench& bench() {
  static std::unique_ptr<Bench> b = [] {
    auto context = EglContext::create();
    if (!context) throw std::runtime_error(context.error().message);
    auto p = std::unique_ptr<Bench>(new Bench{std::move(context).value(), {}, {}, {}, {}});
    p->shaders.emplace(ShaderLibraryOptions{}, nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    p->scene = test::loadRenderScene("turning", 0.1, {0.2, 0.8}, 2, {4, 16});
    auto resources = SceneResources::create(p->scene.scene, p->scene.run->model, p->scene.patches);
    if (!resources) throw std::runtime_error(resources.error().message);
    p->resources.emplace(std::move(resources).value());
    p->renderer.emplace(*p->shaders);
    std::fprintf(
        stderr,
        "turning scene at h = 0.1 mm: %zu triangles, %zu chunks, %zu clusters, set up in %.0f ms\n",
        p->scene.snapshot->triangleCount(), p->scene.snapshot->chunks.size(),
        p->scene.snapshot->clusters.size(),
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    return p;
  }();
  return *b;
}

Camera framing(int which, int width, int height) {
  const sim::Aabb& box = bench().scene.bounds;
  if (which == 0) return frameBox(box, ViewPreset::Iso, width, height);
  return zoomed(frameBox(box, ViewPreset::Front, width, height), 16.0);
}

struct Drawn {
  FrameStats stats;
  Frame frame;
};

// The look's optional parts by BM_Frame's last argument: 0 none of them, 1 ambient occlusion,
// 2 and the contact shadow (the defaults: the full look).
std::map<std::string, std::vector<float>> lookValues(int look) {
  std::map<std::string, std::vector<float>> values;
  if (look < 1) values["ao_radius_mm"] = {0.0f};
  if (look < 2) values["contact_shadow"] = {0.0f};
  return values;
}
const char* lookName(int look) {
  static const char* names[] = {" bare", " +ao", ""};
  return names[std::clamp(look, 0, 2)];
}

Drawn draw(const sim::MeshSnapshot& snapshot, ViewMode mode, const Camera& camera, int samples,
           double max_error_px, int look = 2) {
  Bench& b = bench();
  auto target =
      OffscreenTarget::create({camera.width_px, camera.height_px, samples, ColorFormat::Rgba8});
  if (!target) throw std::runtime_error(target.error().message);
  FrameSettings settings;
  settings.uniform_values = lookValues(look);
  settings.mode = mode;
  settings.max_error_px = max_error_px;
  b.resources->applyLegends(settings);
  auto stats = b.renderer->render(snapshot, b.resources->look(), camera, settings, *target,
                                  b.resources->patchCoordinates());
  if (!stats) throw std::runtime_error(stats.error().message);
  Drawn d{*stats, Frame{camera.width_px, camera.height_px, PixelType::Rgba8, {}, {}}};
  target->readRgba8(d.frame.rgba8);
  return d;
}

// Box-filters a frame `factor` times smaller in each direction.
Frame downsample(const Frame& f, int factor) {
  Frame out = Frame::blank(f.width_px / factor, f.height_px / factor, PixelType::Rgba8);
  for (int y = 0; y < out.height_px; ++y)
    for (int x = 0; x < out.width_px; ++x)
      for (int c = 0; c < 4; ++c) {
        int sum = 0;
        for (int j = 0; j < factor; ++j)
          for (int i = 0; i < factor; ++i)
            sum +=
                f.rgba8[(static_cast<std::size_t>(y * factor + j) * f.width_px + x * factor + i) *
                            4 +
                        c];
        out.rgba8[(static_cast<std::size_t>(y) * out.width_px + x) * 4 + c] =
            static_cast<std::uint8_t>((sum + factor * factor / 2) / (factor * factor));
      }
  return out;
}

void BM_Frame(benchmark::State& state) {
  const auto mode = static_cast<ViewMode>(state.range(0));
  const int width = static_cast<int>(state.range(2));
  const int height = width * 9 / 16;
  const double max_error_px = static_cast<double>(state.range(3));
  const Camera camera = framing(static_cast<int>(state.range(1)), width, height);
  Bench& b = bench();
  const int samples = static_cast<int>(state.range(4));
  const bool clusters = state.range(5) != 0;
  const auto shading = static_cast<ShadingPath>(state.range(6));
  const int look = static_cast<int>(state.range(7));
  // Without clusters: the same snapshot with its clusters left out (the same chunks).
  sim::MeshSnapshot chunks_only;
  if (!clusters) {
    chunks_only = *b.scene.snapshot;
    chunks_only.clusters.clear();
  }
  const sim::MeshSnapshot& snapshot = clusters ? *b.scene.snapshot : chunks_only;
  auto target = OffscreenTarget::create({width, height, samples, ColorFormat::Rgba8});
  if (!target) {
    state.SkipWithError(target.error().message.c_str());
    return;
  }
  FrameSettings settings;
  settings.uniform_values = lookValues(look);
  settings.mode = mode;
  settings.max_error_px = max_error_px;
  settings.shading = shading;
  b.resources->applyLegends(settings);
  const SceneLook scene_look = b.resources->look();
  const PatchCoordinatesFn coordinates = b.resources->patchCoordinates();
  FrameStats stats;
  {  // warm-up: builds the variants, uploads the chunks
    auto s = b.renderer->render(snapshot, scene_look, camera, settings, *target, coordinates);
    if (!s) {
      state.SkipWithError(s.error().message.c_str());
      return;
    }
    glFinish();
  }
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto s = b.renderer->render(snapshot, scene_look, camera, settings, *target, coordinates);
    glFinish();
    state.SetIterationTime(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    stats = *s;
  }
  // Fragment shader invocations per covered pixel (one more frame, outside the timing).
  if (static const bool statistics = hasGlExtension("GL_ARB_pipeline_statistics_query");
      statistics) {
    // glGenQueries, not glCreateQueries: Mesa 22.3's DSA creation refuses the statistics target.
    GLuint names[2] = {0, 0};
    glGenQueries(2, names);
    Query invocations = Query::adopt(names[0]);
    Query passed = Query::adopt(names[1]);
    glBeginQuery(GL_FRAGMENT_SHADER_INVOCATIONS_ARB, invocations.get());
    glBeginQuery(GL_SAMPLES_PASSED, passed.get());
    (void)b.renderer->render(snapshot, scene_look, camera, settings, *target, coordinates);
    glEndQuery(GL_FRAGMENT_SHADER_INVOCATIONS_ARB);
    glEndQuery(GL_SAMPLES_PASSED);
    GLuint64 shaded = 0, covered = 0;
    glGetQueryObjectui64v(invocations.get(), GL_QUERY_RESULT, &shaded);
    glGetQueryObjectui64v(passed.get(), GL_QUERY_RESULT, &covered);
    // Deferred frames count each covered pixel twice: in the surface pass and the shading pass.
    const double pixels = static_cast<double>(covered) / (stats.deferred ? 2.0 : 1.0);
    if (pixels > 0) state.counters["fs_lanes_per_pixel"] = static_cast<double>(shaded) / pixels;
  }
  // The error against a 4x supersampled reference of the same frame.
  Frame frame{width, height, PixelType::Rgba8, {}, {}};
  target->readRgba8(frame.rgba8);
  Camera big = camera;
  big.width_px = width * 4;
  big.height_px = height * 4;
  const Drawn reference = draw(snapshot, mode, big, 1, max_error_px * 4, look);
  const Frame small = downsample(reference.frame, 4);
  const test::ImageDifference d = test::compareFrames(frame, small);
  double mean_abs = 0;
  for (std::size_t i = 0; i < frame.rgba8.size(); ++i)
    if (i % 4 != 3) mean_abs += std::abs(int(frame.rgba8[i]) - int(small.rgba8[i]));
  mean_abs /= 3.0 * static_cast<double>(frame.pixelCount());
  state.counters["triangles"] = static_cast<double>(stats.triangles_drawn);
  state.counters["chunks_culled"] = static_cast<double>(stats.chunks_culled);
  state.counters["clusters"] = static_cast<double>(stats.clusters_drawn);
  state.counters["deferred"] = stats.deferred ? 1.0 : 0.0;
  state.counters["lod_error_px"] = stats.max_lod_error_px;
  state.counters["psnr_db"] = d.psnr_db;
  state.counters["mean_diff"] = mean_abs;
  state.counters["max_diff"] = d.max_abs_diff;
  state.SetLabel(std::string(viewModeName(mode)) + (state.range(1) == 0 ? " whole" : " close-up") +
                 (samples > 1 ? " msaa" : "") + (clusters ? "" : " no-clusters") +
                 (stats.deferred ? " deferred" : " forward") + lookName(look));
}

void frameArgs(benchmark::internal::Benchmark* b) {
  for (int mode = 0; mode <= static_cast<int>(ViewMode::Roughness); ++mode)
    for (int framing_id : {0, 1})
      for (int width : {1280, 1920})
        for (int error : {1, 3})
          for (int samples : {1, 4}) {
            if (framing_id == 1 && error == 3) continue;  // close-ups draw full resolution anyway
            if (samples == 1) {
              for (ShadingPath path : {ShadingPath::Forward, ShadingPath::Deferred})
                b->Args({mode, framing_id, width, error, samples, 1, static_cast<int>(path), 2});
            } else {
              b->Args({mode, framing_id, width, error, samples, 1, 0, 2});
            }
          }
  // What the look's optional parts cost: the live frame (whole part, 720p, 1 px, deferred) of
  // the metal and PBR views, bare and with ambient occlusion only.
  for (int mode : {static_cast<int>(ViewMode::Metal), static_cast<int>(ViewMode::Pbr)})
    for (int look : {0, 1}) b->Args({mode, 0, 1280, 1, 1, 1, 2, look});
}
// The same frames without clusters, for the comparison: whole part, 720p, 1 px.
void frameArgsWithoutClusters(benchmark::internal::Benchmark* b) {
  for (int mode = 0; mode <= static_cast<int>(ViewMode::Roughness); ++mode)
    for (int samples : {1, 4}) b->Args({mode, 0, 1280, 1, samples, 0, 0, 2});
}
BENCHMARK(BM_Frame)
    ->Apply(frameArgsWithoutClusters)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame)->Apply(frameArgs)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_EncodeJpeg(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const Drawn d =
      draw(*bench().scene.snapshot, ViewMode::Metal, framing(0, width, width * 9 / 16), 4, 1.0);
  EncodeOptions options;
  options.format = ImageFormat::Jpeg;
  options.jpeg_quality = 85;
  std::vector<std::uint8_t> bytes;
  for (auto _ : state) {
    if (auto s = encodeImage(d.frame, options, bytes); !s) {
      state.SkipWithError(s.error().message.c_str());
      return;
    }
  }
  auto decoded = decodeImage(bytes);
  state.counters["bytes"] = static_cast<double>(bytes.size());
  if (decoded) state.counters["psnr_db"] = test::compareFrames(d.frame, *decoded).psnr_db;
}
BENCHMARK(BM_EncodeJpeg)->Arg(1280)->Arg(1920)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dextwin::render

BENCHMARK_MAIN();
