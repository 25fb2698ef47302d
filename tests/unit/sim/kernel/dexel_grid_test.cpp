// DexelGrid: interval subtraction on the rays of a box stock — splits, trims, whole intervals,
// spans that only touch, hundreds of holes in one ray across block capacity classes, emptied rays,
// pristine rays, memory accounting — and a randomized comparison with a plain interval model.
#include "dextwin/sim/kernel/dexel_grid.h"

#include "dextwin/sim/kernel/normal_codec.h"
#include "dextwin/sim/kernel/tri_dexel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

namespace dextwin::sim {
namespace {

// A lattice over [0, 16]^3 mm with h = 1: 16 cells a side, rays of 16 mm, so the fixed-point step
// is the smallest power of two with 16 / step <= 2^32 - 1, which is 2^-27 (16 * 2^27 = 2^31).
constexpr int kQuantumLog2 = -27;
// The stock box [4, 12]^3 mm in lattice-local coordinates: rays through nodes 4.5 ... 11.5
// (indices 4 ... 11) cross it.
constexpr int kFirstInside = 4, kLastInside = 11;

// Fixed-point position of `mm` along a ray, computed independently of GridFrame.
std::uint32_t q(double mm) {
  return static_cast<std::uint32_t>(std::ldexp(mm, -kQuantumLog2));
}

GridFrame latticeFrame() {
  auto frame = GridFrame::fit({Vec3(0.0), Vec3(16.0)}, 1.0, Vec3(0.0), 1u << 20);
  EXPECT_TRUE(frame.ok());
  return *frame;
}

Stock boxStock() {
  return Stock{BoxShape{Vec3(4.0), Vec3(12.0)}};
}

std::vector<DexelInterval> rayOf(const DexelGrid& g, int iu, int iv) {
  DexelGrid::Scratch scratch;
  const auto span = g.ray(iu, iv, scratch);
  return {span.begin(), span.end()};
}

// The stock's own ends on a ray of grid k (independent of the grid: the box faces).
DexelEnd stockLo(int k) {
  return {q(4.0), encodeNormal(-axisVector(k)), static_cast<std::uint32_t>(kBoxXMin + 2 * k)};
}
DexelEnd stockHi(int k) {
  return {q(12.0), encodeNormal(axisVector(k)), static_cast<std::uint32_t>(kBoxXMax + 2 * k)};
}

// Arbitrary normal codes: the grid stores what it is given.
constexpr std::uint32_t kN0 = 0x12345678u, kN1 = 0x0BADF00Du;
constexpr std::uint32_t kTag = kFirstCutTag + 3;

class DexelGridTest : public ::testing::Test {
 protected:
  GridFrame frame_ = latticeFrame();
  Stock stock_ = boxStock();
  DexelGrid grid_{2, frame_, stock_};  // rays along z, indexed by (x, y)
};

TEST_F(DexelGridTest, FrameAndPristineRays) {
  EXPECT_EQ(frame_.cells, glm::ivec3(16));
  EXPECT_EQ(frame_.quantum_mm, Vec3(std::ldexp(1.0, kQuantumLog2)));
  EXPECT_EQ(grid_.countU(), 16);
  EXPECT_EQ(grid_.countV(), 16);
  EXPECT_EQ(grid_.rayCount(), 256u);
  EXPECT_EQ(grid_.storedIntervals(), 0u);
  int with_stock = 0;
  for (int iv = 0; iv < 16; ++iv) {
    for (int iu = 0; iu < 16; ++iu) {
      EXPECT_TRUE(grid_.pristine(iu, iv));
      const auto r = rayOf(grid_, iu, iv);
      const bool inside =
          iu >= kFirstInside && iu <= kLastInside && iv >= kFirstInside && iv <= kLastInside;
      ASSERT_EQ(r.size(), inside ? 1u : 0u) << iu << ", " << iv;
      if (inside) {
        ++with_stock;
        EXPECT_EQ(r[0].lo, stockLo(2));
        EXPECT_EQ(r[0].hi, stockHi(2));
      }
    }
  }
  EXPECT_EQ(with_stock, 64);
  EXPECT_EQ(grid_.rayPoint(5, 7), Vec3(5.5, 7.5, 0.0));
}

TEST_F(DexelGridTest, RemovingFromTheMiddleSplitsTheInterval) {
  const std::size_t bytes_before = grid_.bytes();
  ASSERT_TRUE(grid_.subtract(6, 9, q(6.0), q(8.5), kN0, kN1, kTag));
  EXPECT_FALSE(grid_.pristine(6, 9));
  const auto r = rayOf(grid_, 6, 9);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].lo, stockLo(2));
  EXPECT_EQ(r[0].hi, (DexelEnd{q(6.0), kN0, kTag}));
  EXPECT_EQ(r[1].lo, (DexelEnd{q(8.5), kN1, kTag}));
  EXPECT_EQ(r[1].hi, stockHi(2));
  EXPECT_EQ(grid_.storedIntervals(), 2u);
  EXPECT_GE(grid_.bytes(), bytes_before + 2 * sizeof(DexelInterval));
  // Neighbours untouched.
  EXPECT_TRUE(grid_.pristine(5, 9));
  EXPECT_TRUE(grid_.pristine(7, 9));
  EXPECT_TRUE(grid_.pristine(6, 8));
  EXPECT_EQ(rayOf(grid_, 7, 9).size(), 1u);
}

TEST_F(DexelGridTest, TrimmingEitherEnd) {
  // From below the stock into it: the lower end moves up to q1.
  ASSERT_TRUE(grid_.subtract(4, 4, q(1.0), q(6.0), kN0, kN1, kTag));
  auto r = rayOf(grid_, 4, 4);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].lo, (DexelEnd{q(6.0), kN1, kTag}));
  EXPECT_EQ(r[0].hi, stockHi(2));
  // Starting exactly at the stock's end trims the same way.
  ASSERT_TRUE(grid_.subtract(5, 4, q(4.0), q(6.0), kN0, kN1, kTag));
  r = rayOf(grid_, 5, 4);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].lo, (DexelEnd{q(6.0), kN1, kTag}));
  EXPECT_EQ(r[0].hi, stockHi(2));
  // From inside the stock to beyond it: the upper end moves down to q0.
  ASSERT_TRUE(grid_.subtract(11, 11, q(10.0), q(16.0), kN0, kN1, kTag));
  r = rayOf(grid_, 11, 11);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].lo, stockLo(2));
  EXPECT_EQ(r[0].hi, (DexelEnd{q(10.0), kN0, kTag}));
  ASSERT_TRUE(grid_.subtract(11, 10, q(10.0), q(12.0), kN0, kN1, kTag));
  r = rayOf(grid_, 11, 10);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].hi, (DexelEnd{q(10.0), kN0, kTag}));
  // Trimming a stored ray again from both sides.
  ASSERT_TRUE(grid_.subtract(4, 4, q(5.0), q(7.0), kN0 + 1, kN1 + 1, kTag + 1));
  ASSERT_TRUE(grid_.subtract(4, 4, q(11.0), q(13.0), kN0 + 2, kN1 + 2, kTag + 2));
  r = rayOf(grid_, 4, 4);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].lo, (DexelEnd{q(7.0), kN1 + 1, kTag + 1}));
  EXPECT_EQ(r[0].hi, (DexelEnd{q(11.0), kN0 + 2, kTag + 2}));
  EXPECT_EQ(grid_.storedIntervals(), 4u);
}

TEST_F(DexelGridTest, RemovingWholeIntervals) {
  // Three intervals: [4, 6] [7, 9] [10, 12].
  ASSERT_TRUE(grid_.subtract(8, 8, q(6.0), q(7.0), kN0, kN1, kTag));
  ASSERT_TRUE(grid_.subtract(8, 8, q(9.0), q(10.0), kN0, kN1, kTag));
  ASSERT_EQ(rayOf(grid_, 8, 8).size(), 3u);
  // Exactly the middle one's extent: it goes, the others keep their ends.
  ASSERT_TRUE(grid_.subtract(8, 8, q(7.0), q(9.0), kN0 + 5, kN1 + 5, kTag + 5));
  auto r = rayOf(grid_, 8, 8);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].lo, stockLo(2));
  EXPECT_EQ(r[0].hi, (DexelEnd{q(6.0), kN0, kTag}));
  EXPECT_EQ(r[1].lo, (DexelEnd{q(10.0), kN1, kTag}));
  EXPECT_EQ(r[1].hi, stockHi(2));
  // A span over one whole interval and part of the next.
  ASSERT_TRUE(grid_.subtract(8, 8, q(3.0), q(11.0), kN0 + 6, kN1 + 6, kTag + 6));
  r = rayOf(grid_, 8, 8);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].lo, (DexelEnd{q(11.0), kN1 + 6, kTag + 6}));
  EXPECT_EQ(r[0].hi, stockHi(2));

  // Four intervals, then one span from inside the first to inside the last.
  for (double a : {5.0, 7.0, 9.0}) ASSERT_TRUE(grid_.subtract(9, 8, q(a), q(a + 1), 1, 2, kTag));
  ASSERT_EQ(rayOf(grid_, 9, 8).size(), 4u);
  ASSERT_TRUE(grid_.subtract(9, 8, q(4.5), q(11.5), kN0, kN1, kTag + 7));
  r = rayOf(grid_, 9, 8);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].lo, stockLo(2));
  EXPECT_EQ(r[0].hi, (DexelEnd{q(4.5), kN0, kTag + 7}));
  EXPECT_EQ(r[1].lo, (DexelEnd{q(11.5), kN1, kTag + 7}));
  EXPECT_EQ(r[1].hi, stockHi(2));
}

TEST_F(DexelGridTest, SpansThatOnlyTouchChangeNothing) {
  const std::size_t bytes_before = grid_.bytes();
  // Pristine ray: spans ending at the stock's lower end or starting at its upper end.
  EXPECT_FALSE(grid_.subtract(6, 6, q(1.0), q(4.0), kN0, kN1, kTag));
  EXPECT_FALSE(grid_.subtract(6, 6, q(12.0), q(16.0), kN0, kN1, kTag));
  EXPECT_FALSE(grid_.subtract(6, 6, 0, q(2.0), kN0, kN1, kTag));
  EXPECT_TRUE(grid_.pristine(6, 6));
  EXPECT_EQ(grid_.bytes(), bytes_before);
  EXPECT_EQ(grid_.storedIntervals(), 0u);
  // Stored ray with a gap (6, 8): the gap itself, and spans inside it.
  ASSERT_TRUE(grid_.subtract(6, 6, q(6.0), q(8.0), kN0, kN1, kTag));
  const auto before = rayOf(grid_, 6, 6);
  EXPECT_FALSE(grid_.subtract(6, 6, q(6.0), q(8.0), 1, 2, kTag + 1));
  EXPECT_FALSE(grid_.subtract(6, 6, q(6.5), q(7.5), 1, 2, kTag + 1));
  EXPECT_FALSE(grid_.subtract(6, 6, q(6.0), q(6.0) + 1, 1, 2, kTag + 1));
  EXPECT_FALSE(grid_.subtract(6, 6, q(8.0) - 1, q(8.0), 1, 2, kTag + 1));
  EXPECT_FALSE(grid_.subtract(6, 6, q(1.0), q(4.0), 1, 2, kTag + 1));
  EXPECT_FALSE(grid_.subtract(6, 6, q(12.0), q(13.0), 1, 2, kTag + 1));
  EXPECT_EQ(rayOf(grid_, 6, 6), before);
  // One quantum into material does change it.
  EXPECT_TRUE(grid_.subtract(6, 6, q(8.0) - 1, q(8.0) + 1, 1, 2, kTag + 1));
  const auto after = rayOf(grid_, 6, 6);
  ASSERT_EQ(after.size(), 2u);
  EXPECT_EQ(after[1].lo, (DexelEnd{q(8.0) + 1, 2, kTag + 1}));
}

TEST_F(DexelGridTest, EmptyingARayThenSubtractingAgain) {
  ASSERT_TRUE(grid_.subtract(7, 5, q(2.0), q(14.0), kN0, kN1, kTag));
  EXPECT_FALSE(grid_.pristine(7, 5));  // emptied is not pristine: it must not read as stock
  EXPECT_TRUE(rayOf(grid_, 7, 5).empty());
  EXPECT_EQ(grid_.storedIntervals(), 0u);
  EXPECT_FALSE(grid_.subtract(7, 5, q(2.0), q(14.0), kN0, kN1, kTag));
  EXPECT_FALSE(grid_.subtract(7, 5, q(5.0), q(6.0), kN0, kN1, kTag));
  EXPECT_TRUE(rayOf(grid_, 7, 5).empty());

  // A stored ray emptied piece by piece; its block goes back to the row's pool and is reused by a
  // neighbour in the same row without disturbing either.
  ASSERT_TRUE(grid_.subtract(8, 5, q(7.0), q(8.0), kN0, kN1, kTag));
  ASSERT_TRUE(grid_.subtract(8, 5, q(3.0), q(7.5), kN0, kN1, kTag));
  ASSERT_EQ(rayOf(grid_, 8, 5).size(), 1u);
  ASSERT_TRUE(grid_.subtract(8, 5, q(7.5), q(13.0), kN0, kN1, kTag));
  EXPECT_TRUE(rayOf(grid_, 8, 5).empty());
  const std::size_t bytes_emptied = grid_.bytes();
  ASSERT_TRUE(grid_.subtract(9, 5, q(7.0), q(8.0), kN0, kN1, kTag));
  EXPECT_EQ(grid_.bytes(), bytes_emptied);  // the freed two-interval block was reused
  EXPECT_TRUE(rayOf(grid_, 8, 5).empty());
  EXPECT_EQ(rayOf(grid_, 9, 5).size(), 2u);
  EXPECT_FALSE(grid_.subtract(8, 5, q(4.0), q(12.0), kN0, kN1, kTag));
  EXPECT_EQ(grid_.storedIntervals(), 2u);
}

TEST_F(DexelGridTest, PristineRaysStayPristineWhenTheCutMissesTheStock) {
  const std::size_t bytes_before = grid_.bytes();
  // Outside the stock across the ray: nothing to cut, whatever the span.
  EXPECT_FALSE(grid_.subtract(0, 0, 0, q(16.0), kN0, kN1, kTag));
  EXPECT_FALSE(grid_.subtract(12, 8, q(5.0), q(6.0), kN0, kN1, kTag));
  EXPECT_FALSE(grid_.subtract(8, 3, q(5.0), q(6.0), kN0, kN1, kTag));
  // Inside across, but the span misses the stock along the ray.
  EXPECT_FALSE(grid_.subtract(8, 8, q(0.5), q(3.5), kN0, kN1, kTag));
  EXPECT_FALSE(grid_.subtract(8, 8, q(12.5), q(15.5), kN0, kN1, kTag));
  for (auto [iu, iv] : {std::pair{0, 0}, {12, 8}, {8, 3}, {8, 8}}) {
    EXPECT_TRUE(grid_.pristine(iu, iv)) << iu << ", " << iv;
  }
  EXPECT_EQ(rayOf(grid_, 8, 8), (std::vector<DexelInterval>{{stockLo(2), stockHi(2)}}));
  EXPECT_EQ(grid_.bytes(), bytes_before);
  EXPECT_EQ(grid_.storedIntervals(), 0u);
}

// 300 holes in one ray, made in shuffled order: the ray grows through the capacity classes
// 2, 4, ..., 512 and its 301 intervals stay sorted with the right ends.
TEST_F(DexelGridTest, ThreeHundredHolesInOneRay) {
  constexpr int kHoles = 300;
  const std::uint32_t lo = q(4.0), hi = q(12.0);
  const std::uint32_t step = (hi - lo) / (kHoles + 1);
  const std::uint32_t width = step / 3;
  std::vector<int> order(kHoles);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(7);
  std::shuffle(order.begin(), order.end(), rng);
  const std::size_t bytes_before = grid_.bytes();
  auto holeStart = [&](int i) { return lo + static_cast<std::uint32_t>(i + 1) * step; };
  auto holeTag = [](int i) { return static_cast<std::uint32_t>(kFirstCutTag + i); };
  // A neighbour in the same row shares the row's pool: it must survive the moves.
  ASSERT_TRUE(grid_.subtract(6, 9, q(6.0), q(7.0), kN0, kN1, kTag));
  int made = 0;
  for (int i : order) {
    ASSERT_TRUE(
        grid_.subtract(5, 9, holeStart(i), holeStart(i) + width, 2u * i, 2u * i + 1, holeTag(i)));
    ++made;
    const auto r = rayOf(grid_, 5, 9);
    ASSERT_EQ(r.size(), static_cast<std::size_t>(made + 1));
    for (std::size_t j = 0; j < r.size(); ++j) {
      ASSERT_LT(r[j].lo.pos, r[j].hi.pos) << "after " << made << " holes, interval " << j;
      if (j > 0) {
        ASSERT_LT(r[j - 1].hi.pos, r[j].lo.pos) << "after " << made << " holes";
      }
    }
  }
  // Exact ends: interval j runs from the end of hole j - 1 to the start of hole j.
  const auto r = rayOf(grid_, 5, 9);
  ASSERT_EQ(r.size(), static_cast<std::size_t>(kHoles + 1));
  EXPECT_EQ(r.front().lo, stockLo(2));
  EXPECT_EQ(r.back().hi, stockHi(2));
  for (int j = 0; j < kHoles; ++j) {
    const auto uj = static_cast<std::uint32_t>(j);
    EXPECT_EQ(r[j].hi, (DexelEnd{holeStart(j), 2u * uj, holeTag(j)})) << j;
    EXPECT_EQ(r[j + 1].lo, (DexelEnd{holeStart(j) + width, 2u * uj + 1, holeTag(j)})) << j;
  }
  EXPECT_EQ(grid_.storedIntervals(), static_cast<std::size_t>(kHoles + 1 + 2));
  // The ray's block now holds at least 301 intervals (capacity 512).
  EXPECT_GE(grid_.bytes(), bytes_before + 512 * sizeof(DexelInterval));
  const auto neighbour = rayOf(grid_, 6, 9);
  ASSERT_EQ(neighbour.size(), 2u);
  EXPECT_EQ(neighbour[0].hi, (DexelEnd{q(6.0), kN0, kTag}));
  EXPECT_EQ(neighbour[1].lo, (DexelEnd{q(7.0), kN1, kTag}));

  // One span from inside interval 100 to inside interval 200 removes intervals 101 ... 199.
  ASSERT_TRUE(grid_.subtract(5, 9, holeStart(100) - 5, holeStart(199) + width + 5, 7, 8, kTag));
  const auto cut = rayOf(grid_, 5, 9);
  ASSERT_EQ(cut.size(), static_cast<std::size_t>(kHoles + 1 - 99));
  EXPECT_EQ(cut[100].lo, (DexelEnd{holeStart(99) + width, 199, holeTag(99)}));
  EXPECT_EQ(cut[100].hi, (DexelEnd{holeStart(100) - 5, 7, kTag}));
  EXPECT_EQ(cut[101].lo, (DexelEnd{holeStart(199) + width + 5, 8, kTag}));
  EXPECT_EQ(cut[101].hi, (DexelEnd{holeStart(200), 400, holeTag(200)}));
  EXPECT_EQ(cut[102].lo, (DexelEnd{holeStart(200) + width, 401, holeTag(200)}));
  // Then everything.
  ASSERT_TRUE(grid_.subtract(5, 9, 0, q(16.0), 0, 0, kTag));
  EXPECT_TRUE(rayOf(grid_, 5, 9).empty());
  EXPECT_EQ(grid_.storedIntervals(), 2u);
}

// Rays materialise one block each: bytes() grows with them and storedIntervals() counts only
// stored rays' intervals.
TEST_F(DexelGridTest, BytesAndStoredIntervalsAcrossManyRays) {
  const std::size_t bytes0 = grid_.bytes();
  EXPECT_GE(bytes0, grid_.rayCount() * 8);  // one 8-byte slot per ray
  std::size_t expected_intervals = 0;
  for (int iv = kFirstInside; iv <= kLastInside; ++iv) {
    for (int iu = kFirstInside; iu <= kLastInside; ++iu) {
      const bool split = (iu + iv) % 2 == 0;
      ASSERT_TRUE(grid_.subtract(iu, iv, q(split ? 6.0 : 2.0), q(8.0), kN0, kN1, kTag));
      expected_intervals += split ? 2 : 1;
      EXPECT_EQ(grid_.storedIntervals(), expected_intervals);
    }
  }
  // 64 rays, each holding a block of at least one interval.
  EXPECT_GE(grid_.bytes(), bytes0 + 64 * sizeof(DexelInterval));
}

// Every pristine ray of a box grid (computed once per grid) is the quantised Stock::raySpans of
// that ray, including boxes whose faces sit exactly on lattice nodes (half-open across the ray).
TEST(DexelGridBox, PristineRaysMatchTheStockOnEveryRay) {
  const GridFrame frame = latticeFrame();
  DexelGrid::Scratch scratch;
  int rays_with_stock = 0;
  for (const BoxShape& box : {BoxShape{Vec3(4.5), Vec3(11.5)}, BoxShape{Vec3(4.0), Vec3(12.0)},
                              BoxShape{Vec3(0.25, 3.5, 2.0), Vec3(15.5, 4.5, 16.0)},
                              BoxShape{Vec3(-1.0), Vec3(20.0)}, BoxShape{Vec3(4.6), Vec3(4.9)}}) {
    const Stock stock{box};
    for (int k = 0; k < 3; ++k) {
      const DexelGrid g(k, frame, stock);
      for (int iv = 0; iv < g.countV(); ++iv) {
        for (int iu = 0; iu < g.countU(); ++iu) {
          StockSpan s[2];
          const int n = stock.raySpans(k, g.rayPoint(iu, iv), s);
          const auto r = g.ray(iu, iv, scratch);
          ASSERT_EQ(r.size(), static_cast<std::size_t>(n))
              << "axis " << k << " ray " << iu << ", " << iv;
          if (n == 1) {
            ++rays_with_stock;
            EXPECT_EQ(r[0].lo.pos, frame.quantize(k, s[0].t0));
            EXPECT_EQ(r[0].hi.pos, frame.quantize(k, s[0].t1));
            EXPECT_EQ(r[0].lo.tag, s[0].tag0);
            EXPECT_EQ(r[0].hi.tag, s[0].tag1);
          }
        }
      }
    }
  }
  // Box 1: nodes 4.5 ... 10.5 (7 a side, the max face excluded); box 2: 8 a side; box 3: 15 x 1,
  // 1 x 14 and 14 x 15 (x, y, z); box 4: all 16 x 16; box 5: none.
  EXPECT_EQ(rays_with_stock, 3 * 49 + 3 * 64 + (1 * 14 + 14 * 15 + 15 * 1) + 3 * 256);
}

// A box whose faces sit on lattice nodes at a spacing that is not a power of two (node
// coordinates are then rounded): the grid's shortcut for boxes must agree with raySpans.
TEST(DexelGridBox, FacesOnNodesAtDecimalSpacing) {
  auto frame_or = GridFrame::fit({Vec3(0.0), Vec3(3.0)}, 0.1, Vec3(0.0), 1u << 20);
  ASSERT_TRUE(frame_or.ok());
  const GridFrame& frame = *frame_or;
  {
    // The smallest case: the box's min x face is node 1 (0.15000000000000002); the z-rays of
    // column x = node 1 lie on that face, inside by the half-open rule.
    const Stock stock{BoxShape{Vec3(frame.node(1), 0.0, 0.0), Vec3(3.0)}};
    const DexelGrid g(2, frame, stock);
    DexelGrid::Scratch scratch;
    StockSpan s[2];
    ASSERT_EQ(stock.raySpans(2, g.rayPoint(1, 5), s), 1);
    EXPECT_EQ(g.ray(1, 5, scratch).size(), 1u) << "ray on the box's min face";
    EXPECT_EQ(g.ray(0, 5, scratch).size(), 0u);
    EXPECT_EQ(g.ray(2, 5, scratch).size(), 1u);
  }
  DexelGrid::Scratch scratch;
  int compared = 0, mismatches = 0;
  for (int lo = 0; lo < 30; lo += 3) {
    for (int hi = lo + 1; hi < 30; hi += 4) {
      const Vec3 mn(frame.node(lo), frame.node(lo + 1), frame.node(std::min(29, lo + 2)));
      const Vec3 mx(frame.node(hi), frame.node(std::min(29, hi + 1)), 2.95);
      if (!(mn.x < mx.x && mn.y < mx.y && mn.z < mx.z)) continue;
      const Stock stock{BoxShape{mn, mx}};
      for (int k = 0; k < 3; ++k) {
        const DexelGrid g(k, frame, stock);
        for (int iv = 0; iv < g.countV(); ++iv) {
          for (int iu = 0; iu < g.countU(); ++iu) {
            StockSpan s[2];
            const int n = stock.raySpans(k, g.rayPoint(iu, iv), s);
            ++compared;
            if (g.ray(iu, iv, scratch).size() != static_cast<std::size_t>(n) && ++mismatches <= 3) {
              ADD_FAILURE() << "box from node " << lo << " to node " << hi << ", axis " << k
                            << ", ray " << iu << ", " << iv << ": the stock has " << n
                            << " span(s), the pristine ray " << g.ray(iu, iv, scratch).size();
            }
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 10000);
  EXPECT_EQ(mismatches, 0) << "of " << compared << " rays";
}

// The grids of a TriDexel over a box stock start pristine, hold the box's interval on each ray,
// and cost a slot per ray.
TEST(DexelGridBox, ThroughTriDexelCreate) {
  TriDexelSettings settings;
  settings.resolution_mm = 0.5;
  auto model = TriDexel::create(Stock{BoxShape{Vec3(-1, 2, 0), Vec3(3, 5, 1)}}, settings);
  ASSERT_TRUE(model.ok());
  const GridFrame& f = model->frame();
  EXPECT_EQ(f.cells, glm::ivec3(8, 6, 2));
  for (int k = 0; k < 3; ++k) {
    const DexelGrid& g = model->grid(k);
    EXPECT_EQ(g.axis(), k);
    EXPECT_EQ(g.storedIntervals(), 0u);
    DexelGrid::Scratch scratch;
    for (int iv = 0; iv < g.countV(); ++iv) {
      for (int iu = 0; iu < g.countU(); ++iu) {
        const auto r = g.ray(iu, iv, scratch);
        ASSERT_EQ(r.size(), 1u);
        EXPECT_EQ(r[0].lo.pos, 0u);
        EXPECT_NEAR(f.position(k, r[0].hi.pos), f.rayLength(k), f.quantum_mm[k]);
      }
    }
  }
  EXPECT_EQ(model->dexelCount(), 6u * 2 + 2 * 8 + 8 * 6);
}

// ---------------------------------------------------------------------------------------------
// Randomized: ~2000 subtractions over a few rays against a plain model of interval subtraction.

struct ModelEnd {
  std::uint32_t pos, normal, tag;
};
// A ray as sorted (lo, hi) positions with the ends' normal and tag alongside.
struct ModelRay {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> spans;
  std::vector<std::pair<ModelEnd, ModelEnd>> ends;
};

// Keeps, of each interval, the part below q0 and the part above q1; returns whether anything
// changed.
bool modelSubtract(ModelRay& ray, std::uint32_t q0, std::uint32_t q1, std::uint32_t n0,
                   std::uint32_t n1, std::uint32_t tag) {
  ModelRay out;
  for (std::size_t i = 0; i < ray.spans.size(); ++i) {
    const auto [lo, hi] = ray.spans[i];
    const auto [lo_end, hi_end] = ray.ends[i];
    const std::uint32_t below_hi = std::min(hi, q0);
    if (lo < below_hi) {
      out.spans.emplace_back(lo, below_hi);
      out.ends.emplace_back(lo_end, below_hi == hi ? hi_end : ModelEnd{q0, n0, tag});
    }
    const std::uint32_t above_lo = std::max(lo, q1);
    if (above_lo < hi) {
      out.spans.emplace_back(above_lo, hi);
      out.ends.emplace_back(above_lo == lo ? lo_end : ModelEnd{q1, n1, tag}, hi_end);
    }
  }
  const bool changed = out.spans != ray.spans;
  ray = std::move(out);
  return changed;
}

TEST(DexelGridRandom, MatchesIntervalModel) {
  const GridFrame frame = latticeFrame();
  for (int k = 0; k < 3; ++k) {
    DexelGrid grid(k, frame, boxStock());
    // Rays in one row (shared pool), another row, and one outside the stock.
    const std::vector<std::pair<int, int>> rays = {{5, 6}, {6, 6}, {10, 6}, {7, 9}, {1, 2}};
    std::vector<ModelRay> model(rays.size());
    for (std::size_t r = 0; r < rays.size(); ++r) {
      const bool inside = rays[r].first >= kFirstInside && rays[r].first <= kLastInside &&
                          rays[r].second >= kFirstInside && rays[r].second <= kLastInside;
      if (inside) {
        model[r].spans = {{q(4.0), q(12.0)}};
        const DexelEnd a = stockLo(k), b = stockHi(k);
        model[r].ends = {{{a.pos, a.normal, a.tag}, {b.pos, b.normal, b.tag}}};
      }
    }
    std::mt19937 rng(1234u + static_cast<unsigned>(k));
    // Positions on a coarse lattice (so ends coincide often) or anywhere on the ray.
    const std::uint32_t coarse = q(0.25);
    auto position = [&]() -> std::uint32_t {
      if (rng() % 2 == 0) return coarse * static_cast<std::uint32_t>(8 + rng() % 41);  // [2, 12]
      return std::uniform_int_distribution<std::uint32_t>(q(3.0), q(13.0))(rng);
    };
    int changed = 0, unchanged = 0, emptied = 0;
    std::size_t max_count = 0;
    for (int op = 0; op < 2000; ++op) {
      std::size_t r = rng() % rays.size();
      std::uint32_t a = position(), b;
      // Mostly short spans (many splits), sometimes long ones (whole intervals); about a third
      // of each ray is gone by the end.
      if (rng() % 200 == 0) {
        b = a + std::uniform_int_distribution<std::uint32_t>(q(0.1), q(1.0))(rng);
      } else {
        b = a + 1 + std::uniform_int_distribution<std::uint32_t>(0, q(0.01))(rng);
      }
      if (op == 1500) {  // empty one ray, then keep cutting it
        r = 0;
        a = q(3.0);
        b = q(13.0);
      }
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      const auto tag = static_cast<std::uint32_t>(kFirstCutTag + op);
      const auto n0 = static_cast<std::uint32_t>(rng());
      const auto n1 = static_cast<std::uint32_t>(rng());
      const bool want = modelSubtract(model[r], a, b, n0, n1, tag);
      const bool was_pristine = grid.pristine(rays[r].first, rays[r].second);
      ASSERT_EQ(grid.subtract(rays[r].first, rays[r].second, a, b, n0, n1, tag), want)
          << "axis " << k << " op " << op;
      want ? ++changed : ++unchanged;
      if (was_pristine && !want) {
        EXPECT_TRUE(grid.pristine(rays[r].first, rays[r].second));
      }
      if (want && model[r].spans.empty()) ++emptied;
      // Compare every ray after every operation.
      std::size_t stored = 0;
      for (std::size_t s = 0; s < rays.size(); ++s) {
        const auto got = rayOf(grid, rays[s].first, rays[s].second);
        ASSERT_EQ(got.size(), model[s].spans.size())
            << "axis " << k << " op " << op << " ray " << s;
        for (std::size_t i = 0; i < got.size(); ++i) {
          const auto& [lo_end, hi_end] = model[s].ends[i];
          ASSERT_EQ(got[i].lo, (DexelEnd{lo_end.pos, lo_end.normal, lo_end.tag}))
              << "axis " << k << " op " << op << " ray " << s << " interval " << i;
          ASSERT_EQ(got[i].hi, (DexelEnd{hi_end.pos, hi_end.normal, hi_end.tag}))
              << "axis " << k << " op " << op << " ray " << s << " interval " << i;
        }
        if (!grid.pristine(rays[s].first, rays[s].second)) stored += got.size();
        max_count = std::max(max_count, got.size());
      }
      ASSERT_EQ(grid.storedIntervals(), stored) << "axis " << k << " op " << op;
    }
    // The run exercised both outcomes and grew rays past a few capacity classes.
    EXPECT_GT(changed, 500) << "axis " << k;
    EXPECT_GT(unchanged, 50) << "axis " << k;
    EXPECT_GT(max_count, 64u) << "axis " << k;
    EXPECT_GE(emptied, 1) << "axis " << k;
    EXPECT_TRUE(grid.pristine(1, 2));
    EXPECT_TRUE(model[0].spans.empty());
  }
}

}  // namespace
}  // namespace dextwin::sim
