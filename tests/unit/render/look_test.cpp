// The looks as a viewer sees them (issue 16): the metal and PBR views differ under one
// environment; grooves finer than a pixel are filtered into the lobe so that the look tends to
// the resolved one's as the camera closes in; and a camera move over sub-pixel grooves does not
// sparkle. On the standard turning scene, simulated here, under blender-data's interior.exr.
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/scene_resources.h"
#include "draw_frame.h"
#include "gl_test.h"
#include "render_scene.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

namespace dextwin::render {
namespace {

constexpr int kWidth = 320, kHeight = 180;

double srgbToLinear(std::uint8_t v) {
  const double c = v / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

class Look : public test::GlTest {
 protected:
  static SceneResourcesOptions options(float exaggeration = 1.0f) {
    SceneResourcesOptions o;
    o.environment_name = "interior";
    o.height_exaggeration = exaggeration;
    return o;
  }
  // The frame's RGBA8 pixels (rows top first).
  std::vector<std::uint8_t> draw(const dextwin::test::RenderScene& scene,
                                 const SceneResources& resources, ViewMode mode,
                                 const Camera& camera) {
    if (!shaders_) shaders_.emplace(ShaderLibraryOptions{}, log().logger());
    FrameSettings settings;
    settings.mode = mode;
    settings.uniform_values["contact_shadow"] = {0.0f};  // the background is then one colour
    return test::drawFrame(*shaders_, *scene.snapshot, resources, settings, camera, log());
  }
  // Whether a pixel shows the part: anything but the background colour.
  static bool onPart(const std::uint8_t* p, const FrameSettings& s = {}) {
    for (int c = 0; c < 3; ++c) {
      const double bg = std::round(s.background_srgb[c] * 255.0);
      if (std::abs(p[c] - bg) > 1.5) return true;
    }
    return false;
  }

 private:
  std::optional<ShaderLibrary> shaders_;
};

TEST_F(Look, MetalAndPbrDifferVisiblyUnderOneEnvironment) {
  const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene("turning", 0.5, {0.5});
  auto resources = SceneResources::create(scene.scene, scene.run->model, scene.patches, options());
  ASSERT_TRUE(resources.ok()) << resources.error().message;
  const Camera camera = frameBox(scene.bounds, ViewPreset::Iso, kWidth, kHeight);
  const std::vector<std::uint8_t> metal = draw(scene, *resources, ViewMode::Metal, camera);
  const std::vector<std::uint8_t> pbr = draw(scene, *resources, ViewMode::Pbr, camera);
  ASSERT_EQ(metal.size(), pbr.size());
  double sum = 0;
  std::size_t pixels = 0;
  for (std::size_t i = 0; i + 3 < metal.size(); i += 4) {
    if (!onPart(&metal[i]) && !onPart(&pbr[i])) continue;
    for (int c = 0; c < 3; ++c) sum += std::abs(int(metal[i + c]) - int(pbr[i + c]));
    ++pixels;
  }
  const double mean = sum / (3.0 * static_cast<double>(pixels));
  std::printf("metal vs pbr: mean |difference| %.2f of 255 over %zu part pixels\n", mean, pixels);
  EXPECT_GT(pixels, 5000u);
  // Measured 26.4 (before this issue both reflected the same studio and differed by 1.8).
  EXPECT_GT(mean, 15.0) << "the metal and PBR looks are nearly the same";
}

// The same patch of the turned face, framed ever closer (zoom 1 ... 16 from the front): at zoom
// 1 the feed marks are far finer than a pixel and live only in the lobe, at 16 they are drawn.
// The mean linear value of the face's centre region (the whole frame at 16, the matching
// centre at lower zooms) must stay near the resolved one's. Measured (h 0.25, exaggeration 4):
// PBR 0.312 0.312 0.310 0.302 0.282, metal 0.390 0.390 0.389 0.387 0.381 — the filtered lobe is
// up to 10.6 % (PBR) and 2.3 % (metal) brighter than the grooves it stands for. Adding the
// variance twice over (alpha^2 += 4 s2, as before this issue) gave 15.3 % and 3.2 %, and fails.
TEST_F(Look, FilteredGroovesTendToTheResolvedLookAsTheCameraClosesIn) {
  const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene("turning", 0.25);
  auto resources =
      SceneResources::create(scene.scene, scene.run->model, scene.patches, options(4.0f));
  ASSERT_TRUE(resources.ok()) << resources.error().message;
  const Camera base = frameBox(scene.bounds, ViewPreset::Front, kWidth, kHeight);
  const double z_max = 16.0;
  for (ViewMode mode : {ViewMode::Pbr, ViewMode::Metal}) {
    std::vector<double> means;
    for (double z : {1.0, 2.0, 4.0, 8.0, 16.0}) {
      const Camera camera = zoomed(base, z);
      const std::vector<std::uint8_t> px = draw(scene, *resources, mode, camera);
      const double f = z / z_max;  // of each side, the region z_max frames
      const int x0 = static_cast<int>(std::round(kWidth * (0.5 - 0.5 * f)));
      const int x1 = static_cast<int>(std::round(kWidth * (0.5 + 0.5 * f)));
      const int y0 = static_cast<int>(std::round(kHeight * (0.5 - 0.5 * f)));
      const int y1 = static_cast<int>(std::round(kHeight * (0.5 + 0.5 * f)));
      double sum = 0;
      int n = 0;
      for (int y = y0; y < std::max(y1, y0 + 1); ++y)
        for (int x = x0; x < std::max(x1, x0 + 1); ++x) {
          const std::uint8_t* p = &px[static_cast<std::size_t>((y * kWidth + x) * 4)];
          for (int c = 0; c < 3; ++c) sum += srgbToLinear(p[c]);
          ++n;
        }
      means.push_back(sum / (3.0 * n));
    }
    std::printf("%s: mean linear value at zoom 1, 2, 4, 8, 16: %.4f %.4f %.4f %.4f %.4f\n",
                std::string(viewModeName(mode)).c_str(), means[0], means[1], means[2], means[3],
                means[4]);
    const double bound = mode == ViewMode::Pbr ? 0.12 : 0.028;
    for (std::size_t i = 0; i + 1 < means.size(); ++i)
      EXPECT_LT(std::abs(means[i] - means.back()), bound * means.back())
          << viewModeName(mode) << " zoom " << (1 << i);
  }
}

// Nine frames of a slow orbit (0.25 degrees a frame) about the turned part, whole in view, its
// patch's cells (0.1 mm) a third of a pixel and exaggerated 16 times: a pixel's value may drift
// with the motion but must not jump back and forth. The flicker of frame i is
// |f_i - (f_{i-1} + f_{i+1}) / 2| per channel over the part's pixels. Measured: PBR mean 0.248,
// 99th percentile 1.0 levels of 255; metal 0.219 and 1.0. The same frames with the patch's
// filtering switched off (its normals point-sampled at every footprint) gave PBR 0.308 and 1.5,
// metal 0.240: both fail.
TEST_F(Look, ASlowOrbitOverSubPixelGroovesDoesNotSparkle) {
  const dextwin::test::RenderScene scene = dextwin::test::loadRenderScene("turning", 0.25);
  auto resources =
      SceneResources::create(scene.scene, scene.run->model, scene.patches, options(16.0f));
  ASSERT_TRUE(resources.ok()) << resources.error().message;
  const Camera base = frameBox(scene.bounds, ViewPreset::Front, kWidth, kHeight);
  for (ViewMode mode : {ViewMode::Pbr, ViewMode::Metal}) {
    std::vector<std::vector<std::uint8_t>> frames;
    for (int i = 0; i < 9; ++i) {
      Camera camera = base;
      const double a = glm::radians(0.25 * i);
      const glm::dvec3 rel = camera.eye_mm - camera.target_mm;
      camera.eye_mm =
          camera.target_mm + glm::dvec3(std::cos(a) * rel.x - std::sin(a) * rel.y,
                                        std::sin(a) * rel.x + std::cos(a) * rel.y, rel.z);
      frames.push_back(draw(scene, *resources, mode, camera));
    }
    std::vector<double> flicker;
    for (std::size_t i = 1; i + 1 < frames.size(); ++i)
      for (std::size_t p = 0; p + 3 < frames[i].size(); p += 4) {
        if (!onPart(&frames[i - 1][p]) || !onPart(&frames[i][p]) || !onPart(&frames[i + 1][p]))
          continue;
        for (std::size_t c = 0; c < 3; ++c)
          flicker.push_back(
              std::abs(frames[i][p + c] - 0.5 * (frames[i - 1][p + c] + frames[i + 1][p + c])));
      }
    ASSERT_GT(flicker.size(), 10000u);
    double mean = 0;
    for (double f : flicker) mean += f;
    mean /= static_cast<double>(flicker.size());
    std::sort(flicker.begin(), flicker.end());
    const double p99 = flicker[flicker.size() * 99 / 100];
    std::printf("%s: flicker mean %.3f, 99th percentile %.2f levels of 255\n",
                std::string(viewModeName(mode)).c_str(), mean, p99);
    EXPECT_LT(mean, mode == ViewMode::Pbr ? 0.28 : 0.23) << viewModeName(mode);
    EXPECT_LE(p99, 1.0) << viewModeName(mode);
  }
}

}  // namespace
}  // namespace dextwin::render
