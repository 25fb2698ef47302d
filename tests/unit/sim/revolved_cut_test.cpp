// The revolved cut of a turning pass on the dexels: the volume it leaves against the exact solid
// of revolution, the surface on the finished radius with radial normals, and a closed mesh.
#include "dextwin/sim/revolved_cut.h"
#include "dextwin/sim/mesh_topology.h"
#include "dextwin/sim/normal_codec.h"
#include "dextwin/sim/surface_mesher.h"
#include "dextwin/sim/triangle_mesh.h"
#include "dextwin/sim/volume.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace dextwin::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// A Ø20 x 40 mm cylinder along z at the origin, turned to radius 9 from z = 10 to 30 with a
// 0.8 mm nose.
struct Turned {
  TriDexel model;
  RevolvedCutStats stats;
};
Turned turn(double h, int axis = 2, int threads = 1) {
  Vec3 dir(0.0);
  dir[axis] = 1.0;
  const Stock stock(CylinderShape{Vec3(0.0), dir, 10.0, 40.0, 0.0});
  TriDexelSettings s;
  s.resolution_mm = h;
  auto model = TriDexel::create(stock, s);
  EXPECT_TRUE(model.ok());
  RevolvedCut cut;
  cut.axis = axis;
  cut.axis_point_mm = Vec3(0.0);
  cut.radius_mm = 9.0;
  cut.nose_radius_mm = 0.8;
  cut.start_mm = 10.0;
  cut.end_mm = 30.0;
  cut.tag = model->addCutRecord({7, 0, 0, 0, 0});
  auto stats = cutRevolved(*model, cut, threads);
  EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.error().message);
  return {std::move(model).value(), stats.value()};
}

// The exact remaining volume: the stock less the shell 9 < rho < 10 over z in [10, 30] and the
// two revolved nose ends: the region beyond rho = 9.8 - sqrt(0.64 - d^2) for 0 < d < 0.8 past each
// end (flanks beyond the nose centre's radius 9.8).
double exactVolume() {
  const double stock = kPi * 100.0 * 40.0;
  const double shell = kPi * (100.0 - 81.0) * 20.0;
  // One end: integral over d in (0, 0.8) of pi (10^2 - g(d)^2), g = 9.8 - sqrt(0.64 - d^2),
  // by Simpson's rule on 20 000 intervals (smooth but for the endpoint: converged to 1e-9).
  const int n = 20000;
  double end = 0;
  for (int i = 0; i <= n; ++i) {
    const double d = 0.8 * i / n;
    const double g = 9.8 - std::sqrt(std::max(0.0, 0.64 - d * d));
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    end += w * kPi * (100.0 - g * g);
  }
  end *= 0.8 / n / 3.0;
  return stock - shell - 2 * end;
}

TEST(RevolvedCut, LeavesTheExactSolidOfRevolution) {
  // At h = 0.1 each grid's volume is within 1e-4 of the exact solid beyond the lattice error the
  // uncut stock already has on that grid (measured: the stock 1.1e-4 on x and y, 3.8e-4 on z,
  // the grid along the spindle counting lattice points in circles; the turned part 0.9e-4 and
  // 2.2e-4).
  const Turned t = turn(0.1);
  const VolumeEstimate v = measureVolume(t.model);
  TriDexelSettings s;
  s.resolution_mm = 0.1;
  const auto stock = TriDexel::create(Stock(CylinderShape{Vec3(0.0), Vec3(0, 0, 1), 10, 40, 0}), s);
  const VolumeEstimate v0 = measureVolume(*stock);
  const double exact = exactVolume(), exact_stock = kPi * 100.0 * 40.0;
  std::printf("exact %.4f mm^3; grids %.4f %.4f %.4f (stock's errors %.4f %.4f %.4f)\n", exact,
              v.grid_mm3[0], v.grid_mm3[1], v.grid_mm3[2], v0.grid_mm3[0] - exact_stock,
              v0.grid_mm3[1] - exact_stock, v0.grid_mm3[2] - exact_stock);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(v.grid_mm3[k] - exact),
              std::abs(v0.grid_mm3[k] - exact_stock) + 1e-4 * exact)
        << "grid " << k;
  }
  EXPECT_GT(t.stats.interval_updates, 10000u);
}

TEST(RevolvedCut, SurfaceLiesOnTheFinishedRadiusWithRadialNormals) {
  // The x rays at z = 20 (mid pass): their material ends at |x| = sqrt(81 - y^2) within the
  // fixed-point quantum, with normals radial within the codec's 6.5e-5 rad.
  const Turned t = turn(0.1);
  const GridFrame& f = t.model.frame();
  const DexelGrid& gx = t.model.grid(0);  // u = y, v = z
  const int iv = static_cast<int>(std::floor((20.0 - f.origin_mm.z) / f.h_mm));
  int checked = 0;
  DexelGrid::Scratch scratch;
  for (int iu = 0; iu < gx.countU(); ++iu) {
    const double y = f.origin_mm.y + f.node(iu);
    const double z = f.origin_mm.z + f.node(iv);
    if (std::abs(y) > 8.5 || std::abs(z - 20) > 5) continue;
    const auto spans = gx.ray(iu, iv, scratch);
    ASSERT_EQ(spans.size(), 1u) << "y = " << y;
    const double x0 = f.origin_mm.x + f.position(0, spans[0].lo.pos);
    const double x1 = f.origin_mm.x + f.position(0, spans[0].hi.pos);
    const double want = std::sqrt(81.0 - y * y);
    EXPECT_NEAR(x0, -want, 1e-6);
    EXPECT_NEAR(x1, want, 1e-6);
    const Vec3 n1 = decodeNormal(spans[0].hi.normal);
    EXPECT_NEAR(glm::dot(n1, glm::normalize(Vec3(want, y, 0))), 1.0, 1e-8);
    EXPECT_EQ(spans[0].hi.tag, kFirstCutTag);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(RevolvedCut, MeshOfTheTurnedPartIsClosedWithTheDexelVolume) {
  Turned t = turn(0.2, 0);  // spindle along x this time
  SurfaceMesher mesher;
  mesher.update(t.model);
  const TriangleMesh mesh = mergeChunks(*mesher.snapshot());
  const MeshTopology topo = analyzeTopology(mesh);
  EXPECT_TRUE(topo.watertight);
  EXPECT_EQ(topo.non_manifold_edges, 0u);
  const double exact = exactVolume();
  EXPECT_NEAR(meshVolume(mesh), exact, 5e-4 * exact);
}

TEST(RevolvedCut, TwoThreadsCutTheSameDexelsBitForBit) {
  const Turned a = turn(0.25, 1, 1), b = turn(0.25, 1, 2);
  EXPECT_EQ(a.stats.interval_updates, b.stats.interval_updates);
  std::size_t rays = 0;
  for (int k = 0; k < 3; ++k) {
    const DexelGrid& ga = a.model.grid(k);
    const DexelGrid& gb = b.model.grid(k);
    DexelGrid::Scratch sa, sb;
    for (int iv = 0; iv < ga.countV(); ++iv) {
      for (int iu = 0; iu < ga.countU(); ++iu) {
        const auto ra = ga.ray(iu, iv, sa);
        const auto rb = gb.ray(iu, iv, sb);
        ASSERT_TRUE(std::equal(ra.begin(), ra.end(), rb.begin(), rb.end())) << k << " " << iu;
        ++rays;
      }
    }
  }
  EXPECT_GT(rays, 10000u);
}

TEST(RevolvedCut, BadCutNamesTheField) {
  TriDexel model = turn(0.5).model;
  RevolvedCut c;
  c.axis = 3;
  auto a = cutRevolved(model, c);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("axis: 3"), std::string::npos);
  c.axis = 2;
  c.radius_mm = -1;
  c.nose_radius_mm = 0.8;
  auto b = cutRevolved(model, c);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("radius_mm: -1"), std::string::npos);
}

}  // namespace
}  // namespace dextwin::sim
