// planFrame without GL: culling, clusters standing in for their members, the level of detail
// under a triangle budget, materials grouped by shader variant, and the shading path's decision
// with its refusals. CPU-only (label "plan"): no context is made.
#include "dextwin/render/frame_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

// A square of side `size_mm` in the plane z = center.z, facing +z, as one chunk whose triangles
// (two, at full resolution only) all carry `tag`.
std::unique_ptr<ChunkGeometry> square(glm::ivec3 chunk, sim::Vec3 center_mm, double size_mm,
                                      std::uint32_t tag) {
  auto g = std::make_unique<ChunkGeometry>();
  g->chunk = chunk;
  g->version = 1;
  g->origin_mm = center_mm;
  const double h = size_mm / 2;
  g->bounds_mm = {center_mm + sim::Vec3(-h, -h, 0), center_mm + sim::Vec3(h, h, 0)};
  g->levels = {{{{tag, 0, 6}}}};
  g->lod_levels = {{0.0, 2}};
  g->full_triangles = 2;
  return g;
}

// What planFrame reads, and the chunks and clusters it points into.
struct Chunks {
  std::vector<std::unique_ptr<ChunkGeometry>> owned;
  std::vector<const ChunkGeometry*> chunks, clusters;

  ChunkGeometry& addChunk(std::unique_ptr<ChunkGeometry> g) {
    chunks.push_back(g.get());
    owned.push_back(std::move(g));
    return *owned.back();
  }
  // A cluster of `members` covering the box `center_mm` +- (half_x, half_y), whose one level has
  // the error bound `error_mm`; call in ascending tier order, as a snapshot lists them.
  ChunkGeometry& addCluster(std::vector<glm::ivec3> members, sim::Vec3 center_mm, double half_x,
                            double half_y, double error_mm) {
    auto g = square(members.front(), center_mm, 1.0, sim::kFirstCutTag);
    g->bounds_mm = {center_mm - sim::Vec3(half_x, half_y, 0),
                    center_mm + sim::Vec3(half_x, half_y, 0)};
    g->lod_levels.front().error_mm = error_mm;
    g->is_cluster = true;
    g->full_triangles = 2 * members.size();
    g->members = std::move(members);
    clusters.push_back(g.get());
    owned.push_back(std::move(g));
    return *owned.back();
  }
};

// Looking down at the plane z = 0 from `eye_z_mm` above (x, y), square pixels.
Camera lookingDown(double x, double y, double eye_z_mm, int size_px) {
  Camera cam;
  cam.eye_mm = {x, y, eye_z_mm};
  cam.target_mm = {x, y, 0};
  cam.up = {0, 1, 0};
  cam.width_px = cam.height_px = size_px;
  cam.far_mm = std::max(1000.0, 2.0 * eye_z_mm);
  return cam;
}

Result<FramePlan> plan(const Chunks& c, const MaterialTable& materials, const Camera& camera,
                       const FrameSettings& settings = {}, int samples = 1,
                       std::span<const PatchShape> patches = {}, bool environment = false) {
  return planFrame(c.chunks, c.clusters, PlanLook{&materials, patches, environment}, camera,
                   settings, samples);
}

TEST(FramePlan, CullsChunksOutsideTheFrustumAndCountsThem) {
  Chunks c;
  c.addChunk(square({0, 0, 0}, {0, 0, 0}, 10, sim::kFirstCutTag));
  c.addChunk(square({1, 0, 0}, {400, 0, 0}, 10, sim::kFirstCutTag));  // far to the side
  c.addChunk(square({2, 0, 0}, {0, 0, 300}, 10, sim::kFirstCutTag));  // behind the eye
  c.addChunk(square({3, 0, 0}, {20, 0, 0}, 10, sim::kFirstCutTag));
  const MaterialTable materials{Material{}};
  auto p = plan(c, materials, lookingDown(0, 0, 100, 32));
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->stats.chunks, 4u);
  EXPECT_EQ(p->stats.chunks_culled, 2u);
  EXPECT_EQ(p->stats.chunks_drawn, 2u);
  EXPECT_EQ(p->stats.clusters_drawn, 0u);
  EXPECT_EQ(p->stats.triangles_full, 4u);
  ASSERT_EQ(p->visible.size(), 2u);
  EXPECT_EQ(p->visible[0].index, 0u);
  EXPECT_EQ(p->visible[1].index, 3u);
  EXPECT_FALSE(p->visible[0].cluster);
  EXPECT_EQ(p->visible[0].level, 0);
  // The part's bounds hold every chunk, culled or not: the backdrop's ground and the contact
  // shadow stay where the part is whatever the view crops.
  EXPECT_EQ(p->part_bounds_mm.lo, sim::Vec3(-5, -5, 0));
  EXPECT_EQ(p->part_bounds_mm.hi, sim::Vec3(405, 5, 300));
}

// Two 10 mm squares side by side and one beyond; a cluster of the first two (a 20 x 10 mm
// rectangle, error 0.5 mm) and, a tier up, one of all three (30 x 10 mm, error 0.6 mm).
TEST(FramePlan, AClusterWithinThePixelErrorStandsInForItsMembersLargestTierFirst) {
  Chunks c;
  c.addChunk(square({0, 0, 0}, {-5, 0, 0}, 10, sim::kFirstCutTag));
  c.addChunk(square({1, 0, 0}, {5, 0, 0}, 10, sim::kFirstCutTag));
  c.addChunk(square({2, 0, 0}, {15, 0, 0}, 10, sim::kFirstCutTag));
  c.addCluster({{0, 0, 0}, {1, 0, 0}}, {0, 0, 0}, 10, 5, 0.5);
  const MaterialTable materials{Material{}};

  // Far: at 400 mm a millimetre is 64 / (800 tan 0.3) = 0.259 px; 0.5 mm is 0.13 px.
  Camera cam = lookingDown(5, 0, 400, 64);
  auto far = plan(c, materials, cam);
  ASSERT_TRUE(far.ok()) << far.error().message;
  EXPECT_EQ(far->stats.clusters_drawn, 1u);
  EXPECT_EQ(far->stats.chunks_in_clusters, 2u);
  EXPECT_EQ(far->stats.chunks_drawn, 1u);
  EXPECT_EQ(far->stats.chunks_culled, 0u);
  EXPECT_EQ(far->stats.triangles_full, 6u);  // the cluster's members' 4 and the third square's 2
  ASSERT_EQ(far->visible.size(), 2u);
  EXPECT_TRUE(far->visible[0].cluster);
  EXPECT_EQ(far->visible[0].index, 0u);
  EXPECT_FALSE(far->visible[1].cluster);
  EXPECT_EQ(far->visible[1].index, 2u);
  const double ppm = cam.pixelsPerMm({5, 0, 0});
  EXPECT_NEAR(ppm, 64.0 / (800.0 * std::tan(0.3)), 1e-12);
  EXPECT_DOUBLE_EQ(far->stats.max_lod_error_px, 0.5 * ppm);

  // Near: at 10 mm, 0.5 mm is 5 px: the chunks draw themselves.
  auto near = plan(c, materials, lookingDown(5, 0, 10, 64));
  ASSERT_TRUE(near.ok());
  EXPECT_EQ(near->stats.clusters_drawn, 0u);
  EXPECT_EQ(near->stats.chunks_in_clusters, 0u);
  EXPECT_EQ(near->stats.max_lod_error_px, 0.0);

  // Outside the view but within the pixel error: its members are neither culled nor drawn.
  auto away = plan(c, materials, lookingDown(200, 0, 400, 64));
  ASSERT_TRUE(away.ok());
  EXPECT_EQ(away->stats.clusters_drawn, 0u);
  EXPECT_EQ(away->stats.chunks_in_clusters, 2u);
  EXPECT_EQ(away->stats.chunks_culled, 1u);
  EXPECT_TRUE(away->visible.empty());

  // A larger tier within the pixel error wins; the smaller one inside it is skipped.
  c.addCluster({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {5, 0, 0}, 15, 5, 0.6);
  auto tiers = plan(c, materials, cam);
  ASSERT_TRUE(tiers.ok());
  EXPECT_EQ(tiers->stats.clusters_drawn, 1u);
  EXPECT_EQ(tiers->stats.chunks_in_clusters, 3u);
  EXPECT_EQ(tiers->stats.chunks_drawn, 0u);
  EXPECT_EQ(tiers->stats.triangles_full, 6u);
  ASSERT_EQ(tiers->visible.size(), 1u);
  EXPECT_TRUE(tiers->visible[0].cluster);
  EXPECT_EQ(tiers->visible[0].index, 1u);
  EXPECT_DOUBLE_EQ(tiers->stats.max_lod_error_px, 0.6 * ppm);
}

TEST(FramePlan, ChoosesTheLevelWithinThePixelErrorAndCoarsensUnderATriangleBudget) {
  Chunks c;
  ChunkGeometry& g = c.addChunk(square({0, 0, 0}, {0, 0, 0}, 10, sim::kFirstCutTag));
  const Camera cam = lookingDown(0, 0, 100, 64);
  const double ppm = cam.pixelsPerMm({0, 0, 0});  // at the square's point nearest the eye
  // Levels of 1000, 400 and 100 triangles whose errors project to 0, 0.5 and 2 px.
  g.lod_levels = {{0.0, 1000}, {0.5 / ppm, 400}, {2.0 / ppm, 100}};
  g.levels = {{{{sim::kFirstCutTag, 0, 3000}}},
              {{{sim::kFirstCutTag, 3000, 1200}}},
              {{{sim::kFirstCutTag, 4200, 300}}}};
  const MaterialTable materials{Material{}};
  FrameSettings settings;
  auto within = plan(c, materials, cam, settings);
  ASSERT_TRUE(within.ok());
  ASSERT_EQ(within->visible.size(), 1u);
  EXPECT_EQ(within->visible[0].level, 1);
  EXPECT_NEAR(within->stats.max_lod_error_px, 0.5, 1e-12);
  EXPECT_FALSE(within->stats.budget_limited);

  settings.triangle_budget = 150;
  auto budget = plan(c, materials, cam, settings);
  ASSERT_TRUE(budget.ok());
  EXPECT_EQ(budget->visible[0].level, 2);
  EXPECT_NEAR(budget->stats.max_lod_error_px, 2.0, 1e-12);
  EXPECT_TRUE(budget->stats.budget_limited);

  settings.triangle_budget = 1500000;
  settings.max_error_px = 0.25;
  auto fine = plan(c, materials, cam, settings);
  ASSERT_TRUE(fine.ok());
  EXPECT_EQ(fine->visible[0].level, 0);
  EXPECT_EQ(fine->stats.max_lod_error_px, 0.0);
}

// Six materials, material m on the square of tag kFirstCutTag + m, side by side along x: 0 plain
// (the fallback), 1 noisy, 2 on a cylindrical patch, 3 plain, 4 on a planar patch but 500 mm away,
// 5 on a patch the look lacks (so drawn without one).
struct SixMaterials {
  MaterialTable table{Material{}};
  std::vector<PatchShape> patches{PatchShape::Cylindrical, PatchShape::Planar, PatchShape::Missing};
  Chunks c;
  SixMaterials() {
    Material noisy, cylindrical, planar, missing;
    noisy.noise_amplitude = 0.3f;
    cylindrical.patch = 0;
    planar.patch = 1;
    missing.patch = 2;
    const Material added[] = {noisy, cylindrical, Material{}, planar, missing};
    for (std::uint32_t i = 0; i < 5; ++i)
      table.assign(sim::kFirstCutTag + i + 1, table.add(added[i]));
    for (std::uint32_t m = 0; m < 6; ++m) {
      const sim::Vec3 at = m == 4 ? sim::Vec3(500, 0, 0) : sim::Vec3(12.0 * m - 30.0, 0, 0);
      c.addChunk(square({static_cast<int>(m), 0, 0}, at, 10, sim::kFirstCutTag + m));
    }
  }
};

TEST(FramePlan, GroupsTheMaterialsInViewByFeatureSet) {
  SixMaterials s;
  const Camera cam = lookingDown(0, 0, 100, 64);
  FrameSettings settings;
  settings.shading = ShadingPath::Forward;
  auto p = plan(s.c, s.table, cam, settings, 1, s.patches, true);
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->stats.chunks_culled, 1u);
  EXPECT_EQ(p->materials_in_view, 5u);
  EXPECT_FALSE(p->deferred);
  EXPECT_FALSE(p->planar_patch_in_view);  // material 4's square is out of view
  EXPECT_TRUE(p->stencil_slot.empty());   // forward
  // In std::set order: {ENVIRONMENT, HEIGHT_FIELD, ...} < {ENVIRONMENT, NOISE, ...} <
  // {ENVIRONMENT, VIEW_METAL}; material 4 (not in view) in none.
  ASSERT_EQ(p->variants.size(), 3u);
  EXPECT_EQ(p->variants[0].features, (FeatureSet{"VIEW_METAL", "ENVIRONMENT", "HEIGHT_FIELD"}));
  EXPECT_EQ(p->variants[0].materials, (std::vector<std::uint32_t>{2}));
  EXPECT_EQ(p->variants[1].features, (FeatureSet{"VIEW_METAL", "ENVIRONMENT", "NOISE"}));
  EXPECT_EQ(p->variants[1].materials, (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(p->variants[2].features, (FeatureSet{"VIEW_METAL", "ENVIRONMENT"}));
  EXPECT_EQ(p->variants[2].materials, (std::vector<std::uint32_t>{0, 3, 5}));

  // The tool view needs none of those features: one variant for all five.
  settings.mode = ViewMode::Tool;
  auto tool = plan(s.c, s.table, cam, settings, 1, s.patches, true);
  ASSERT_TRUE(tool.ok());
  ASSERT_EQ(tool->variants.size(), 1u);
  EXPECT_EQ(tool->variants[0].features, (FeatureSet{"VIEW_TOOL"}));
  EXPECT_EQ(tool->variants[0].materials, (std::vector<std::uint32_t>{0, 1, 2, 3, 5}));

  // Deferred: the stencil slots count the materials in view in material order, and each one's
  // screen rectangle holds its square (none for material 4).
  settings.mode = ViewMode::Metal;
  settings.shading = ShadingPath::Deferred;
  auto d = plan(s.c, s.table, cam, settings, 1, s.patches, true);
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_TRUE(d->deferred);
  EXPECT_TRUE(d->stats.deferred);
  EXPECT_EQ(d->stencil_slot, (std::vector<int>{1, 2, 3, 4, 0, 5}));
  ASSERT_EQ(d->screen_rect.size(), 6u);
  EXPECT_TRUE(d->screen_rect[4].empty());
  const PixelRect& left = d->screen_rect[0];  // x -35 ... -25 mm of the 62 mm the view spans
  EXPECT_EQ(left.x, 0);
  EXPECT_GT(left.width, 1);
  EXPECT_LT(left.width, 12);
  EXPECT_EQ(d->screen_rect[3].x, 32);  // x 1 ... 11 mm: from the centre (33.0 px) less a pixel

  // From farther away material 4's planar patch is in view: the surface buffers carry patch
  // coordinates.
  auto wide = plan(s.c, s.table, lookingDown(250, 0, 1200, 64), settings, 1, s.patches, true);
  ASSERT_TRUE(wide.ok());
  EXPECT_EQ(wide->stats.chunks_culled, 0u);
  EXPECT_TRUE(wide->planar_patch_in_view);
  EXPECT_EQ(wide->stencil_slot, (std::vector<int>{1, 2, 3, 4, 5, 6}));
  EXPECT_GT(wide->screen_rect[4].x, 32);
}

// One chunk with a group per material: `count` materials in view.
Chunks manyMaterials(int count, MaterialTable& table) {
  Chunks c;
  ChunkGeometry& g = c.addChunk(square({0, 0, 0}, {0, 0, 0}, 10, sim::kFirstCutTag));
  g.levels[0].groups.clear();
  for (int i = 0; i < count; ++i) {
    const auto tag = sim::kFirstCutTag + static_cast<std::uint32_t>(i);
    if (table.materialOf(tag) == 0) table.assign(tag, table.add(Material{}));
    g.levels[0].groups.push_back({tag, static_cast<std::uint32_t>(3 * i), 3});
  }
  return c;
}

TEST(FramePlan, RefusesDeferredOnAMultisampledTargetAndBeyond255Materials) {
  MaterialTable table{Material{}};
  const Camera cam = lookingDown(0, 0, 100, 64);
  FrameSettings settings;
  settings.shading = ShadingPath::Deferred;
  const Chunks few = manyMaterials(3, table);
  auto msaa = plan(few, table, cam, settings, 4);
  ASSERT_FALSE(msaa.ok());
  EXPECT_EQ(msaa.error().message,
            "FrameSettings.shading deferred needs a 1-sample target; this one has 4 samples");

  const Chunks many = manyMaterials(256, table);
  auto refused = plan(many, table, cam, settings);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            "FrameSettings.shading deferred: 256 materials in view, more than the 255 the "
            "stencil can tell apart");
  // Auto shades such a frame forward; 255 materials it defers, with slots 1...255.
  settings.shading = ShadingPath::Auto;
  auto automatic = plan(many, table, cam, settings);
  ASSERT_TRUE(automatic.ok());
  EXPECT_EQ(automatic->materials_in_view, 256u);
  EXPECT_FALSE(automatic->deferred);
  const Chunks most = manyMaterials(255, table);
  settings.shading = ShadingPath::Deferred;
  auto deferred = plan(most, table, cam, settings);
  ASSERT_TRUE(deferred.ok()) << deferred.error().message;
  EXPECT_TRUE(deferred->deferred);
  EXPECT_EQ(deferred->stencil_slot[table.materialOf(sim::kFirstCutTag + 254)], 255);

  auto no_materials = planFrame(few.chunks, few.clusters, PlanLook{}, cam, settings, 1);
  ASSERT_FALSE(no_materials.ok());
  EXPECT_EQ(no_materials.error().message, "PlanLook.materials is null");
}

TEST(FramePlan, AutoShadesTheToolViewForwardAndDefersTheMetalViewOnOneSample) {
  SixMaterials s;
  const Camera cam = lookingDown(0, 0, 100, 64);
  FrameSettings settings;  // Auto
  const auto deferred = [&](ViewMode mode, int samples, std::span<const PatchShape> patches) {
    settings.mode = mode;
    auto p = plan(s.c, s.table, cam, settings, samples, patches, true);
    if (!p.ok()) {
      ADD_FAILURE() << p.error().message;
      return false;
    }
    EXPECT_EQ(p->stats.deferred, p->deferred);
    return p->deferred;
  };
  // The tool view has no patch or noise feature, even on noisy and patched materials.
  EXPECT_FALSE(deferred(ViewMode::Tool, 1, s.patches));
  EXPECT_TRUE(deferred(ViewMode::Metal, 1, s.patches));
  EXPECT_TRUE(deferred(ViewMode::Pbr, 1, s.patches));
  EXPECT_FALSE(deferred(ViewMode::Metal, 4, s.patches));
  // The height view samples the cylindrical patch: deferred; without patches, forward.
  EXPECT_TRUE(deferred(ViewMode::Height, 1, s.patches));
  const std::vector<PatchShape> none(3, PatchShape::Missing);
  EXPECT_FALSE(deferred(ViewMode::Height, 1, none));
  // The normals view perturbs by the noise of material 1: deferred even without patches.
  EXPECT_TRUE(deferred(ViewMode::Normals, 1, none));
  settings.shading = ShadingPath::Forward;
  EXPECT_FALSE(deferred(ViewMode::Metal, 1, s.patches));
}

TEST(FramePlan, FeaturesForTakesOnlyWhatTheViewUses) {
  Material m;
  m.noise_amplitude = 0.2f;
  m.patch = 0;
  EXPECT_EQ(featuresFor(ViewMode::Metal, m, true),
            (FeatureSet{"VIEW_METAL", "ENVIRONMENT", "NOISE", "HEIGHT_FIELD"}));
  EXPECT_EQ(featuresFor(ViewMode::Pbr, m, false),
            (FeatureSet{"VIEW_PBR", "NOISE", "HEIGHT_FIELD"}));
  EXPECT_EQ(featuresFor(ViewMode::Normals, m, true),
            (FeatureSet{"VIEW_NORMALS", "NOISE", "HEIGHT_FIELD"}));
  EXPECT_EQ(featuresFor(ViewMode::Roughness, m, true),
            (FeatureSet{"VIEW_ROUGHNESS", "HEIGHT_FIELD"}));
  EXPECT_EQ(featuresFor(ViewMode::Tool, m, true), (FeatureSet{"VIEW_TOOL"}));
}

}  // namespace
}  // namespace dextwin::render
