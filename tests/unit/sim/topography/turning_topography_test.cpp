// Turning micro-topography: the lower envelope of the nose arcs against the exact scallop of a
// vibration-free cut, the height a radial mode adds, the chatter frequency found on the surface,
// and float height fields that keep half-micrometre modes on a 50 mm radius.
#include "dextwin/sim/topography/turning_topography.h"
#include "dextwin/sim/topography/roughness.h"
#include "standard_turning.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dextwin::sim {
namespace {

const double kRt0Um = kTurningRt0Um;  // 3.068 µm

std::vector<double> toMm(const std::vector<double>& um) {
  std::vector<double> mm(um.size());
  for (std::size_t i = 0; i < um.size(); ++i) mm[i] = 1e-3 * um[i];
  return mm;
}

// A roughness profile at angle theta from z = 40 mm: 500 samples per feed mark over 5 cut-offs of
// 0.8 mm plus one of run-out (sampling places the cusps within 0.4 % of Rt).
ProfileRoughness roughnessAt(const TurningTopography& t, double theta) {
  const double spacing = 0.14 / 500;
  const int n = 6 * static_cast<int>(std::lround(0.8 / spacing));  // whole samples a cut-off
  const auto r = profileRoughness(toMm(t.axialProfileUm(theta, 40.0, spacing, n)), spacing, {});
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.value();
}

TEST(TurningTopography, VibrationFreeCutHasTheExactScallop) {
  // DESIGN.md: Rt = r - sqrt(r^2 - f^2 / 4) = 3.068 µm and Ra = 0.787 µm, within 1 %.
  auto t = TurningTopography::create(standardTurningCut(), Vibration());
  ASSERT_TRUE(t.ok());
  for (double theta : {0.0, 1.3, 4.0}) {
    const ProfileRoughness r = roughnessAt(*t, theta);
    EXPECT_NEAR(r.Rt_um, kRt0Um, 0.01 * kRt0Um) << theta;
    EXPECT_NEAR(r.Rz_um, kRt0Um, 0.01 * kRt0Um) << theta;
    EXPECT_NEAR(r.Ra_um, kTurningRaUm, 0.01 * kTurningRaUm) << theta;
  }
  // At angle 0 revolution k's nose centre passes z = 0.14 k: the groove bottoms lie on the
  // nominal radius, the cusps between them Rt0 above it.
  EXPECT_NEAR(t->heightUm(0.0, 0.14 * 286), 0.0, 1e-9);
  EXPECT_NEAR(t->heightUm(0.0, 0.14 * 286.5), kRt0Um, 1e-6);
}

TEST(TurningTopography, RadialModeAddsTwiceItsAmplitudeAndIsFoundOnTheSurface) {
  // One radial mode of A = 1 µm at 91.93 Hz = 3.94 spindle revolutions (not a multiple): the
  // grooves' depths drift slowly from revolution to revolution, so over enough feed marks the
  // unfiltered profile's peak-to-valley height (ISO 4287 Pt) grows to Rt0 + 2A, within 5 % of 2A.
  const double amplitude_um = 1.0, f_hz = 91.93;
  auto v = Vibration::fromModes({{0, f_hz, amplitude_um, 0.4}});
  auto t = TurningTopography::create(standardTurningCut(), *v);
  ASSERT_TRUE(t.ok());
  const double spacing = 0.14 / 500;
  const std::vector<double> p = t->axialProfileUm(0.7, 20.0, spacing, 20 * 500 * 7);  // 19.6 mm
  const auto [lo, hi] = std::minmax_element(p.begin(), p.end());
  EXPECT_NEAR(*hi - *lo, kRt0Um + 2 * amplitude_um, 0.05 * 2 * amplitude_um);
  // The chatter frequency from the groove bottoms along the tool's path (359 samples a
  // revolution over 100 revolutions): within 1 % (found within 0.1 % here), amplitude within 5 %.
  const int per_rev = 359;
  const std::vector<double> bottoms = t->grooveBottomsUm(50.0, 100.0, per_rev);
  const double rate = per_rev * standardTurningCut().revolutionsPerSecond();
  const auto peak = dominantFrequency(bottoms, rate, 30.0, 1000.0);
  ASSERT_TRUE(peak.ok()) << peak.error().message;
  EXPECT_NEAR(peak->frequency, f_hz, 0.001 * f_hz);
  EXPECT_NEAR(peak->amplitude, amplitude_um, 0.05 * amplitude_um);
}

TEST(TurningTopography, HalfMicrometreModesSurviveInFloatOffsets) {
  // The paper's Fig. 13: two 0.5 µm radial modes at 91.93 and 117.83 Hz on a Ø100 part. The
  // float patch holds offsets, so each value equals the double height to float precision
  // (3e-7 of a few µm), and both modes come back from the float values with 0.5 µm each (5 %).
  auto v = Vibration::fromModes({{0, 91.93, 0.5, 0.0}, {0, 117.83, 0.5, 1.0}});
  auto t = TurningTopography::create(standardTurningCut(), *v);
  ASSERT_TRUE(t.ok());
  const HeightPatch p = t->patch("turned", 359, 1000, 0.0, 100.0);
  ASSERT_EQ(p.offsets_um.size(), 359u * 1000u);
  for (int row : {0, 100, 358}) {
    for (int col : {3, 500, 997}) {
      const double theta = 2 * std::numbers::pi * row / 359;
      const double z = col * p.colSpacingMm();
      EXPECT_NEAR(p.at(row, col), t->heightUm(theta, z), 2e-6) << row << " " << col;
    }
  }
  // An absolute radius in float would round to 3.8 nm steps at 50 mm; offsets keep 0.5 pm.
  std::vector<double> bottoms = t->grooveBottomsUm(50.0, 200.0, 359);
  for (double& b : bottoms) b = static_cast<float>(b);
  const double rate = 359 * standardTurningCut().revolutionsPerSecond();
  for (const auto& [lo, hi, f] :
       {std::tuple{60.0, 105.0, 91.93}, std::tuple{105.0, 200.0, 117.83}}) {
    const auto peak = dominantFrequency(bottoms, rate, lo, hi);
    ASSERT_TRUE(peak.ok());
    EXPECT_NEAR(peak->frequency, f, 0.001 * f);
    EXPECT_NEAR(peak->amplitude, 0.5, 0.05 * 0.5);
  }
}

TEST(TurningTopography, PatchSamplingSaysWhenItAliasesTheFeedMarks) {
  auto t = TurningTopography::create(standardTurningCut(), Vibration());
  ASSERT_TRUE(t.ok());
  // The paper's 1000 points over 100 mm: 0.1 mm apart, 1.4 samples per 0.14 mm feed mark.
  const PatchSampling coarse = t->sampling(t->patch("display", 8, 1000, 0, 100));
  EXPECT_NEAR(coarse.samples_per_feed, 0.14 / (100.0 / 999), 1e-9);
  EXPECT_TRUE(coarse.aliased);
  EXPECT_FALSE(coarse.fit_for_roughness);
  const PatchSampling fine = t->sampling(t->patch("fine", 2, 2001, 40, 42));
  EXPECT_NEAR(fine.samples_per_feed, 140.0, 1e-9);
  EXPECT_FALSE(fine.aliased);
  EXPECT_TRUE(fine.fit_for_roughness);
}

TEST(TurningTopography, BeyondThePassTheStockRemains) {
  TurningCut c = standardTurningCut();
  c.z_start_mm = 10;
  c.z_end_mm = 20;
  c.stock_allowance_mm = 0.25;
  auto t = TurningTopography::create(c, Vibration());
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->heightUm(0.5, 5.0), 250.0);  // before the pass: untouched stock
  EXPECT_EQ(t->heightUm(0.5, 25.0), 250.0);
  EXPECT_LT(t->heightUm(0.5, 15.0), kRt0Um + 1e-6);  // machined
  // A pass from high z to low z leaves the same scallop.
  c.z_start_mm = 20;
  c.z_end_mm = 10;
  auto back = TurningTopography::create(c, Vibration());
  ASSERT_TRUE(back.ok());
  const ProfileRoughness r = roughnessAt(*back, 0.2);  // profile from 40 mm: stock only
  EXPECT_NEAR(r.Rt_um, 0.0, 1e-9);
  const auto prof = back->axialProfileUm(0.2, 12.0, 0.14 / 500, 500 * 30);
  const auto [lo, hi] = std::minmax_element(prof.begin(), prof.end());
  EXPECT_NEAR(*hi - *lo, kRt0Um, 0.01 * kRt0Um);
}

TEST(TurningTopography, BadCutNamesTheField) {
  TurningCut c = standardTurningCut();
  c.feed_mm_per_rev = -0.1;
  auto a = TurningTopography::create(c, Vibration());
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("feed_mm_per_rev: -0.1"), std::string::npos)
      << a.error().message;
  c = standardTurningCut();
  c.z_end_mm = c.z_start_mm;
  auto b = TurningTopography::create(c, Vibration());
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("z_end_mm: 0"), std::string::npos) << b.error().message;
  c = standardTurningCut();
  c.axial_axis = c.radial_axis;
  EXPECT_FALSE(TurningTopography::create(c, Vibration()).ok());
  c = standardTurningCut();
  c.spindle_rpm = std::nan("");
  auto d = TurningTopography::create(c, Vibration());
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("spindle_rpm"), std::string::npos);
}

TEST(TurningTopography, MeasuredSamplesGiveTheSurfaceOfTheProcess) {
  // The standard cut with the paper's two 0.5 µm modes, reported as 2 kHz samples of the nose's
  // machine position and the spindle angle: the mean motion is the process's, heights match the
  // process description's within 0.03 µm (cubic convolution of 17 to 22 samples a vibration
  // period), and Rt and Ra within 1 %.
  const TurningCut cut = standardTurningCut();
  auto modes = Vibration::fromModes({{0, 91.93, 0.5, 0.0}, {0, 117.83, 0.5, 0.0}});
  ASSERT_TRUE(modes.ok());
  auto process = TurningTopography::create(cut, *modes);
  ASSERT_TRUE(process.ok());
  auto sampled = TurningTopography::createFromSamples(cut, turningSamples(cut, *modes, 2000.0),
                                                      Vec3(0.0), Vibration());
  ASSERT_TRUE(sampled.ok()) << sampled.error().message;
  EXPECT_NEAR(sampled->cut().spindle_rpm, 1400, 1e-6);
  EXPECT_NEAR(sampled->cut().feed_mm_per_rev, 0.14, 1e-9);
  EXPECT_NEAR(sampled->cut().revolutions(), cut.revolutions(), 1e-6);
  double worst = 0;
  for (double theta : {0.0, 1.3, 4.0}) {
    const auto a = process->axialProfileUm(theta, 40.0, 0.001, 2000);
    const auto b = sampled->axialProfileUm(theta, 40.0, 0.001, 2000);
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
    const ProfileRoughness ra = roughnessAt(*process, theta), rb = roughnessAt(*sampled, theta);
    EXPECT_NEAR(rb.Rt_um, ra.Rt_um, 0.01 * ra.Rt_um) << theta;
    EXPECT_NEAR(rb.Ra_um, ra.Ra_um, 0.01 * ra.Ra_um) << theta;
  }
  std::printf("largest height difference, samples against process: %.4f um\n", worst);
  EXPECT_LT(worst, 0.03);
}

TEST(TurningTopography, SamplesThatStopOrRunBackAreRefused) {
  const TurningCut cut = standardTurningCut();
  auto samples = turningSamples(cut, Vibration(), 1000.0);
  samples.resize(200);
  auto few = TurningTopography::createFromSamples(cut, {samples.begin(), samples.begin() + 3},
                                                  Vec3(0.0), Vibration());
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.error().message.find("3 given"), std::string::npos) << few.error().message;
  auto back = samples;
  back[50].t_s = back[49].t_s;
  auto r = TurningTopography::createFromSamples(cut, back, Vec3(0.0), Vibration());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("samples[50].t_s"), std::string::npos) << r.error().message;
  back = samples;
  back[80].spindle_angle_rad = back[79].spindle_angle_rad - 0.1;
  r = TurningTopography::createFromSamples(cut, back, Vec3(0.0), Vibration());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("samples[80].spindle_angle_rad"), std::string::npos)
      << r.error().message;
  samples.resize(20);  // under a revolution
  r = TurningTopography::createFromSamples(cut, samples, Vec3(0.0), Vibration());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("at least one is needed"), std::string::npos);
}

}  // namespace
}  // namespace dextwin::sim
