// Ambient occlusion (shaders/ambient_occlusion.glsl, the deferred pass) and the backdrop
// (shaders/backdrop.frag): on the pocket, occlusion darkens the inside corners and nothing that is
// open; the backdrop's modes draw behind the part, the same forward and deferred, and the contact
// shadow darkens the ground under the part and nothing far from it.
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/scene_resources.h"
#include "draw_frame.h"
#include "gl_test.h"
#include "render_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

constexpr int kWidth = 320, kHeight = 180;

class Occlusion : public test::GlTest {
 protected:
  static const dextwin::test::RenderScene& pocket() {
    static const dextwin::test::RenderScene scene =
        dextwin::test::loadRenderScene("pocket", 0.5, {0.5});
    return scene;
  }
  const SceneResources& resources() {
    if (!resources_) {
      SceneResourcesOptions o;
      o.environment_name = "interior";
      auto made = SceneResources::create(pocket().scene, pocket().run->model, pocket().patches, o);
      EXPECT_TRUE(made.ok()) << made.error().message;
      if (made.ok()) resources_.emplace(std::move(made).value());
    }
    return *resources_;
  }
  std::vector<std::uint8_t> draw(FrameSettings settings, const Camera& camera,
                                 ShadingPath path = ShadingPath::Deferred) {
    if (!shaders_) shaders_.emplace(ShaderLibraryOptions{}, log().logger());
    settings.shading = path;
    return test::drawFrame(*shaders_, *pocket().snapshot, resources(), settings, camera, log());
  }
  static FrameSettings settingsOf(ViewMode mode,
                                  std::initializer_list<std::pair<const char*, float>> values) {
    FrameSettings s;
    s.mode = mode;
    for (const auto& [name, value] : values) s.uniform_values[name] = {value};
    return s;
  }
  static double luma(const std::vector<std::uint8_t>& px, std::size_t i) {
    return (px[4 * i] + px[4 * i + 1] + px[4 * i + 2]) / 3.0;
  }
  // The part's pixels: those that differ from the plain background with no shadow.
  std::vector<bool> partPixels(const Camera& camera) {
    const FrameSettings plain = settingsOf(ViewMode::Tool, {{"contact_shadow", 0.0f}});
    const std::vector<std::uint8_t> px = draw(plain, camera);
    std::vector<bool> part(px.size() / 4, false);
    for (std::size_t i = 0; i < part.size(); ++i)
      for (int c = 0; c < 3; ++c)
        if (std::abs(px[4 * i + c] - std::round(plain.background_srgb[c] * 255.0)) > 1.5)
          part[i] = true;
    return part;
  }

 private:
  std::optional<ShaderLibrary> shaders_;
  std::optional<SceneResources> resources_;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

TEST_F(Occlusion, DarkensThePocketsCornersAndNothingOpen) {
  const Camera camera = frameBox(pocket().bounds, ViewPreset::Iso, kWidth, kHeight);
  const std::vector<bool> part = partPixels(camera);
  for (ViewMode mode : {ViewMode::Pbr, ViewMode::Metal}) {
    SCOPED_TRACE(std::string(viewModeName(mode)));
    const std::vector<std::uint8_t> open = draw(settingsOf(mode, {{"ao_radius_mm", 0.0f}}), camera);
    const std::vector<std::uint8_t> occluded = draw(settingsOf(mode, {}), camera);  // the defaults
    ASSERT_EQ(open.size(), occluded.size());
    std::vector<double> darkening;
    double brightest = -1e9;
    for (std::size_t i = 0; i < part.size(); ++i) {
      if (!part[i]) continue;
      const double d = luma(open, i) - luma(occluded, i);
      darkening.push_back(d);
      brightest = std::max(brightest, -d);
    }
    ASSERT_GT(darkening.size(), 5000u);
    const double p50 = percentile(darkening, 0.5), p99 = percentile(darkening, 0.99);
    const double darkened = static_cast<double>(std::count_if(darkening.begin(), darkening.end(),
                                                              [](double d) { return d > 2.0; })) /
                            static_cast<double>(darkening.size());
    std::printf(
        "[ measured ] %s: darkening median %.2f, 99th percentile %.1f levels; %.1f %% of "
        "%zu part pixels darker by more than 2; brightest change %.2f\n",
        std::string(viewModeName(mode)).c_str(), p50, p99, 100.0 * darkened, darkening.size(),
        brightest);
    EXPECT_LE(brightest, 1.0);  // occlusion only takes light away
    EXPECT_LE(p50, 0.5);        // the open faces (most of the part) keep their light
    // The corners and the pocket walls' feet darken visibly (measured: 7.7 PBR, 9.3 metal; 0
    // without occlusion).
    EXPECT_GE(p99, 5.0);
    EXPECT_GT(darkened, 0.01);
    EXPECT_LT(darkened, 0.5);
  }
}

TEST_F(Occlusion, TheBackdropIsTheSameForwardAndDeferred) {
  const Camera camera = frameBox(pocket().bounds, ViewPreset::Iso, kWidth, kHeight);
  const std::vector<bool> part = partPixels(camera);
  for (int background : {0, 1, 2}) {
    SCOPED_TRACE("background " + std::to_string(background));
    const FrameSettings s =
        settingsOf(ViewMode::Pbr, {{"background", static_cast<float>(background)}});
    const std::vector<std::uint8_t> deferred = draw(s, camera, ShadingPath::Deferred);
    const std::vector<std::uint8_t> forward = draw(s, camera, ShadingPath::Forward);
    int worst = 0;
    for (std::size_t i = 0; i < part.size(); ++i)
      if (!part[i])
        for (int c = 0; c < 3; ++c)
          worst = std::max(worst, std::abs(deferred[4 * i + c] - forward[4 * i + c]));
    EXPECT_LE(worst, 1);
  }
}

TEST_F(Occlusion, TheBackgroundModesDrawWhatTheyName) {
  const Camera camera = frameBox(pocket().bounds, ViewPreset::Iso, kWidth, kHeight);
  const std::vector<bool> part = partPixels(camera);
  const auto row = [&](const std::vector<std::uint8_t>& px, int y) {
    double sum = 0;
    int n = 0;
    for (int x = 0; x < kWidth; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kWidth + static_cast<std::size_t>(x);
      if (part[i]) continue;
      sum += luma(px, i);
      ++n;
    }
    return n ? sum / n : -1.0;
  };
  // No shadow, so that the ground's darkening does not enter the comparison.
  const auto drawn = [&](float background, float rotation) {
    return draw(settingsOf(ViewMode::Pbr, {{"background", background},
                                           {"contact_shadow", 0.0f},
                                           {"env_rotation_deg", rotation}}),
                camera);
  };
  const std::vector<std::uint8_t> plain = drawn(0, 0), sweep = drawn(2, 0);
  const std::vector<std::uint8_t> environment = drawn(1, 0), turned = drawn(1, 90);
  const FrameSettings defaults;
  for (std::size_t i = 0; i < part.size(); ++i) {
    if (part[i]) continue;
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(plain[4 * i + c], std::round(defaults.background_srgb[c] * 255.0), 1.0);
  }
  // The sweep: light at the bottom, dark at the top (row 0).
  std::printf("[ measured ] studio sweep: bottom row %.1f, top row %.1f levels\n",
              row(sweep, kHeight - 1), row(sweep, 0));
  EXPECT_GT(row(sweep, kHeight - 1) - row(sweep, 0), 60.0);
  // The environment: not uniform, and it turns with the environment's rotation.
  double sum = 0, sum_sq = 0, turned_diff = 0, n = 0;
  for (std::size_t i = 0; i < part.size(); ++i) {
    if (part[i]) continue;
    const double l = luma(environment, i);
    sum += l;
    sum_sq += l * l;
    turned_diff += std::abs(l - luma(turned, i));
    ++n;
  }
  const double mean = sum / n, spread = std::sqrt(std::max(sum_sq / n - mean * mean, 0.0));
  std::printf(
      "[ measured ] environment background: mean %.1f, spread %.1f levels; turned 90 "
      "degrees changes it by %.1f on average\n",
      mean, spread, turned_diff / n);
  EXPECT_GT(spread, 5.0);
  EXPECT_GT(turned_diff / n, 5.0);
}

TEST_F(Occlusion, TheContactShadowLiesUnderThePart) {
  const Camera camera = frameBox(pocket().bounds, ViewPreset::Iso, kWidth, kHeight);
  const std::vector<bool> part = partPixels(camera);
  const std::vector<std::uint8_t> none =
      draw(settingsOf(ViewMode::Metal, {{"contact_shadow", 0.0f}}), camera);
  const std::vector<std::uint8_t> shadowed =
      draw(settingsOf(ViewMode::Metal, {{"contact_shadow", 1.0f}}), camera);
  // The shadow's darkening per background pixel; where it is, against the part's outline.
  std::size_t darker = 0, brighter = 0, background = 0, touching = 0;
  double deepest = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kWidth + static_cast<std::size_t>(x);
      if (part[i]) continue;
      ++background;
      const double d = luma(none, i) - luma(shadowed, i);
      brighter += d < -0.5;
      if (d <= 2.0) continue;
      ++darker;
      deepest = std::max(deepest, d);
      // Next to the part's outline (a part pixel within 2 pixels).
      bool near = false;
      for (int dy = -2; dy <= 2 && !near; ++dy)
        for (int dx = -2; dx <= 2 && !near; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx >= 0 && yy >= 0 && xx < kWidth && yy < kHeight)
            near = part[static_cast<std::size_t>(yy) * kWidth + static_cast<std::size_t>(xx)];
        }
      touching += near;
    }
  const auto corner_unchanged = [&](int x, int y) {
    const std::size_t i = static_cast<std::size_t>(y) * kWidth + static_cast<std::size_t>(x);
    return std::abs(luma(none, i) - luma(shadowed, i)) <= 0.5;
  };
  std::printf(
      "[ measured ] contact shadow: %zu of %zu background pixels darker by more than 2 "
      "levels (deepest %.1f), %zu of them next to the part\n",
      darker, background, deepest, touching);
  EXPECT_EQ(brighter, 0u);
  EXPECT_GT(deepest, 15.0);
  EXPECT_GT(darker, background / 50);   // a visible patch
  EXPECT_LT(darker, background / 2);    // not the whole ground
  EXPECT_GT(touching, 20u);             // it meets the part
  EXPECT_TRUE(corner_unchanged(0, 0));  // the far ground, top left and right (rows top first)
  EXPECT_TRUE(corner_unchanged(kWidth - 1, 0));
}

}  // namespace
}  // namespace dextwin::render
