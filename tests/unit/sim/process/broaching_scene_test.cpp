// The standard broaching scene: every point of the finished surface carries the last tooth that
// cut it (DESIGN.md), checked on every dexel end against the teeth's shifted profiles.
#include "dexel_ends.h"
#include "scene_runs.h"

#include "dextwin/sim/process/broaching_analysis.h"
#include "dextwin/sim/topography/broach_topography.h"

#include <gtest/gtest.h>

#include <map>

namespace dextwin::sim {
namespace {

TEST(BroachingScene, EverySurfacePointCarriesTheLastToothThatCutIt) {
  // Each dexel end the broach made lies on the boundary of some tooth's shifted profile (within
  // 1e-6 mm), and its tag names the tooth lastToothAt finds there: the nearest shifted boundary
  // among the teeth that reach the point, ties to the tooth that passed later.
  const Scene scene = loadScene("broaching.json");
  const BroachingProcess& b = *scene.processes[0].broaching;
  auto topo =
      BroachTopography::create(b.teeth, b.motion, broachStockSection(scene.stock, b.motion.start));
  ASSERT_TRUE(topo.ok()) << topo.error().message;
  const Simulation sim = run(scene, 0.25);
  std::size_t checked = 0, wrong = 0, unknown = 0;
  std::map<std::uint32_t, std::size_t> by_tooth;
  forEachEnd(sim.model, [&](const Vec3& p, const DexelEnd& end, int) {
    if (end.tag < kFirstCutTag) return;
    const CutRecord* record = sim.model.cutRecord(end.tag);
    ASSERT_NE(record, nullptr);
    ASSERT_EQ(record->tool_id, b.tool_id);
    const auto want = topo->lastToothAt(topo->toProfile(p));
    if (!want) {
      ++unknown;
      return;
    }
    ++checked;
    ++by_tooth[record->tooth_id];
    if (record->tooth_id != *want) ++wrong;
  });
  std::printf("%zu ends checked, %zu wrong, %zu on no tooth's boundary; %zu teeth on the surface\n",
              checked, wrong, unknown, by_tooth.size());
  EXPECT_GT(checked, 20000u);
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(unknown, 0u);
  EXPECT_GE(by_tooth.size(), 4u);  // the jitter shares the flanks among the finishing teeth
}

TEST(BroachingScene, AnalysisFindsTheVibrationAndSharesTheSurfaceAmongTeeth) {
  // The scene's 0.4 µm mode at 180 Hz across the slot comes back within 1 % from the heights
  // along the stroke; the tooth shares of the patch add up to the whole.
  const Scene scene = loadScene("broaching.json");
  const BroachingProcess& b = *scene.processes[0].broaching;
  auto a = analyzeBroaching(b, b.teeth, scene.stock);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(a->dominant.has_value());
  EXPECT_NEAR(a->dominant_frequency_hz, 180.0, 1.8);
  double share = 0;
  for (const ToothShare& s : a->tooth_shares) share += s.share;
  EXPECT_NEAR(share, 1.0, 1e-9);
  EXPECT_EQ(a->uncut_cells, 0);
  ASSERT_TRUE(a->roughness.has_value()) << a->roughness_note;
  std::printf("Ra %.4f um, Rz %.4f um, %zu teeth on the patch, contour %.2f mm\n",
              a->roughness->Ra_um, a->roughness->Rz_um, a->tooth_shares.size(),
              a->contour_length_mm);
}

}  // namespace
}  // namespace dextwin::sim
