// Queries on a cut TriDexel: one straight slot of a flat end mill in a box. The slot's volume and
// areas are known in closed form, so measureVolume, surfaceAreaByTag, containsPoint, the chunk
// flags and the cut records are checked against geometry with tolerances derived from h.
#include "dextwin/sim/kernel/chunk_flags.h"
#include "dextwin/sim/kernel/chunk_window.h"
#include "dextwin/sim/kernel/cutter.h"
#include "dextwin/sim/kernel/point_query.h"
#include "dextwin/sim/kernel/surface_area.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/kernel/volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <set>

namespace dextwin::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Stock [0, 40] x [0, 30] x [0, 20] mm. A flat end mill of radius 3 with its tip at z = 15 moves
// along y = 15 from x = 10 to x = 30: a slot of depth 5 through the top face, a stadium of
// length 20 and width 6 in plan (round ends of radius 3 centred on x = 10 and x = 30).
constexpr double kSx = 40, kSy = 30, kSz = 20;
constexpr double kR = 3, kDepth = 5, kX0 = 10, kX1 = 30, kYc = 15;
constexpr double kFloorZ = kSz - kDepth;
constexpr double kLen = kX1 - kX0;

constexpr double kStadiumArea = kLen * 2 * kR + kPi * kR * kR;
constexpr double kStadiumPerimeter = 2 * kLen + 2 * kPi * kR;
constexpr double kSlotVolume = kStadiumArea * kDepth;
constexpr double kStockVolume = kSx * kSy * kSz;

// Inside the removed region (open set).
bool inSlot(const Vec3& p) {
  if (!(p.z > kFloorZ && p.z < kSz)) return false;
  const double cx = std::clamp(p.x, kX0, kX1);
  return std::hypot(p.x - cx, p.y - kYc) < kR;
}

// A lower bound on the distance from p to the stock's faces and the slot's floor and walls, for
// telling which points lie clearly inside or outside.
double distanceToSurfaces(const Vec3& p) {
  double d = std::min({std::abs(p.x), std::abs(kSx - p.x), std::abs(p.y), std::abs(kSy - p.y),
                       std::abs(p.z), std::abs(kSz - p.z)});
  const double radial = std::hypot(p.x - std::clamp(p.x, kX0, kX1), p.y - kYc);
  // Floor: the stadium radial <= R in the plane z = kFloorZ.
  d = std::min(d, std::hypot(std::max(0.0, radial - kR), p.z - kFloorZ));
  // Walls: radial = R for z in [kFloorZ, kSz].
  const double dz_wall = std::max({0.0, kFloorZ - p.z, p.z - kSz});
  d = std::min(d, std::hypot(radial - kR, dz_wall));
  return d;
}

struct SlotModel {
  std::unique_ptr<TriDexel> model;
  Tool tool;
  std::uint32_t tag = 0;
  CutStats stats;
};

SlotModel cutSlot(double h_mm) {
  SlotModel s;
  TriDexelSettings settings;
  settings.resolution_mm = h_mm;
  auto created = TriDexel::create(Stock{BoxShape{Vec3(0), Vec3(kSx, kSy, kSz)}}, settings);
  EXPECT_TRUE(created.ok());
  s.model = std::make_unique<TriDexel>(std::move(created).value());
  s.tool = makeFlatEndMill(3, kR, 30.0);
  s.tag = s.model->addCutRecord({3, 0, 0, 1, 1});
  const PlacedMove move{&s.tool, rotationFromZ(Vec3(0, 0, 1)), Vec3(kX0, kYc, kFloorZ),
                        Vec3(kX1, kYc, kFloorZ), s.tag};
  s.stats = Cutter().cut(*s.model, std::span(&move, 1));
  return s;
}

// The measured volume of one grid errs only across its rays (exact along them): the removed
// region's cross-section is integrated by the midpoint rule on the h lattice. At h = 0.1 and 0.2
// with no offset, the straight walls (y = 12, 18), the seams of the round ends (x = 10, 30) and
// the floor (z = 15) lie midway between node rows, so the straight part is counted exactly and
// only the two half-disc ends err; shifted by 20 mm (a whole number of cells) they form one disc
// of radius R. For the z-rays that is a lattice-point count in a disc, within P / (2h) + 1 cells
// of its area (Nosarzewska), each cell of depth 5; for the x- and y-rays it is a 1-D midpoint
// sum of the disc's chord lengths, within h times their total variation 4R. Both are below
// depth * h * 4R.
double volumeTolerance(double h) {
  return kDepth * h * 4 * kR;
}

class SlotQueries : public ::testing::TestWithParam<double> {};

TEST_P(SlotQueries, VolumePerGridAndMean) {
  const double h = GetParam();
  const SlotModel s = cutSlot(h);
  const VolumeEstimate v = measureVolume(*s.model);
  const double want = kStockVolume - kSlotVolume;
  const double tol = volumeTolerance(h);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(v.grid_mm3[k], want, tol) << "grid "
                                          << "xyz"[k] << " at h = " << h;
  }
  EXPECT_NEAR(v.mean_mm3, want, tol);
  EXPECT_DOUBLE_EQ(v.mean_mm3, (v.grid_mm3[0] + v.grid_mm3[1] + v.grid_mm3[2]) / 3.0);
  RecordProperty("slot_volume_error_mm3", std::to_string(v.mean_mm3 - want));
}

INSTANTIATE_TEST_SUITE_P(TwoResolutions, SlotQueries, ::testing::Values(0.2, 0.1));

TEST(SlotQueriesFixed, UncutStockIsMeasuredExactly) {
  // The box's faces lie on the lattice's bounds: every ray holds its full length, one interval.
  for (double h : {0.2, 0.1}) {
    TriDexelSettings settings;
    settings.resolution_mm = h;
    auto m = TriDexel::create(Stock{BoxShape{Vec3(0), Vec3(kSx, kSy, kSz)}}, settings);
    ASSERT_TRUE(m.ok());
    const VolumeEstimate v = measureVolume(*m);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(v.grid_mm3[k], kStockVolume, 1e-6) << h;
    const std::size_t cx = static_cast<std::size_t>(std::lround(kSx / h));
    const std::size_t cy = static_cast<std::size_t>(std::lround(kSy / h));
    const std::size_t cz = static_cast<std::size_t>(std::lround(kSz / h));
    EXPECT_EQ(v.intervals, cy * cz + cz * cx + cx * cy);
  }
}

// Shared model at h = 0.1 for the other queries.
class SlotAtTenthMm : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { slot_ = new SlotModel(cutSlot(kH)); }
  static void TearDownTestSuite() {
    delete slot_;
    slot_ = nullptr;
  }
  static constexpr double kH = 0.1;
  static SlotModel* slot_;
};
SlotModel* SlotAtTenthMm::slot_ = nullptr;

TEST_F(SlotAtTenthMm, IntervalCountFollowsTheSlot) {
  // Lattice 400 x 300 x 200. z-rays keep one interval each; x-rays through the slot (y nodes in
  // (12, 18): 60, z nodes in (15, 20): 50) split in two; y-rays through it (x nodes in (7, 33):
  // 260, z nodes 50) split in two.
  const VolumeEstimate v = measureVolume(*slot_->model);
  const std::size_t base = 300 * 200 + 200 * 400 + 400 * 300;
  EXPECT_EQ(v.intervals, base + 60 * 50 + 260 * 50);
  EXPECT_GT(slot_->stats.interval_updates, 0u);
  EXPECT_EQ(slot_->stats.moves, 1u);
}

TEST_F(SlotAtTenthMm, SurfaceAreaByTag) {
  const auto area = surfaceAreaByTag(*slot_->model);
  std::set<std::uint32_t> tags;
  for (const auto& [tag, a] : area) tags.insert(tag);
  EXPECT_EQ(tags, (std::set<std::uint32_t>{kBoxXMin, kBoxXMax, kBoxYMin, kBoxYMax, kBoxZMin,
                                           kBoxZMax, slot_->tag}));
  // Faces the slot does not reach: exact (axis normals decode exactly, each face is seen by the
  // rays along its normal only, h^2 per ray).
  const auto at = [&](std::uint32_t tag) { return area.count(tag) ? area.at(tag) : -1.0; };
  EXPECT_NEAR(at(kBoxXMin), kSy * kSz, 1e-9 * kSy * kSz);
  EXPECT_NEAR(at(kBoxXMax), kSy * kSz, 1e-9 * kSy * kSz);
  EXPECT_NEAR(at(kBoxYMin), kSx * kSz, 1e-9 * kSx * kSz);
  EXPECT_NEAR(at(kBoxYMax), kSx * kSz, 1e-9 * kSx * kSz);
  EXPECT_NEAR(at(kBoxZMin), kSx * kSy, 1e-9 * kSx * kSy);
  // The top lost the slot's opening; the z-rays count lattice points outside the stadium, within
  // h^2 (P / (2h) + 1) of the exact area.
  const double h = kH;
  EXPECT_NEAR(at(kBoxZMax), kSx * kSy - kStadiumArea, h * h * (kStadiumPerimeter / (2 * h) + 1));
  // The cut: floor (the stadium) plus walls (perimeter times depth). Each grid integrates the
  // projection of the surface it sees by the midpoint rule; bound each projected patch by
  // h P_patch / 2 + h^2: the floor seen along z (the stadium), the straight walls seen along y
  // (two 20 x 5 rectangles), the round walls seen along x (two 6 x 5 rectangles) and along y
  // (four 3 x 5 rectangles, the front and back halves of each end).
  const double want = kStadiumArea + kStadiumPerimeter * kDepth;
  auto patch = [&](double perimeter) { return h * perimeter / 2 + h * h; };
  const double tol = patch(kStadiumPerimeter) + 2 * patch(2 * (kLen + kDepth)) +
                     2 * patch(2 * (2 * kR + kDepth)) + 4 * patch(2 * (kR + kDepth)) +
                     1e-4 * want;  // normal codec: |n_k| off by < 1e-4
  EXPECT_NEAR(at(slot_->tag), want, tol);
  EXPECT_LT(tol / want, 0.05);  // "a few percent"
}

TEST_F(SlotAtTenthMm, ContainsPointAtChosenPlaces) {
  const TriDexel& m = *slot_->model;
  EXPECT_TRUE(containsPoint(m, Vec3(5, 5, 5)));
  EXPECT_TRUE(containsPoint(m, Vec3(20, 15, 14)));     // under the floor
  EXPECT_FALSE(containsPoint(m, Vec3(20, 15, 17.5)));  // in the slot
  EXPECT_FALSE(containsPoint(m, Vec3(8, 15, 18)));     // in a round end (2 from its centre)
  EXPECT_TRUE(containsPoint(m, Vec3(6.5, 15, 18)));    // beyond it (3.5 from its centre)
  EXPECT_FALSE(containsPoint(m, Vec3(20, 12.5, 19.5)));
  EXPECT_TRUE(containsPoint(m, Vec3(20, 11.5, 19.5)));  // beside the slot wall
  EXPECT_FALSE(containsPoint(m, Vec3(50, 5, 5)));       // outside the lattice
  EXPECT_FALSE(containsPoint(m, Vec3(-1, 5, 5)));
  EXPECT_FALSE(containsPoint(m, Vec3(5, 5, 20.5)));
}

TEST_F(SlotAtTenthMm, ContainsPointMatchesGeometryAwayFromSurfaces) {
  const TriDexel& m = *slot_->model;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> dx(-1, kSx + 1), dy(-1, kSy + 1), dz(-1, kSz + 1);
  int checked = 0, in_slot = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 p(dx(rng), dy(rng), dz(rng));
    // Each grid answers from the ray within h / sqrt(2) of p across it: points farther than h
    // from every surface are answered right by all three.
    if (distanceToSurfaces(p) < 2 * kH) continue;
    const bool in_stock = p.x > 0 && p.x < kSx && p.y > 0 && p.y < kSy && p.z > 0 && p.z < kSz;
    const bool want = in_stock && !inSlot(p);
    in_slot += inSlot(p);
    ++checked;
    EXPECT_EQ(containsPoint(m, p), want) << p.x << ", " << p.y << ", " << p.z;
  }
  EXPECT_GT(checked, 15000);
  EXPECT_GT(in_slot, 10);
}

TEST_F(SlotAtTenthMm, DirtyChunksAreThoseAroundTheSlot) {
  // chunk_cells 48 over 400 x 300 x 200 cells.
  const ChunkFlags& flags = slot_->model->chunks();
  EXPECT_EQ(flags.dims(), glm::ivec3(9, 7, 5));
  const auto dirty = flags.dirtyChunks();
  std::set<std::tuple<int, int, int>> got;
  for (const glm::ivec3& c : dirty) got.insert({c.x, c.y, c.z});
  EXPECT_EQ(got.size(), dirty.size());
  EXPECT_EQ(flags.dirtyCount(), dirty.size());
  const int cc = flags.chunkCells();
  // Every chunk holding a lattice node inside the removed region must be marked.
  std::set<std::tuple<int, int, int>> must;
  for (int i = 60; i < 340; ++i) {
    for (int j = 110; j < 190; ++j) {
      for (int k = 140; k < 200; ++k) {
        const Vec3 node((i + 0.5) * kH, (j + 0.5) * kH, (k + 0.5) * kH);
        if (inSlot(node)) must.insert({i / cc, j / cc, k / cc});
      }
    }
  }
  EXPECT_FALSE(must.empty());
  for (const auto& c : must) {
    EXPECT_TRUE(got.count(c)) << "chunk " << std::get<0>(c) << ", " << std::get<1>(c) << ", "
                              << std::get<2>(c) << " holds slot nodes but is not marked";
  }
  // No chunk away from the slot: every marked chunk meets the node range of the slot's bounds
  // grown by two nodes (ends are marked with the nodes on either side of them) and by the mesh
  // window's halo (chunk_window.h: two nodes along a ray, one ray across).
  const int grow = 2 + std::max(kMeshHaloAlong, kMeshHaloRays);
  const auto nodeRange = [&](double lo, double hi, int& a, int& b) {
    a = static_cast<int>(std::floor(lo / kH - 0.5)) - grow;
    b = static_cast<int>(std::ceil(hi / kH - 0.5)) + grow;
  };
  int x0, x1, y0, y1, z0, z1;
  nodeRange(kX0 - kR, kX1 + kR, x0, x1);
  nodeRange(kYc - kR, kYc + kR, y0, y1);
  nodeRange(kFloorZ, kSz, z0, z1);
  for (const glm::ivec3& c : dirty) {
    const bool near = c.x * cc <= x1 && (c.x + 1) * cc - 1 >= x0 && c.y * cc <= y1 &&
                      (c.y + 1) * cc - 1 >= y0 && c.z * cc <= z1 && (c.z + 1) * cc - 1 >= z0;
    EXPECT_TRUE(near) << "chunk " << c.x << ", " << c.y << ", " << c.z << " is far from the slot";
  }
  // Here the two sets coincide: chunks 1..6 in x, 2..3 in y, 3..4 in z.
  EXPECT_EQ(got.size(), 6u * 2u * 2u);
}

TEST(ChunkFlagsClear, ClearEmptiesThem) {
  SlotModel s = cutSlot(0.2);
  ChunkFlags flags = s.model->chunks();
  ASSERT_GT(flags.dirtyCount(), 0u);
  flags.clear();
  EXPECT_EQ(flags.dirtyCount(), 0u);
  EXPECT_TRUE(flags.dirtyChunks().empty());
  for (int z = 0; z < flags.dims().z; ++z) {
    for (int y = 0; y < flags.dims().y; ++y) {
      for (int x = 0; x < flags.dims().x; ++x) EXPECT_FALSE(flags.dirty({x, y, z}));
    }
  }
  // Cutting again where the material is already gone changes no dexel and marks nothing.
  const PlacedMove again{&s.tool, rotationFromZ(Vec3(0, 0, 1)), Vec3(kX0 + 1, kYc, kFloorZ + 1),
                         Vec3(kX1 - 1, kYc, kFloorZ + 1), s.tag};
  const CutStats st = Cutter().cut(*s.model, std::span(&again, 1));
  EXPECT_EQ(st.interval_updates, 0u);
  EXPECT_EQ(flags.dirtyCount(), 0u);
}

TEST_F(SlotAtTenthMm, CutRecords) {
  const TriDexel& m = *slot_->model;
  EXPECT_EQ(slot_->tag, static_cast<std::uint32_t>(kFirstCutTag));
  const CutRecord* r = m.cutRecord(slot_->tag);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->tool_id, 3u);
  EXPECT_EQ(r->tooth_id, 0u);
  EXPECT_EQ(r->process, 0u);
  EXPECT_EQ(r->first_move, 1u);
  EXPECT_EQ(r->last_move, 1u);
  EXPECT_EQ(m.cutRecords().size(), 1u);
  for (std::uint32_t tag = kNoTag; tag < kFirstCutTag; ++tag) EXPECT_EQ(m.cutRecord(tag), nullptr);
  EXPECT_EQ(m.cutRecord(kFirstCutTag + 1), nullptr);
  EXPECT_EQ(m.cutRecord(0xFFFFFFFFu), nullptr);
  // The floor's dexel ends carry the tag: the z-ray under the slot's middle ends at z = 15.
  const GridFrame& f = m.frame();
  const DexelGrid& gz = m.grid(2);
  DexelGrid::Scratch scratch;
  const auto ray = gz.ray(200, 150, scratch);  // node (20.05, 15.05)
  ASSERT_EQ(ray.size(), 1u);
  EXPECT_EQ(ray[0].hi.tag, slot_->tag);
  EXPECT_NEAR(f.position(2, ray[0].hi.pos), kFloorZ, f.quantum_mm.z);
  EXPECT_EQ(ray[0].lo.tag, static_cast<std::uint32_t>(kBoxZMin));
}

TEST(CutRecordsMany, TagsCountUp) {
  TriDexelSettings settings;
  settings.resolution_mm = 1.0;
  auto m = TriDexel::create(Stock{BoxShape{Vec3(0), Vec3(4)}}, settings);
  ASSERT_TRUE(m.ok());
  for (std::uint32_t i = 0; i < 5; ++i) {
    EXPECT_EQ(m->addCutRecord({10 + i, i, 2, i, i + 1}), kFirstCutTag + i);
  }
  for (std::uint32_t i = 0; i < 5; ++i) {
    const CutRecord* r = m->cutRecord(kFirstCutTag + i);
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(r->tool_id, 10 + i);
    EXPECT_EQ(r->last_move, i + 1);
  }
  EXPECT_EQ(m->cutRecord(kFirstCutTag + 5), nullptr);
}

}  // namespace
}  // namespace dextwin::sim
