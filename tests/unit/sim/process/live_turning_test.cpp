// Turning from live samples: batches of measured positions and spindle angles cut the dexels as
// the process description does (sector by sector), the micro-topography of the samples has the
// exact scallop, and a bad batch is refused whole without touching what was accepted.
#include "scene_runs.h"
#include "standard_turning.h"

#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/process/live_turning.h"
#include "dextwin/sim/topography/roughness.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dextwin::sim {
namespace {

struct Streamed {
  TriDexel model;
  LiveTurning live;
};

// The standard turning scene's pass (z from 100 to 0) streamed at 1 kHz in batches of 33
// samples (30 frames a second), on a lattice of spacing h.
Streamed stream(const Scene& scene, double h, const Vibration& vibration) {
  TriDexelSettings settings;
  settings.resolution_mm = h;
  auto model = TriDexel::create(scene.stock, settings);
  EXPECT_TRUE(model.ok());
  const TurningProcess& t = *scene.processes[0].turning;
  LiveTurningSetup setup;
  setup.tool_id = t.tool_id;
  setup.nose_radius_mm = t.nose_radius_mm;
  setup.axis = t.pass.axis;
  auto live = LiveTurning::create(setup);
  EXPECT_TRUE(live.ok());
  TurningCut cut = standardTurningCut();
  cut.z_start_mm = t.pass.start_mm;
  cut.z_end_mm = t.pass.end_mm;
  const std::vector<TurningSample> samples = turningSamples(cut, vibration, 1000.0);
  for (std::size_t i = 0; i < samples.size(); i += 33) {
    const std::size_t n = std::min<std::size_t>(33, samples.size() - i);
    auto r = live->append(*model, std::span<const TurningSample>(samples.data() + i, n));
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  }
  return {std::move(model).value(), std::move(live).value()};
}

TEST(LiveTurning, StreamedSamplesCutWhatTheProcessDescriptionCuts) {
  // Rays across the spindle axis between z = 1 and 99 mm (away from the pass's first and last
  // revolution) end where the process description's revolved cut leaves them, within 1e-6 mm;
  // the removed volumes agree within 1e-4 of the removed volume on every grid.
  const Scene scene = loadScene("turning.json");
  const double h = 0.5;
  const Simulation reference = run(scene, h);
  const Streamed s = stream(scene, h, Vibration());
  EXPECT_EQ(s.live.stats().samples, 30614u);  // every ms over 30.61 s, and the end
  EXPECT_LE(s.live.stats().radial_spread_mm, 1e-9);
  EXPECT_LT(s.live.stats().axial_travel_mm, 0.14);
  std::printf("%llu cuts, largest axial travel of one %.4f mm\n",
              static_cast<unsigned long long>(s.live.stats().cuts), s.live.stats().axial_travel_mm);
  const GridFrame& f = s.model.frame();
  DexelGrid::Scratch sa, sb;
  std::size_t rays = 0, worse = 0;
  for (int k = 0; k < 2; ++k) {
    const DexelGrid& a = s.model.grid(k);
    const DexelGrid& b = reference.model.grid(k);
    for (int iv = 0; iv < a.countV(); ++iv) {
      for (int iu = 0; iu < a.countU(); ++iu) {
        const double z = f.origin_mm.z + f.node(k == 0 ? iv : iu);  // x rays: v is z; y: u
        if (z < 1 || z > 99) continue;
        const auto ra = a.ray(iu, iv, sa);
        const auto rb = b.ray(iu, iv, sb);
        ++rays;
        if (ra.size() != rb.size()) {
          if (worse++ < 5) {
            std::printf("grid %d (%d, %d) z %.2f: %zu vs %zu intervals;", k, iu, iv, z, ra.size(),
                        rb.size());
            for (const auto& i : ra)
              std::printf(" [%.4f %.4f]", f.position(k, i.lo.pos) + f.origin_mm[k],
                          f.position(k, i.hi.pos) + f.origin_mm[k]);
            std::printf(" vs");
            for (const auto& i : rb)
              std::printf(" [%.4f %.4f]", f.position(k, i.lo.pos) + f.origin_mm[k],
                          f.position(k, i.hi.pos) + f.origin_mm[k]);
            std::printf("\n");
          }
          continue;
        }
        for (std::size_t j = 0; j < ra.size(); ++j) {
          const double d0 = std::abs(f.position(k, ra[j].lo.pos) - f.position(k, rb[j].lo.pos));
          const double d1 = std::abs(f.position(k, ra[j].hi.pos) - f.position(k, rb[j].hi.pos));
          if (std::max(d0, d1) > 1e-6 && worse++ < 8) {
            std::printf("grid %d (%d, %d) z %.2f: [%.6f %.6f] vs [%.6f %.6f]\n", k, iu, iv, z,
                        f.position(k, ra[j].lo.pos) + f.origin_mm[k],
                        f.position(k, ra[j].hi.pos) + f.origin_mm[k],
                        f.position(k, rb[j].lo.pos) + f.origin_mm[k],
                        f.position(k, rb[j].hi.pos) + f.origin_mm[k]);
          } else if (std::max(d0, d1) > 1e-6) {
            ++worse;
          }
        }
      }
    }
  }
  EXPECT_GT(rays, 70000u);
  EXPECT_EQ(worse, 0u);
  const VolumeEstimate va = measureVolume(s.model), vb = measureVolume(reference.model);
  const double removed = reference.stock_volume.mean_mm3 - vb.mean_mm3;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(va.grid_mm3[k], vb.grid_mm3[k], 1e-4 * removed) << k;
}

TEST(LiveTurning, TheSamplesMicroTopographyHasTheExactScallop) {
  const Scene scene = loadScene("turning.json");
  const Streamed s = stream(scene, 1.0, Vibration());
  auto topo = s.live.topography(standardTurningCut(), Vibration());
  ASSERT_TRUE(topo.ok()) << topo.error().message;
  const double spacing = 0.14 / 500;
  const int n = 6 * static_cast<int>(std::lround(0.8 / spacing));
  std::vector<double> mm;
  for (double um : topo->axialProfileUm(1.0, 40.0, spacing, n)) mm.push_back(1e-3 * um);
  auto r = profileRoughness(mm, spacing, {});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->Rt_um, kTurningRt0Um, 0.01 * kTurningRt0Um);
  EXPECT_NEAR(r->Ra_um, kTurningRaUm, 0.01 * kTurningRaUm);
}

TEST(LiveTurning, ABadBatchIsRefusedWholeAndLosesNothing) {
  const Scene scene = loadScene("turning.json");
  TriDexelSettings settings;
  settings.resolution_mm = 1.0;
  auto model = TriDexel::create(scene.stock, settings);
  ASSERT_TRUE(model.ok());
  LiveTurningSetup setup;
  setup.tool_id = 1;
  setup.nose_radius_mm = 0.8;
  auto live = LiveTurning::create(setup);
  ASSERT_TRUE(live.ok());
  std::vector<TurningSample> samples = turningSamples(standardTurningCut(), Vibration(), 1000.0);
  samples.resize(200);
  ASSERT_TRUE(live->append(*model, std::span<const TurningSample>(samples.data(), 100)).ok());
  const double before = measureVolume(*model).mean_mm3;
  std::vector<TurningSample> bad(samples.begin() + 100, samples.end());
  bad[40].t_s = bad[39].t_s;  // sample 140 overall
  auto r = live->append(*model, bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("samples[140].t_s"), std::string::npos) << r.error().message;
  bad = std::vector<TurningSample>(samples.begin() + 100, samples.end());
  bad[10].spindle_angle_rad = bad[9].spindle_angle_rad - 0.01;
  r = live->append(*model, bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("samples[110].spindle_angle_rad"), std::string::npos)
      << r.error().message;
  EXPECT_EQ(live->samples().size(), 100u);
  EXPECT_EQ(measureVolume(*model).mean_mm3, before);
  // The good remainder is still accepted after the refusals.
  EXPECT_TRUE(live->append(*model, std::span<const TurningSample>(samples.data() + 100, 100)).ok());
  EXPECT_EQ(live->samples().size(), 200u);
}

}  // namespace
}  // namespace dextwin::sim
