// The revolved cut of a turning pass on the dexels: the volume it leaves against the exact solid
// of revolution, the surface on the finished radius with radial normals, and a closed mesh; the
// full turn against the previous implementation bit for bit; sharp corners (exact ends, flat end
// faces); partial turns (exact ends and face normals, the angle convention, wrap-around, sectors
// covering the turn, threads); random cuts of every kind and a live stream's sectors against a
// reference ray by ray, bit for bit.
#include "dextwin/sim/kernel/revolved_cut.h"
#include "dexel_editor.h"
#include "dextwin/sim/kernel/normal_codec.h"
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/surface/mesh_topology.h"
#include "dextwin/sim/surface/surface_mesher.h"
#include "dextwin/sim/surface/triangle_mesh.h"

#include <gtest/gtest.h>
#include <oneapi/tbb/parallel_for.h>  // the previous implementation's
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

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

// ---------------------------------------------------------------------------------------------
// The full turn against the previous implementation

// cutRevolved as it was before the per-offset tables, row skips, sharp corners and sectors (kept
// verbatim but for its validation): a full turn with a nose must give the same dexels, chunk
// flags and counts bit for bit.
namespace previous {

// The cut in lattice-local coordinates: ρ measured from the axis, a along it.
struct Local {
  int axis;
  Vec3 point;                                      // on the axis, local
  double radius, nose, a0, a1;                     // a0 <= a1
  double centre() const { return radius + nose; }  // the nose centre's distance from the axis

  // The radius beyond which material goes at axial position a (infinite: none removed).
  double limit(double a) const {
    if (a >= a0 && a <= a1) return radius;
    const double d = a < a0 ? a0 - a : a - a1;
    if (d >= nose) return std::numeric_limits<double>::infinity();
    return centre() - std::sqrt(nose * nose - d * d);
  }
  // The material's outward normal (into the removed region) at a boundary point with axial
  // position a and unit radial direction rho_hat at radius rho = limit(a).
  Vec3 normal(double a, double rho, const Vec3& rho_hat) const {
    Vec3 e(0.0);
    e[axis] = 1.0;
    if (a >= a0 && a <= a1) return rho_hat;
    const double end = a < a0 ? a0 : a1;
    const Vec3 n = (centre() - rho) * rho_hat + (end - a) * e;  // towards the nose centre
    const double len = glm::length(n);
    return len > 0 ? n / len : rho_hat;
  }
};

RevolvedCutStats cutRevolved(TriDexel& model, const RevolvedCut& cut, int threads) {
  const GridFrame& f = model.frame();
  Local c;
  c.axis = cut.axis;
  c.point = model.toLocal(cut.axis_point_mm);
  c.radius = cut.radius_mm;
  c.nose = cut.nose_radius_mm;
  const double o = f.origin_mm[cut.axis];
  c.a0 = std::min(cut.start_mm, cut.end_mm) - o;
  c.a1 = std::max(cut.start_mm, cut.end_mm) - o;
  RevolvedCutStats stats;
  tbb::task_arena arena(std::max(1, threads));
  const auto enc = [](const Vec3& n) { return encodeNormal(n); };
  for (int k = 0; k < 3; ++k) {
    DexelGrid& grid = DexelEditor(model).grid(k);
    const double length = f.rayLength(k);
    const std::uint32_t q_end = f.quantize(k, length);
    // One row of rays; rows of different pool blocks may be cut from different threads.
    const auto cutRow = [&](int iv, RevolvedCutStats& row_stats) {
      int changed_lo = std::numeric_limits<int>::max(), changed_hi = -1;
      double t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo;
      for (int iu = 0; iu < grid.countU(); ++iu) {
        const Vec3 p = grid.rayPoint(iu, iv);  // local, its own axis coordinate 0
        ++row_stats.ray_tests;
        bool changed = false;
        double lo = 0, hi = 0;
        if (k == c.axis) {
          // Along the axis: the radius is constant; the removed span is the pass widened by
          // the nose at this radius.
          Vec3 d = p - c.point;
          d[k] = 0;
          const double rho = glm::length(d);
          if (!(rho > c.radius)) continue;
          const double off =
              rho >= c.centre()
                  ? c.nose
                  : std::sqrt(c.nose * c.nose - (c.centre() - rho) * (c.centre() - rho));
          lo = std::max(c.a0 - off, 0.0);
          hi = std::min(c.a1 + off, length);
          if (!(lo < hi)) continue;
          const Vec3 rho_hat = d / rho;
          Vec3 e(0.0);
          e[k] = 1.0;
          const Vec3 n0 = rho >= c.centre() ? e : c.normal(c.a0 - off, rho, rho_hat);
          const Vec3 n1 = rho >= c.centre() ? -e : c.normal(c.a1 + off, rho, rho_hat);
          changed = grid.subtract(iu, iv, f.quantize(k, lo), f.quantize(k, hi), enc(n0), enc(n1),
                                  cut.tag);
        } else {
          // Across the axis: the axial position is constant; material goes where the distance
          // from the axis exceeds the limit there, on both sides of the axis.
          const double a = p[c.axis];
          const double g = c.limit(a);
          if (!std::isfinite(g)) continue;
          // w: the ray's offset from the axis across both (the third axis' coordinate).
          const int w_axis = 3 - k - c.axis;
          const double w = p[w_axis] - c.point[w_axis];
          const double tc = c.point[k];
          const double s2 = g * g - w * w;
          const double s = s2 > 0 ? std::sqrt(s2) : 0.0;
          const auto normalAt = [&](double t) {
            Vec3 d(0.0);
            d[k] = t - tc;
            d[w_axis] = w;
            const double rho = glm::length(d);
            return c.normal(a, rho, rho > 0 ? d / rho : Vec3(0.0));
          };
          // Below the axis' crossing: (0, tc - s); above: (tc + s, length).
          const double below = std::min(tc - s, length), above = std::max(tc + s, 0.0);
          if (s2 <= 0) {  // the whole ray lies beyond the limit
            changed = grid.subtract(iu, iv, 0, q_end, enc(Vec3(0.0)), enc(Vec3(0.0)), cut.tag);
            lo = 0;
            hi = length;
          } else {
            if (below > 0) {
              changed |= grid.subtract(iu, iv, 0, f.quantize(k, below), enc(Vec3(0.0)),
                                       enc(normalAt(below)), cut.tag);
            }
            if (above < length) {
              changed |= grid.subtract(iu, iv, f.quantize(k, above), q_end, enc(normalAt(above)),
                                       enc(Vec3(0.0)), cut.tag);
            }
            lo = below > 0 ? 0 : above;
            hi = above < length ? length : below;
          }
        }
        if (changed) {
          ++row_stats.interval_updates;
          changed_lo = std::min(changed_lo, iu);
          changed_hi = std::max(changed_hi, iu);
          t_lo = std::min(t_lo, std::max(lo, 0.0));
          t_hi = std::max(t_hi, std::min(hi, length));
        }
      }
      if (changed_hi >= 0) {
        DexelEditor(model).chunks().markSpan(k, changed_lo, changed_hi, iv, t_lo, t_hi, f.h_mm);
      }
    };
    const int rows = grid.countV(), block = DexelGrid::kRowsPerPool;
    const int blocks = (rows + block - 1) / block;
    std::atomic<std::uint64_t> tests{0}, updates{0};
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, blocks, 1), [&](const auto& r) {
        RevolvedCutStats local;
        for (int b = r.begin(); b != r.end(); ++b) {
          for (int iv = b * block; iv < std::min(rows, (b + 1) * block); ++iv) cutRow(iv, local);
        }
        tests += local.ray_tests;
        updates += local.interval_updates;
      });
    });
    stats.ray_tests += tests;
    stats.interval_updates += updates;
  }
  return stats;
}

}  // namespace previous

// Whether two models hold the same dexels (every ray's intervals, pristine or not) and flags.
void expectSameModels(const TriDexel& a, const TriDexel& b, const char* what) {
  for (int k = 0; k < 3; ++k) {
    const DexelGrid& ga = a.grid(k);
    const DexelGrid& gb = b.grid(k);
    DexelGrid::Scratch sa, sb;
    for (int iv = 0; iv < ga.countV(); ++iv) {
      for (int iu = 0; iu < ga.countU(); ++iu) {
        const auto ra = ga.ray(iu, iv, sa);
        const auto rb = gb.ray(iu, iv, sb);
        ASSERT_EQ(ga.pristine(iu, iv), gb.pristine(iu, iv)) << what << ": " << k << " " << iu;
        ASSERT_TRUE(std::equal(ra.begin(), ra.end(), rb.begin(), rb.end()))
            << what << ": grid " << k << " ray " << iu << " " << iv;
      }
    }
  }
  EXPECT_EQ(a.chunks().dirtyChunks(), b.chunks().dirtyChunks()) << what;
}

TEST(RevolvedCut, FullTurnEqualsThePreviousImplementationBitForBit) {
  struct Case {
    const char* what;
    Stock stock;
    double h;
    Vec3 offset;
    std::vector<RevolvedCut> cuts;  // in order, on the same model
    int threads;
  };
  const auto cylinder = [](int axis, double sign, const Vec3& base, double inner) {
    Vec3 dir(0.0);
    dir[axis] = sign;
    return Stock(CylinderShape{base, dir, 10.0, 40.0, inner});
  };
  const auto pass = [](int axis, const Vec3& point, double radius, double nose, double a0,
                       double a1) {
    RevolvedCut c;
    c.axis = axis;
    c.axis_point_mm = point;
    c.radius_mm = radius;
    c.nose_radius_mm = nose;
    c.start_mm = a0;
    c.end_mm = a1;
    return c;
  };
  std::vector<Case> cases;
  for (int axis = 0; axis < 3; ++axis) {
    cases.push_back({"standard",
                     cylinder(axis, 1, Vec3(0.0), 0),
                     0.2,
                     Vec3(0.0),
                     {pass(axis, Vec3(0.0), 9.0, 0.8, 10, 30)},
                     1 + axis % 2});
  }
  // A tube along -y, the spindle off the stock's axis, the pass leaving the part at one end
  // (start after end), a shifted lattice, then a second, deeper pass over rays already cut.
  cases.push_back({"tube, off-axis, two passes",
                   cylinder(1, -1, Vec3(1.5, 3.0, -2.0), 4.0),
                   0.25,
                   Vec3(0.3, 0.6, 0.1),
                   {pass(1, Vec3(1.6, 0.0, -2.1), 8.5, 0.6, -10.0, -50.0),
                    pass(1, Vec3(1.6, 0.0, -2.1), 7.25, 1.2, -30.0, -20.0)},
                   2});
  // A plunge (no travel) with a nose wider than the stock's wall; a box stock.
  cases.push_back({"plunge",
                   cylinder(2, 1, Vec3(0.0), 0),
                   0.2,
                   Vec3(0.5, 0.5, 0.5),
                   {pass(2, Vec3(0.0), 6.0, 5.0, 20.0, 20.0)},
                   1});
  cases.push_back({"box",
                   Stock(BoxShape{Vec3(-8, -9, 0), Vec3(8, 9, 30)}),
                   0.25,
                   Vec3(0.0),
                   {pass(0, Vec3(0, 0.5, 15), 7.0, 0.8, -3.0, 5.0)},
                   2});
  for (const Case& c : cases) {
    TriDexelSettings s;
    s.resolution_mm = c.h;
    s.grid_offset_cells = c.offset;
    auto before = TriDexel::create(c.stock, s);
    auto after = TriDexel::create(c.stock, s);
    ASSERT_TRUE(before.ok() && after.ok());
    for (RevolvedCut cut : c.cuts) {
      cut.tag = before->addCutRecord({3, 0, 0, 0, 0});
      after->addCutRecord({3, 0, 0, 0, 0});
      const RevolvedCutStats want = previous::cutRevolved(*before, cut, 1);
      const auto got = cutRevolved(*after, cut, c.threads);
      ASSERT_TRUE(got.ok());
      EXPECT_EQ(got->ray_tests, want.ray_tests) << c.what;
      EXPECT_EQ(got->interval_updates, want.interval_updates) << c.what;
      EXPECT_GT(want.interval_updates, 100u) << c.what;
    }
    expectSameModels(*before, *after, c.what);
  }
}

// ---------------------------------------------------------------------------------------------
// Sharp corners (nose radius 0)

// The ends of ray (iu, iv) of grid k: positions in mm (workpiece frame), normals, tags.
struct Ends {
  double t0, t1;
  Vec3 n0, n1;
  std::uint32_t tag0, tag1;
};
std::vector<Ends> rayEnds(const TriDexel& m, int k, int iu, int iv) {
  const GridFrame& f = m.frame();
  DexelGrid::Scratch scratch;
  std::vector<Ends> out;
  for (const DexelInterval& i : m.grid(k).ray(iu, iv, scratch)) {
    out.push_back({f.origin_mm[k] + f.position(k, i.lo.pos),
                   f.origin_mm[k] + f.position(k, i.hi.pos), decodeNormal(i.lo.normal),
                   decodeNormal(i.hi.normal), i.lo.tag, i.hi.tag});
  }
  return out;
}

// A lattice coordinate of grid k's ray (iu, iv) along lattice axis j (workpiece frame).
double rayCoord(const TriDexel& m, int k, int iu, int iv, int j) {
  return m.frame().origin_mm[j] + m.grid(k).rayPoint(iu, iv)[j];
}

// The Ø20 x 40 mm cylinder of turn() along `axis`, not yet cut.
TriDexel stockModel(double h, int axis) {
  Vec3 dir(0.0);
  dir[axis] = 1.0;
  TriDexelSettings s;
  s.resolution_mm = h;
  auto model = TriDexel::create(Stock(CylinderShape{Vec3(0.0), dir, 10.0, 40.0, 0.0}), s);
  EXPECT_TRUE(model.ok());
  return std::move(model).value();
}

// turn()'s pass (radius 9 from 10 to 30 mm, 0.8 mm nose), tagged with a new cut record.
RevolvedCut standardPass(TriDexel& model, int axis) {
  RevolvedCut cut;
  cut.axis = axis;
  cut.radius_mm = 9.0;
  cut.nose_radius_mm = 0.8;
  cut.start_mm = 10.0;
  cut.end_mm = 30.0;
  cut.tag = model.addCutRecord({7, 0, 0, 0, 0});
  return cut;
}

// A decoded normal along `want` (within the codec's 6.5e-5 rad: cos > 1 - 3e-9).
void expectNormal(const Vec3& got, const Vec3& want, const std::string& what) {
  EXPECT_GT(glm::dot(got, glm::normalize(want)), 1.0 - 1e-8) << what;
}

TEST(RevolvedCut, SharpCornerCutsARectangleWithFlatEnds) {
  TriDexel m = stockModel(0.1, 2);
  RevolvedCut cut = standardPass(m, 2);
  cut.nose_radius_mm = 0.0;
  ASSERT_EQ(cut.problem(), "");
  ASSERT_TRUE(cutRevolved(m, cut).ok());
  // Along the spindle beyond the radius: material up to z = 10 and from z = 30, the end faces'
  // normals along the axis; within the radius untouched.
  const DexelGrid& gz = m.grid(2);
  int along = 0;
  for (int iv = 0; iv < gz.countV(); ++iv) {
    for (int iu = 0; iu < gz.countU(); ++iu) {
      const double x = rayCoord(m, 2, iu, iv, 0), y = rayCoord(m, 2, iu, iv, 1);
      const double rho = std::hypot(x, y);
      if (rho >= 10.0) continue;
      const auto e = rayEnds(m, 2, iu, iv);
      if (rho <= 9.0) {
        EXPECT_TRUE(gz.pristine(iu, iv));
        continue;
      }
      ASSERT_EQ(e.size(), 2u);
      EXPECT_NEAR(e[0].t0, 0.0, 1e-6);
      EXPECT_NEAR(e[0].t1, 10.0, 1e-6);
      EXPECT_NEAR(e[1].t0, 30.0, 1e-6);
      EXPECT_NEAR(e[1].t1, 40.0, 1e-6);
      expectNormal(e[0].n1, Vec3(0, 0, 1), "end face at 10");
      expectNormal(e[1].n0, Vec3(0, 0, -1), "end face at 30");
      EXPECT_EQ(e[0].tag1, cut.tag);
      EXPECT_EQ(e[1].tag0, cut.tag);
      ++along;
    }
  }
  // Across: the finished radius with radial normals strictly within the travel, nothing beyond
  // (the nearest rows are 0.05 mm past the ends).
  const DexelGrid& gx = m.grid(0);  // u = y, v = z
  int across = 0, outside = 0;
  for (int iv = 0; iv < gx.countV(); ++iv) {
    const double z = rayCoord(m, 0, 0, iv, 2);
    for (int iu = 0; iu < gx.countU(); ++iu) {
      const double y = rayCoord(m, 0, iu, iv, 1);
      if (std::abs(y) >= 10.0) continue;
      if (z < 10.0 || z > 30.0) {
        EXPECT_TRUE(gx.pristine(iu, iv)) << "z = " << z;
        ++outside;
        continue;
      }
      const auto e = rayEnds(m, 0, iu, iv);
      if (std::abs(y) > 9.0) {
        EXPECT_TRUE(e.empty()) << "y = " << y;
        continue;
      }
      ASSERT_EQ(e.size(), 1u);
      const double want = std::sqrt(81.0 - y * y);
      EXPECT_NEAR(e[0].t0, -want, 1e-6);
      EXPECT_NEAR(e[0].t1, want, 1e-6);
      expectNormal(e[0].n1, Vec3(want, y, 0), "radial");
      EXPECT_EQ(e[0].tag1, cut.tag);
      ++across;
    }
  }
  EXPECT_GT(along, 1000);
  EXPECT_GT(across, 10000);
  EXPECT_GT(outside, 10000);
  // The volume: the stock less the shell 9 < rho < 10 over z in [10, 30], as the lattice sees it.
  const VolumeEstimate v = measureVolume(m);
  const VolumeEstimate v0 = measureVolume(stockModel(0.1, 2));
  const double exact = kPi * 100.0 * 40.0 - kPi * 19.0 * 20.0, exact_stock = kPi * 100.0 * 40.0;
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(v.grid_mm3[k] - exact),
              std::abs(v0.grid_mm3[k] - exact_stock) + 1e-4 * exact)
        << "grid " << k;
  }
}

TEST(RevolvedCut, SharpCornerWithoutTravelRemovesNothing) {
  TriDexel m = stockModel(0.2, 1);
  RevolvedCut cut = standardPass(m, 1);
  cut.nose_radius_mm = 0.0;
  cut.start_mm = cut.end_mm = 20.1;  // on a lattice row (nodes at 0.1 + 0.2 i)
  const auto r = cutRevolved(m, cut);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->interval_updates, 0u);
  EXPECT_EQ(m.chunks().dirtyCount(), 0u);
}

// ---------------------------------------------------------------------------------------------
// Partial turns

// A quarter turn about z (x >= 0, y >= 0 in the wedge) on the rays of each direction, mid pass:
// radial ends on the finished radius, flat ends on the wedge's faces with the faces' normals, the
// rest untouched.
TEST(RevolvedCut, QuarterSectorExactEndsOnRaysInEachDirection) {
  TriDexel m = stockModel(0.1, 2);
  RevolvedCut cut = standardPass(m, 2);
  cut.angle0_rad = 0.0;
  cut.angle1_rad = 0.5 * kPi;
  ASSERT_FALSE(cut.fullTurn());
  ASSERT_TRUE(cutRevolved(m, cut).ok());
  int radial = 0, face = 0, untouched = 0, along = 0;
  // Rays along x (u = y, v = z) and along y (u = z, v = x): the ray's offset c from the axis is
  // y, respectively x; the cut is where the other coordinate is >= 0 beyond the radius.
  for (int k = 0; k < 2; ++k) {
    const DexelGrid& g = m.grid(k);
    const int across = 1 - k;  // the lattice axis of the offset
    for (int iv = 0; iv < g.countV(); ++iv) {
      for (int iu = 0; iu < g.countU(); ++iu) {
        const double z = rayCoord(m, k, iu, iv, 2), c = rayCoord(m, k, iu, iv, across);
        if (z < 12 || z > 28 || std::abs(c) >= 10.0) continue;
        const std::string what = "grid " + std::to_string(k) + " offset " + std::to_string(c);
        const auto e = rayEnds(m, k, iu, iv);
        if (c < 0) {
          EXPECT_TRUE(g.pristine(iu, iv)) << what;
          ++untouched;
          continue;
        }
        ASSERT_EQ(e.size(), 1u) << what;
        EXPECT_NEAR(e[0].t0, -std::sqrt(100.0 - c * c), 1e-6) << what;
        EXPECT_EQ(e[0].tag0, static_cast<std::uint32_t>(kCylinderSide));
        EXPECT_EQ(e[0].tag1, cut.tag);
        Vec3 n(0.0);
        if (c < 9.0) {  // the finished radius
          const double t = std::sqrt(81.0 - c * c);
          EXPECT_NEAR(e[0].t1, t, 1e-6) << what;
          n[k] = t;
          n[across] = c;
          ++radial;
        } else {  // the face at 90 degrees (+y) for rays along x, at 0 (+x) for rays along y
          EXPECT_NEAR(e[0].t1, 0.0, 1e-6) << what;
          n[k] = 1.0;
          ++face;
        }
        expectNormal(e[0].n1, n, what);
      }
    }
  }
  // Along the spindle: cut iff in the quadrant, beyond the radius, over the pass widened by the
  // nose at the ray's radius.
  const DexelGrid& gz = m.grid(2);
  for (int iv = 0; iv < gz.countV(); ++iv) {
    for (int iu = 0; iu < gz.countU(); ++iu) {
      const double x = rayCoord(m, 2, iu, iv, 0), y = rayCoord(m, 2, iu, iv, 1);
      const double rho = std::hypot(x, y);
      if (rho >= 10.0) continue;
      if (!(x > 0 && y > 0 && rho > 9.0)) {
        EXPECT_TRUE(gz.pristine(iu, iv)) << x << " " << y;
        continue;
      }
      const double off = rho >= 9.8 ? 0.8 : std::sqrt(0.64 - (9.8 - rho) * (9.8 - rho));
      const auto e = rayEnds(m, 2, iu, iv);
      ASSERT_EQ(e.size(), 2u);
      EXPECT_NEAR(e[0].t1, 10.0 - off, 1e-6);
      EXPECT_NEAR(e[1].t0, 30.0 + off, 1e-6);
      EXPECT_EQ(e[0].tag1, cut.tag);
      EXPECT_EQ(e[1].tag0, cut.tag);
      ++along;
    }
  }
  EXPECT_GT(radial, 10000);
  EXPECT_GT(face, 1000);
  EXPECT_GT(untouched, 10000);
  EXPECT_GT(along, 1000);
}

// The angle convention per spindle axis: from the first other lattice axis towards the second in
// cyclic order (x: from y towards z; y: from z towards x; z: from x towards y). A quarter turn
// cuts the rays along the spindle whose two other coordinates are both positive, in that order
// measured from the axis.
TEST(RevolvedCut, SectorAngleConventionPerSpindleAxis) {
  for (int axis = 0; axis < 3; ++axis) {
    TriDexel m = stockModel(0.2, axis);
    RevolvedCut cut = standardPass(m, axis);
    cut.angle0_rad = 0.1;  // the first other axis' half-plane, 0.1 rad towards the second
    cut.angle1_rad = 0.5 * kPi;
    ASSERT_TRUE(cutRevolved(m, cut).ok());
    const int first = (axis + 1) % 3, second = (axis + 2) % 3;
    const DexelGrid& g = m.grid(axis);
    int cut_rays = 0;
    for (int iv = 0; iv < g.countV(); ++iv) {
      for (int iu = 0; iu < g.countU(); ++iu) {
        const double p = rayCoord(m, axis, iu, iv, first), q = rayCoord(m, axis, iu, iv, second);
        const double rho = std::hypot(p, q);
        if (rho >= 10.0 || rho <= 9.0) continue;
        const double angle = std::atan2(q, p);
        if (std::abs(angle - 0.1) < 1e-3) continue;  // on the face
        EXPECT_EQ(g.pristine(iu, iv), !(angle > 0.1 && angle < 0.5 * kPi))
            << "axis " << axis << " at " << p << " " << q;
        cut_rays += g.pristine(iu, iv) ? 0 : 1;
      }
    }
    EXPECT_GT(cut_rays, 50) << "axis " << axis;
  }
}

// A sector across angle pi, [3 pi / 4, 5 pi / 4], about z: on a ray along x at offset y the wedge
// is x <= -|y|; the same sector written as [-5 pi / 4, -3 pi / 4] cuts the same.
TEST(RevolvedCut, SectorAcrossPiWrapsAround) {
  TriDexel m = stockModel(0.1, 2), mirror = stockModel(0.1, 2);
  RevolvedCut cut = standardPass(m, 2);
  standardPass(mirror, 2);
  cut.angle0_rad = 0.75 * kPi;
  cut.angle1_rad = 1.25 * kPi;
  ASSERT_TRUE(cutRevolved(m, cut).ok());
  RevolvedCut shifted = cut;
  shifted.angle0_rad = -1.25 * kPi;
  shifted.angle1_rad = -0.75 * kPi;
  ASSERT_TRUE(cutRevolved(mirror, shifted).ok());
  const DexelGrid& gx = m.grid(0);
  int radial = 0, face = 0, untouched = 0;
  for (int iv = 0; iv < gx.countV(); ++iv) {
    for (int iu = 0; iu < gx.countU(); ++iu) {
      const double y = rayCoord(m, 0, iu, iv, 1), z = rayCoord(m, 0, iu, iv, 2);
      if (z < 12 || z > 28 || std::abs(y) >= 10.0) continue;
      const auto e = rayEnds(m, 0, iu, iv);
      const std::string what = "y = " + std::to_string(y);
      if (std::abs(y) > std::sqrt(50.0)) {  // the wedge misses the stock on this ray
        EXPECT_TRUE(gx.pristine(iu, iv)) << what;
        ++untouched;
        continue;
      }
      ASSERT_EQ(e.size(), 1u) << what;
      EXPECT_NEAR(e[0].t1, std::sqrt(100.0 - y * y), 1e-6) << what;
      EXPECT_EQ(e[0].tag1, static_cast<std::uint32_t>(kCylinderSide));
      EXPECT_EQ(e[0].tag0, cut.tag);
      if (std::abs(y) < 9.0 / std::sqrt(2.0)) {  // the finished radius
        const double t = std::sqrt(81.0 - y * y);
        EXPECT_NEAR(e[0].t0, -t, 1e-6) << what;
        expectNormal(e[0].n0, Vec3(-t, y, 0), what);
        ++radial;
      } else {  // a face: at 3 pi / 4 above the axis, at 5 pi / 4 below
        EXPECT_NEAR(e[0].t0, -std::abs(y), 1e-6) << what;
        expectNormal(e[0].n0, y > 0 ? Vec3(-1, -1, 0) : Vec3(-1, 1, 0), what);
        ++face;
      }
    }
  }
  EXPECT_GT(radial, 10000);
  EXPECT_GT(face, 1000);
  EXPECT_GT(untouched, 1000);
  // Along the spindle: cut iff x < 0 and |y| <= -x (rays on the faces' diagonals left out).
  const DexelGrid& gz = m.grid(2);
  int along = 0;
  for (int iv = 0; iv < gz.countV(); ++iv) {
    for (int iu = 0; iu < gz.countU(); ++iu) {
      const double x = rayCoord(m, 2, iu, iv, 0), y = rayCoord(m, 2, iu, iv, 1);
      const double rho = std::hypot(x, y);
      if (rho >= 10.0 || rho <= 9.0 || std::abs(std::abs(y) + x) < 1e-9) continue;
      const bool in = x < 0 && std::abs(y) < -x;
      EXPECT_EQ(gz.pristine(iu, iv), !in) << x << " " << y;
      along += in ? 1 : 0;
    }
  }
  EXPECT_GT(along, 500);
  // The same sector shifted by -2 pi: every ray's ends within a quantum, the same tags.
  for (int k = 0; k < 3; ++k) {
    const DexelGrid& a = m.grid(k);
    const double quantum = m.frame().quantum_mm[k];
    for (int iv = 0; iv < a.countV(); ++iv) {
      for (int iu = 0; iu < a.countU(); ++iu) {
        if (k == 2) {
          const double x = rayCoord(m, 2, iu, iv, 0), y = rayCoord(m, 2, iu, iv, 1);
          if (std::abs(std::abs(y) + x) < 1e-9) continue;
        }
        const auto ea = rayEnds(m, k, iu, iv), eb = rayEnds(mirror, k, iu, iv);
        ASSERT_EQ(ea.size(), eb.size()) << k << " " << iu << " " << iv;
        for (std::size_t i = 0; i < ea.size(); ++i) {
          EXPECT_NEAR(ea[i].t0, eb[i].t0, 1.5 * quantum);
          EXPECT_NEAR(ea[i].t1, eb[i].t1, 1.5 * quantum);
          EXPECT_EQ(ea[i].tag0, eb[i].tag0);
          EXPECT_EQ(ea[i].tag1, eb[i].tag1);
        }
      }
    }
  }
}

// Three sectors that together cover the turn (one of them reflex) remove what the full turn
// does: the volumes per grid agree within a quantum per piece end, whatever the spindle axis.
TEST(RevolvedCut, SectorsCoveringTheTurnRemoveTheFullCutsVolume) {
  for (int axis = 0; axis < 3; ++axis) {
    TriDexel whole = stockModel(0.2, axis), parts = stockModel(0.2, axis);
    ASSERT_TRUE(cutRevolved(whole, standardPass(whole, axis)).ok());
    RevolvedCut cut = standardPass(parts, axis);
    for (const auto& [a0, a1] :
         {std::pair{-1.0, 0.5}, std::pair{0.5, 4.0}, std::pair{4.0, 2.0 * kPi - 1.0}}) {
      cut.angle0_rad = a0;
      cut.angle1_rad = a1;
      ASSERT_TRUE(cutRevolved(parts, cut).ok());
    }
    const VolumeEstimate vw = measureVolume(whole), vp = measureVolume(parts);
    const GridFrame& f = whole.frame();
    for (int k = 0; k < 3; ++k) {
      const double bound = 4.0 * f.quantum_mm[k] * f.h_mm * f.h_mm * static_cast<double>(f.rays(k));
      EXPECT_NEAR(vp.grid_mm3[k], vw.grid_mm3[k], bound) << "axis " << axis << " grid " << k;
    }
    // And that is the turned part's volume, to the lattice's error at this spacing.
    EXPECT_NEAR(vp.mean_mm3, exactVolume(), 1e-3 * exactVolume());
  }
}

TEST(RevolvedCut, SectorCutIsTheSameBitForBitOnTwoThreads) {
  TriDexel one = stockModel(0.25, 1), two = stockModel(0.25, 1);
  for (TriDexel* m : {&one, &two}) {
    RevolvedCut cut = standardPass(*m, 1);
    cut.angle0_rad = 1.0;  // reflex: 4.5 rad
    cut.angle1_rad = 5.5;
    ASSERT_TRUE(cutRevolved(*m, cut, m == &one ? 1 : 2).ok());
    cut.nose_radius_mm = 0.0;  // and a sharp-cornered quarter deeper in
    cut.radius_mm = 8.0;
    cut.angle0_rad = 2.0;
    cut.angle1_rad = 2.0 + 0.5 * kPi;
    const auto r = cutRevolved(*m, cut, m == &one ? 1 : 2);
    ASSERT_TRUE(r.ok());
    EXPECT_GT(r->interval_updates, 1000u);
  }
  expectSameModels(one, two, "threads");
}

// ---------------------------------------------------------------------------------------------
// Any cut against a reference ray by ray

// The revolved cut computed for every ray of every grid on its own, with no row bounds, skips or
// tables (the cut's definition as the sector implementation first wrote it, full turns and sharp
// corners included): the implementation must give the same dexels, chunk flags and counts bit
// for bit.
namespace by_ray {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Local {
  int axis;
  Vec3 point;
  double radius, nose, a0, a1;
  double centre() const { return radius + nose; }
  bool inPass(double a) const { return nose > 0 ? a >= a0 && a <= a1 : a > a0 && a < a1; }
  double limit(double a) const {
    if (inPass(a)) return radius;
    if (!(nose > 0)) return kInf;
    const double d = a < a0 ? a0 - a : a - a1;
    if (d >= nose) return kInf;
    return centre() - std::sqrt(nose * nose - d * d);
  }
  Vec3 normal(double a, double rho, const Vec3& rho_hat) const {
    Vec3 e(0.0);
    e[axis] = 1.0;
    if (inPass(a)) return rho_hat;
    const double end = a < a0 ? a0 : a1;
    const Vec3 n = (centre() - rho) * rho_hat + (end - a) * e;
    const double len = glm::length(n);
    return len > 0 ? n / len : rho_hat;
  }
};

// The closed set of angles [angle0, angle1] in the spindle's (U, V) plane.
struct Wedge {
  Vec2 b0{0.0}, b1{0.0};
  bool convex = true;
  double side0(const Vec2& x) const { return b0.x * x.y - b0.y * x.x; }
  double side1(const Vec2& x) const { return x.x * b1.y - x.y * b1.x; }
  bool contains(const Vec2& x) const {
    const bool in0 = side0(x) >= 0.0, in1 = side1(x) >= 0.0;
    return convex ? in0 && in1 : in0 || in1;
  }
};

enum class Bound { None, Radial, Face0, Face1 };
struct Range {
  double lo, hi;
  Bound blo, bhi;
};

bool halfLine(double alpha, double beta, double tc, Bound face, Range& r) {
  r = {-kInf, kInf, Bound::None, Bound::None};
  if (beta > 0) {
    r.lo = tc - alpha / beta;
    r.blo = face;
  } else if (beta < 0) {
    r.hi = tc - alpha / beta;
    r.bhi = face;
  } else {
    return alpha >= 0.0;
  }
  return true;
}

// The line's ranges in the wedge (at most two, sorted).
int inWedge(const Wedge& wedge, const Vec2& p0, const Vec2& dir, double tc, Range out[2]) {
  Range h0, h1;
  const bool in0 = halfLine(wedge.side0(p0), wedge.side0(dir), tc, Bound::Face0, h0);
  const bool in1 = halfLine(wedge.side1(p0), wedge.side1(dir), tc, Bound::Face1, h1);
  int n = 0;
  if (wedge.convex) {
    if (in0 && in1) {
      Range x = h0;
      if (h1.lo > x.lo) {
        x.lo = h1.lo;
        x.blo = h1.blo;
      }
      if (h1.hi < x.hi) {
        x.hi = h1.hi;
        x.bhi = h1.bhi;
      }
      if (x.lo < x.hi) out[n++] = x;
    }
    return n;
  }
  if (in0 && in1) {
    const bool all0 = h0.lo == -kInf && h0.hi == kInf, all1 = h1.lo == -kInf && h1.hi == kInf;
    if (all0 || all1) {
      out[n++] = {-kInf, kInf, Bound::None, Bound::None};
    } else if (h0.hi == kInf && h1.hi == kInf) {
      out[n++] = h0.lo < h1.lo ? h0 : h1;
    } else if (h0.lo == -kInf && h1.lo == -kInf) {
      out[n++] = h0.hi > h1.hi ? h0 : h1;
    } else {
      const Range& down = h0.lo == -kInf ? h0 : h1;
      const Range& up = h0.lo == -kInf ? h1 : h0;
      if (up.lo <= down.hi) {
        out[n++] = {-kInf, kInf, Bound::None, Bound::None};
      } else {
        out[n++] = down;
        out[n++] = up;
      }
    }
  } else if (in0 || in1) {
    out[n++] = in0 ? h0 : h1;
  }
  return n;
}

struct Piece {
  std::uint32_t q0, q1, n0, n1;
};

RevolvedCutStats cutRevolved(TriDexel& model, const RevolvedCut& cut) {
  const GridFrame& f = model.frame();
  Local c{cut.axis, model.toLocal(cut.axis_point_mm), cut.radius_mm, cut.nose_radius_mm, 0, 0};
  c.a0 = std::min(cut.start_mm, cut.end_mm) - f.origin_mm[cut.axis];
  c.a1 = std::max(cut.start_mm, cut.end_mm) - f.origin_mm[cut.axis];
  RevolvedCutStats stats;
  for (int k = 0; k < 3; ++k) stats.ray_tests += f.rays(k);
  if (cut.angle1_rad == cut.angle0_rad) return stats;
  const bool full = cut.fullTurn();
  Wedge wedge;
  wedge.b0 = Vec2(std::cos(cut.angle0_rad), std::sin(cut.angle0_rad));
  wedge.b1 = Vec2(std::cos(cut.angle1_rad), std::sin(cut.angle1_rad));
  wedge.convex = cut.angle1_rad - cut.angle0_rad <= kPi;
  const int cu = (c.axis + 1) % 3, cv = (c.axis + 2) % 3;  // the wedge's U and V
  const std::uint32_t enc_zero = encodeNormal(Vec3(0.0));
  for (int k = 0; k < 3; ++k) {
    DexelGrid& grid = DexelEditor(model).grid(k);
    const double length = f.rayLength(k);
    const std::uint32_t q_end = f.quantize(k, length);
    const int u = (k + 1) % 3, v = (k + 2) % 3;
    for (int iv = 0; iv < grid.countV(); ++iv) {
      int changed_lo = std::numeric_limits<int>::max(), changed_hi = -1;
      double t_lo = kInf, t_hi = -kInf;
      for (int iu = 0; iu < grid.countU(); ++iu) {
        Piece pieces[3];
        int count = 0;
        double lo = 0, hi = 0;  // the span the pieces cover
        if (k == c.axis) {
          Vec3 d(0.0);
          d[u] = f.node(iu) - c.point[u];
          d[v] = f.node(iv) - c.point[v];
          const double rho = glm::length(d);
          if (!(rho > c.radius)) continue;
          if (!full && !wedge.contains(Vec2(d[u], d[v]))) continue;
          const double off =
              rho >= c.centre()
                  ? c.nose
                  : std::sqrt(c.nose * c.nose - (c.centre() - rho) * (c.centre() - rho));
          lo = std::max(c.a0 - off, 0.0);
          hi = std::min(c.a1 + off, length);
          if (!(lo < hi)) continue;
          Vec3 e(0.0);
          e[k] = 1.0;
          const Vec3 rho_hat = d / rho;
          pieces[count++] = {f.quantize(k, lo), f.quantize(k, hi),
                             rho >= c.centre() ? encodeNormal(e)
                                               : encodeNormal(c.normal(c.a0 - off, rho, rho_hat)),
                             rho >= c.centre() ? encodeNormal(-e)
                                               : encodeNormal(c.normal(c.a1 + off, rho, rho_hat))};
        } else {
          const int w_axis = 3 - k - c.axis;
          const double a = f.node(u == c.axis ? iu : iv);
          const double w = f.node(u == w_axis ? iu : iv) - c.point[w_axis];
          const double g = c.limit(a);
          if (!std::isfinite(g)) continue;
          const double tc = c.point[k];
          const double s2 = g * g - w * w;
          const double s = s2 > 0 ? std::sqrt(s2) : 0.0;
          const auto radial = [&](double t) {
            Vec3 d(0.0);
            d[k] = t - tc;
            d[w_axis] = w;
            const double rho = glm::length(d);
            return encodeNormal(c.normal(a, rho, rho > 0 ? d / rho : Vec3(0.0)));
          };
          if (full) {
            const double below = std::min(tc - s, length), above = std::max(tc + s, 0.0);
            if (s2 <= 0) {
              pieces[count++] = {0, q_end, enc_zero, enc_zero};
              lo = 0;
              hi = length;
            } else {
              if (below > 0) pieces[count++] = {0, f.quantize(k, below), enc_zero, radial(below)};
              if (above < length) {
                pieces[count++] = {f.quantize(k, above), q_end, radial(above), enc_zero};
              }
              lo = below > 0 ? 0 : above;
              hi = above < length ? length : below;
            }
          } else {
            // The line in (U, V) and its part in the wedge, met with its part beyond the limit.
            Vec2 p0(0.0), dir(0.0);
            if (k == cu) {
              p0 = Vec2(0.0, w);
              dir = Vec2(1.0, 0.0);
            } else {
              p0 = Vec2(w, 0.0);
              dir = Vec2(0.0, 1.0);
            }
            Range in[2];
            const int wn = inWedge(wedge, p0, dir, tc, in);
            Range beyond[2];
            int bn = 0;
            if (s2 <= 0) {
              beyond[bn++] = {-kInf, kInf, Bound::None, Bound::None};
            } else {
              beyond[bn++] = {-kInf, tc - s, Bound::None, Bound::Radial};
              beyond[bn++] = {tc + s, kInf, Bound::Radial, Bound::None};
            }
            const auto encodeAt = [&](Bound b, double t) {
              if (b == Bound::Radial) return radial(t);
              if (b == Bound::None) return enc_zero;
              Vec3 n(0.0);
              n[cu] = b == Bound::Face0 ? -wedge.b0.y : wedge.b1.y;
              n[cv] = b == Bound::Face0 ? wedge.b0.x : -wedge.b1.x;
              return encodeNormal(n);
            };
            for (int i = 0; i < wn; ++i) {
              for (int j = 0; j < bn; ++j) {
                Range x = in[i];
                if (beyond[j].lo > x.lo) {
                  x.lo = beyond[j].lo;
                  x.blo = beyond[j].blo;
                }
                if (beyond[j].hi < x.hi) {
                  x.hi = beyond[j].hi;
                  x.bhi = beyond[j].bhi;
                }
                if (!(x.lo < x.hi) || x.hi <= 0 || x.lo >= length) continue;
                Piece p;
                if (x.lo <= 0) {
                  x.lo = 0;
                  p.q0 = 0;
                  p.n0 = enc_zero;
                } else {
                  p.q0 = f.quantize(k, x.lo);
                  p.n0 = encodeAt(x.blo, x.lo);
                }
                if (x.hi >= length) {
                  x.hi = length;
                  p.q1 = q_end;
                  p.n1 = enc_zero;
                } else {
                  p.q1 = f.quantize(k, x.hi);
                  p.n1 = encodeAt(x.bhi, x.hi);
                }
                if (count == 0) lo = x.lo;
                hi = x.hi;
                pieces[count++] = p;
              }
            }
          }
        }
        bool changed = false;
        for (int i = 0; i < count; ++i) {
          const Piece& p = pieces[i];
          if (p.q0 < p.q1) changed |= grid.subtract(iu, iv, p.q0, p.q1, p.n0, p.n1, cut.tag);
        }
        if (changed) {
          ++stats.interval_updates;
          changed_lo = std::min(changed_lo, iu);
          changed_hi = std::max(changed_hi, iu);
          t_lo = std::min(t_lo, std::max(lo, 0.0));
          t_hi = std::max(t_hi, std::min(hi, length));
        }
      }
      if (changed_hi >= 0) {
        DexelEditor(model).chunks().markSpan(k, changed_lo, changed_hi, iv, t_lo, t_hi, f.h_mm);
      }
    }
  }
  return stats;
}

}  // namespace by_ray

// Random cuts (sectors of every kind, full turns, sharp corners, passes beyond the stock or
// without travel, on rays already cut, repeated a hair deeper) one after another on stocks of every
// shape, each spindle axis, shifted lattices, one and two threads: the same as the reference ray by
// ray.
TEST(RevolvedCut, RandomCutsEqualTheReferenceRayByRayBitForBit) {
  std::mt19937 rng(20240611);
  const auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  int cuts = 0;
  std::uint64_t updates = 0;
  for (int model_index = 0; model_index < 12; ++model_index) {
    const int axis = model_index % 3;
    Vec3 dir(0.0), base(0.0), spindle(0.0);
    dir[axis] = model_index % 2 == 0 ? 1.0 : -1.0;
    base[axis] = dir[axis] > 0 ? 0.0 : 40.0;
    Stock stock;
    switch (model_index / 3) {
      case 0:  // the standard cylinder
        stock = Stock(CylinderShape{base, dir, 10.0, 40.0, 0.0});
        break;
      case 1:  // a tube, the spindle off its axis
        stock = Stock(CylinderShape{base, dir, 10.0, 40.0, 5.0});
        spindle[(axis + 1) % 3] = 0.3;
        spindle[(axis + 2) % 3] = -0.2;
        break;
      case 2: {  // a box
        Vec3 lo(-8.0), hi(9.0);
        lo[axis] = 0.0;
        hi[axis] = 40.0;
        stock = Stock(BoxShape{lo, hi});
        break;
      }
      default: {  // a cylinder tilted off the lattice
        Vec3 tilted = dir;
        tilted[(axis + 1) % 3] = 0.05;
        stock = Stock(CylinderShape{base, glm::normalize(tilted), 10.0, 40.0, 0.0});
        break;
      }
    }
    TriDexelSettings s;
    s.resolution_mm = 0.25;
    s.grid_offset_cells = Vec3(uniform(0, 1), uniform(0, 1), uniform(0, 1));
    auto want = TriDexel::create(stock, s);
    auto got = TriDexel::create(stock, s);
    ASSERT_TRUE(want.ok() && got.ok());
    RevolvedCut cut;
    for (int i = 0; i < 14; ++i, ++cuts) {
      if (i % 3 == 2) {
        // The cut before again a hair deeper (down to a fixed-point step): pieces that barely
        // meet the material, or (the same cut) none.
        const double deeper[] = {0.0, 1e-8, 1e-7, 1e-6, 1e-5};
        cut.radius_mm -= deeper[std::uniform_int_distribution<int>(0, 4)(rng)];
        const std::string what =
            "model " + std::to_string(model_index) + " recut " + std::to_string(i);
        const RevolvedCutStats w = by_ray::cutRevolved(*want, cut);
        const auto g = cutRevolved(*got, cut, 1 + i % 2);
        ASSERT_TRUE(g.ok()) << what;
        EXPECT_EQ(g->interval_updates, w.interval_updates) << what;
        continue;
      }
      cut = RevolvedCut();
      cut.axis = axis;
      cut.axis_point_mm = spindle;
      cut.radius_mm = uniform(5.5, 11.0);  // sometimes beyond the stock
      cut.nose_radius_mm = i % 4 == 0 ? 0.0 : uniform(0.2, 3.0);
      cut.start_mm = uniform(-5.0, 45.0);
      cut.end_mm = i % 5 == 0 ? cut.start_mm : cut.start_mm + uniform(-15.0, 15.0);
      cut.angle0_rad = uniform(-10.0, 10.0);
      const double spans[] = {0.0,
                              1e-3,
                              uniform(0.0, kPi),
                              kPi,
                              uniform(kPi, 2 * kPi),
                              2 * kPi,
                              uniform(0.0, 0.5 * kPi)};
      cut.angle1_rad = cut.angle0_rad + spans[std::uniform_int_distribution<int>(0, 6)(rng)];
      if (i % 7 == 3) {  // on the lattice's axes: faces through rays
        cut.angle0_rad = 0.0;
        cut.angle1_rad = 0.5 * kPi * (1 + i % 3);
      }
      cut.tag = want->addCutRecord({3, 0, 0, 0, 0});
      got->addCutRecord({3, 0, 0, 0, 0});
      const std::string what = "model " + std::to_string(model_index) + " cut " + std::to_string(i);
      const RevolvedCutStats w = by_ray::cutRevolved(*want, cut);
      const auto g = cutRevolved(*got, cut, 1 + i % 2);
      ASSERT_TRUE(g.ok()) << what;
      EXPECT_EQ(g->ray_tests, w.ray_tests) << what;
      EXPECT_EQ(g->interval_updates, w.interval_updates) << what;
      updates += w.interval_updates;
    }
    expectSameModels(*want, *got, ("model " + std::to_string(model_index)).c_str());
  }
  EXPECT_EQ(cuts, 168);
  EXPECT_GT(updates, 100000u);
}

// A live stream's sectors: batches of 0.77 of a revolution, each from one revolution back to
// the tool's position, down a cylinder (as LiveTurning cuts them): the same as the reference ray
// by ray after every batch's chunk flags and at the end.
TEST(RevolvedCut, LiveBatchSectorsEqualTheReferenceRayByRayBitForBit) {
  for (int axis : {2, 0}) {
    TriDexel want = stockModel(0.2, axis), got = stockModel(0.2, axis);
    const std::uint32_t tag = want.addCutRecord({1, 0, 0, 0, 0});
    got.addCutRecord({1, 0, 0, 0, 0});
    const double feed = 0.6, batch = 0.77 * 2 * kPi;  // per revolution, per batch
    double angle = 0.4;
    for (int b = 0; b < 60; ++b, angle -= batch) {  // the tool's angle decreases
      const double z1 = 38.0 - feed * (b + 1) * 0.77, back = z1 + feed * (1 + 0.77);
      RevolvedCut cut;
      cut.axis = axis;
      cut.radius_mm = 9.5;
      cut.nose_radius_mm = 0.8;
      cut.start_mm = z1;
      cut.end_mm = back;
      cut.angle0_rad = angle - batch;
      cut.angle1_rad = angle;
      cut.tag = tag;
      const RevolvedCutStats w = by_ray::cutRevolved(want, cut);
      const auto g = cutRevolved(got, cut, 1 + b % 2);
      ASSERT_TRUE(g.ok());
      ASSERT_EQ(g->interval_updates, w.interval_updates) << "axis " << axis << " batch " << b;
      ASSERT_GT(w.interval_updates, 100u);
      ASSERT_EQ(got.chunks().dirtyChunks(), want.chunks().dirtyChunks()) << b;
    }
    expectSameModels(want, got, axis == 2 ? "live, z" : "live, x");
  }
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
  c.radius_mm = 9;
  c.nose_radius_mm = -0.5;
  EXPECT_NE(c.problem().find("nose_radius_mm: -0.5"), std::string::npos);
  c.nose_radius_mm = 0;  // a sharp corner is valid
  EXPECT_EQ(c.problem(), "");
  c.angle0_rad = 1.0;
  c.angle1_rad = 0.5;
  EXPECT_NE(c.problem().find("angle1_rad: 0.5"), std::string::npos);
  c.angle1_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(c.problem().find("angle1_rad"), std::string::npos);
  c.angle0_rad = std::numeric_limits<double>::infinity();
  EXPECT_NE(c.problem().find("angle0_rad"), std::string::npos);
}

}  // namespace
}  // namespace dextwin::sim
