// FrameRenderer and what it draws with: camera framing and frustum, level-of-detail choice,
// incremental chunk upload, culling, and the metal view's Blinn-Phong against its closed form.
#include "dextwin/render/frame_renderer.h"

#include "chunk_buffers.h"
#include "dextwin/render/builtin_shaders.h"
#include "dextwin/render/lod_select.h"
#include "dextwin/render/parameter_values.h"
#include "gl_test.h"

#include <unistd.h>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

// A square of side `size_mm` in the plane z = z_mm, facing +z, as one chunk of `tag`.
std::shared_ptr<sim::ChunkMesh> square(glm::ivec3 chunk, sim::Vec3 center_mm, double size_mm,
                                       std::uint32_t tag, std::uint64_t version = 1) {
  auto m = std::make_shared<sim::ChunkMesh>();
  m->chunk = chunk;
  m->version = version;
  m->origin_mm = center_mm;
  const float h = static_cast<float>(size_mm / 2);
  m->positions = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  m->normals.assign(4, sim::packNormal({0, 0, 1}));
  m->vertex_cells = {0, 1, 2, 3};
  m->cell_stride = 1;
  m->indices = {0, 1, 2, 0, 2, 3};
  m->groups = {{tag, 0, 6}};
  return m;
}

TEST(Camera, FrameBoxKeepsTheWholeBoxInView) {
  sim::Aabb box{{-50, -50, 0}, {50, 50, 100}};
  for (ViewPreset p : {ViewPreset::Iso, ViewPreset::Front, ViewPreset::Top, ViewPreset::Left}) {
    const Camera c = frameBox(box, p, 1280, 720);
    const glm::dmat4 vp = c.viewProjection();
    double extent = 0;  // largest |ndc| over the corners
    for (int i = 0; i < 8; ++i) {
      const sim::Vec3 corner{i & 1 ? box.hi.x : box.lo.x, i & 2 ? box.hi.y : box.lo.y,
                             i & 4 ? box.hi.z : box.lo.z};
      const glm::dvec4 clip = vp * glm::dvec4(corner, 1.0);
      ASSERT_GT(clip.w, 0.0);
      const glm::dvec3 ndc = glm::dvec3(clip) / clip.w;
      extent = std::max({extent, std::abs(ndc.x), std::abs(ndc.y)});
      EXPECT_GT(ndc.z, -1.0);
      EXPECT_LT(ndc.z, 1.0);
    }
    EXPECT_LT(extent, 1.0) << viewPresetName(p);
    EXPECT_GT(extent, 0.5) << viewPresetName(p) << ": the box should fill the view";
    EXPECT_TRUE(c.frustum().intersects(box));
  }
}

TEST(Camera, PixelsPerMmMatchesTheProjectionOfAMillimetre) {
  sim::Aabb box{{-10, -10, -10}, {10, 10, 10}};
  const Camera c = frameBox(box, ViewPreset::Front, 800, 600);
  // A 1 mm segment across the view at the target projects to pixelsPerMm pixels.
  const glm::dmat4 vp = c.viewProjection();
  const auto px = [&](sim::Vec3 p) {
    const glm::dvec4 clip = vp * glm::dvec4(p, 1.0);
    return glm::dvec2(clip) / clip.w * glm::dvec2(c.width_px / 2.0, c.height_px / 2.0);
  };
  const double measured =
      glm::length(px(c.target_mm + sim::Vec3(0.5, 0, 0)) - px(c.target_mm - sim::Vec3(0.5, 0, 0)));
  EXPECT_NEAR(c.pixelsPerMm(c.target_mm), measured, 1e-9 * measured);
}

TEST(Camera, FrustumRejectsBoxesBehindAndBeside) {
  Camera c;
  c.eye_mm = {0, -100, 0};
  c.target_mm = {0, 0, 0};
  const Frustum f = c.frustum();
  EXPECT_TRUE(f.intersects({{-1, -1, -1}, {1, 1, 1}}));
  EXPECT_FALSE(f.intersects({{-1, -300, -1}, {1, -200, 1}}));  // behind the eye
  EXPECT_FALSE(f.intersects({{500, -1, -1}, {510, 1, 1}}));    // far to the side
  EXPECT_FALSE(f.intersects({{-1, 2000, -1}, {1, 2010, 1}}));  // beyond the far plane
}

TEST(Camera, ScreenRectHoldsTheProjectedBoxAndClampsToTheViewport) {
  const sim::Aabb box{{-10, -10, -10}, {10, 10, 10}};
  const Camera c = frameBox(box, ViewPreset::Iso, 320, 180);
  const glm::dmat4 vp = c.viewProjection();
  const sim::Aabb inner{{2, -3, 1}, {6, 1, 4}};
  const PixelRect r = screenRect(c, inner);
  ASSERT_FALSE(r.empty());
  double lo_x = 1e9, lo_y = 1e9, hi_x = -1e9, hi_y = -1e9;
  for (int i = 0; i < 8; ++i) {
    const sim::Vec3 p{i & 1 ? inner.hi.x : inner.lo.x, i & 2 ? inner.hi.y : inner.lo.y,
                      i & 4 ? inner.hi.z : inner.lo.z};
    const glm::dvec4 clip = vp * glm::dvec4(p, 1.0);
    const double x = (clip.x / clip.w * 0.5 + 0.5) * 320, y = (clip.y / clip.w * 0.5 + 0.5) * 180;
    lo_x = std::min(lo_x, x);
    lo_y = std::min(lo_y, y);
    hi_x = std::max(hi_x, x);
    hi_y = std::max(hi_y, y);
  }
  // A pixel of margin, no more than two.
  EXPECT_LE(r.x, lo_x - 1.0);
  EXPECT_GE(r.x, lo_x - 2.0);
  EXPECT_LE(r.y, lo_y - 1.0);
  EXPECT_GE(r.y, lo_y - 2.0);
  EXPECT_GE(r.x + r.width, hi_x + 1.0);
  EXPECT_LE(r.x + r.width, hi_x + 2.0);
  EXPECT_GE(r.y + r.height, hi_y + 1.0);
  EXPECT_LE(r.y + r.height, hi_y + 2.0);

  // Larger than the view: the viewport. Behind the eye: the viewport (not projected).
  const PixelRect all{0, 0, 320, 180};
  const auto same = [](const PixelRect& a, const PixelRect& b) {
    return a.x == b.x && a.y == b.y && a.width == b.width && a.height == b.height;
  };
  EXPECT_TRUE(same(screenRect(c, {{-500, -500, -500}, {500, 500, 500}}), all));
  const sim::Vec3 behind = c.eye_mm - 5.0 * c.viewDirection();
  EXPECT_TRUE(same(screenRect(c, {behind - 1.0, behind + 1.0}), all));
  // Beside the view: empty.
  const sim::Vec3 right = glm::normalize(glm::cross(c.viewDirection(), c.up));
  const sim::Vec3 beside = c.target_mm + 400.0 * right;
  EXPECT_TRUE(screenRect(c, {beside - 1.0, beside + 1.0}).empty());
  // unite: the rectangle holding both; an empty one adds nothing.
  EXPECT_TRUE(same(unite({10, 20, 5, 5}, {30, 5, 10, 2}), PixelRect{10, 5, 30, 20}));
  EXPECT_TRUE(same(unite({}, {3, 4, 5, 6}), PixelRect{3, 4, 5, 6}));
}

TEST(Camera, ParsesPresetsAndNamesBadOnes) {
  EXPECT_EQ(parseViewPreset("top").value(), ViewPreset::Top);
  const auto bad = parseViewPreset("diagonal");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("\"diagonal\""), std::string::npos);
  EXPECT_NE(bad.error().message.find("iso"), std::string::npos);
  EXPECT_EQ(parseViewMode("pbr").value(), ViewMode::Pbr);
  EXPECT_FALSE(parseViewMode("chrome").ok());
}

TEST(LodSelect, TakesTheCoarsestLevelWithinThePixelError) {
  const std::vector<LodLevel> levels{{0.0, 1000}, {0.1, 400}, {0.4, 100}, {1.6, 20}};
  // 5 px per mm: errors 0, 0.5, 2, 8 px.
  const std::vector<LodCandidate> one{{levels, 5.0}};
  EXPECT_EQ(chooseLods(one, 1.0, 1u << 30).level[0], 1);
  EXPECT_EQ(chooseLods(one, 2.0, 1u << 30).level[0], 2);
  EXPECT_EQ(chooseLods(one, 0.1, 1u << 30).level[0], 0);
  const LodChoice c = chooseLods(one, 1.0, 1u << 30);
  EXPECT_EQ(c.triangles, 400u);
  EXPECT_DOUBLE_EQ(c.max_error_px, 0.5);
  EXPECT_FALSE(c.budget_limited);
}

TEST(LodSelect, ABudgetCoarsensTheChunksWhereItCostsTheLeastError) {
  const std::vector<LodLevel> levels{{0.0, 1000}, {0.1, 400}, {0.4, 100}};
  // Near (10 px/mm) and far (1 px/mm) chunks: within 1 px the near one keeps level 1
  // (1 px), the far one takes level 2 (0.4 px).
  const std::vector<LodCandidate> two{{levels, 10.0}, {levels, 1.0}};
  LodChoice c = chooseLods(two, 1.0, 1u << 30);
  EXPECT_EQ(c.level, (std::vector<int>{1, 2}));
  EXPECT_EQ(c.triangles, 500u);
  // 200 triangles: only the near chunk can give more (400 -> 100, +4 px).
  c = chooseLods(two, 1.0, 200);
  EXPECT_EQ(c.level, (std::vector<int>{2, 2}));
  EXPECT_EQ(c.triangles, 200u);
  EXPECT_TRUE(c.budget_limited);
  EXPECT_FALSE(c.over_budget);
  EXPECT_DOUBLE_EQ(c.max_error_px, 4.0);
  // 100 cannot be met.
  c = chooseLods(two, 1.0, 100);
  EXPECT_TRUE(c.over_budget);
  EXPECT_EQ(c.triangles, 200u);
}

TEST(LodSelect, SkipsLevelsThatSaveNothing) {
  // A level whose simplification failed keeps the full triangle count: never chosen.
  const std::vector<LodLevel> levels{{0.0, 1000}, {0.1, 1000}};
  const std::vector<LodCandidate> one{{levels, 1.0}};
  EXPECT_EQ(chooseLods(one, 1.0, 1u << 30).level[0], 1);  // same count, allowed: no worse
  EXPECT_EQ(chooseLods(one, 1.0, 10).triangles, 1000u);
}

class FrameRendererGl : public test::GlTest {};

TEST_F(FrameRendererGl, UploadsOnlyChangedChunksAndDropsRemovedOnes) {
  ChunkBuffers buffers;
  sim::MeshSnapshot s;
  s.version = 1;
  s.chunks = {square({0, 0, 0}, {0, 0, 0}, 10, sim::kFirstCutTag),
              square({1, 0, 0}, {10, 0, 0}, 10, sim::kFirstCutTag)};
  ChunkSyncStats st = buffers.sync(s);
  EXPECT_EQ(st.uploaded, 2u);
  EXPECT_EQ(st.kept, 0u);
  EXPECT_EQ(st.bytes_uploaded, 2u * (4 * 16 + 6 * 4));
  st = buffers.sync(s);
  EXPECT_EQ(st.uploaded, 0u);
  EXPECT_EQ(st.kept, 2u);
  s.version = 2;
  s.chunks[1] = square({1, 0, 0}, {10, 0, 0}, 8, sim::kFirstCutTag, 2);
  st = buffers.sync(s);
  EXPECT_EQ(st.uploaded, 1u);
  EXPECT_EQ(st.kept, 1u);
  s.chunks.pop_back();
  st = buffers.sync(s);
  EXPECT_EQ(st.dropped, 1u);
  EXPECT_EQ(buffers.chunks().size(), 1u);
  EXPECT_EQ(buffers.residentBytes(), 4u * 16 + 6 * 4);
  ASSERT_EQ(buffers.chunks()[0]->bounds_mm.lo, sim::Vec3(-5, -5, 0));
}

// The closed form of surface_shading.glsl's metal view for one light, no reflection: ambient and
// diffuse (on oxide or scale) plus the Blinn-Phong highlight tinted by Schlick's Fresnel.
glm::dvec3 blinnPhong(const Material& m, const Light& light, glm::dvec3 n, glm::dvec3 v) {
  const glm::dvec3 l = glm::normalize(glm::dvec3(light.direction));
  const glm::dvec3 h = glm::normalize(l + v);
  const glm::dvec3 base(m.base_color);
  const glm::dvec3 f0(m.f0);
  const glm::dvec3 fresnel = f0 + (1.0 - f0) * std::pow(1.0 - glm::dot(v, h), 5.0);
  return base * double(m.ambient) +
         glm::dvec3(light.color) *
             (base * double(m.diffuse) * glm::dot(n, l) +
              fresnel * double(m.specular) * std::pow(glm::dot(n, h), double(m.shininess)));
}
// tonemap.glsl: Khronos PBR Neutral, then sRGB.
glm::dvec3 display(glm::dvec3 c) {
  const double x = std::min({c.r, c.g, c.b});
  c -= x < 0.08 ? x - 6.25 * x * x : 0.04;
  const double peak = std::max({c.r, c.g, c.b});
  constexpr double kStart = 0.76, kD = 0.24, kDesaturation = 0.15;
  if (peak >= kStart) {
    const double new_peak = 1.0 - kD * kD / (peak + kD - kStart);
    c *= new_peak / peak;
    const double g = 1.0 - 1.0 / (kDesaturation * (peak - new_peak) + 1.0);
    c = c + (glm::dvec3(new_peak) - c) * g;
  }
  glm::dvec3 out;
  for (int k = 0; k < 3; ++k) {
    const double f = std::clamp(c[k], 0.0, 1.0);
    out[k] = f <= 0.0031308 ? 12.92 * f : 1.055 * std::pow(f, 1 / 2.4) - 0.055;
  }
  return out;
}

TEST_F(FrameRendererGl, MetalViewOfAPlaneIsTheBlinnPhongClosedForm) {
  ShaderLibrary shaders({}, log().logger());  // built-in copies
  FrameRenderer renderer(shaders);
  sim::MeshSnapshot s;
  s.chunks = {square({0, 0, 0}, {0, 0, 0}, 200, sim::kFirstCutTag)};
  Material m;
  m.base_color = {0.5f, 0.4f, 0.3f};
  m.ambient = 0.1f;
  m.diffuse = 0.6f;
  m.specular = 0.8f;
  m.shininess = 20.0f;
  m.reflection = 0.0f;
  MaterialTable materials(m);
  const std::vector<Light> lights{{glm::normalize(glm::vec3(0.3f, -0.4f, 0.8f)), glm::vec3(0.9f)}};
  SceneLook look;
  look.materials = &materials;
  look.lights = lights;
  Camera cam;
  cam.eye_mm = {0, 0, 100};
  cam.target_mm = {0, 0, 0};
  cam.up = {0, 1, 0};
  cam.width_px = cam.height_px = 65;
  cam.near_mm = 10;
  cam.far_mm = 500;
  auto target = OffscreenTarget::create({65, 65, 1, ColorFormat::Rgba32F});
  ASSERT_TRUE(target.ok()) << target.error().message;
  FrameSettings settings;
  auto stats = renderer.render(s, look, cam, settings, *target);
  ASSERT_TRUE(stats.ok()) << stats.error().message << "\n" << log().text();
  EXPECT_EQ(stats->triangles_drawn, 2u);
  EXPECT_EQ(stats->chunks_culled, 0u);
  ASSERT_EQ(stats->variants.size(), 1u);
  EXPECT_EQ(stats->variants[0], (FeatureSet{"VIEW_METAL"}));

  std::vector<float> px;
  target->readRgbaFloat(px);
  const glm::dmat4 inv = glm::inverse(cam.viewProjection());
  double worst = 0;
  for (int row = 2; row < 65; row += 10) {
    for (int col = 2; col < 65; col += 10) {
      // The pixel centre's ray meets the plane z = 0 at p; the view vector is from p to the eye.
      const glm::dvec2 ndc{(col + 0.5) / 65 * 2 - 1, 1 - (row + 0.5) / 65 * 2};
      glm::dvec4 a = inv * glm::dvec4(ndc, -1, 1), b = inv * glm::dvec4(ndc, 1, 1);
      const glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
      const glm::dvec3 p = pa + (pb - pa) * (-pa.z / (pb.z - pa.z));
      const glm::dvec3 c =
          display(blinnPhong(m, lights[0], {0, 0, 1}, glm::normalize(cam.eye_mm - p)));
      const float* got = &px[static_cast<std::size_t>(row * 65 + col) * 4];
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(got[k] - c[k]));
    }
  }
  EXPECT_LT(worst, 2e-4) << "largest difference from the closed form, of 1.0 full scale";
}

TEST_F(FrameRendererGl, CullsChunksOutsideTheViewAndDrawsNothingForThem) {
  ShaderLibrary shaders({}, log().logger());
  FrameRenderer renderer(shaders);
  sim::MeshSnapshot s;
  s.chunks = {square({0, 0, 0}, {0, 0, 0}, 10, sim::kFirstCutTag),
              square({1, 0, 0}, {400, 0, 0}, 10, sim::kFirstCutTag),
              square({2, 0, 0}, {0, 0, 300}, 10, sim::kFirstCutTag)};  // behind the eye
  MaterialTable materials{Material{}};
  const std::vector<Light> lights = studioLights();
  SceneLook look{&materials, {}, nullptr, lights};
  Camera cam;
  cam.eye_mm = {0, 0, 100};
  cam.up = {0, 1, 0};
  cam.width_px = cam.height_px = 32;
  auto target = OffscreenTarget::create({32, 32, 1, ColorFormat::Rgba8});
  ASSERT_TRUE(target.ok());
  auto stats = renderer.render(s, look, cam, FrameSettings{}, *target);
  ASSERT_TRUE(stats.ok()) << stats.error().message;
  EXPECT_EQ(stats->chunks, 3u);
  EXPECT_EQ(stats->chunks_culled, 2u);
  EXPECT_EQ(stats->chunks_drawn, 1u);
  EXPECT_EQ(stats->triangles_drawn, 2u);
}

// A cluster stands in for its members where its error projects within the pixel error, and only
// there: the members and a chunk outside it, two 10 mm squares side by side and one beyond, with
// a cluster of the first two as one 20 x 10 mm rectangle (error 0.5 mm).
TEST_F(FrameRendererGl, AClusterStandsInForItsMembersWhereItsErrorIsBelowAPixel) {
  ShaderLibrary shaders({}, log().logger());
  FrameRenderer renderer(shaders);
  sim::MeshSnapshot s;
  s.chunks = {square({0, 0, 0}, {-5, 0, 0}, 10, sim::kFirstCutTag),
              square({1, 0, 0}, {5, 0, 0}, 10, sim::kFirstCutTag),
              square({2, 0, 0}, {15, 0, 0}, 10, sim::kFirstCutTag)};
  auto cluster = std::make_shared<sim::ClusterMesh>();
  cluster->cluster = {0, 0, 0};
  cluster->chunks_per_side = 2;
  cluster->version = 1;
  cluster->members = {{0, 0, 0}, {1, 0, 0}};
  cluster->error_mm = 0.5;
  cluster->full_triangles = 4;
  cluster->mesh = *square({0, 0, 0}, {0, 0, 0}, 10, sim::kFirstCutTag);
  cluster->mesh.positions = {{-10, -5, 0}, {10, -5, 0}, {10, 5, 0}, {-10, 5, 0}};
  s.clusters = {cluster};
  s.cluster_chunks = {2};
  MaterialTable materials{Material{}};
  const std::vector<Light> lights = studioLights();
  SceneLook look{&materials, {}, nullptr, lights};
  auto target = OffscreenTarget::create({64, 64, 1, ColorFormat::Rgba8});
  ASSERT_TRUE(target.ok());
  Camera cam;
  cam.target_mm = {5, 0, 0};
  cam.up = {0, 1, 0};
  cam.width_px = cam.height_px = 64;

  // Far: 64 px over about 0.83 * 400 mm, so 0.5 mm is well under a pixel.
  cam.eye_mm = {5, 0, 400};
  auto far = renderer.render(s, look, cam, FrameSettings{}, *target);
  ASSERT_TRUE(far.ok()) << far.error().message;
  EXPECT_EQ(far->clusters_drawn, 1u);
  EXPECT_EQ(far->chunks_in_clusters, 2u);
  EXPECT_EQ(far->chunks_drawn, 1u);
  EXPECT_EQ(far->triangles_drawn, 4u);  // the cluster's 2 and the third square's 2
  EXPECT_EQ(far->triangles_full, 6u);
  EXPECT_LE(far->max_lod_error_px, 1.0);
  std::vector<std::uint8_t> with_cluster, without;
  target->readRgba8(with_cluster);
  // The same frame without the cluster: the same pixels (it covers the same rectangle).
  sim::MeshSnapshot plain = s;
  plain.clusters.clear();
  FrameRenderer plain_renderer(shaders);
  ASSERT_TRUE(plain_renderer.render(plain, look, cam, FrameSettings{}, *target).ok());
  target->readRgba8(without);
  EXPECT_EQ(with_cluster, without);

  // Near: 64 px over about 8 mm, 0.5 mm is 4 pixels: the chunks draw themselves.
  cam.eye_mm = {5, 0, 10};
  auto near = renderer.render(s, look, cam, FrameSettings{}, *target);
  ASSERT_TRUE(near.ok()) << near.error().message;
  EXPECT_EQ(near->clusters_drawn, 0u);
  EXPECT_EQ(near->chunks_in_clusters, 0u);
  EXPECT_GE(near->chunks_drawn, 1u);

  // A cluster outside the view but within the pixel error: its members are not drawn either.
  cam.eye_mm = {200, 0, 400};
  cam.target_mm = {200, 0, 0};
  auto away = renderer.render(s, look, cam, FrameSettings{}, *target);
  ASSERT_TRUE(away.ok()) << away.error().message;
  EXPECT_EQ(away->clusters_drawn, 0u);
  EXPECT_EQ(away->chunks_in_clusters, 2u);
  EXPECT_EQ(away->triangles_drawn, 0u);
}

// The stencil tells 255 materials apart: with more in view, Auto shades forward and Deferred is
// refused with the count; with 255, both paths give the same frame.
TEST_F(FrameRendererGl, DeferredShadingTellsUpTo255MaterialsApart) {
  ShaderLibrary shaders({}, log().logger());
  FrameRenderer renderer(shaders);
  Material fallback;
  MaterialTable materials(fallback);
  const auto grid = [&](int count) {
    sim::MeshSnapshot s;
    for (int i = 0; i < count; ++i) {
      const int x = i % 16, y = i / 16;
      s.chunks.push_back(square({x, y, 0}, {x * 2.0 - 15.0, y * 2.0 - 15.0, 0}, 1.8,
                                sim::kFirstCutTag + static_cast<std::uint32_t>(i)));
    }
    return s;
  };
  for (int i = 0; i < 256; ++i) {
    Material m;
    m.base_color = glm::vec3(float(i % 16) / 15.0f, float(i / 16) / 15.0f, 0.5f);
    materials.assign(sim::kFirstCutTag + static_cast<std::uint32_t>(i), materials.add(m));
  }
  const std::vector<Light> lights{{glm::vec3(0, 0, 1), glm::vec3(1.0f)}};
  SceneLook look{&materials, {}, nullptr, lights};
  Camera cam;
  cam.eye_mm = {0, 0, 60};
  cam.up = {0, 1, 0};
  cam.width_px = cam.height_px = 96;
  auto target = OffscreenTarget::create({96, 96, 1, ColorFormat::Rgba8});
  ASSERT_TRUE(target.ok());
  FrameSettings settings;

  const sim::MeshSnapshot many = grid(256);
  auto automatic = renderer.render(many, look, cam, settings, *target);
  ASSERT_TRUE(automatic.ok()) << automatic.error().message;
  EXPECT_FALSE(automatic->deferred);
  EXPECT_EQ(automatic->triangles_drawn, 512u);
  settings.shading = ShadingPath::Deferred;
  auto refused = renderer.render(many, look, cam, settings, *target);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("256 materials"), std::string::npos)
      << refused.error().message;

  const sim::MeshSnapshot fewer = grid(255);
  std::vector<std::uint8_t> deferred, forward;
  auto d = renderer.render(fewer, look, cam, settings, *target);
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_TRUE(d->deferred);
  target->readRgba8(deferred);
  settings.shading = ShadingPath::Forward;
  ASSERT_TRUE(renderer.render(fewer, look, cam, settings, *target).ok());
  target->readRgba8(forward);
  EXPECT_EQ(deferred, forward);
  // And the squares are in their own colours: two squares apart (about 10 px), red differs.
  const std::size_t centre = (48 * 96 + 48) * 4;
  EXPECT_NE(forward[centre], forward[centre + 4 * 10]);
}

TEST_F(FrameRendererGl, ToolViewColoursEachTagAndNeedsNoOtherFeature) {
  ShaderLibrary shaders({}, log().logger());
  FrameRenderer renderer(shaders);
  sim::MeshSnapshot s;
  // Two squares side by side, seen from above, each its own tag and material.
  s.chunks = {square({0, 0, 0}, {-10, 0, 0}, 20, sim::kFirstCutTag),
              square({1, 0, 0}, {10, 0, 0}, 20, sim::kFirstCutTag + 1)};
  Material a, b;
  a.tag_color = {1, 0, 0};
  b.tag_color = {0, 0, 1};
  b.noise_amplitude = 0.5f;  // noisy, but the tool view does not need the noise
  MaterialTable materials(a);
  materials.assign(sim::kFirstCutTag + 1, materials.add(b));
  const std::vector<Light> lights{{glm::vec3(0, 0, 1), glm::vec3(1.0f)}};
  SceneLook look{&materials, {}, nullptr, lights};
  Camera cam;
  cam.eye_mm = {0, 0, 60};
  cam.up = {0, 1, 0};
  cam.width_px = 64;
  cam.height_px = 32;
  auto target = OffscreenTarget::create({64, 32, 1, ColorFormat::Rgba8});
  ASSERT_TRUE(target.ok());
  FrameSettings settings;
  settings.mode = ViewMode::Tool;
  auto stats = renderer.render(s, look, cam, settings, *target);
  ASSERT_TRUE(stats.ok()) << stats.error().message;
  ASSERT_EQ(stats->variants.size(), 1u);
  EXPECT_EQ(stats->variants[0], (FeatureSet{"VIEW_TOOL"}));
  std::vector<std::uint8_t> px;
  target->readRgba8(px);
  const std::uint8_t* left = &px[(16 * 64 + 16) * 4];
  const std::uint8_t* right = &px[(16 * 64 + 48) * 4];
  EXPECT_GT(left[0], 200);
  EXPECT_EQ(left[2], 0);
  EXPECT_GT(right[2], 200);
  EXPECT_EQ(right[0], 0);
}

}  // namespace
}  // namespace dextwin::render

namespace dextwin::render {
namespace {

// A copy of the built-in shaders in a temporary directory, removed at the end.
class ShaderCopy {
 public:
  ShaderCopy()
      : dir_(std::filesystem::temp_directory_path() /
             ("dextwin-shaders-" + std::to_string(::getpid()) + "-" +
              std::to_string(reinterpret_cast<std::uintptr_t>(this)))) {
    std::filesystem::create_directories(dir_);
    for (const BuiltinShader& s : builtinShaders())
      std::ofstream(dir_ / std::string(s.name)) << s.source;
  }
  ~ShaderCopy() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

TEST_F(FrameRendererGl, HotReloadOfABrokenSurfaceShaderKeepsDrawingAndNamesFileAndLine) {
  ShaderCopy copy;
  ShaderLibrary shaders({copy.dir()}, log().logger());
  FrameRenderer renderer(shaders);
  sim::MeshSnapshot s;
  s.chunks = {square({0, 0, 0}, {0, 0, 0}, 200, sim::kFirstCutTag)};
  Material m;
  m.tag_color = {0, 1, 0};
  MaterialTable materials(m);
  const std::vector<Light> lights{{glm::vec3(0, 0, 1), glm::vec3(1.0f)}};
  SceneLook look{&materials, {}, nullptr, lights};
  Camera cam;
  cam.eye_mm = {0, 0, 100};
  cam.up = {0, 1, 0};
  cam.width_px = cam.height_px = 16;
  auto target = OffscreenTarget::create({16, 16, 1, ColorFormat::Rgba8});
  ASSERT_TRUE(target.ok());
  FrameSettings settings;
  settings.mode = ViewMode::Tool;
  const auto centre = [&] {
    auto stats = renderer.render(s, look, cam, settings, *target);
    EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.error().message);
    std::vector<std::uint8_t> px;
    target->readRgba8(px);
    return glm::ivec3(px[(8 * 16 + 8) * 4], px[(8 * 16 + 8) * 4 + 1], px[(8 * 16 + 8) * 4 + 2]);
  };
  const glm::ivec3 before = centre();
  EXPECT_GT(before.g, 200);

  // Break the tool view's colour line: a syntax error on a known line of surface_shading.glsl
  // (which surface.frag includes).
  const std::filesystem::path frag = copy.dir() / "surface_shading.glsl";
  std::string text;
  {
    std::ifstream in(frag);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t at = text.find("  color = u_tag_color * 0.16;");
  ASSERT_NE(at, std::string::npos);
  const int line = 1 + static_cast<int>(std::count(
                           text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  std::string broken = text;
  broken.insert(at, "  this is not glsl;\n");
  std::ofstream(frag) << broken;
  std::filesystem::last_write_time(
      frag, std::filesystem::last_write_time(frag) + std::chrono::seconds(2));
  ReloadReport report = renderer.reloadShaders();
  ASSERT_EQ(report.errors.size(), 1u);
  EXPECT_NE(report.errors[0].message.find("surface_shading.glsl:" + std::to_string(line) + ":"),
            std::string::npos)
      << report.errors[0].message;
  EXPECT_EQ(centre(), before) << "the last good program keeps drawing";

  // A working change (the tool view's colour doubled dimmer) takes effect without a restart.
  std::string dimmer = text;
  dimmer.replace(at, std::string("  color = u_tag_color * 0.16;").size(),
                 "  color = u_tag_color * 0.0;");
  dimmer.replace(dimmer.find("* max(dot(n, u_light_dir[i]), 0.0) * 0.8;"),
                 std::string("* max(dot(n, u_light_dir[i]), 0.0) * 0.8;").size(),
                 "* max(dot(n, u_light_dir[i]), 0.0) * 0.2;");
  std::ofstream(frag) << dimmer;
  std::filesystem::last_write_time(
      frag, std::filesystem::last_write_time(frag) + std::chrono::seconds(4));
  report = renderer.reloadShaders();
  EXPECT_TRUE(report.errors.empty());
  EXPECT_GE(report.programs_rebuilt, 1);
  const glm::ivec3 after = centre();
  EXPECT_LT(after.g, before.g - 60);
  EXPECT_GT(after.g, 20);
}

TEST_F(FrameRendererGl, PublishesTheSurfaceParametersWithRangesForAMaterialEditor) {
  ShaderLibrary shaders({}, log().logger());
  auto params = shaders.parameters(FrameRenderer::surfaceProgram(), {"VIEW_METAL"});
  ASSERT_TRUE(params.ok()) << params.error().message;
  const auto find = [&](const std::string& name) -> const ShaderParameter* {
    for (const ShaderParameter& p : *params)
      if (p.name == name) return &p;
    return nullptr;
  };
  const ShaderParameter* shininess = find("u_shininess");
  ASSERT_NE(shininess, nullptr);
  EXPECT_EQ(shininess->type, ParameterType::Float);
  ASSERT_TRUE(shininess->min && shininess->max);
  EXPECT_FLOAT_EQ(*shininess->min, 1.0f);
  EXPECT_FLOAT_EQ(*shininess->max, 2000.0f);
  ASSERT_EQ(shininess->default_value.size(), 1u);
  EXPECT_FLOAT_EQ(shininess->default_value[0], 60.0f);
  const ShaderParameter* base = find("u_base_color");
  ASSERT_NE(base, nullptr);
  EXPECT_EQ(base->type, ParameterType::Color3);
  EXPECT_EQ(base->label, "Base colour (Phong diffuse, tool view), linear RGB");
}

// The parameter list of the shipped shaders is their annotations: every annotated uniform, by
// its name without "u_", with the annotation's range and label and the initializer as default;
// and GL, compiling each view, reports the same types and initializers for those it keeps.
TEST_F(FrameRendererGl, TheShippedShadersListEveryAnnotatedUniformAsAParameter) {
  ShaderLibrary shaders({}, log().logger());
  Result<ParameterSchema> schema = FrameRenderer::parameterSchema(shaders);
  ASSERT_TRUE(schema.ok()) << schema.error().message;
  std::vector<std::string> material, frame;
  for (const ParamInfo* p : schema->inScope(ParameterScope::Material)) {
    material.push_back(p->name);
    EXPECT_TRUE(isMaterialField(p->name)) << p->name << ": a shipped parameter has its field";
  }
  std::vector<std::string> frame_by_name;  // no FrameSettings field: set through uniform_values
  for (const ParamInfo* p : schema->inScope(ParameterScope::Frame)) {
    frame.push_back(p->name);
    if (!isFrameField(p->name)) frame_by_name.push_back(p->name);
  }
  EXPECT_EQ(material,
            (std::vector<std::string>{"ambient", "base_color", "diffuse", "f0", "noise_amplitude",
                                      "noise_octaves", "noise_wavelength_mm", "reflection",
                                      "roughness", "shininess", "specular", "tag_color"}));
  EXPECT_EQ(frame, (std::vector<std::string>{"ao_radius_mm", "ao_strength", "background",
                                             "contact_shadow", "env_rotation_deg", "env_strength",
                                             "exposure", "height_range_um", "normal_length_mm",
                                             "ra_range_um", "tone_curve"}));
  EXPECT_EQ(frame_by_name,
            (std::vector<std::string>{"ao_radius_mm", "ao_strength", "background", "contact_shadow",
                                      "env_rotation_deg", "env_strength", "tone_curve"}));
  struct Expected {
    ParameterScope scope;
    const char* name;
    ParameterType type;
    std::optional<double> min, max;
    const char* label;
    std::vector<double> default_value;
  };
  const auto M = ParameterScope::Material;
  const auto F = ParameterScope::Frame;
  const std::vector<Expected> expected{
      {M,
       "roughness",
       ParameterType::Float,
       0.02,
       1,
       "GGX roughness (pbr view; alpha = r^2)",
       {0.3}},
      {M, "shininess", ParameterType::Float, 1, 2000, "Blinn-Phong exponent (metal view)", {60}},
      {M,
       "base_color",
       ParameterType::Color3,
       0,
       1,
       "Base colour (Phong diffuse, tool view), linear RGB",
       {0.5, 0.5, 0.5}},
      {M,
       "f0",
       ParameterType::Color3,
       0,
       1,
       "Reflectance at normal incidence F0 (pbr view), linear RGB",
       {0.56, 0.57, 0.58}},
      {M, "noise_octaves", ParameterType::Int, 0, 8, "Noise octaves", {2}},
      {M,
       "noise_wavelength_mm",
       ParameterType::Vec3,
       0.001,
       100,
       "Noise wavelength along x, y, z, mm (first octave)",
       {0.5, 0.5, 0.5}},
      {F, "exposure", ParameterType::Float, 0.05, 8, "Exposure", {1}},
      {F,
       "height_range_um",
       ParameterType::Vec2,
       std::nullopt,
       std::nullopt,
       "Height legend, um",
       {-3, 3}},
      {F, "normal_length_mm", ParameterType::Float, 0.01, 20, "Normal length, mm", {0.5}},
      {F,
       "env_rotation_deg",
       ParameterType::Float,
       -180,
       180,
       "Environment rotation about z, degrees",
       {0}},
      {F,
       "tone_curve",
       ParameterType::Int,
       0,
       1,
       "Tone curve: 0 Khronos PBR Neutral, 1 ACES fit",
       {0}},
      {F,
       "ao_radius_mm",
       ParameterType::Float,
       0,
       100,
       "Ambient occlusion radius, mm (0: none; live frames only)",
       {5}},
      {F,
       "background",
       ParameterType::Int,
       0,
       2,
       "Background: 0 plain colour, 1 the environment (blurred), 2 studio sweep",
       {0}},
      {F,
       "contact_shadow",
       ParameterType::Float,
       0,
       1,
       "Contact shadow under the part (0: none)",
       {0.5}},
  };
  for (const Expected& e : expected) {
    const ParamInfo* p = schema->find(e.scope, e.name);
    ASSERT_NE(p, nullptr) << e.name;
    EXPECT_EQ(p->uniform, std::string("u_") + e.name);
    EXPECT_EQ(p->type, e.type) << e.name;
    EXPECT_EQ(p->min, e.min) << e.name;  // exact: the annotation's decimal, as written
    EXPECT_EQ(p->max, e.max) << e.name;
    EXPECT_EQ(p->label, e.label);
    EXPECT_EQ(p->default_value, e.default_value) << e.name;
  }

  // GL's view of every look: each annotated uniform a variant keeps is listed, with its type and
  // (the program fresh, nothing set yet) its initializer, to the float.
  std::set<std::string> seen;
  const std::vector<std::pair<const ProgramSpec*, FeatureSet>> variants{
      {&FrameRenderer::surfaceProgram(), {"VIEW_METAL", "NOISE"}},
      {&FrameRenderer::surfaceProgram(), {"VIEW_PBR", "ENVIRONMENT"}},
      {&FrameRenderer::surfaceProgram(), {"VIEW_TOOL"}},
      {&FrameRenderer::surfaceProgram(), {"VIEW_HEIGHT"}},
      {&FrameRenderer::surfaceProgram(), {"VIEW_ROUGHNESS"}},
      {&FrameRenderer::deferredProgram(), {"VIEW_METAL"}},
      {&FrameRenderer::deferredProgram(), {"VIEW_PBR", "ENVIRONMENT"}},
      {&FrameRenderer::normalsProgram(), {}},
      {&FrameRenderer::backdropProgram(), {"ENVIRONMENT"}},
  };
  for (const auto& [spec, features] : variants) {
    Result<std::vector<ShaderParameter>> active = shaders.parameters(*spec, features);
    ASSERT_TRUE(active.ok()) << spec->label << ": " << active.error().message;
    for (const ShaderParameter& a : *active) {
      if (!a.annotated) continue;
      const ParamInfo* p = schema->find(a.scope, paramName(a.name));
      ASSERT_NE(p, nullptr) << a.name << " in " << spec->label;
      EXPECT_EQ(p->type, a.type) << a.name;
      ASSERT_EQ(p->default_value.size(), a.default_value.size()) << a.name;
      for (std::size_t i = 0; i < a.default_value.size(); ++i)
        EXPECT_EQ(static_cast<float>(p->default_value[i]), a.default_value[i]) << a.name;
      seen.insert(a.name);
    }
  }
  EXPECT_EQ(seen.size(), schema->params().size()) << "a listed parameter no view uses";
}

// A uniform annotated in a shader file on disk, that no Material field stands for, joins the
// list at the hot reload and is set by name: per material (only where that material is drawn)
// and per frame; a value set survives the next reload.
TEST_F(FrameRendererGl, AnAnnotatedUniformAddedOnDiskIsSetPerMaterialAndPerFrame) {
  ShaderCopy copy;
  ShaderLibrary shaders({copy.dir()}, log().logger());
  FrameRenderer renderer(shaders);
  sim::MeshSnapshot s;
  s.chunks = {square({0, 0, 0}, {-10, 0, 0}, 20, sim::kFirstCutTag),
              square({1, 0, 0}, {10, 0, 0}, 20, sim::kFirstCutTag + 1)};
  Material a, b;
  a.tag_color = {1, 0, 0};
  b.tag_color = {0, 0, 1};
  MaterialTable materials(a);
  const std::uint32_t mb = materials.add(b);
  materials.assign(sim::kFirstCutTag + 1, mb);
  const std::vector<Light> lights{{glm::vec3(0, 0, 1), glm::vec3(1.0f)}};
  SceneLook look{&materials, {}, nullptr, lights};
  Camera cam;
  cam.eye_mm = {0, 0, 60};
  cam.up = {0, 1, 0};
  cam.width_px = 64;
  cam.height_px = 32;
  auto target = OffscreenTarget::create({64, 32, 1, ColorFormat::Rgba8});
  ASSERT_TRUE(target.ok());
  FrameSettings settings;
  settings.mode = ViewMode::Tool;
  const auto draw = [&](ShadingPath path) {
    settings.shading = path;
    auto stats = renderer.render(s, look, cam, settings, *target);
    EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.error().message);
    std::vector<std::uint8_t> px;
    target->readRgba8(px);
    return px;
  };
  using Px = std::array<int, 3>;
  const auto at = [](const std::vector<std::uint8_t>& px, int x, int y) {
    const std::size_t i = (static_cast<std::size_t>(y) * 64 + static_cast<std::size_t>(x)) * 4;
    return Px{px[i], px[i + 1], px[i + 2]};
  };
  const std::vector<std::uint8_t> before = draw(ShadingPath::Forward);
  const std::vector<std::uint8_t> before_deferred = draw(ShadingPath::Deferred);
  ASSERT_EQ(at(before, 48, 16)[0], 0);  // the blue square
  Result<ParameterSchema> schema = FrameRenderer::parameterSchema(shaders);
  ASSERT_TRUE(schema.ok());
  EXPECT_EQ(schema->find(ParameterScope::Material, "grain"), nullptr);

  // The shader author adds a material uniform (towards white) and a frame one (towards black).
  const std::filesystem::path file = copy.dir() / "surface_shading.glsl";
  std::string text;
  {
    std::ifstream in(file);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string declare = "// Analysis views.";
  // The tool view's last line: the test draws that view.
  const std::string finish = "  return vec4(linearToSrgb(color * u_exposure), 1.0);";
  ASSERT_NE(text.find(declare), std::string::npos);
  ASSERT_NE(text.find(finish), std::string::npos);
  text.replace(text.find(finish), finish.size(),
               "  color = mix(color, vec3(1.0), u_grain);\n  color *= 1.0 - u_veil;\n" + finish);
  text.replace(text.find(declare), declare.size(),
               "uniform float u_grain = 0.0;  // @range(0, 1) @label(\"Grain\")\n"
               "uniform float u_veil = 0.0;  // @range(0, 1) @label(\"Veil\") @frame\n" +
                   declare);
  const auto write = [&](const std::string& content, int seconds) {
    std::ofstream(file) << content;
    std::filesystem::last_write_time(
        file, std::filesystem::last_write_time(file) + std::chrono::seconds(seconds));
  };
  write(text, 2);
  ReloadReport report = renderer.reloadShaders();
  EXPECT_TRUE(report.errors.empty()) << report.errors[0].message;
  EXPECT_EQ(report.parameters_changed, (std::vector<std::string>{"surface", "surface_deferred"}));
  schema = FrameRenderer::parameterSchema(shaders);
  ASSERT_TRUE(schema.ok()) << schema.error().message;
  const ParamInfo* grain = schema->find(ParameterScope::Material, "grain");
  ASSERT_NE(grain, nullptr);
  EXPECT_EQ(grain->type, ParameterType::Float);
  EXPECT_EQ(grain->min, 0.0);
  EXPECT_EQ(grain->max, 1.0);
  EXPECT_EQ(grain->label, "Grain");
  EXPECT_EQ(grain->default_value, std::vector<double>{0.0});
  ASSERT_NE(schema->find(ParameterScope::Frame, "veil"), nullptr);

  // Nothing set: the defaults, the frame as before (bit for bit).
  EXPECT_EQ(draw(ShadingPath::Forward), before);

  // Grain 1 on b: its square turns white (each channel >= 200, grey within 2 levels, from blue
  // (0, 0, 230); llvmpipe draws (232, 232, 232)), a's square and the background keep every bit;
  // forward and deferred alike.
  setMaterialParam(materials.material(mb), *grain, std::vector<double>{1.0});
  EXPECT_EQ(materials.material(mb).uniform_values.at("grain"), std::vector<float>{1.0f});
  std::vector<std::uint8_t> grained;
  for (const ShadingPath path : {ShadingPath::Forward, ShadingPath::Deferred}) {
    const std::vector<std::uint8_t> px = draw(path);
    const std::vector<std::uint8_t>& was = path == ShadingPath::Forward ? before : before_deferred;
    const Px right = at(px, 48, 16);
    EXPECT_GE(right[0], 200) << shadingPathName(path);
    EXPECT_GE(right[1], 200);
    EXPECT_GE(right[2], 200);
    EXPECT_LE(std::abs(right[0] - right[2]), 2);
    for (int x = 0; x < 30; ++x)  // the left half: a's square (and any background)
      for (int y = 0; y < 32; ++y) ASSERT_EQ(at(px, x, y), at(was, x, y)) << x << ", " << y;
    if (path == ShadingPath::Forward) grained = px;
  }

  // Veil 1 for the frame: every surface pixel black.
  settings.uniform_values["veil"] = {1.0f};
  const std::vector<std::uint8_t> veiled = draw(ShadingPath::Forward);
  EXPECT_EQ(at(veiled, 16, 16), (Px{0, 0, 0}));
  EXPECT_EQ(at(veiled, 48, 16), (Px{0, 0, 0}));
  settings.uniform_values.clear();

  // Another edit of the file (a comment): rebuilt, the list unchanged, the value still drawn.
  write(text + "// edited again\n", 4);
  report = renderer.reloadShaders();
  EXPECT_GE(report.programs_rebuilt, 1);
  EXPECT_TRUE(report.parameters_changed.empty());
  EXPECT_EQ(draw(ShadingPath::Forward), grained);
}

}  // namespace
}  // namespace dextwin::render
