// Whole-kernel accuracy and stability: the standard scenes against their exact answers
// (DESIGN.md), convergence in h, far-from-origin parts, degenerate and huge move streams, tools
// along dexel directions, and bit-identical results whatever the thread count.
#include "dextwin/sim/kernel/cutter.h"
#include "dextwin/sim/kernel/normal_codec.h"
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/scene/scene_load.h"
#include "exact_solid.h"
#include "scene_runs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace dextwin::sim {
namespace {

double removed(const Simulation& s) {
  return s.stock_volume.mean_mm3 - measureVolume(s.model).mean_mm3;
}

double relError(double got, double want) {
  return std::abs(got - want) / want;
}

TEST(KernelAccuracy, PocketRemovedVolumeWithinOneInTenThousandAtTenthMillimetre) {
  const Simulation s = run(loadScene("pocket.json"), 0.1);
  EXPECT_EQ(s.plan.source_moves, 25u);
  EXPECT_LT(relError(removed(s), kPocketRemovedMm3), 1e-4);
  // Every grid on its own is within 1e-4 too.
  const VolumeEstimate after = measureVolume(s.model);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(relError(s.stock_volume.grid_mm3[k] - after.grid_mm3[k], kPocketRemovedMm3), 1e-4)
        << "grid "
        << "xyz"[k];
  }
  // The untouched stock is measured exactly by every grid (box faces between lattice nodes).
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.stock_volume.grid_mm3[k], 500000.0, 1e-6);
}

TEST(KernelAccuracy, PocketErrorShrinksAsTheSpacingHalves) {
  const Scene scene = loadScene("pocket.json");
  double last = 0;
  std::vector<double> errors;
  for (double h : {0.4, 0.2, 0.1}) {
    const double e = relError(removed(run(scene, h)), kPocketRemovedMm3);
    errors.push_back(e);
    std::printf("h = %.2f mm: relative volume error %.3g\n", h, e);
    if (last > 0) {
      EXPECT_LT(e, last / 2) << "h = " << h;
    }
    last = e;
  }
  // At least first order between the two finest (measured: about 1.9).
  EXPECT_GT(std::log2(errors[1] / errors[2]), 1.0);
}

TEST(KernelAccuracy, PocketFloorAndWallsAreExact) {
  const Simulation s = run(loadScene("pocket.json"), 0.1);
  const TriDexel& m = s.model;
  const GridFrame& f = m.frame();
  DexelGrid::Scratch scratch;
  // Z rays in the pocket end at the floor z = 40, the normal up, tagged by the cut.
  const DexelGrid& gz = m.grid(2);
  for (int i : {200, 400, 799}) {
    for (int j : {200, 500, 799}) {
      const auto ray = gz.ray(i, j, scratch);
      ASSERT_EQ(ray.size(), 1u);
      EXPECT_NEAR(f.position(2, ray[0].hi.pos), 40.0, 1e-6);
      EXPECT_NEAR(decodeNormal(ray[0].hi.normal).z, 1.0, 1e-8);
      ASSERT_NE(m.cutRecord(ray[0].hi.tag), nullptr);
      EXPECT_EQ(m.cutRecord(ray[0].hi.tag)->tool_id, 1u);
    }
  }
  // Where a joining move overlaps the passes the wall is straight: at x = 15 for y in [45, 50]
  // (joined at x = 20), at x = 85 for y in [50, 55] (joined at x = 80). X rays at z = 45.05.
  const auto left = m.grid(0).ray(475, 450, scratch);  // y = 47.55
  ASSERT_EQ(left.size(), 2u);
  EXPECT_NEAR(f.position(0, left[0].hi.pos), 15.0, 1e-6);
  EXPECT_NEAR(decodeNormal(left[0].hi.normal).x, 1.0, 1e-8);
  const auto right = m.grid(0).ray(525, 450, scratch);  // y = 52.55
  ASSERT_EQ(right.size(), 2u);
  EXPECT_NEAR(f.position(0, right[1].lo.pos), 85.0, 1e-6);
  EXPECT_NEAR(decodeNormal(right[1].lo.normal).x, -1.0, 1e-8);
}

TEST(KernelAccuracy, ScallopCuspsAreExactOnRaysThroughThem) {
  const Scene scene = loadScene("scallops.json");
  const double cusp = 5 - std::sqrt(25.0 - 1.0);  // 0.10102 mm
  // Offset half a cell: Z rays run through the pass centres (y even) and the cusps (y odd).
  const double h = 0.125;
  const Simulation s = run(scene, h, 1, Vec3(0.5));
  const GridFrame& f = s.model.frame();
  DexelGrid::Scratch scratch;
  const auto top = [&](double y) {
    const int j = static_cast<int>(std::lround((y - f.origin_mm.y) / h - 0.5));
    EXPECT_NEAR(f.origin_mm.y + f.node(j), y, 1e-9);
    const auto ray = s.model.grid(2).ray(400, j, scratch);
    EXPECT_EQ(ray.size(), 1u);
    return f.origin_mm.z + f.position(2, ray.back().hi.pos);
  };
  for (double y : {11.0, 23.0, 37.0, 49.0}) EXPECT_NEAR(top(y) - 45.0, cusp, 1e-6) << "y = " << y;
  for (double y : {10.0, 24.0, 50.0}) EXPECT_NEAR(top(y), 45.0, 1e-6) << "y = " << y;
  // The Z grid integrates heights exactly along its rays; its rays do not meet the faces the
  // passes cut, so it stays accurate with this offset too.
  const VolumeEstimate after = measureVolume(s.model);
  EXPECT_LT(relError(s.stock_volume.grid_mm3[2] - after.grid_mm3[2], scallopsRemovedMm3()), 5e-4);
}

TEST(KernelAccuracy, ScallopsRemovedVolume) {
  // Lattice nodes between the stock's faces (offset 0): every grid within 0.15 %, the mean
  // within 0.1 % (measured 5.5e-4 at h = 0.125: the X and Y grids count the cross-section's
  // cells, the Z grid is within 1e-4).
  const Simulation s = run(loadScene("scallops.json"), 0.125);
  const VolumeEstimate after = measureVolume(s.model);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(relError(s.stock_volume.grid_mm3[k] - after.grid_mm3[k], scallopsRemovedMm3()),
              1.5e-3)
        << "grid "
        << "xyz"[k];
  }
  EXPECT_LT(relError(s.stock_volume.grid_mm3[2] - after.grid_mm3[2], scallopsRemovedMm3()), 1e-4);
  EXPECT_LT(relError(removed(s), scallopsRemovedMm3()), 1e-3);
}

// The pocket moved far from the origin: same dexels (relative to the lattice), same volume.
TEST(KernelStress, StockTenThousandMillimetresFromTheOrigin) {
  const Scene near_scene = loadScene("pocket.json");
  Scene far_scene = near_scene;
  const Vec3 shift(10000.123456789, -10000.987654321, 10000.5);
  far_scene.stock = far_scene.stock.translated(shift);
  for (Process& p : far_scene.processes) {
    for (Pose& pose : p.toolpath.poses) pose.position_mm += shift;
  }
  const Simulation a = run(near_scene, 0.25);
  const Simulation b = run(far_scene, 0.25);
  EXPECT_NEAR(removed(b), removed(a), 1e-9 * kPocketRemovedMm3);
  // Ends agree to 1e-6 mm, ray by ray.
  DexelGrid::Scratch sa, sb;
  double worst = 0;
  for (int k = 0; k < 3; ++k) {
    const DexelGrid& ga = a.model.grid(k);
    const DexelGrid& gb = b.model.grid(k);
    ASSERT_EQ(ga.rayCount(), gb.rayCount());
    for (int iv = 0; iv < ga.countV(); iv += 3) {
      for (int iu = 0; iu < ga.countU(); iu += 3) {
        const auto ra = ga.ray(iu, iv, sa);
        const auto rb = gb.ray(iu, iv, sb);
        ASSERT_EQ(ra.size(), rb.size());
        for (std::size_t i = 0; i < ra.size(); ++i) {
          worst = std::max(worst, std::abs(a.model.frame().position(k, ra[i].lo.pos) -
                                           b.model.frame().position(k, rb[i].lo.pos)));
          worst = std::max(worst, std::abs(a.model.frame().position(k, ra[i].hi.pos) -
                                           b.model.frame().position(k, rb[i].hi.pos)));
        }
      }
    }
  }
  EXPECT_LT(worst, 1e-6);
}

Scene oneToolScene(const Tool& tool, const Vec3& lo, const Vec3& hi) {
  Scene s;
  s.name = "stress";
  s.stock = Stock(BoxShape{lo, hi});
  s.tools.push_back(tool);
  s.processes.push_back({"cut", {tool.id, {}}, std::nullopt, std::nullopt, std::nullopt});
  return s;
}

// A straight slot of a flat end mill R along x over length L, depth d, cut from a box's top.
TEST(KernelStress, ZeroAndNanometreMovesChangeNothing) {
  Scene plain = oneToolScene(makeFlatEndMill(1, 5, 30), Vec3(0), Vec3(100, 50, 20));
  plain.processes[0].toolpath.poses = {{{20, 25, 15}}, {{80, 25, 15}}};
  Scene noisy = plain;
  auto& poses = noisy.processes[0].toolpath.poses;
  poses.clear();
  for (int i = 0; i <= 60; ++i) {
    const Vec3 p(20.0 + i, 25, 15);
    poses.push_back({p});
    poses.push_back({p});                        // zero length
    poses.push_back({p + Vec3(1e-9, 0, 0)});     // a nanometre on
    poses.push_back({p + Vec3(0, 1e-9, 1e-9)});  // and a nanometre aside
  }
  const double exact = 60.0 * 10 * 5 + std::numbers::pi * 25 * 5;
  for (double merge : {-1.0, 0.0}) {
    SimulationOptions o;
    o.resolution_mm = 0.1;
    o.merge_tolerance_mm = merge;
    auto a = simulate(plain, o);
    auto b = simulate(noisy, o);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_NEAR(removed(*b), removed(*a), 1e-6) << "merge " << merge;
    EXPECT_LT(relError(removed(*a), exact), 1e-3);
  }
}

TEST(KernelStress, MillionTinyMoves) {
  // 10^6 poses 50 nm apart along a gentle arc (R = 2000 mm, 50 mm long): merged within h / 20
  // they cut what the arc cuts; the dexels see about a thousand moves.
  Scene scene = oneToolScene(makeBallEndMill(1, 3, 20), Vec3(0), Vec3(60, 40, 20));
  auto& poses = scene.processes[0].toolpath.poses;
  const int n = 1000000;
  const double radius = 2000.0;
  poses.reserve(n);
  for (int i = 0; i < n; ++i) {
    const double a = i * 2.5e-8;  // 50 nm of arc
    poses.push_back({{5 + radius * std::sin(a), 20 - radius * (1 - std::cos(a)), 18}});
  }
  SimulationOptions o;
  o.resolution_mm = 0.25;
  auto sim = simulate(scene, o);
  ASSERT_TRUE(sim.ok());
  EXPECT_EQ(sim->plan.source_moves, static_cast<std::size_t>(n - 1));
  EXPECT_LT(sim->plan.planned_moves, 2000u);
  EXPECT_GT(sim->plan.planned_moves, 100u);
  // Volume: a ball R3 dipping 1 mm swept 50 mm along the arc, measured against a coarse polyline
  // of the same arc (merging keeps within 0.0125 mm of it).
  Scene coarse = scene;
  auto& cp = coarse.processes[0].toolpath.poses;
  cp.clear();
  for (int i = 0; i < n; i += 1000) cp.push_back(poses[static_cast<std::size_t>(i)]);
  cp.push_back(poses.back());
  auto ref = simulate(coarse, o);
  ASSERT_TRUE(ref.ok());
  EXPECT_LT(relError(removed(*sim), removed(*ref)), 2e-3);
  EXPECT_GT(removed(*sim), 0.0);
}

TEST(KernelStress, MovesOutsideTheStockCostNothing) {
  Scene scene = oneToolScene(makeFlatEndMill(1, 5, 30), Vec3(0), Vec3(100, 100, 50));
  auto& poses = scene.processes[0].toolpath.poses;
  // A zig-zag with the tip 10 mm above the stock, then one beside it, then plunges far away.
  for (int i = 0; i < 1000; ++i) poses.push_back({{-50.0 + (i % 2) * 200.0, 0.1 * i, 60}});
  for (int i = 0; i < 1000; ++i) poses.push_back({{120.0, 0.1 * i, 60.0 - (i % 2) * 70.0}});
  poses.push_back({{120.0, 100.0, 60.0}});  // up, then round to a far corner
  poses.push_back({{120.0, -200.0, 60.0}});
  poses.push_back({{-200.0, -200.0, 60.0}});
  for (int i = 0; i < 1000; ++i) poses.push_back({{-200.0, -200.0, 0.01 * i}});
  SimulationOptions o;
  o.resolution_mm = 0.1;
  o.merge_tolerance_mm = -1.0;
  auto sim = simulate(scene, o);
  ASSERT_TRUE(sim.ok());
  EXPECT_EQ(sim->plan.planned_moves, poses.size() - 1);
  EXPECT_EQ(sim->cut.interval_updates, 0u);
  EXPECT_EQ(sim->cut.ray_hits, 0u);
  EXPECT_EQ(sim->model.chunks().dirtyCount(), 0u);
  EXPECT_EQ(measureVolume(sim->model).mean_mm3, sim->stock_volume.mean_mm3);
  std::size_t stored = 0;
  for (int k = 0; k < 3; ++k) stored += sim->model.grid(k).storedIntervals();
  EXPECT_EQ(stored, 0u);
}

TEST(KernelStress, ToolAxisAlongEachDexelDirection) {
  // A flat end mill R4 with its axis along +x, -y, +z and -z cuts a slot 3 mm deep into a face
  // of the box; every orientation removes the same exact volume L * 2R * d + pi R^2 d.
  const double R = 4, L = 30, d = 3;
  const double exact = L * 2 * R * d + std::numbers::pi * R * R * d;
  struct Orientation {
    Vec3 axis, a, b;
  };
  // Box [0,60]^3; each slot enters the face the tool axis points away from.
  const std::vector<Orientation> cases = {
      {{0, 0, 1}, {15, 30, 60 - d}, {15 + L, 30, 60 - d}},
      {{0, 0, -1}, {15, 30, d}, {15 + L, 30, d}},
      {{1, 0, 0}, {60 - d, 15, 30}, {60 - d, 15 + L, 30}},
      {{0, -1, 0}, {30, d, 15}, {30, d, 15 + L}},
  };
  for (const Orientation& c : cases) {
    Scene scene = oneToolScene(makeFlatEndMill(1, R, 20), Vec3(0), Vec3(60));
    scene.processes[0].toolpath.poses = {{c.a, c.axis}, {c.b, c.axis}};
    const Simulation s = run(scene, 0.1);
    EXPECT_EQ(s.cut.general_rays, 0u) << "closed form expected";
    EXPECT_LT(relError(removed(s), exact), 2e-3) << "axis " << c.axis.x << c.axis.y << c.axis.z;
  }
}

TEST(KernelAccuracy, RampingFlatEndMillInClosedForm) {
  // A flat end mill R5 ramping from the top (20, 50, 50) down to (80, 50, 40): the depth grows
  // linearly to 10 mm along the ramp and stays 10 under the end position, so the removed volume
  // is the integral over the stadium, 3000 + 250 pi mm^3.
  Scene scene = loadScene("pocket.json");
  scene.processes[0].toolpath.poses = {{{20, 50, 50}}, {{80, 50, 40}}};
  const Simulation s = run(scene, 0.1);
  EXPECT_EQ(s.cut.general_rays, 0u);
  EXPECT_LT(relError(removed(s), 3000 + 250 * std::numbers::pi), 2e-4);
}

TEST(KernelStress, TiltedBallIsACapsule) {
  // A ball end mill tilted 30 degrees about y, moving along x: the slot cross-section is still the
  // ball's (the shank stays above the stock), so the volume is the ball's swept segment plus a cap.
  const double R = 3, depth = 1.2;  // shallow enough that the tilted shank stays above the stock
  Scene scene = oneToolScene(makeBallEndMill(1, R, 20), Vec3(0), Vec3(60, 40, 20));
  const Vec3 axis(std::sin(0.5236), 0, std::cos(0.5236));
  // Put the ball centre at z = 20 + R - depth: the reference point is the tip along the axis.
  const Vec3 centre_a(10, 20, 20 + R - depth), centre_b(50, 20, 20 + R - depth);
  scene.processes[0].toolpath.poses = {{centre_a - R * axis, axis}, {centre_b - R * axis, axis}};
  const Simulation s = run(scene, 0.1);
  EXPECT_EQ(s.cut.general_rays, 0u) << "spheres sweep capsules, in closed form";
  const double seg = R * R * std::acos((R - depth) / R) -
                     (R - depth) * std::sqrt(R * R - (R - depth) * (R - depth));
  const double cap = std::numbers::pi * depth * depth * (3 * R - depth) / 3;
  EXPECT_LT(relError(removed(s), 40 * seg + cap), 2e-3);
}

TEST(KernelStress, TiltedFlatEndMillThroughTheGeneralMethod) {
  // A flat end mill R4 tilted 30 degrees about y, moving along x, its lowest point 1.5 mm below
  // the top. Seen along x its bottom disk is an ellipse of semi-axes R and R sin 30 degrees, so a
  // move longer by L removes L times that ellipse's segment more (the ends cancel).
  const double R = 4, depth = 1.5, theta = std::numbers::pi / 6;
  const Vec3 axis(std::sin(theta), 0, std::cos(theta));
  const double tip_z = 20 - depth + R * std::sin(theta);
  const auto removedFor = [&](double length) {
    Scene scene = oneToolScene(makeFlatEndMill(1, R, 20), Vec3(0), Vec3(80, 40, 20));
    scene.processes[0].toolpath.poses = {{{10, 20, tip_z}, axis}, {{10 + length, 20, tip_z}, axis}};
    const Simulation s = run(scene, 0.1);
    EXPECT_GT(s.cut.general_rays, 0u);
    // Most rays end on the bottom disk's plane or on surfaces swept along their rows: those are
    // interpolated between searched neighbours (the volume above checks them).
    EXPECT_LT(s.cut.general_searched * 2, s.cut.general_rays)
        << s.cut.general_searched << " of " << s.cut.general_rays << " searched";
    return removed(s);
  };
  const double a = R, b = R * std::sin(theta), c = 1 - depth / b;
  const double segment = a * b * (std::acos(c) - c * std::sqrt(1 - c * c));
  EXPECT_LT(relError(removedFor(50) - removedFor(20), 30 * segment), 3e-3);
}

TEST(KernelDeterminism, SameDexelsWhateverTheThreadCount) {
  const Scene scene = loadScene("pocket.json");
  const Simulation one = run(scene, 0.2, 1);
  for (int threads : {2, 3}) {
    const Simulation many = run(scene, 0.2, threads);
    DexelGrid::Scratch sa, sb;
    for (int k = 0; k < 3; ++k) {
      const DexelGrid& ga = one.model.grid(k);
      const DexelGrid& gb = many.model.grid(k);
      for (int iv = 0; iv < ga.countV(); ++iv) {
        for (int iu = 0; iu < ga.countU(); ++iu) {
          const auto ra = ga.ray(iu, iv, sa);
          const auto rb = gb.ray(iu, iv, sb);
          ASSERT_TRUE(std::equal(ra.begin(), ra.end(), rb.begin(), rb.end()))
              << threads << " threads, grid " << k << " ray " << iu << "," << iv;
        }
      }
    }
    EXPECT_EQ(one.model.chunks().dirtyChunks(), many.model.chunks().dirtyChunks());
  }
}

}  // namespace
}  // namespace dextwin::sim
