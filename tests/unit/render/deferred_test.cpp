// The deferred path (FrameRenderer with ShadingPath::Deferred, gbuffer.h) against the forward
// one: every view of every standard scene, drawn both ways on a 1-sample target, must give the
// same frame within rounding (with ambient occlusion, which only the deferred path has, off);
// and when each path is taken (ShadingPath::Auto) or refused.
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/scene_resources.h"
#include "gl_test.h"
#include "image_compare.h"
#include "render_scene.h"

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace dextwin::render {
namespace {

constexpr int kWidth = 320, kHeight = 180;

class DeferredShading : public test::GlTest {
 protected:
  struct Drawn {
    FrameStats stats;
    Frame frame;
  };
  Drawn draw(const dextwin::test::RenderScene& scene, const SceneResources& resources,
             FrameSettings settings, const Camera& camera, int samples = 1) {
    Drawn d{{}, Frame{camera.width_px, camera.height_px, PixelType::Rgba8, {}, {}}};
    auto target =
        OffscreenTarget::create({camera.width_px, camera.height_px, samples, ColorFormat::Rgba8});
    EXPECT_TRUE(target.ok()) << target.error().message;
    if (!target.ok()) return d;
    // Ambient occlusion needs the neighbours' surfaces, which only the deferred path has
    // (occlusion_test.cpp): off, so that both paths draw the same look.
    settings.uniform_values.try_emplace("ao_radius_mm", std::vector<float>{0.0f});
    resources.applyLegends(settings);
    auto stats = renderer().render(*scene.snapshot, resources.look(), camera, settings, *target,
                                   resources.patchCoordinates());
    EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.error().message) << "\n" << log().text();
    if (stats.ok()) d.stats = *stats;
    target->readRgba8(d.frame.rgba8);
    return d;
  }

  // Every view of `scene` from `camera`, forward and deferred: the same frame, within rounding
  // (the look is compiled into two programs, whose last bits may differ on another CPU).
  void checkAllModes(const dextwin::test::RenderScene& scene, const SceneResources& resources,
                     const Camera& camera, const std::string& name, bool show_normals = false) {
    for (ViewMode mode : {ViewMode::Metal, ViewMode::Tool, ViewMode::Pbr, ViewMode::Height,
                          ViewMode::Normals, ViewMode::Roughness}) {
      SCOPED_TRACE(name + " " + std::string(viewModeName(mode)));
      FrameSettings settings;
      settings.mode = mode;
      settings.show_normals = show_normals;
      settings.shading = ShadingPath::Forward;
      const Drawn forward = draw(scene, resources, settings, camera);
      settings.shading = ShadingPath::Deferred;
      const Drawn deferred = draw(scene, resources, settings, camera);
      EXPECT_FALSE(forward.stats.deferred);
      EXPECT_TRUE(deferred.stats.deferred);
      EXPECT_GT(deferred.stats.triangles_drawn, 0u);
      EXPECT_EQ(forward.stats.triangles_drawn, deferred.stats.triangles_drawn);
      EXPECT_EQ(forward.stats.variants, deferred.stats.variants);
      // Measured here: identical in every view of every scene. A real fault is far outside: with
      // the patch coordinates left out of the broached part's buffers, 1103 pixels differ by up
      // to 255 levels.
      const dextwin::test::ImageDifference d =
          dextwin::test::compareFrames(forward.frame, deferred.frame, 0);
      EXPECT_LE(d.max_abs_diff, 1);
      EXPECT_LE(d.pixels_over, d.pixels / 1000) << "pixels that differ at all";
    }
  }

  void checkScene(const std::string& scene_name) {
    const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene(scene_name, 0.5, {0.5});
    auto resources = SceneResources::create(scene.scene, scene.run->model, scene.patches);
    ASSERT_TRUE(resources.ok()) << resources.error().message;
    checkAllModes(scene, *resources, frameBox(scene.bounds, ViewPreset::Iso, kWidth, kHeight),
                  scene_name);
  }

  FrameRenderer& renderer() {
    if (!shaders_) shaders_.emplace(ShaderLibraryOptions{}, log().logger());  // built-in copies
    if (!renderer_) renderer_.emplace(*shaders_);
    return *renderer_;
  }

 private:
  std::optional<ShaderLibrary> shaders_;
  std::optional<FrameRenderer> renderer_;
};

TEST_F(DeferredShading, MatchesForwardOnThePocket) {
  checkScene("pocket");
}
TEST_F(DeferredShading, MatchesForwardOnTheScallops) {
  checkScene("scallops");
}
TEST_F(DeferredShading, MatchesForwardOnTheTurnedPart) {
  checkScene("turning");
}
TEST_F(DeferredShading, MatchesForwardOnTheGroundPart) {
  checkScene("grinding");
}
// Broaching has planar height patches: the surface buffers then carry patch coordinates.
TEST_F(DeferredShading, MatchesForwardOnTheBroachedPart) {
  checkScene("broaching");
}

// Where the feed marks resolve (bicubic normals, not the filtered path), with the normals
// overlay depth-tested against the surface buffers' depth.
TEST_F(DeferredShading, MatchesForwardInACloseUpWithTheNormalsOverlay) {
  const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene("turning", 0.25);
  SceneResourcesOptions options;
  options.height_exaggeration = 4.0f;
  auto resources = SceneResources::create(scene.scene, scene.run->model, scene.patches, options);
  ASSERT_TRUE(resources.ok()) << resources.error().message;
  const Camera camera = zoomed(frameBox(scene.bounds, ViewPreset::Front, kWidth, kHeight), 16.0);
  checkAllModes(scene, *resources, camera, "turning close-up", /*show_normals=*/true);
}

// Auto defers where the look is costly, on one sample only. The pocket's milled faces are noisy
// and it has no height patch: metal, PBR and normals (which perturbs by the noise) are deferred;
// tool, roughness and height (no patch to sample) are not.
TEST_F(DeferredShading, AutoDefersTheCostlyLooksOnOneSampleOnly) {
  const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene("pocket", 0.5, {0.5});
  auto resources = SceneResources::create(scene.scene, scene.run->model, scene.patches);
  ASSERT_TRUE(resources.ok()) << resources.error().message;
  const Camera camera = frameBox(scene.bounds, ViewPreset::Iso, 64, 36);
  const std::pair<ViewMode, bool> expected[] = {
      {ViewMode::Metal, true}, {ViewMode::Pbr, true},        {ViewMode::Normals, true},
      {ViewMode::Tool, false}, {ViewMode::Roughness, false}, {ViewMode::Height, false}};
  for (const auto& [mode, deferred] : expected) {
    SCOPED_TRACE(std::string(viewModeName(mode)));
    FrameSettings settings;
    settings.mode = mode;
    EXPECT_EQ(draw(scene, *resources, settings, camera, 1).stats.deferred, deferred);
    EXPECT_FALSE(draw(scene, *resources, settings, camera, 4).stats.deferred);
  }
}

TEST_F(DeferredShading, TheSurfaceBuffersFollowTheTargetSize) {
  const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene("pocket", 0.5, {0.5});
  auto resources = SceneResources::create(scene.scene, scene.run->model, scene.patches);
  ASSERT_TRUE(resources.ok()) << resources.error().message;
  FrameSettings settings;
  for (int width : {64, 96, 48}) {
    SCOPED_TRACE(width);
    const Camera camera = frameBox(scene.bounds, ViewPreset::Iso, width, width * 9 / 16);
    settings.shading = ShadingPath::Deferred;
    const Drawn deferred = draw(scene, *resources, settings, camera);
    settings.shading = ShadingPath::Forward;
    const Drawn forward = draw(scene, *resources, settings, camera);
    EXPECT_LE(dextwin::test::compareFrames(forward.frame, deferred.frame).max_abs_diff, 1);
  }
}

TEST_F(DeferredShading, AMultisampledTargetIsRefusedNamingTheSettingAndTheSamples) {
  const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene("pocket", 0.5, {0.5});
  auto resources = SceneResources::create(scene.scene, scene.run->model, scene.patches);
  ASSERT_TRUE(resources.ok()) << resources.error().message;
  const Camera camera = frameBox(scene.bounds, ViewPreset::Iso, 64, 36);
  auto target = OffscreenTarget::create({64, 36, 4, ColorFormat::Rgba8});
  ASSERT_TRUE(target.ok()) << target.error().message;
  FrameSettings settings;
  settings.shading = ShadingPath::Deferred;
  auto stats = renderer().render(*scene.snapshot, resources->look(), camera, settings, *target,
                                 resources->patchCoordinates());
  ASSERT_FALSE(stats.ok());
  EXPECT_NE(stats.error().message.find("FrameSettings.shading"), std::string::npos)
      << stats.error().message;
  EXPECT_NE(stats.error().message.find("4 samples"), std::string::npos) << stats.error().message;
  EXPECT_EQ(parseShadingPath("deferred").value(), ShadingPath::Deferred);
  const auto bad = parseShadingPath("tiled");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("\"tiled\""), std::string::npos);
}

}  // namespace
}  // namespace dextwin::render
