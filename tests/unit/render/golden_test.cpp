// Golden images: every view of every standard scene, drawn on llvmpipe, against the PNGs under
// tests/golden/. A frame passes with PSNR >= 45 dB and at most 0.5 % of its pixels off by more
// than 4 levels in any channel. Frames here are bit-identical from run to run and across the
// sessions that made them (Mesa 22.3 llvmpipe, AVX-512 Xeon); the margin is for llvmpipe's
// rounding on another CPU. Measured on the pocket's metal view under interior.exr: its key light
// (the environment's brightest area) 20 % brighter gives 44.5 dB and 2835 pixels (4.9 %) over 4
// levels, halving the shininess 37.2 dB and 3929 pixels (6.8 %) — both fail
// (Golden.ASmallChangeOfLightOrMaterialFailsTheTolerance).
//
// DEXTWIN_UPDATE_GOLDEN=1 rewrites the PNGs from this build (look at them before committing).
// A failing frame writes <name>.actual.png and <name>.diff.png into the working directory.
#include "dextwin/render/frame_encode.h"
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/scene_resources.h"
#include "gl_test.h"
#include "image_compare.h"
#include "render_scene.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace dextwin::render {
namespace {

constexpr int kWidth = 320, kHeight = 180;
constexpr double kMinPsnrDb = 45.0;
constexpr int kLevels = 4;
constexpr double kMaxPixelsOver = 0.005;

// The shipped look, pinned: blender-data's interior.exr (which .ci/install-deps installs) rather
// than whatever defaultEnvironment() finds on the machine.
SceneResourcesOptions goldenOptions() {
  SceneResourcesOptions options;
  options.environment_name = "interior";
  return options;
}

bool updating() {
  const char* v = std::getenv("DEXTWIN_UPDATE_GOLDEN");
  return v && std::string(v) == "1";
}

std::vector<std::uint8_t> readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class Golden : public test::GlTest {
 protected:
  // Draws `mode` of `scene` with `look` at the golden size.
  // `settings` gives the frame's parameters, `samples` the target's (4: MSAA, shaded forward;
  // 1: the live frames' deferred path, with ambient occlusion).
  Frame draw(const dextwin::test::RenderScene& scene, const SceneResources& resources,
             const SceneLook& look, ViewMode mode, const Camera& camera,
             FrameSettings settings = {}, int samples = 4) {
    FrameRenderer renderer(library());
    Frame frame{kWidth, kHeight, PixelType::Rgba8, {}, {}};
    auto target = OffscreenTarget::create({kWidth, kHeight, samples, ColorFormat::Rgba8});
    EXPECT_TRUE(target.ok()) << target.error().message;
    if (!target.ok()) return frame;
    settings.mode = mode;
    resources.applyLegends(settings);
    auto stats = renderer.render(*scene.snapshot, look, camera, settings, *target,
                                 resources.patchCoordinates());
    EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.error().message) << "\n" << log().text();
    if (stats.ok()) {
      EXPECT_GT(stats->triangles_drawn, 0u);
    }
    target->readRgba8(frame.rgba8);
    return frame;
  }

  // `frame` against tests/golden/<name>.png (nullopt, with a failure, where it cannot be read).
  std::optional<dextwin::test::ImageDifference> compareWithGolden(const Frame& frame,
                                                                  const std::string& name,
                                                                  Frame* golden_out = nullptr) {
    const std::string path = std::string(DEXTWIN_GOLDEN_DIR) + "/" + name + ".png";
    const std::vector<std::uint8_t> golden_bytes = readFile(path);
    EXPECT_FALSE(golden_bytes.empty())
        << "no golden image " << path << " (DEXTWIN_UPDATE_GOLDEN=1 writes it)";
    if (golden_bytes.empty()) return std::nullopt;
    auto golden = decodeImage(golden_bytes);
    EXPECT_TRUE(golden.ok()) << path << ": " << (golden.ok() ? "" : golden.error().message);
    if (!golden.ok()) return std::nullopt;
    EXPECT_EQ(golden->width_px, kWidth);
    EXPECT_EQ(golden->height_px, kHeight);
    if (golden->width_px != kWidth || golden->height_px != kHeight) return std::nullopt;
    if (golden_out) *golden_out = *golden;
    return dextwin::test::compareFrames(frame, *golden, kLevels);
  }

  static bool withinTolerance(const dextwin::test::ImageDifference& d) {
    const double over = static_cast<double>(d.pixels_over) / static_cast<double>(d.pixels);
    return d.psnr_db >= kMinPsnrDb && over <= kMaxPixelsOver;
  }

  // Draws `mode` of `scene` and compares it with tests/golden/<name>.png.
  void check(const dextwin::test::RenderScene& scene, SceneResources& resources, ViewMode mode,
             const Camera& camera, const std::string& name, const FrameSettings& settings = {},
             int samples = 4) {
    SCOPED_TRACE(name);
    const Frame frame = draw(scene, resources, resources.look(), mode, camera, settings, samples);
    ASSERT_EQ(frame.rgba8.size(), static_cast<std::size_t>(kWidth) * kHeight * 4);
    EncodeOptions png;
    png.format = ImageFormat::Png8;
    png.png_compression = 9;
    const std::string path = std::string(DEXTWIN_GOLDEN_DIR) + "/" + name + ".png";
    if (updating()) {
      auto bytes = encodeImage(frame, png);
      ASSERT_TRUE(bytes.ok());
      std::ofstream(path, std::ios::binary)
          .write(reinterpret_cast<const char*>(bytes->data()),
                 static_cast<std::streamsize>(bytes->size()));
      return;
    }
    Frame golden;
    const auto d = compareWithGolden(frame, name, &golden);
    ASSERT_TRUE(d.has_value());
    const double over = static_cast<double>(d->pixels_over) / static_cast<double>(d->pixels);
    EXPECT_GE(d->psnr_db, kMinPsnrDb) << "max difference " << d->max_abs_diff << " levels";
    EXPECT_LE(over, kMaxPixelsOver) << d->pixels_over << " pixels off by more than " << kLevels;
    if (!withinTolerance(*d)) {
      auto bytes = encodeImage(frame, png);
      if (bytes.ok())
        std::ofstream(name + ".actual.png", std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes->data()),
                   static_cast<std::streamsize>(bytes->size()));
      dextwin::test::writeDifferenceImage(frame, golden, name + ".diff.png");
    }
  }

  // Every view of a scene from the iso framing.
  void checkAllModes(const std::string& scene_name, double h_mm) {
    const dextwin::test::RenderScene scene =
        dextwin::test::loadRenderScene(scene_name, h_mm, {h_mm});
    auto resources =
        SceneResources::create(scene.scene, scene.run->model, scene.patches, goldenOptions());
    ASSERT_TRUE(resources.ok()) << resources.error().message;
    const Camera camera = frameBox(scene.bounds, ViewPreset::Iso, kWidth, kHeight);
    for (ViewMode mode : {ViewMode::Metal, ViewMode::Tool, ViewMode::Pbr, ViewMode::Height,
                          ViewMode::Normals, ViewMode::Roughness})
      check(scene, *resources, mode, camera, scene_name + "-" + std::string(viewModeName(mode)));
  }

  ShaderLibrary& library() {
    if (!shaders_) shaders_.emplace(ShaderLibraryOptions{}, log().logger());  // built-in copies
    return *shaders_;
  }

 private:
  std::optional<ShaderLibrary> shaders_;
};

TEST_F(Golden, Pocket) {
  checkAllModes("pocket", 0.5);
}
TEST_F(Golden, Scallops) {
  checkAllModes("scallops", 0.5);
}
TEST_F(Golden, Turning) {
  checkAllModes("turning", 0.5);
}
TEST_F(Golden, Grinding) {
  checkAllModes("grinding", 0.5);
}
TEST_F(Golden, Broaching) {
  checkAllModes("broaching", 0.5);
}

// A close-up of the turned surface, where the feed marks of the height field resolve.
TEST_F(Golden, TurningCloseUp) {
  const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene("turning", 0.25);
  SceneResourcesOptions options = goldenOptions();
  options.height_exaggeration = 4.0f;
  auto resources = SceneResources::create(scene.scene, scene.run->model, scene.patches, options);
  ASSERT_TRUE(resources.ok()) << resources.error().message;
  const Camera camera = zoomed(frameBox(scene.bounds, ViewPreset::Front, kWidth, kHeight), 16.0);
  for (ViewMode mode : {ViewMode::Metal, ViewMode::Height, ViewMode::Normals})
    check(scene, *resources, mode, camera, "turning-closeup-" + std::string(viewModeName(mode)));
}

// The live frames' path (1 sample, deferred): ambient occlusion in the pocket's corners, and the
// other backdrops — the studio sweep behind the pocket, the blurred environment behind the turned
// part — each with the default contact shadow.
TEST_F(Golden, DeferredWithOcclusionAndBackdrops) {
  for (const auto& [scene_name, mode, background] :
       {std::tuple{"pocket", ViewMode::Pbr, 2.0f}, std::tuple{"turning", ViewMode::Metal, 1.0f}}) {
    const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene(scene_name, 0.5, {0.5});
    auto resources =
        SceneResources::create(scene.scene, scene.run->model, scene.patches, goldenOptions());
    ASSERT_TRUE(resources.ok()) << resources.error().message;
    FrameSettings settings;
    settings.uniform_values["background"] = {background};
    check(scene, *resources, mode, frameBox(scene.bounds, ViewPreset::Iso, kWidth, kHeight),
          std::string(scene_name) + "-" + std::string(viewModeName(mode)) + "-deferred-" +
              (background == 2.0f ? "studio" : "environment"),
          settings, 1);
  }
}

// The tolerance is one a real regression exceeds: the pocket's metal view with its key light 20 %
// brighter, or its materials' shininess 60 -> 30, must fail against the golden image.
TEST_F(Golden, ASmallChangeOfLightOrMaterialFailsTheTolerance) {
  if (updating()) GTEST_SKIP() << "updating the golden images";
  const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene("pocket", 0.5, {0.5});
  auto resources =
      SceneResources::create(scene.scene, scene.run->model, scene.patches, goldenOptions());
  ASSERT_TRUE(resources.ok()) << resources.error().message;
  const Camera camera = frameBox(scene.bounds, ViewPreset::Iso, kWidth, kHeight);
  const SceneLook look = resources->look();
  ASSERT_FALSE(look.lights.empty());

  // Unchanged: within the tolerance (the same frame as Golden.Pocket's).
  const auto same =
      compareWithGolden(draw(scene, *resources, look, ViewMode::Metal, camera), "pocket-metal");
  ASSERT_TRUE(same.has_value());
  EXPECT_TRUE(withinTolerance(*same)) << same->psnr_db << " dB";

  std::vector<Light> brighter(look.lights.begin(), look.lights.end());
  brighter[0].color *= 1.2f;
  SceneLook changed = look;
  changed.lights = brighter;
  const auto light =
      compareWithGolden(draw(scene, *resources, changed, ViewMode::Metal, camera), "pocket-metal");
  ASSERT_TRUE(light.has_value());
  std::printf("20 %% brighter key light: %.1f dB, %zu pixels over %d levels\n", light->psnr_db,
              light->pixels_over, kLevels);
  EXPECT_FALSE(withinTolerance(*light))
      << "a 20 % brighter key light passes: " << light->psnr_db << " dB, " << light->pixels_over
      << " pixels over " << kLevels << " levels";

  MaterialTable duller = *look.materials;
  for (std::uint32_t i = 0; i < duller.materials().size(); ++i)
    duller.material(i).shininess = 30.0f;
  changed = look;
  changed.materials = &duller;
  const auto material =
      compareWithGolden(draw(scene, *resources, changed, ViewMode::Metal, camera), "pocket-metal");
  ASSERT_TRUE(material.has_value());
  std::printf("shininess 30: %.1f dB, %zu pixels over %d levels\n", material->psnr_db,
              material->pixels_over, kLevels);
  EXPECT_FALSE(withinTolerance(*material))
      << "shininess 30 instead of 60 passes: " << material->psnr_db << " dB";
}

// The roughness view shows the local Ra of the patch's map, region by region: the turned part
// drawn with a map of 0.4 um below mid pass and 1.6 um above matches, pixel for pixel, the part
// drawn with a uniform 0.4 um map below and with a uniform 1.6 um map above, except for a band
// at the change (the map's linear filtering and its mips).
TEST_F(Golden, RoughnessViewShowsTheLocalRaOfEachRegion) {
  if (updating()) GTEST_SKIP() << "updating the golden images";
  dextwin::test::RenderScene scene = dextwin::test::loadRenderScene("turning", 0.5, {0.5});
  ASSERT_EQ(scene.revolving.size(), 1u);
  const sim::RoughnessMap measured = scene.revolving[0].ra_map;
  const double mid = 0.5 * (measured.u0_mm + measured.u1_mm);
  const auto withMap = [&](auto ra_at_u) {
    sim::RoughnessMap m = measured;
    for (int r = 0; r < m.rows; ++r)
      for (int c = 0; c < m.cols; ++c)
        m.ra_um[static_cast<std::size_t>(r * m.cols + c)] =
            ra_at_u(m.u0_mm + (m.u1_mm - m.u0_mm) * c / (m.cols - 1));
    return m;
  };
  const sim::RoughnessMap split = withMap([&](double u) { return u < mid ? 0.4f : 1.6f; });
  const sim::RoughnessMap low = withMap([](double) { return 0.4f; });
  const sim::RoughnessMap high = withMap([](double) { return 1.6f; });
  const Camera camera = frameBox(scene.bounds, ViewPreset::Front, kWidth, kHeight);
  const auto drawWith = [&](const sim::RoughnessMap& map) {
    std::vector<sim::PatchSource> patches = scene.patches;
    patches[0].ra_map = &map;
    auto resources = SceneResources::create(scene.scene, scene.run->model, patches);
    EXPECT_TRUE(resources.ok()) << resources.error().message;
    Frame frame{kWidth, kHeight, PixelType::Rgba8, {}, {}};
    if (!resources.ok()) return frame;
    FrameRenderer renderer(library());
    auto target = OffscreenTarget::create({kWidth, kHeight, 1, ColorFormat::Rgba8});
    EXPECT_TRUE(target.ok());
    FrameSettings settings;
    settings.mode = ViewMode::Roughness;
    settings.ra_range_um = {0.0f, 2.0f};  // one legend for all three frames
    auto stats = renderer.render(*scene.snapshot, resources->look(), camera, settings, *target,
                                 resources->patchCoordinates());
    EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.error().message);
    target->readRgba8(frame.rgba8);
    return frame;
  };
  const Frame a = drawWith(split), lo = drawWith(low), hi = drawWith(high);
  ASSERT_EQ(a.rgba8.size(), lo.rgba8.size());
  const auto near = [](const Frame& x, const Frame& y, std::size_t p) {
    for (std::size_t c = 0; c < 3; ++c)
      if (std::abs(int(x.rgba8[p * 4 + c]) - int(y.rgba8[p * 4 + c])) > 2) return false;
    return true;
  };
  std::size_t differing = 0, as_low = 0, as_high = 0, neither = 0;
  double low_row = 0, high_row = 0;
  for (std::size_t p = 0; p < a.pixelCount(); ++p) {
    if (near(lo, hi, p)) continue;  // background, the end face: no patch there
    ++differing;
    const double row = static_cast<double>(p / kWidth);
    if (near(a, lo, p)) {
      ++as_low;
      low_row += row;
    } else if (near(a, hi, p)) {
      ++as_high;
      high_row += row;
    } else {
      ++neither;
    }
  }
  ASSERT_GT(differing, 5000u) << "the turned face should cover much of the frame";
  EXPECT_GT(as_low, differing / 3);
  EXPECT_GT(as_high, differing / 3);
  EXPECT_LT(neither, differing / 20) << "pixels like neither uniform map (the band at mid pass)";
  // Rows count from the top: the low-Ra half (small u, low z) lies below the high-Ra half.
  EXPECT_GT(low_row / static_cast<double>(as_low), high_row / static_cast<double>(as_high));
}

}  // namespace
}  // namespace dextwin::render
