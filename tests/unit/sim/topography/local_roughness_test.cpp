// localRa and the turning analysis' roughness map: a running Ra that finds where a profile is
// rough, equal to the profile's Ra where its texture is uniform.
#include "dextwin/sim/topography/local_roughness.h"
#include "dextwin/sim/process/turning_analysis.h"
#include "dextwin/sim/topography/roughness.h"
#include "standard_turning.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace dextwin::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// A profile of `n` samples every `spacing_mm` from 0: amplitude_um(u) * sin(2 pi u / wavelength).
template <typename Amplitude>
std::vector<double> sineProfile(int n, double spacing_mm, double wavelength_mm, Amplitude a) {
  std::vector<double> h(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double u = i * spacing_mm;
    h[static_cast<std::size_t>(i)] = a(u) * std::sin(2 * kPi * u / wavelength_mm);
  }
  return h;
}

std::vector<double> positions(double u0, double u1, int count) {
  std::vector<double> at;
  for (int i = 0; i < count; ++i) at.push_back(u0 + (u1 - u0) * i / (count - 1));
  return at;
}

// Ra of a sine of amplitude A is 2 A / pi: within 1 % in the interior, 3 % in the first and last
// half cut-off (the mean line's regression there).
TEST(LocalRa, ASineHasTwoAOverPiEverywhere) {
  const std::vector<double> h = sineProfile(10001, 0.001, 0.1, [](double) { return 1.0; });
  const std::vector<double> at = positions(0.0, 10.0, 41);
  auto ra = localRa(h, 0.0, 0.001, 0.8, at);
  ASSERT_TRUE(ra.ok()) << ra.error().message;
  ASSERT_EQ(ra->size(), at.size());
  for (std::size_t i = 0; i < at.size(); ++i) {
    const bool end = at[i] < 0.4 || at[i] > 9.6;
    EXPECT_NEAR((*ra)[i], 2.0 / kPi, (end ? 0.03 : 0.01) * 2.0 / kPi) << "at " << at[i] << " mm";
  }
}

// Three times the amplitude past 5 mm: three times the Ra there; in between within one cut-off
// of the change.
TEST(LocalRa, FindsTheRougherRegion) {
  const std::vector<double> h =
      sineProfile(10001, 0.001, 0.1, [](double u) { return u < 5.0 ? 1.0 : 3.0; });
  const std::vector<double> at{1.0, 2.0, 4.0, 5.0, 6.0, 8.0, 9.5};
  auto ra = localRa(h, 0.0, 0.001, 0.8, at);
  ASSERT_TRUE(ra.ok()) << ra.error().message;
  for (int i : {0, 1, 2}) EXPECT_NEAR((*ra)[i], 2.0 / kPi, 0.01 * 2.0 / kPi) << at[i];
  for (int i : {4, 5, 6}) EXPECT_NEAR((*ra)[i], 6.0 / kPi, 0.01 * 6.0 / kPi) << at[i];
  EXPECT_GT((*ra)[3], 1.5 * 2.0 / kPi);
  EXPECT_LT((*ra)[3], 0.8 * 6.0 / kPi);
}

// On a uniform texture of several incommensurate components, the mean of the local Ra over the
// evaluation length is the profile's Ra (the same mean line, averaged in windows).
TEST(LocalRa, AveragesToTheProfilesRaOnAUniformTexture) {
  const double spacing = 0.0005;
  const int n = 12001;  // 6 mm: 5 cut-offs of 0.8 mm plus one of run-out, and some
  std::vector<double> h_um(static_cast<std::size_t>(n)), h_mm(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double u = i * spacing;
    const double v = 0.7 * std::sin(2 * kPi * u / 0.14) +
                     0.25 * std::sin(2 * kPi * u / 0.0377 + 1.0) +
                     0.1 * std::cos(2 * kPi * u / 0.0213);
    h_um[static_cast<std::size_t>(i)] = v;
    h_mm[static_cast<std::size_t>(i)] = 1e-3 * v;
  }
  auto whole = profileRoughness(h_mm, spacing, {});
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  // The evaluation length: the central 5 cut-offs.
  const double mid = 0.5 * (n - 1) * spacing;
  const std::vector<double> at = positions(mid - 2.0 + 0.4, mid + 2.0 - 0.4, 5);
  auto ra = localRa(h_um, 0.0, spacing, 0.8, at);
  ASSERT_TRUE(ra.ok()) << ra.error().message;
  double mean = 0;
  for (double v : *ra) mean += v / static_cast<double>(ra->size());
  EXPECT_NEAR(mean, whole->Ra_um, 0.01 * whole->Ra_um);
  for (double v : *ra) EXPECT_NEAR(v, whole->Ra_um, 0.03 * whole->Ra_um);
}

TEST(LocalRa, RefusesBadInputNamingTheField) {
  const std::vector<double> h(100, 0.0), at{0.01};
  const auto message = [&](double u0, double spacing, double cutoff, std::vector<double> heights,
                           std::vector<double> where) {
    auto r = localRa(heights, u0, spacing, cutoff, where);
    return r.ok() ? std::string("ok") : r.error().message;
  };
  EXPECT_NE(message(0, 0.0, 0.8, h, at).find("spacing_mm"), std::string::npos);
  EXPECT_NE(message(0, 0.001, -1, h, at).find("cutoff_mm: -1"), std::string::npos);
  EXPECT_NE(message(0, 0.001, 0.003, h, at).find("cutoff_mm: 0.003 spans 3"), std::string::npos);
  EXPECT_NE(message(0, 0.001, 0.8, {1.0}, at).find("heights_um: 1 samples"), std::string::npos);
  std::vector<double> bad = h;
  bad[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message(0, 0.001, 0.8, bad, at).find("heights_um[7]"), std::string::npos);
  EXPECT_NE(
      message(0, 0.001, 0.8, h, {0.0, std::numeric_limits<double>::infinity()}).find("at_mm[1]"),
      std::string::npos);
  EXPECT_NE(message(std::numeric_limits<double>::quiet_NaN(), 0.001, 0.8, h, at).find("u0_mm"),
            std::string::npos);
}

// The standard turning pass without vibration: the same feed marks everywhere, so the map is
// the profiles' Ra (0.787 um, within 1 %) over the whole face, away from the pass' first and
// last cut-off (where the nose enters and leaves).
TEST(TurningRoughnessMap, IsTheProfilesRaOverAUniformPass) {
  const TurningCut cut = standardTurningCut();
  TurningProcess t;
  t.nose_radius_mm = cut.nose_radius_mm;
  t.pass.spindle_rpm = cut.spindle_rpm;
  t.pass.feed_mm_per_rev = cut.feed_mm_per_rev;
  t.pass.finished_radius_mm = cut.radius_mm;
  t.pass.start_mm = cut.z_start_mm;
  t.pass.end_mm = cut.z_end_mm;
  t.pass.patch_name = "turned";
  t.pass.patch_angles = 90;
  t.pass.patch_axial_points = 200;
  auto a = analyzeTurning(t);
  ASSERT_TRUE(a.ok()) << a.error().message;
  const RoughnessMap& m = a->ra_map;
  EXPECT_EQ(m.rows, 16);
  EXPECT_EQ(m.u0_mm, a->patch.u0_mm);
  EXPECT_EQ(m.u1_mm, a->patch.u1_mm);
  EXPECT_EQ(m.cutoff_mm, a->cutoff_mm);
  ASSERT_GE(m.cols, 2);
  EXPECT_LE((m.u1_mm - m.u0_mm) / (m.cols - 1), 0.25 * m.cutoff_mm + 1e-12);
  ASSERT_EQ(m.ra_um.size(), static_cast<std::size_t>(m.rows * m.cols));
  int checked = 0;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      const double u = m.u0_mm + (m.u1_mm - m.u0_mm) * c / (m.cols - 1);
      if (u < m.u0_mm + m.cutoff_mm || u > m.u1_mm - m.cutoff_mm) continue;
      ASSERT_NEAR(m.at(r, c), kTurningRaUm, 0.01 * kTurningRaUm) << "row " << r << ", u " << u;
      ++checked;
    }
  EXPECT_GT(checked, 16 * 100);
  EXPECT_NEAR(a->roughness.Ra_um, kTurningRaUm, 0.01 * kTurningRaUm);
}

}  // namespace
}  // namespace dextwin::sim
