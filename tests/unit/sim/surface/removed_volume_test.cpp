// The removed volume (removed_volume.h) against exact answers wherever the part sits in the
// lattice: every end-mill kind, straight and tilted 20 degrees across the move or along it, at
// lattice offsets 0, 0.25, 0.5 and 0.75, with the box's faces and the tool's depth at heights
// that are no multiple of h.
#include "dextwin/sim/surface/removed_volume.h"

#include "dextwin/sim/kernel/surface_area.h"
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/process/simulation.h"
#include "scene_runs.h"
#include "swept_tool_volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace dextwin::sim {
namespace {

// A box whose faces sit at no multiple of any h tried, and a move across its top.
const Vec3 kBoxLo(1.37, 2.113, 0.71), kBoxHi(41.93, 27.457, 17.289);
constexpr double kDepthMm = 3.173, kMoveY = 14.77, kFromX = 12.3, kToX = 31.7;
constexpr double kToolLength = 20;

struct ToolCase {
  const char* name;
  Tool tool;
  RevolvedProfile profile;
};

std::vector<ToolCase> toolCases() {
  return {
      {"flat R4", makeFlatEndMill(1, 4, kToolLength), flatProfile(4, kToolLength)},
      {"ball R4", makeBallEndMill(1, 4, kToolLength), ballProfile(4, kToolLength)},
      {"bull-nose R4 r1.5", makeBullNoseEndMill(1, 4, 1.5, kToolLength),
       bullNoseProfile(4, 1.5, kToolLength)},
      {"tapered r1.5 10 deg", makeTaperedEndMill(1, 1.5, 10 * std::numbers::pi / 180, kToolLength),
       taperedProfile(1.5, 10 * std::numbers::pi / 180, kToolLength)}};
}

struct Measured {
  double exact_mm3 = 0, mesh_mm3 = 0, bound_mm3 = 0, dexel_mean_mm3 = 0;
};

// How the tool leans, 20 degrees: across the move (y-z plane) or along it (x-z, a lead angle).
enum class Lean { None, Across, Along };
constexpr double kLeanRad = 20 * std::numbers::pi / 180;

Measured cutOnce(const ToolCase& c, Lean lean, double h, double offset) {
  const double theta_rad = lean == Lean::None ? 0.0 : kLeanRad;
  Scene scene;
  scene.name = "removed-volume";
  scene.stock = Stock(BoxShape{kBoxLo, kBoxHi});
  scene.tools.push_back(c.tool);
  scene.processes.push_back({"cut", {1, {}}, std::nullopt, std::nullopt, std::nullopt});
  const Vec3 axis = lean == Lean::Along ? Vec3(std::sin(theta_rad), 0, std::cos(theta_rad))
                                        : Vec3(0, -std::sin(theta_rad), std::cos(theta_rad));
  const double tip_z = kBoxHi.z - kDepthMm;
  scene.processes[0].toolpath.poses = {{{kFromX, kMoveY, tip_z}, axis},
                                       {{kToX, kMoveY, tip_z}, axis}};
  const Simulation s = run(scene, h, 1, Vec3(offset));
  Measured m;
  m.exact_mm3 = lean == Lean::Along
                    ? sweptRemovedLeadMm3(c.profile, theta_rad, kDepthMm, kToX - kFromX)
                    : sweptRemovedMm3(c.profile, theta_rad, kDepthMm, kToX - kFromX);
  const RemovedVolume r = measureRemovedVolume(s.model);
  m.mesh_mm3 = r.removed_mm3;
  m.bound_mm3 = r.error_bound_mm3;
  m.dexel_mean_mm3 = s.stock_volume.mean_mm3 - measureVolume(s.model).mean_mm3;
  return m;
}

void expectWithin(double h, double tolerance) {
  for (const ToolCase& c : toolCases()) {
    for (const Lean lean : {Lean::None, Lean::Across, Lean::Along}) {
      const char* leaning = lean == Lean::None     ? "straight"
                            : lean == Lean::Across ? "across"
                                                   : "along";
      for (const double offset : {0.0, 0.25, 0.5, 0.75}) {
        const Measured m = cutOnce(c, lean, h, offset);
        const double err = (m.mesh_mm3 - m.exact_mm3) / m.exact_mm3;
        std::printf(
            "h %.2f %-20s %-8s offset %.2f: exact %.4f mm^3, mesh %+.2e, "
            "bound %.2e, dexel mean %+.2e (relative)\n",
            h, c.name, leaning, offset, m.exact_mm3, err, m.bound_mm3 / m.exact_mm3,
            (m.dexel_mean_mm3 - m.exact_mm3) / m.exact_mm3);
        EXPECT_LT(std::abs(err), tolerance)
            << c.name << ", " << leaning << ", offset " << offset << ", h " << h;
        // The bound the report gives holds (it is the uncorrected mesh's error, to leading order).
        EXPECT_LE(std::abs(m.mesh_mm3 - m.exact_mm3), m.bound_mm3)
            << c.name << ", " << leaning << ", offset " << offset << ", h " << h;
      }
    }
  }
}

TEST(RemovedVolume, WithinOneInTenThousandAtATenthOfAMillimetreWhereverThePartSits) {
  expectWithin(0.1, 1e-4);
}

TEST(RemovedVolume, WithinFourInTenThousandAtTwoTenths) {
  expectWithin(0.2, 4e-4);
}

TEST(RemovedVolume, TheDexelMeanIsBiasedWhenFacesFallBetweenRayRows) {
  // What the report gave before: the mean of the three grids' midpoint rules. A flat floor and
  // walls between ray rows leave it off by about h/2 times their area (here 5e-4 ... 2e-3).
  const ToolCase flat = toolCases()[0];
  const Measured m = cutOnce(flat, Lean::None, 0.1, 0.5);
  EXPECT_GT(std::abs(m.dexel_mean_mm3 - m.exact_mm3) / m.exact_mm3, 3e-4);
  EXPECT_LT(std::abs(m.mesh_mm3 - m.exact_mm3) / m.exact_mm3, 1e-4);
}

TEST(RemovedVolume, SurfaceAreasOfAFlatSlotWhereverItSits) {
  // The flat end mill's slot: its floor is a stadium (2 R L + pi R^2), its walls 2 L d + 2 pi R d,
  // and the box's top loses the stadium. Mesh areas of the changed chunks, the stock's exact
  // faces elsewhere.
  const ToolCase flat = toolCases()[0];
  const double R = 4, L = kToX - kFromX, d = kDepthMm;
  const double stadium = 2 * R * L + std::numbers::pi * R * R;
  const double cut = stadium + 2 * L * d + 2 * std::numbers::pi * R * d;
  const Vec3 box = kBoxHi - kBoxLo;
  for (const double offset : {0.0, 0.25, 0.5, 0.75}) {
    Scene scene;
    scene.stock = Stock(BoxShape{kBoxLo, kBoxHi});
    scene.tools.push_back(flat.tool);
    scene.processes.push_back({"cut", {1, {}}, std::nullopt, std::nullopt, std::nullopt});
    scene.processes[0].toolpath.poses = {{{kFromX, kMoveY, kBoxHi.z - d}},
                                         {{kToX, kMoveY, kBoxHi.z - d}}};
    const Simulation s = run(scene, 0.1, 1, Vec3(offset));
    const RemovedVolume r = measureRemovedVolume(s.model);
    double cut_area = 0;
    for (const auto& [tag, area] : r.area_change_mm2) {
      if (tag >= kFirstCutTag) cut_area += area;
    }
    const double top = box.x * box.y + r.area_change_mm2.at(kBoxZMax);
    double dexel_cut = 0;  // what the report gave before: normal-weighted dexel ends
    for (const auto& [tag, area] : surfaceAreaByTag(s.model)) {
      if (tag >= kFirstCutTag) dexel_cut += area;
    }
    std::printf("offset %.2f: dexel-end cut area %+.2e\n", offset, (dexel_cut - cut) / cut);
    std::printf("offset %.2f: cut %.5f (exact %.5f, %+.2e), top %.5f (exact %.5f, %+.2e)\n", offset,
                cut_area, cut, (cut_area - cut) / cut, top, box.x * box.y - stadium,
                (top - (box.x * box.y - stadium)) / (box.x * box.y - stadium));
    // Measured within 1.0e-5 and 8e-6; the dexel ends were off by 4e-3 ... 1.1e-2.
    EXPECT_NEAR(cut_area, cut, 5e-5 * cut) << offset;
    EXPECT_NEAR(top, box.x * box.y - stadium, 5e-5 * (box.x * box.y - stadium)) << offset;
    // The untouched faces are not in the change at all.
    EXPECT_EQ(r.area_change_mm2.count(kBoxZMin), 0u);
  }
}

TEST(RemovedVolume, ThePristineCacheGivesTheSameFigures) {
  // A session keeps the pristine chunks' figures: after one move and then a second, the cached
  // run reuses the first's chunks and gives exactly what measuring from scratch gives.
  Scene scene;
  scene.stock = Stock(BoxShape{kBoxLo, kBoxHi});
  scene.tools.push_back(toolCases()[1].tool);
  scene.processes.push_back({"cut", {1, {}}, std::nullopt, std::nullopt, std::nullopt});
  const double z = kBoxHi.z - kDepthMm;
  scene.processes[0].toolpath.poses = {{{kFromX, kMoveY, z}}, {{kToX, kMoveY, z}}};
  const Simulation first = run(scene, 0.2);
  scene.processes[0].toolpath.poses.push_back({{kToX, kMoveY + 6, z}});
  const Simulation second = run(scene, 0.2);
  PristineChunkCache cache;
  const RemovedVolume a = measureRemovedVolume(first.model, {}, 1, nullptr, &cache);
  EXPECT_EQ(a.cached_chunks, 0u);
  EXPECT_EQ(cache.chunks.size(), a.chunks);
  const RemovedVolume b = measureRemovedVolume(second.model, {}, 1, nullptr, &cache);
  const RemovedVolume fresh = measureRemovedVolume(second.model);
  EXPECT_GT(b.cached_chunks, 0u);
  EXPECT_LT(b.cached_chunks, b.chunks);
  EXPECT_EQ(b.removed_mm3, fresh.removed_mm3);
  EXPECT_EQ(b.error_bound_mm3, fresh.error_bound_mm3);
  EXPECT_EQ(b.area_change_mm2, fresh.area_change_mm2);
  // Another lattice empties it.
  const Simulation shifted = run(scene, 0.2, 1, Vec3(0.5));
  const RemovedVolume c = measureRemovedVolume(shifted.model, {}, 1, nullptr, &cache);
  EXPECT_EQ(c.cached_chunks, 0u);
  EXPECT_EQ(cache.chunks.size(), c.chunks);
}

TEST(RemovedVolume, NothingCutNothingRemoved) {
  auto model = TriDexel::create(Stock(BoxShape{kBoxLo, kBoxHi}), {.resolution_mm = 0.25});
  ASSERT_TRUE(model);
  const RemovedVolume r = measureRemovedVolume(*model);
  EXPECT_EQ(r.chunks, 0u);
  EXPECT_EQ(r.removed_mm3, 0.0);
}

TEST(RemovedVolume, TheSameWhateverTheThreadCount) {
  const ToolCase ball = toolCases()[1];
  Scene scene;
  scene.stock = Stock(BoxShape{kBoxLo, kBoxHi});
  scene.tools.push_back(ball.tool);
  scene.processes.push_back({"cut", {1, {}}, std::nullopt, std::nullopt, std::nullopt});
  scene.processes[0].toolpath.poses = {{{kFromX, kMoveY, kBoxHi.z - kDepthMm}},
                                       {{kToX, kMoveY + 5, kBoxHi.z - kDepthMm}}};
  const Simulation s = run(scene, 0.2);
  const RemovedVolume one = measureRemovedVolume(s.model, {}, 1);
  const RemovedVolume four = measureRemovedVolume(s.model, {}, 4);
  EXPECT_GT(one.chunks, 1u);
  EXPECT_EQ(one.removed_mm3, four.removed_mm3);
  EXPECT_EQ(one.error_bound_mm3, four.error_bound_mm3);
}

}  // namespace
}  // namespace dextwin::sim
