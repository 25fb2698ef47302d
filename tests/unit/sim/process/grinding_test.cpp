// Cylindrical grinding: the wheel's grit imprint (statistics, determinism, periodicity), the
// wheel profile's envelope, chatter found through the grit, and the standard grinding scene's
// zones carrying the wheel that ground them (an exact answer from the revolved profiles).
#include "dexel_ends.h"
#include "scene_runs.h"

#include "dextwin/sim/process/turning_analysis.h"
#include "dextwin/sim/topography/grit_field.h"
#include "dextwin/sim/topography/turning_topography.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

namespace dextwin::sim {
namespace {

constexpr double kPi = std::numbers::pi;

GritField grit(double rms_um, double axial_mm, double circ_mm, std::uint64_t seed,
               double radius_mm = 30) {
  GritTopography g;
  g.seed = seed;
  g.rms_um = rms_um;
  g.axial_correlation_mm = axial_mm;
  g.circumferential_correlation_mm = circ_mm;
  auto f = GritField::create(g, radius_mm);
  EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.error().message);
  return std::move(f).value();
}

TEST(GritField, RmsAndCorrelationLengthsAreTheWheels) {
  // Over 400 x 4000 points of a 60 mm long part, the rms is the wheel's within 5 %, and the
  // autocorrelation at one correlation length is 1/e within 0.1 (128 modes: its spread is
  // about 0.4 / sqrt(128) = 0.035 about the expectation).
  const double rms = 0.8, lz = 0.08, ls = 1.0, radius = 30;
  const GritField f = grit(rms, lz, ls, 101, radius);
  const int rows = 400, cols = 4000;
  const double dz = 60.0 / cols;
  double sum2 = 0, lag_z = 0, lag_s = 0;
  const int shift_z = static_cast<int>(std::lround(lz / dz));  // 0.015 mm steps: 5 or 6
  std::vector<double> row(cols), row_shifted(cols);
  const double dtheta = ls / radius;
  for (int r = 0; r < rows; ++r) {
    const double theta = 2 * kPi * r / rows;
    std::fill(row.begin(), row.end(), 0.0);
    std::fill(row_shifted.begin(), row_shifted.end(), 0.0);
    f.addRowUm(theta, 0.0, dz, cols, row.data());
    f.addRowUm(theta + dtheta, 0.0, dz, cols, row_shifted.data());
    for (int c = 0; c < cols; ++c) {
      sum2 += row[c] * row[c];
      lag_s += row[c] * row_shifted[c];
      if (c + shift_z < cols) lag_z += row[c] * row[c + shift_z];
    }
  }
  const double n = static_cast<double>(rows) * cols;
  const double var = sum2 / n;
  EXPECT_NEAR(std::sqrt(var), rms, 0.05 * rms);
  const double rho_z = lag_z / (static_cast<double>(rows) * (cols - shift_z)) / var;
  const double rho_s = lag_s / n / var;
  const double want_z = std::exp(-std::pow(shift_z * dz / lz, 2));
  std::printf(
      "rms %.4f um; correlation at %.4f mm axially %.3f (want %.3f), at %.2f mm around "
      "%.3f (want %.3f)\n",
      std::sqrt(var), shift_z * dz, rho_z, want_z, ls, rho_s, std::exp(-1.0));
  EXPECT_NEAR(rho_z, want_z, 0.1);
  EXPECT_NEAR(rho_s, std::exp(-1.0), 0.1);
}

TEST(GritField, RowsEqualPointsRepeatBySeedAndArePeriodic) {
  const GritField a = grit(0.3, 0.05, 0.8, 7), b = grit(0.3, 0.05, 0.8, 7),
                  c = grit(0.3, 0.05, 0.8, 8);
  std::vector<double> row(2000, 0.0);
  a.addRowUm(1.25, -3.0, 0.003, 2000, row.data());
  double differs = 0;
  for (int i = 0; i < 2000; ++i) {
    const double z = -3.0 + 0.003 * i;
    ASSERT_NEAR(row[static_cast<std::size_t>(i)], a.heightUm(1.25, z), 1e-9) << i;
    EXPECT_EQ(a.heightUm(1.25, z), b.heightUm(1.25, z));
    EXPECT_NEAR(a.heightUm(1.25 + 2 * kPi, z), a.heightUm(1.25, z), 1e-9);
    differs = std::max(differs, std::abs(a.heightUm(1.25, z) - c.heightUm(1.25, z)));
  }
  EXPECT_GT(differs, 0.1);
}

TEST(GritField, RefusesBadStatistics) {
  GritTopography g;
  g.rms_um = -1;
  auto f = GritField::create(g, 30);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("grit.rms_um: -1"), std::string::npos) << f.error().message;
  g.rms_um = 0.2;
  g.axial_correlation_mm = 0;
  f = GritField::create(g, 30);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("grit.axial_correlation_mm: 0"), std::string::npos);
}

TurningCut wheelCut() {
  TurningCut cut;
  cut.spindle_rpm = 120;
  cut.feed_mm_per_rev = 5;
  cut.nose_radius_mm = 1;
  cut.flat_width_mm = 18;
  cut.radius_mm = 29.5;
  cut.z_start_mm = 10;
  cut.z_end_mm = 30;
  return cut;
}

TEST(GrindingTopography, FlatRimLeavesNoMarksAndItsEdgeArcIsExact) {
  // No vibration and no grit: at every angle the flat rim passes every point of [6, 34] mm (the
  // travel [10, 30] widened by the half flat, 9 mm, less the feed) at the nominal radius (0 µm);
  // past the last revolution's edge the height is that edge arc's sag.
  auto topo = TurningTopography::create(wheelCut(), Vibration());
  ASSERT_TRUE(topo.ok()) << topo.error().message;
  for (int i = 0; i <= 100; ++i) {
    for (const double theta : {0.0, 1.0, 4.0}) {
      EXPECT_EQ(topo->heightUm(theta, 6.0 + 0.28 * i), 0.0) << theta << " " << 6.0 + 0.28 * i;
    }
  }
  // At angle 0 the last revolution (the 4th after the start) centres the wheel at z = 30: its
  // flat ends at 39 and the arc rises 1 - sqrt(1 - 0.5^2) mm half a millimetre further on.
  EXPECT_NEAR(topo->heightUm(0.0, 39.5), 1e3 * (1 - std::sqrt(0.75)), 1e-9);
}

TEST(GrindingTopography, ChatterIsFoundThroughTheGrit) {
  // A 0.3 µm radial mode at 23.7 Hz (11.85 waves a revolution) comes out of the heights along
  // the path within 1 % even with a 0.8 µm grit imprint; without the mode no chatter is
  // reported.
  GrindingProcess g;
  g.tool_id = 1;
  g.wheel_width_mm = 20;
  g.edge_radius_mm = 1;
  g.grit = {101, 0.8, 0.08, 1.0};
  g.pass.axis = 2;
  g.pass.spindle_rpm = 120;
  g.pass.feed_mm_per_rev = 5;
  g.pass.finished_radius_mm = 29.5;
  g.pass.start_mm = 10;
  g.pass.end_mm = 60;
  g.pass.patch_name = "zone";
  g.pass.patch_angles = 36;
  g.pass.patch_axial_points = 200;
  auto quiet = analyzeGrinding(g);
  ASSERT_TRUE(quiet.ok()) << quiet.error().message;
  EXPECT_FALSE(quiet->chatter.has_value());
  EXPECT_GT(quiet->roughness.Ra_um, 0.2);  // the grit's texture
  auto modes = Vibration::fromModes({{0, 23.7, 0.3, 0.0}});
  ASSERT_TRUE(modes.ok());
  g.pass.vibration = *modes;
  auto chatter = analyzeGrinding(g);
  ASSERT_TRUE(chatter.ok()) << chatter.error().message;
  ASSERT_TRUE(chatter->chatter.has_value());
  EXPECT_NEAR(chatter->chatter->frequency, 23.7, 0.01 * 23.7);
}

// Signed distance (mm, positive in the material left) in the (z, r) half-plane from the region a
// grinding traverse removes: the capsule swept by the edge arcs' centres, and everything beyond
// the arcs' centres over the wheel's width.
double passDistance(const GrindingProcess& g, double z, double r) {
  const double e = g.edge_radius_mm, half_flat = 0.5 * g.wheel_width_mm - e;
  const double za = std::min(g.pass.start_mm, g.pass.end_mm) - half_flat;
  const double zb = std::max(g.pass.start_mm, g.pass.end_mm) + half_flat;
  const double rc = g.pass.finished_radius_mm + e;
  const double capsule = std::hypot(z - std::clamp(z, za, zb), r - rc) - e;
  // The slab r >= rc, za - e <= z <= zb + e.
  const double dz = std::max(za - e - z, z - zb - e), dr = rc - r;
  const double slab =
      dz > 0 || dr > 0 ? std::hypot(std::max(dz, 0.0), std::max(dr, 0.0)) : std::max(dz, dr);
  return std::min(capsule, slab);
}

TEST(GrindingScene, EveryZoneCarriesTheWheelThatGroundIt) {
  // Every dexel end a wheel made lies on the revolved profile of the traverse nearest to it
  // (within 1e-6 mm), and carries that traverse's wheel; ends where two profiles meet within
  // 1e-6 mm are ties and not counted.
  const Scene scene = loadScene("grinding.json");
  std::vector<const GrindingProcess*> passes;
  for (const Process& p : scene.processes) {
    ASSERT_TRUE(p.grinding.has_value());
    passes.push_back(&*p.grinding);
  }
  ASSERT_EQ(passes.size(), 3u);
  const Simulation sim = run(scene, 0.25);
  std::size_t checked = 0, ties = 0, wrong = 0, off = 0;
  std::map<std::uint32_t, std::size_t> by_wheel;
  forEachEnd(sim.model, [&](const Vec3& p, const DexelEnd& end, int) {
    if (end.tag < kFirstCutTag) return;
    const CutRecord* record = sim.model.cutRecord(end.tag);
    ASSERT_NE(record, nullptr);
    const double z = p.z, r = std::hypot(p.x, p.y);
    double best = std::numeric_limits<double>::infinity(), second = best;
    std::uint32_t want = 0;
    for (const GrindingProcess* g : passes) {
      const double d = passDistance(*g, z, r);
      if (d < best) {
        second = best;
        best = d;
        want = g->tool_id;
      } else {
        second = std::min(second, d);
      }
    }
    if (std::abs(best) > 1e-6) ++off;
    if (second - best < 1e-6) {
      ++ties;
      return;
    }
    ++checked;
    ++by_wheel[record->tool_id];
    if (record->tool_id != want) ++wrong;
  });
  std::printf("%zu ends checked, %zu ties, %zu off the profiles; wheels 1/2/3: %zu %zu %zu\n",
              checked, ties, off, by_wheel[1], by_wheel[2], by_wheel[3]);
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(off, 0u);
  EXPECT_LT(ties, checked / 1000);
  for (std::uint32_t wheel : {1u, 2u, 3u}) EXPECT_GT(by_wheel[wheel], 10000u) << wheel;
}

TEST(GrindingScene, FinerWheelsLeaveSmootherZones) {
  // The coarse, medium and fine wheels (0.8, 0.3, 0.1 µm grit) leave Ra in that order, each
  // between 0.3 and 1.2 of its grit's rms (plus the medium zone's 0.3 µm vibration).
  const Scene scene = loadScene("grinding.json");
  std::vector<double> ra;
  for (std::size_t i : {0u, 1u, 2u}) {
    GrindingProcess g = *scene.processes[i].grinding;
    g.pass.patch_angles = 36;  // the display patch is not what this test reads
    auto a = analyzeGrinding(g);
    ASSERT_TRUE(a.ok()) << a.error().message;
    std::printf("%s: Ra %.4f um, Rz %.4f um, Sa %.4f um\n", g.pass.patch_name.c_str(),
                a->roughness.Ra_um, a->roughness.Rz_um, a->areal.Sa_um);
    EXPECT_GT(a->roughness.Ra_um, 0.3 * g.grit.rms_um);
    EXPECT_LT(a->roughness.Ra_um, 1.2 * g.grit.rms_um + 0.3);
    ra.push_back(a->roughness.Ra_um);
  }
  EXPECT_GT(ra[0], ra[1]);
  EXPECT_GT(ra[1], ra[2]);
}

}  // namespace
}  // namespace dextwin::sim
