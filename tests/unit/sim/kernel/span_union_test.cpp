// SpanUnion (span_union.h): subtracting each ray's merged spans gives the same rays, end by end
// (position, normal, tag), as subtracting the spans one after another — on random runs of spans
// with ties and touching ends, and through the Cutter on pockets, ball passes and tilted tools of
// several tools.
#include "span_union.h"

#include "dextwin/sim/kernel/cutter.h"
#include "dextwin/sim/kernel/dexel_grid.h"
#include "dextwin/sim/kernel/tool.h"
#include "dextwin/sim/kernel/tri_dexel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <span>
#include <vector>

namespace dextwin::sim {
namespace {

std::vector<DexelInterval> rayOf(const DexelGrid& g, int iu, int iv) {
  DexelGrid::Scratch scratch;
  const auto span = g.ray(iu, iv, scratch);
  return {span.begin(), span.end()};
}

// Every ray of every grid, end by end.
void expectSameRays(const TriDexel& a, const TriDexel& b) {
  for (int k = 0; k < 3; ++k) {
    const DexelGrid& ga = a.grid(k);
    const DexelGrid& gb = b.grid(k);
    int differing = 0;
    for (int iv = 0; iv < ga.countV(); ++iv) {
      for (int iu = 0; iu < ga.countU(); ++iu) {
        if (rayOf(ga, iu, iv) != rayOf(gb, iu, iv) && ++differing <= 3) {
          ADD_FAILURE() << "grid " << k << " ray (" << iu << ", " << iv << ") differs";
        }
      }
    }
    EXPECT_EQ(differing, 0) << "grid " << k;
  }
}

// Random runs on a box [2, 62] x [2, 62] x [2, 14] in a lattice over [0, 64]^2 x [0, 16] at
// h = 1, rays along z: each row gets `runs` runs of width_lo to width_hi rays, with spans whose
// ends lie on a 0.5 mm grid (so that ends tie and touch often), each with its own normals and
// tag. Returns how many rays had their union in more than one call (more than kInline disjoint
// spans at once).
int expectMergedRunsSubtractInTurn(int runs, int width_lo, int width_hi) {
  auto frame = GridFrame::fit({Vec3(0.0), Vec3(64.0, 64.0, 16.0)}, 1.0, Vec3(0.0), 1u << 20);
  EXPECT_TRUE(frame.ok());
  const Stock stock{BoxShape{Vec3(2.0), Vec3(62.0, 62.0, 14.0)}};
  DexelGrid in_turn(2, *frame, stock), merged(2, *frame, stock);
  std::mt19937 rng(20261224 + width_hi);
  const int nu = in_turn.countU();
  std::uniform_int_distribution<int> first(0, nu - 1), width(width_lo, width_hi), end(0, 32),
      length(1, 6);
  SpanUnion spans(nu);
  std::uint32_t serial = 0;
  int repeated = 0;
  for (int iv = 0; iv < in_turn.countV(); ++iv) {
    for (int r = 0; r < runs; ++r) {
      const int iu0 = first(rng), iu1 = std::min(nu - 1, iu0 + width(rng) - 1);
      const int a = end(rng);
      const std::uint32_t q0 = frame->quantize(2, 0.5 * a);
      const std::uint32_t q1 = frame->quantize(2, 0.5 * (a + length(rng)));
      ++serial;
      const SpanUnion::Span s{{q0, 2 * serial, 100 + serial}, {q1, 2 * serial + 1, 100 + serial}};
      for (int iu = iu0; iu <= iu1; ++iu) in_turn.subtract(iu, iv, s.lo, s.hi);
      spans.add({iu0, iu1, s});
    }
    std::vector<int> calls(static_cast<std::size_t>(nu));
    spans.flush([&](int iu0, int iu1, std::span<const SpanUnion::Span> union_spans) {
      EXPECT_LE(iu0, iu1);
      EXPECT_FALSE(union_spans.empty());
      for (std::size_t t = 1; t < union_spans.size(); ++t) {
        EXPECT_LT(union_spans[t - 1].hi.pos, union_spans[t].lo.pos);  // disjoint, in order
      }
      for (int iu = iu0; iu <= iu1; ++iu) {
        if (++calls[static_cast<std::size_t>(iu)] == 2) ++repeated;
        for (const SpanUnion::Span& m : union_spans) merged.subtract(iu, iv, m.lo, m.hi);
      }
    });
    EXPECT_TRUE(spans.empty());
  }
  for (int iv = 0; iv < in_turn.countV(); ++iv) {
    for (int iu = 0; iu < nu; ++iu) {
      if (rayOf(in_turn, iu, iv) != rayOf(merged, iu, iv)) {
        ADD_FAILURE() << "ray " << iu << ", " << iv << " differs";
        return repeated;
      }
    }
  }
  return repeated;
}

TEST(SpanUnion, ShortRunsMergedRayByRaySubtractLikeTheSpansInTurn) {
  EXPECT_GT(expectMergedRunsSubtractInTurn(100, 1, 4), 100);
}

TEST(SpanUnion, LongRunsMergedByStretchSubtractLikeTheSpansInTurn) {
  static_assert(SpanUnion::kStretchRays <= 10);
  EXPECT_GT(expectMergedRunsSubtractInTurn(30, 10, 40), 100);
}

// Moves of three tools, straight and tilted, overlapping each other, cut with and without
// merging.
TEST(SpanUnion, TheCutterGivesTheSameModelMergedOrNot) {
  const Stock stock{BoxShape{Vec3(0.0), Vec3(60.0, 50.0, 30.0)}};
  const Tool flat = makeFlatEndMill(1, 4.0, 40.0);
  const Tool ball = makeBallEndMill(2, 3.0, 40.0);
  const Tool bull = makeBullNoseEndMill(3, 4.0, 1.0, 40.0);
  for (int threads : {1, 2}) {
    TriDexel a = TriDexel::create(stock, {.resolution_mm = 0.5}).value();
    TriDexel b = TriDexel::create(stock, {.resolution_mm = 0.5}).value();
    std::vector<PlacedMove> moves;
    const auto add = [&](const Tool& tool, const Vec3& axis, const Vec3& from, const Vec3& to) {
      const std::uint32_t tag = a.addCutRecord({tool.id, 0, 0, 0, 0});
      ASSERT_EQ(tag, b.addCutRecord({tool.id, 0, 0, 0, 0}));
      moves.push_back({&tool, rotationFromZ(axis), from, to, tag});
    };
    // A zig-zag pocket with a step of 3 mm under an 8 mm tool, at two depths.
    for (int pass = 0; pass < 8; ++pass) {
      const double y = 12.0 + 3.0 * pass, z = pass < 4 ? 24.0 : 22.5;
      add(flat, Vec3(0, 0, 1), Vec3(pass % 2 ? 45.0 : 12.0, y, z),
          Vec3(pass % 2 ? 12.0 : 45.0, y, z));
    }
    // Ball passes across them, a bull-nose ramp, and tilted tools crossing everything.
    for (int pass = 0; pass < 5; ++pass) {
      add(ball, Vec3(0, 0, 1), Vec3(20.0 + 2.0 * pass, 5.0, 25.0),
          Vec3(20.0 + 2.0 * pass, 45.0, 25.0));
    }
    add(bull, Vec3(0, 0, 1), Vec3(5.0, 40.0, 31.0), Vec3(50.0, 40.0, 23.0));
    add(flat, glm::normalize(Vec3(0.3, 0.1, 1.0)), Vec3(10.0, 20.0, 23.0), Vec3(50.0, 30.0, 23.5));
    add(bull, glm::normalize(Vec3(-0.2, 0.35, 1.0)), Vec3(30.0, 8.0, 24.0), Vec3(32.0, 44.0, 24.0));
    CutterOptions merged{.threads = threads};
    CutterOptions in_turn{.threads = threads, .merge_spans = false};
    const CutStats sm = Cutter(merged).cut(a, moves);
    const CutStats st = Cutter(in_turn).cut(b, moves);
    expectSameRays(a, b);
    EXPECT_EQ(sm.ray_hits, st.ray_hits);
    // Merging saves most subtractions where passes overlap.
    EXPECT_LT(2 * sm.interval_updates, st.interval_updates) << "threads " << threads;
    // It marks every chunk for re-meshing that subtracting in turn marks, and hardly more.
    const std::vector<glm::ivec3> dirty_merged = a.chunks().dirtyChunks();
    const std::vector<glm::ivec3> dirty_in_turn = b.chunks().dirtyChunks();
    for (const glm::ivec3& c : dirty_in_turn) {
      EXPECT_TRUE(a.chunks().dirty(c)) << c.x << ", " << c.y << ", " << c.z;
    }
    EXPECT_LE(dirty_merged.size(), dirty_in_turn.size() + dirty_in_turn.size() / 10);
  }
}

}  // namespace
}  // namespace dextwin::sim
