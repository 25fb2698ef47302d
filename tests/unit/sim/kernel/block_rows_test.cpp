// BlockRows against single rays: a block's rows, found by rows or by columns, give every ray the
// span PartSweep::intersect gives it alone, to the general method's tolerance.
#include "block_rows.h"

#include "dextwin/sim/kernel/tool.h"
#include "sweep_cases.h"

#include <gtest/gtest.h>

#include <numbers>

namespace dextwin::sim {
namespace {

TEST(BlockRows, GiveEveryRayItsOwnSpanByRowsOrByColumns) {
  const double lean = 20 * std::numbers::pi / 180;
  // Frusta and the torus go by the general method, the ball's sphere as a capsule, the broach's
  // tooth as a polytope.
  const std::vector<Tool> tools = {makeFlatEndMill(1, 4, 20), makeBullNoseEndMill(2, 4, 1.5, 20),
                                   makeTaperedEndMill(3, 1, 0.2, 20), makeBallEndMill(4, 4, 20),
                                   makeBroach(5, {{11, {{-4, 0}, {4, 0}, {3, 2}, {-3, 2}}, 0, 3}})};
  const std::vector<testing::SweepCase> cases = {
      {"leaning along x", {std::sin(lean), 0, std::cos(lean)}, {19.4, 0, 0}},
      {"leaning across x", {0, -std::sin(lean), std::cos(lean)}, {19.4, 0, 0}},
      {"leaning along y, ramp", {0, std::sin(lean), std::cos(lean)}, {0, 12, -1.5}},
      {"oblique", {0.3, -0.2, 0.93}, {6, 4, -3}},
  };
  auto frame = GridFrame::fit({Vec3(-20), Vec3(40)}, 0.23, Vec3(0.21, 0.5, 0.77), 1u << 30);
  ASSERT_TRUE(frame.ok());
  constexpr int kRows = 8;
  long rays = 0, hits = 0, column_rays = 0, column_searched = 0;
  BlockRows block;
  testing::forEachPartSweep(
      tools, cases,
      [&](const Tool& tool, const testing::SweepCase& c, const PartSweep& sweep, int k) {
        if (!sweep.interpolates()) return;
        const int u = axisU(k), v = axisV(k);
        const int cu = frame->cells[u], cv = frame->cells[v];
        std::vector<RowRun> runs(static_cast<std::size_t>(cu));
        for (int v0 = 0; v0 < cv; v0 += kRows) {
          const int v1 = std::min(cv - 1, v0 + kRows - 1);
          block.start(sweep, *frame, k, v0, v1, 0, cu - 1);
          for (int iv = v0; iv <= v1; ++iv) {
            const int n = block.rowRuns(iv, runs.data());
            std::vector<char> covered(static_cast<std::size_t>(cu), 0);
            for (int r = 0; r < n; ++r) {
              const RowRun& run = runs[static_cast<std::size_t>(r)];
              for (int iu = run.iu0; iu <= run.iu1; ++iu) {
                covered[static_cast<std::size_t>(iu)] = 1;
                Vec3 p(0.0);
                p[u] = frame->node(iu);
                p[v] = frame->node(iv);
                SweepHit one;
                ASSERT_TRUE(sweep.intersect(p, one))
                    << toolKindName(tool.kind) << " " << c.name << " grid " << k;
                testing::expectOwnSpan(run.hit, one, frame->rayLength(k));
                ++hits;
              }
            }
            // Rays left out miss.
            for (int iu = 0; iu < cu; iu += 5) {
              if (covered[static_cast<std::size_t>(iu)] != 0) continue;
              Vec3 p(0.0);
              p[u] = frame->node(iu);
              p[v] = frame->node(iv);
              SweepHit one;
              EXPECT_FALSE(sweep.intersect(p, one)) << toolKindName(tool.kind) << " " << c.name
                                                    << " grid " << k << " ray " << iu << "," << iv;
            }
          }
          const long block_rays = static_cast<long>(v1 - v0 + 1) * cu;
          rays += block_rays;
          if (block.byColumns()) {
            column_rays += block_rays;
            column_searched += block.searched();
          }
        }
      });
  EXPECT_GT(hits, rays / 50);
  // Columns were taken, and searched fewer rays than the blocks hold.
  EXPECT_GT(column_rays, rays / 20);
  EXPECT_LT(column_searched * 2, column_rays) << column_searched << " of " << column_rays;
}

}  // namespace
}  // namespace dextwin::sim
