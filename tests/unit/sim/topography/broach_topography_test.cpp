// Broaching micro-topography: the finished contour (the teeth's union clipped to the stock), the
// last tooth on each flank worked out by hand, the tie rule, a rise-per-tooth broach whose
// surface is exactly its last tooth's offset, a vibration mode's amplitude and frequency along
// the stroke, patch metadata, and errors that name the field.
#include "dextwin/sim/topography/broach_topography.h"
#include "dextwin/sim/process/broaching_analysis.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dextwin::sim {
namespace {

std::vector<Vec2> rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

BroachToothShape tooth(std::uint32_t id, std::vector<Vec2> profile, double w) {
  BroachToothShape t;
  t.tooth_id = id;
  t.profile_mm = std::move(profile);
  t.offset_along_cut_mm = w;
  t.width_mm = 1.0;
  return t;
}

// A keyway: the stroke along +z from z = -15, 60 mm long at 100 mm/s, through a box of
// [-20, 20]^2 x [0, 40], so profile coordinates are (x, y) and the rows span v in [15, 55].
BroachingProcess keywayProcess(std::vector<ToothOffset> offsets) {
  BroachingProcess p;
  p.motion.start.position_mm = {0, 0, -15};
  p.motion.start.axis = {0, 0, 1};
  p.motion.stroke_mm = 60;
  p.motion.speed_mm_per_s = 100;
  p.motion.start_s = 0.25;
  p.motion.tooth_offsets = std::move(offsets);
  p.patch_name = "keyway";
  return p;
}

Stock keywayStock() {
  return Stock(BoxShape{{-20, -20, 0}, {20, 20, 40}});
}

BroachTopography make(const std::vector<BroachToothShape>& teeth, const BroachingProcess& p,
                      const Stock& stock) {
  auto t = BroachTopography::create(teeth, p.motion, broachStockSection(stock, p.motion.start));
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);
  return std::move(t).value();
}

// Two equal slot teeth [-3, 3] x [10, 25]: tooth 0 (w = 10) passes first, tooth 1 (w = 0) last.
// The clipped contour runs down the left flank (u 0..10, n = -x), along the bottom (u 10..16,
// n = -y) and up the right flank (u 16..26, n = +x).
std::vector<BroachToothShape> twoTeeth() {
  return {tooth(0, rect(-3, 10, 3, 25), 10.0), tooth(1, rect(-3, 10, 3, 25), 0.0)};
}

TEST(BroachTopography, TwoTeethLastToothOnEachFlankByHand) {
  // Tooth 0 shifted +2 µm in x, tooth 1 by (-1, +0.5) µm. Left flank: tooth 1 reaches 1 µm
  // into the material, tooth 0 stops 2 µm short: tooth 1, -1 µm. Bottom: tooth 0 at y = 10,
  // tooth 1 0.5 µm higher: tooth 0, 0 µm. Right flank: tooth 0 2 µm in: tooth 0, -2 µm.
  const auto teeth = twoTeeth();
  const auto p = keywayProcess({{0, {2.0, 0.0}}, {1, {-1.0, 0.5}}});
  const BroachTopography b = make(teeth, p, keywayStock());
  ASSERT_EQ(b.contours().size(), 1u);
  EXPECT_NEAR(b.contourLengthMm(), 26.0, 1e-12);
  EXPECT_EQ(b.contour().front(), Vec2(-3, 20));
  EXPECT_EQ(b.contour().back(), Vec2(3, 20));
  for (double v : {15.5, 30.0, 54.0}) {
    const BroachHeight left = b.heightAt(5.0, v), bottom = b.heightAt(13.0, v),
                       right = b.heightAt(21.0, v);
    EXPECT_EQ(left.tooth_id, 1u);
    EXPECT_NEAR(left.height_um, -1.0, 1e-9);
    EXPECT_EQ(bottom.tooth_id, 0u);
    EXPECT_NEAR(bottom.height_um, 0.0, 1e-9);
    EXPECT_EQ(right.tooth_id, 0u);
    EXPECT_NEAR(right.height_um, -2.0, 1e-9);
  }
  // The dexel model's surface points (on the shifted teeth's union).
  EXPECT_EQ(b.lastToothAt({-3.001, 15.0}), 1u);
  EXPECT_EQ(b.lastToothAt({0.0, 10.0}), 0u);
  EXPECT_EQ(b.lastToothAt({3.002, 15.0}), 0u);
  EXPECT_EQ(b.lastToothAt({3.002 + 5e-7, 15.0}), 0u);  // within the tolerance outside
  EXPECT_EQ(b.lastToothAt({-3.001, 25.0005}), 1u);     // tooth 1's top-left corner
  EXPECT_FALSE(b.lastToothAt({3.002 + 1e-5, 15.0}).has_value());
  EXPECT_FALSE(b.lastToothAt({10.0, 5.0}).has_value());

  auto patch = b.patch("keyway", 20, 261);  // columns every 0.1 mm
  ASSERT_TRUE(patch.ok()) << patch.error().message;
  EXPECT_EQ(patch->uncut_cells, 0);
  for (int r = 0; r < 20; ++r) {
    for (int c = 0; c < 261; ++c) {
      const double u = 0.1 * c;
      const std::uint32_t id = patch->tooth_ids[static_cast<std::size_t>(r * 261 + c)];
      if (u < 10 - 1e-9) {
        EXPECT_EQ(id, 1u) << c;
      } else if (u > 10 + 1e-9) {
        EXPECT_EQ(id, 0u) << c;
      }
    }
  }
}

TEST(BroachTopography, TiesGoToTheToothThatPassedLater) {
  // Tooth 1 at the same depth as tooth 0 on the bottom (offset y 0, then 5e-7 µm = 5e-10 mm,
  // within kTieMm): it passed later (smaller w), so it left the bottom. 1e-3 µm is no tie.
  for (double dy_um : {0.0, 5e-7}) {
    const auto p = keywayProcess({{0, {2.0, 0.0}}, {1, {-1.0, dy_um}}});
    const BroachTopography b = make(twoTeeth(), p, keywayStock());
    EXPECT_EQ(b.heightAt(13.0, 30.0).tooth_id, 1u) << dy_um;
    EXPECT_NEAR(b.heightAt(13.0, 30.0).height_um, 0.0, 1e-6);
    EXPECT_EQ(b.lastToothAt({0.0, 10.0}), 1u) << dy_um;
  }
  {
    const auto p = keywayProcess({{0, {2.0, 0.0}}, {1, {-1.0, 1e-3}}});
    const BroachTopography b = make(twoTeeth(), p, keywayStock());
    EXPECT_EQ(b.heightAt(13.0, 30.0).tooth_id, 0u);
    EXPECT_EQ(b.lastToothAt({0.0, 10.0}), 0u);
  }
  // Equal offsets along the cut: the later in the tooth list.
  std::vector<BroachToothShape> teeth = {tooth(7, rect(-3, 10, 3, 25), 4.0),
                                         tooth(3, rect(-3, 10, 3, 25), 4.0)};
  const BroachTopography b = make(teeth, keywayProcess({}), keywayStock());
  EXPECT_EQ(b.heightAt(5.0, 30.0).tooth_id, 3u);
  EXPECT_EQ(b.heightAt(13.0, 30.0).tooth_id, 3u);
  EXPECT_EQ(b.lastToothAt({3.0, 15.0}), 3u);
}

// Five teeth, tooth k = [-3, 3] x [10, 25] grown by k * 20 µm, passing in order 0 ... 4
// (w = (4 - k) * 2 mm), small offsets; the last tooth's offset is (0.3, -0.4) µm.
constexpr double kRiseMm = 0.02;
std::vector<BroachToothShape> riseTeeth() {
  std::vector<BroachToothShape> teeth;
  for (int k = 0; k < 5; ++k) {
    const double g = k * kRiseMm;
    teeth.push_back(tooth(static_cast<std::uint32_t>(10 + k), rect(-3 - g, 10 - g, 3 + g, 25 + g),
                          (4 - k) * 2.0));
  }
  return teeth;
}
std::vector<ToothOffset> riseOffsets() {
  return {{10, {1.5, -0.7}},
          {11, {-1.2, 0.9}},
          {12, {0.8, 1.1}},
          {13, {-0.5, -1.3}},
          {14, {0.3, -0.4}}};
}

TEST(BroachTopography, RisePerToothLeavesTheLastToothsOffsetExactly) {
  const BroachTopography b = make(riseTeeth(), keywayProcess(riseOffsets()), keywayStock());
  ASSERT_EQ(b.contours().size(), 1u);
  const double g = 4 * kRiseMm, flank = 20 - (10 - g), bottom = 6 + 2 * g;
  EXPECT_NEAR(b.contourLengthMm(), 2 * flank + bottom, 1e-12);
  // Height = -(o . n): left flank n = -x: +0.3; bottom n = -y: -0.4; right flank n = +x: -0.3.
  for (double v : {15.0, 33.3, 55.0}) {
    for (double f : {0.01, 0.3, 0.77, 0.99}) {
      const BroachHeight l = b.heightAt(f * flank, v);
      const BroachHeight m = b.heightAt(flank + f * bottom, v);
      const BroachHeight r = b.heightAt(flank + bottom + f * flank, v);
      EXPECT_EQ(l.tooth_id, 14u);
      EXPECT_EQ(m.tooth_id, 14u);
      EXPECT_EQ(r.tooth_id, 14u);
      EXPECT_NEAR(l.height_um, 0.3, 1e-9);
      EXPECT_NEAR(m.height_um, -0.4, 1e-9);
      EXPECT_NEAR(r.height_um, -0.3, 1e-9);
    }
  }
  auto patch = b.patch("keyway", 50, 1000);
  ASSERT_TRUE(patch.ok()) << patch.error().message;
  EXPECT_EQ(patch->uncut_cells, 0);
  for (std::uint32_t id : patch->tooth_ids) ASSERT_EQ(id, 14u);
  const HeightPatch& hp = patch->patch;
  for (int c = 0; c < hp.cols; ++c) {
    const double u = hp.colSpacingMm() * c;
    const double expect = u < flank ? 0.3 : u < flank + bottom ? -0.4 : -0.3;
    if (std::abs(u - flank) < 1e-3 || std::abs(u - flank - bottom) < 1e-3) continue;
    for (int r = 0; r < hp.rows; r += 7) ASSERT_NEAR(hp.at(r, c), expect, 1e-6) << r << " " << c;
  }
  // Points of the shifted last tooth's boundary belong to it; the earlier teeth lie 20 µm and
  // more inside it.
  const Vec2 o = 1e-3 * Vec2(0.3, -0.4);
  EXPECT_EQ(b.lastToothAt(Vec2(-3 - g, 15) + o), 14u);
  EXPECT_EQ(b.lastToothAt(Vec2(1.7, 10 - g) + o), 14u);
  EXPECT_EQ(b.lastToothAt(Vec2(3 + g, 19.9) + o), 14u);

  auto a = analyzeBroaching(keywayProcess(riseOffsets()), riseTeeth(), keywayStock());
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_FALSE(a->dominant.has_value());
  ASSERT_EQ(a->tooth_shares.size(), 5u);
  EXPECT_EQ(a->tooth_shares[4].tooth_id, 14u);
  EXPECT_DOUBLE_EQ(a->tooth_shares[4].share, 1.0);
  ASSERT_TRUE(a->roughness.has_value()) << a->roughness_note;
  EXPECT_NEAR(a->roughness->Ra_um, 0.0, 1e-9);
  EXPECT_NEAR(a->form_error_bound_um, 0.4, 1e-6);
}

TEST(BroachTopography, OneModeGivesItsAmplitudeAndFrequencyAlongTheStroke) {
  // 1 µm along y at 237 Hz: at 100 mm/s a mark every 0.422 mm. The bottom (n = -y) reads
  // -0.4 µm + the mode at the last tooth's pass time t = start_s + (v - 0) / speed; the flanks
  // (n = +-x) do not see it.
  const double f_hz = 237, amp_um = 1.0, phase = 0.3;
  BroachingProcess p = keywayProcess(riseOffsets());
  p.motion.vibration = *Vibration::fromModes({{1, f_hz, amp_um, phase}});
  const BroachTopography b = make(riseTeeth(), p, keywayStock());
  const double g = 4 * kRiseMm, flank = 20 - (10 - g), bottom = 6 + 2 * g;
  const double u = flank + 0.5 * bottom;
  for (double v : {15.0, 20.123, 41.7}) {
    const double t = p.motion.start_s + v / p.motion.speed_mm_per_s;
    const double expect = -0.4 + amp_um * std::sin(2 * std::numbers::pi * f_hz * t + phase);
    EXPECT_NEAR(b.heightAt(u, v).height_um, expect, 1e-9) << v;
    EXPECT_NEAR(b.heightAt(0.5 * flank, v).height_um, 0.3, 1e-9) << v;
  }
  const double wavelength = p.motion.speed_mm_per_s / f_hz;
  const auto prof = b.strokeProfile(u, 20.0, wavelength / 200, 2000);  // 10 marks
  double lo = 1e9, hi = -1e9;
  for (const BroachHeight& h : prof) {
    EXPECT_EQ(h.tooth_id, 14u);
    lo = std::min(lo, h.height_um);
    hi = std::max(hi, h.height_um);
  }
  EXPECT_NEAR(0.5 * (hi - lo), amp_um, 0.01 * amp_um);
  EXPECT_NEAR(0.5 * (hi + lo), -0.4, 0.01);

  auto a = analyzeBroaching(p, riseTeeth(), keywayStock());
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(a->dominant.has_value());
  EXPECT_NEAR(a->dominant_frequency_hz, f_hz, 0.01 * f_hz);
  EXPECT_NEAR(a->dominant_wavelength_mm, wavelength, 0.01 * wavelength);
  EXPECT_NEAR(a->dominant->amplitude, amp_um, 0.01 * amp_um);
  EXPECT_NEAR(a->shortest_wavelength_mm, wavelength, 1e-12);
  EXPECT_EQ(a->cutoff_mm, 2.5);  // ISO 4288 for RSm 0.42 mm
  ASSERT_TRUE(a->roughness.has_value()) << a->roughness_note;
  // Two of the eight profiles lie on the bottom: Ra of a sine is 2 A / pi.
  EXPECT_NEAR(a->roughness->Ra_um, 2.0 / 8 * 2 * amp_um / std::numbers::pi, 0.01);
  // 20 samples a mark place each peak within 1 - cos(pi / 20) = 1.2 % of the amplitude.
  EXPECT_NEAR(a->roughness->Rt_um, 2 * amp_um, 0.03 * amp_um);
  EXPECT_LE(a->roughness->Rt_um, 2 * amp_um + 1e-9);
  // The default 200 rows over 40 mm sample a mark twice: no areal roughness, and a note says so.
  EXPECT_FALSE(a->areal.has_value());
  EXPECT_NE(a->areal_note.find("samples per shortest vibration mark"), std::string::npos);
  p.patch_rows = 4001;  // 0.01 mm: 42 samples a mark
  p.patch_cols = 300;
  auto fine = analyzeBroaching(p, riseTeeth(), keywayStock());
  ASSERT_TRUE(fine.ok()) << fine.error().message;
  ASSERT_TRUE(fine->areal.has_value()) << fine->areal_note;
  EXPECT_GT(fine->areal->Sq_um, 0.1);
}

TEST(BroachTopography, LastToothAtAgreesWithTheCastOnTheFinishedSurface) {
  // Eight teeth with shared flanks (only the depth rises, 5 µm a tooth) and lateral offsets of
  // up to 2 µm: each flank is left by the tooth with the largest offset towards it among those
  // deep enough, worked out by the cast. The surface point q = p + s* n it finds must be that
  // tooth's for lastToothAt too (what the dexel model's tags are compared with).
  std::vector<BroachToothShape> teeth;
  std::vector<ToothOffset> offsets;
  for (int k = 0; k < 8; ++k) {
    teeth.push_back(
        tooth(static_cast<std::uint32_t>(k), rect(-3, 10 - 0.005 * k, 3, 25), (7 - k) * 1.5));
    offsets.push_back(
        {static_cast<std::uint32_t>(k), {2.0 * std::sin(1.7 * k + 0.3), 0.5 * std::cos(2.3 * k)}});
  }
  const BroachTopography b = make(teeth, keywayProcess(offsets), keywayStock());
  int checked = 0;
  for (int i = 0; i <= 2000; ++i) {
    const double u = b.contourLengthMm() * i / 2000;
    const BroachHeight h = b.heightAt(u, 30.0);
    ASSERT_NE(h.tooth_id, kNoTooth) << u;
    // The contour point and normal, away from the corners.
    const double flank = 20 - (10 - 0.035);
    Vec2 p, n;
    if (u < flank - 1e-3) {
      p = {-3, 20 - u}, n = {-1, 0};
    } else if (u > flank + 1e-3 && u < flank + 6 - 1e-3) {
      p = {-3 + (u - flank), 10 - 0.035}, n = {0, -1};
    } else if (u > flank + 6 + 1e-3) {
      p = {3, 10 - 0.035 + (u - flank - 6)}, n = {1, 0};
    } else {
      continue;
    }
    const Vec2 q = p - 1e-3 * h.height_um * n;
    EXPECT_EQ(b.lastToothAt(q), h.tooth_id) << u;
    ++checked;
  }
  EXPECT_GT(checked, 1900);
}

TEST(BroachTopography, PatchMetadataAndContourPieces) {
  const auto p = keywayProcess({});
  const BroachTopography b = make(twoTeeth(), p, keywayStock());
  auto patch = b.patch("keyway", 200, 1000);
  ASSERT_TRUE(patch.ok());
  const HeightPatch& hp = patch->patch;
  EXPECT_EQ(hp.name, "keyway");
  EXPECT_EQ(hp.kind, PatchParametrisation::Planar);
  EXPECT_EQ(hp.rows, 200);
  EXPECT_EQ(hp.cols, 1000);
  EXPECT_EQ(hp.offsets_um.size(), 200u * 1000u);
  EXPECT_EQ(patch->tooth_ids.size(), 200u * 1000u);
  EXPECT_EQ(hp.u0_mm, 0.0);
  EXPECT_EQ(hp.u1_mm, 26.0);  // the union's boundary inside the stock, exactly
  EXPECT_EQ(hp.v0_mm, 15.0);  // the stock's z from 0 to 40, from z = -15
  EXPECT_EQ(hp.v1_mm, 55.0);
  EXPECT_EQ(hp.contour_mm, b.contour());
  EXPECT_EQ(hp.origin_mm, Vec3(0, 0, -15));
  EXPECT_EQ(hp.profile_x, Vec3(1, 0, 0));
  EXPECT_EQ(hp.profile_y, Vec3(0, 1, 0));
  EXPECT_EQ(hp.sweep_dir, Vec3(0, 0, 1));
  EXPECT_TRUE(b.clipped());
  // Cells agree with heightAt.
  for (int r : {0, 77, 199}) {
    for (int c : {0, 384, 999}) {
      const BroachHeight h = b.heightAt(hp.colSpacingMm() * c, hp.v0_mm + hp.rowSpacingMm() * r);
      EXPECT_EQ(hp.at(r, c), static_cast<float>(h.height_um));
      EXPECT_EQ(patch->tooth_ids[static_cast<std::size_t>(r * 1000 + c)], h.tooth_id);
    }
  }

  // The stroke along +x: profile x = R (1, 0, 0) = -z, profile y = y; the same keyway.
  BroachingProcess px = p;
  px.motion.start.position_mm = {-15, 0, 0};
  px.motion.start.axis = {1, 0, 0};
  const Stock xs(BoxShape{{0, -20, -20}, {40, 20, 20}});
  const BroachStockSection sx = broachStockSection(xs, px.motion.start);
  EXPECT_TRUE(sx.has_extent);
  EXPECT_EQ(sx.v0_mm, 15.0);
  EXPECT_EQ(sx.v1_mm, 55.0);
  const BroachTopography bx = make(twoTeeth(), px, xs);
  EXPECT_EQ(bx.contourLengthMm(), 26.0);
  EXPECT_EQ(bx.profileX(), Vec3(0, 0, -1));
  EXPECT_EQ(bx.profileY(), Vec3(0, 1, 0));
  EXPECT_EQ(bx.toProfile({20, 4, 2}), Vec2(-2, 4));
  EXPECT_EQ(bx.strokePosition({20, 4, 2}), 35.0);

  // No cross-section (a cylinder): the union's whole boundary, a closed loop.
  const Stock cyl(CylinderShape{{0, 0, 0}, {0, 0, 1}, 30, 40, 0});
  const BroachTopography bc = make(twoTeeth(), p, cyl);
  EXPECT_FALSE(bc.clipped());
  ASSERT_EQ(bc.contours().size(), 1u);
  EXPECT_EQ(bc.contour().front(), bc.contour().back());
  EXPECT_EQ(bc.contourLengthMm(), 42.0);

  // Two slots: two pieces, the longest first and the patch's.
  const std::vector<BroachToothShape> two = {tooth(0, rect(-13, 12, -9, 25), 0.0),
                                             tooth(1, rect(2, 8, 8, 25), 0.0)};
  const BroachTopography b2 = make(two, p, keywayStock());
  ASSERT_EQ(b2.contours().size(), 2u);
  EXPECT_EQ(b2.contourLengthMm(), 12.0 + 12.0 + 6.0);
  EXPECT_EQ(b2.contour().front(), Vec2(2, 20));
}

TEST(BroachTopography, ErrorsNameTheFieldAndValue) {
  const auto p = keywayProcess({});
  const auto message = [](const auto& r) { return r.ok() ? std::string() : r.error().message; };
  EXPECT_NE(message(BroachTopography::create({}, p.motion)).find("teeth: empty"),
            std::string::npos);
  BroachingProcess slow = p;
  slow.motion.speed_mm_per_s = -1;
  EXPECT_NE(message(BroachTopography::create(twoTeeth(), slow.motion)).find("speed_mm_per_s: -1"),
            std::string::npos);
  BroachingProcess bad_offset = p;
  bad_offset.motion.tooth_offsets = {{9, {1, 0}}};
  EXPECT_NE(message(BroachTopography::create(twoTeeth(), bad_offset.motion))
                .find("tooth_offsets[0].tooth_id: 9 names no tooth"),
            std::string::npos);
  auto bowtie = twoTeeth();
  bowtie[1].profile_mm = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  EXPECT_NE(message(BroachTopography::create(bowtie, p.motion)).find("teeth[1].profile_mm"),
            std::string::npos);
  auto same = twoTeeth();
  same[1].tooth_id = 0;
  EXPECT_NE(message(BroachTopography::create(same, p.motion)).find("teeth[1].tooth_id: 0"),
            std::string::npos);
  BroachingProcess shortstroke = p;
  shortstroke.motion.stroke_mm = 5;  // tooth 0's face (w = 10) never reaches the stock (v 15 to 55)
  EXPECT_NE(message(BroachTopography::create(twoTeeth(), shortstroke.motion,
                                             broachStockSection(keywayStock(), p.motion.start)))
                .find("stroke_mm: 5 mm"),
            std::string::npos);
  BroachingProcess tilted = p;
  tilted.motion.start.axis = {0, 0, 2};
  EXPECT_NE(
      message(BroachTopography::create(twoTeeth(), tilted.motion)).find("start.axis: (0, 0, 2)"),
      std::string::npos);

  const BroachTopography b = make(twoTeeth(), p, keywayStock());
  EXPECT_NE(message(b.patch("x", 1, 1000)).find("patch_rows: 1 is out of range"),
            std::string::npos);
  EXPECT_NE(message(b.patch("x", 200, 0)).find("patch_cols: 0 is out of range"), std::string::npos);
  EXPECT_NE(message(b.patch("x", 10000, 10000)).find("patch_rows x patch_cols: 10000 x 10000"),
            std::string::npos);
  BroachingProcess big = p;
  big.patch_rows = 100000;
  big.patch_cols = 1000;
  EXPECT_NE(message(analyzeBroaching(big, twoTeeth(), keywayStock())).find("patch_rows x"),
            std::string::npos);
}

TEST(BroachTopography, ThirtyToothSplineBroachLeavesOnlyItsLastTooth) {
  // 30 teeth of a 28-vertex profile (six splines 1.2 mm wide, 1 mm deep, along a 12 mm flat),
  // rising 10 µm a tooth, offsets of up to 1.3 µm, three modes: on the default 200 x 1000 patch
  // every cell is the last tooth's (the rise beats offsets and vibration), none uncut. (Its time
  // is bench_topography's BroachPatch.)
  std::vector<BroachToothShape> teeth;
  std::vector<ToothOffset> offsets;
  for (int k = 0; k < 30; ++k) {
    const double g = 0.01 * k;
    std::vector<Vec2> closed = {{-6 - g, 10 - g}};
    for (int s = 0; s < 6; ++s) {
      const double x0 = -6 + 2 * s;
      closed.push_back({x0 + 0.4 - g, 10 - g});
      closed.push_back({x0 + 0.4 - g, 9 - g});
      closed.push_back({x0 + 1.6 + g, 9 - g});
      closed.push_back({x0 + 1.6 + g, 10 - g});
    }
    closed.push_back({6 + g, 10 - g});
    closed.push_back({6 + g, 25 + g});
    closed.push_back({-6 - g, 25 + g});
    teeth.push_back(tooth(static_cast<std::uint32_t>(k), closed, (29 - k) * 1.0));
    offsets.push_back({static_cast<std::uint32_t>(k), {0.9 * std::sin(k), 0.9 * std::cos(3 * k)}});
  }
  BroachingProcess p = keywayProcess(offsets);
  p.motion.stroke_mm = 80;
  p.motion.vibration =
      *Vibration::fromModes({{0, 180, 0.6, 0.1}, {1, 410, 0.3, 1.2}, {2, 90, 1, 0}});
  const BroachTopography b = make(teeth, p, keywayStock());
  EXPECT_EQ(b.contours().size(), 1u);
  const Result<BroachPatch> patch = b.patch("splines", 200, 1000);
  ASSERT_TRUE(patch.ok());
  EXPECT_EQ(patch->uncut_cells, 0);
  for (std::uint32_t id : patch->tooth_ids) ASSERT_EQ(id, 29u);
  auto a = analyzeBroaching(p, teeth, keywayStock());
  ASSERT_TRUE(a.ok()) << a.error().message;
  for (const ToothShare& share : a->tooth_shares) {
    EXPECT_EQ(share.share, share.tooth_id == 29u ? 1.0 : 0.0) << share.tooth_id;
  }
}

}  // namespace
}  // namespace dextwin::sim
