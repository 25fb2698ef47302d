// PartSweep against the independent reference (reference_sweep.h): every tool kind, tool axes
// along and oblique to the grid, moves along, across and oblique to the rays, plunges, zero-length
// moves, and rays exactly tangent to the tool.
#include "part_sweep.h"

#include "dextwin/sim/kernel/tool.h"
#include "reference_sweep.h"
#include "sweep_cases.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <random>

namespace dextwin::sim {
namespace {

struct RowHit {
  int iu = 0;
  SweepHit hit;
};

using testing::ReferenceSweep;

constexpr double kTolMm = 1e-6;

std::vector<Tool> allToolKinds() {
  std::vector<Tool> tools;
  tools.push_back(makeFlatEndMill(1, 5, 20));
  tools.push_back(makeBallEndMill(2, 5, 20));
  tools.push_back(makeBullNoseEndMill(3, 5, 1.5, 20));
  tools.push_back(makeTaperedEndMill(4, 1, 0.2, 20));
  tools.push_back(makeTurningInsert(5, 0.8, 80 * std::numbers::pi / 180, 6, 4, 0.3));
  tools.push_back(makeGrindingWheel(6, 30, 12, 2));
  // A tree-shaped (non-convex) tooth profile.
  tools.push_back(makeBroach(
      7, {{11, {{-4, 0}, {4, 0}, {4, 2}, {1.5, 2}, {3, 4}, {-3, 4}, {-1.5, 2}, {-4, 2}}, 0, 3},
          {12, {{-5, -1}, {5, -1}, {5, 1}, {-5, 1}}, 5, 2}}));
  return tools;
}

using Case = testing::SweepCase;

// Counts rays compared and the largest end error; records every disagreement beyond tolerance.
struct Tally {
  int compared = 0;
  int hits = 0;
  double max_err = 0;
  int normals = 0;  // ends where the reference is smooth enough to give a normal
  int covered = 0;  // spans left out as inside a covering part's sweep
  double max_normal_err = 0;
};

// A ray along axis k through a random point of the box's cross-section (its k coordinate 0).
Vec3 randomRay(const Aabb& box, int k, std::mt19937& rng) {
  const int u = axisU(k), v = axisV(k);
  std::uniform_real_distribution<double> du(box.lo[u], box.hi[u]), dv(box.lo[v], box.hi[v]);
  Vec3 p(0.0);
  p[u] = du(rng);
  p[v] = dv(rng);
  return p;
}

// The reference's gradient at x by central differences; false where the one-sided differences
// disagree (an edge or corner of the sweep, where no single normal is right).
bool smoothGradient(const ReferenceSweep& ref, const Vec3& x, Vec3& gradient) {
  constexpr double kStep = 1e-6;
  const double here = ref.phi(x);
  for (int i = 0; i < 3; ++i) {
    Vec3 a = x, b = x;
    a[i] += kStep;
    b[i] -= kStep;
    const double fa = ref.phi(a), fb = ref.phi(b);
    if (std::abs((fa - here) - (here - fb)) > 1e-3 * kStep) return false;
    gradient[i] = (fa - fb) / (2 * kStep);
  }
  return glm::length(gradient) > 0.5;
}

void compareRays(const Tool& tool, const Case& c, int ray_axis, std::mt19937& rng, Tally& tally) {
  const Mat3 rot = rotationFromZ(glm::normalize(c.axis));
  const Vec3 from = testing::kSweepFrom;
  const Vec3 to = from + c.move;
  for (const ConvexPart& part : tool.parts) {
    const PartSweep sweep(part, rot, from, to, ray_axis);
    const ReferenceSweep whole{&part, rot, from, to - from};
    // A corner covered above may give its lower half's sweep instead, or nothing where its span
    // lies in a covering part's sweep (the union is the same: CoveredCornerGivesTheSameToolSweep).
    const ReferenceSweep lower{&part, rot, from, to - from, true};
    std::vector<ReferenceSweep> covers;
    if (part.covered_above) {
      for (const ConvexPart& other : tool.parts) {
        if (&other != &part && other.tooth_slot == part.tooth_slot) {
          covers.push_back({&other, rot, from, to - from});
        }
      }
    }
    const Aabb box = sweep.bounds().inflated(0.5);
    const int u = axisU(ray_axis), v = axisV(ray_axis);
    for (int r = 0; r < 16; ++r) {
      const Vec3 p = randomRay(box, ray_axis, rng);
      SweepHit hit;
      const bool got = sweep.intersect(p, hit);
      const double lo = box.lo[ray_axis] - 1, hi = box.hi[ray_axis] + 1;
      using Span = std::optional<std::pair<double, double>>;
      const Span want_whole = whole.ray(p, ray_axis, lo, hi);
      const Span want_lower = part.covered_above ? lower.ray(p, ray_axis, lo, hi) : Span{};
      // The reference nearer to what was got.
      const auto distance = [&](const Span& w) {
        if (!w || !got) return w.has_value() == got ? 0.0 : 1e300;
        return std::max(std::abs(hit.t0 - w->first), std::abs(hit.t1 - w->second));
      };
      const bool use_lower = part.covered_above && distance(want_lower) < distance(want_whole);
      const Span& want = use_lower ? want_lower : want_whole;
      const ReferenceSweep& ref = use_lower ? lower : whole;
      ++tally.compared;
      char at[96];
      std::snprintf(at, sizeof at, " at (%.17g, %.17g)", p[u], p[v]);
      const std::string what =
          std::string(toolKindName(tool.kind)) + " / " + c.name + " / ray " + "xyz"[ray_axis] + at;
      if (!want) {
        // A miss, or a graze the reference cannot see (zero-length span).
        if (got) {
          EXPECT_LT(hit.t1 - hit.t0, 1e-5) << what;
        }
        continue;
      }
      if (!got && want_whole) {
        const auto inCover = [&](const ReferenceSweep& cover) {
          Vec3 a = p, b = p;
          a[ray_axis] = want_whole->first;
          b[ray_axis] = want_whole->second;
          return cover.phi(a) <= 1e-7 && cover.phi(b) <= 1e-7;
        };
        if (std::any_of(covers.begin(), covers.end(), inCover)) {
          ++tally.covered;
          continue;
        }
      }
      if (!got) {
        EXPECT_LT(want->second - want->first, 1e-5)
            << what << ": missed a span of " << want->second - want->first << " mm";
        continue;
      }
      ++tally.hits;
      const double err = std::max(std::abs(hit.t0 - want->first), std::abs(hit.t1 - want->second));
      tally.max_err = std::max(tally.max_err, err);
      EXPECT_LT(err, kTolMm) << what << ": got [" << hit.t0 << ", " << hit.t1 << "], want ["
                             << want->first << ", " << want->second << "]";
      // Normals are unit and face away from the span.
      EXPECT_NEAR(glm::length(hit.n0), 1.0, 1e-9) << what;
      EXPECT_NEAR(glm::length(hit.n1), 1.0, 1e-9) << what;
      EXPECT_LE(hit.n0[ray_axis], 1e-9) << what;
      EXPECT_GE(hit.n1[ray_axis], -1e-9) << what;
      // Where the sweep is smooth at an end, its normal is the reference's gradient there.
      for (const auto& [t, n] : {std::pair{hit.t0, hit.n0}, std::pair{hit.t1, hit.n1}}) {
        Vec3 at_end = p;
        at_end[ray_axis] = t;
        Vec3 gradient;
        if (!smoothGradient(ref, at_end, gradient)) continue;
        ++tally.normals;
        const double off = glm::length(n - glm::normalize(gradient));
        tally.max_normal_err = std::max(tally.max_normal_err, off);
        EXPECT_LT(off, 1e-4) << what << " at t = " << t;
      }
    }
  }
}

TEST(PartSweep, MatchesReferenceForEveryToolKindMoveAndRay) {
  const std::vector<Case> cases = {
      {"axis z, move along x", {0, 0, 1}, {12, 0, 0}},
      {"axis z, move along y", {0, 0, 1}, {0, -9, 0}},
      {"axis z, planar oblique", {0, 0, 1}, {7, 5, 0}},
      {"axis z, plunge", {0, 0, 1}, {0, 0, -6}},
      {"axis z, ramp", {0, 0, 1}, {8, 3, -2}},
      {"axis z, zero length", {0, 0, 1}, {0, 0, 0}},
      {"axis z, 1e-9 mm", {0, 0, 1}, {1e-9, 0, 0}},
      {"axis x, move along y", {1, 0, 0}, {0, 10, 0}},
      {"axis -y, move along x", {0, -1, 0}, {10, 0, 0}},
      {"axis tilted, oblique", {0.3, -0.2, 0.93}, {6, 4, -3}},
      {"axis tilted, along x", {0.5, 0.0, 0.86}, {9, 0, 0}},
      // Moves across a tilted axis (in a torus' plane) and a tilted part at rest.
      {"axis tilted, across along y", {0.5, 0.0, 0.86}, {0, 9, 0}},
      {"axis tilted, across oblique", {0.3, -0.2, 0.93}, {6, 9, 0}},
      {"axis tilted, zero length", {0.3, -0.2, 0.93}, {0, 0, 0}},
  };
  std::mt19937 rng(20261212);
  for (const Tool& tool : allToolKinds()) {
    Tally tally;
    for (const Case& c : cases) {
      for (int k = 0; k < 3; ++k) compareRays(tool, c, k, rng, tally);
    }
    EXPECT_GT(tally.hits, tally.compared / 5) << toolKindName(tool.kind) << ": too few rays hit";
    EXPECT_GT(tally.normals, tally.hits / 2) << toolKindName(tool.kind) << ": too few normals";
    std::printf(
        "%-20s %5d rays, %5d hits, max end error %.3g mm, %d normals within %.3g, %d covered\n",
        toolKindName(tool.kind), tally.compared, tally.hits, tally.max_err, tally.normals,
        tally.max_normal_err, tally.covered);
  }
}

// The closed forms where they switch or degenerate: random tilted axes, moves whose part along
// the axis is 0, 1e-13 (taken as in the torus' plane), 1e-11 ... 1e-6 (ill-conditioned for the
// oblique cylinder: iterated), 1e-4 and 0.3 of their length, and moves along the axis;
// bull-nose, tapered and wheel parts. With the oblique closed form down to 1e-11 this found
// spans off by 3.6 mm.
TEST(PartSweep, ClosedFormsHoldWhereTheMoveNearlyLiesInThePartsPlane) {
  const std::vector<Tool> tools = {makeBullNoseEndMill(3, 5, 1.5, 20),
                                   makeTaperedEndMill(4, 1, 0.2, 20),
                                   makeGrindingWheel(6, 30, 12, 2)};
  std::mt19937 rng(20261224);
  std::normal_distribution<double> gauss;
  Tally tally;
  for (const double axial : {0.0, 1e-13, 1e-11, 1e-8, 1e-6, 1e-4, 0.3, 1.0}) {
    Tally here;
    for (int trial = 0; trial < 3; ++trial) {
      const Vec3 axis = glm::normalize(Vec3(gauss(rng), gauss(rng), 3.0 + gauss(rng)));
      // A direction across the axis, then the axial part mixed in.
      const Vec3 across =
          glm::normalize(glm::cross(axis, Vec3(gauss(rng), gauss(rng), gauss(rng))));
      const Vec3 move = 9.0 * (std::sqrt(1 - axial * axial) * across + axial * axis);
      char name[64];
      std::snprintf(name, sizeof name, "axial %.0e, trial %d", axial, trial);
      const Case c{name, axis, move};
      for (const Tool& tool : tools) {
        for (int k = 0; k < 3; ++k) compareRays(tool, c, k, rng, here);
      }
    }
    std::printf("axial %.0e: %d rays, %d hits, max end error %.3g mm, normals within %.3g\n", axial,
                here.compared, here.hits, here.max_err, here.max_normal_err);
    // Far tighter than the other tests' 1e-6 mm: the switches must not cost accuracy.
    EXPECT_LT(here.max_err, 1e-10) << "axial part " << axial;
    tally.compared += here.compared;
    tally.hits += here.hits;
  }
  // Moves nearly along a ray (x): the frustum's span along the move switches at 1e-12 across.
  for (const double across : {0.0, 3e-13, 1e-11, 1e-10, 1e-8, 1e-6, 1e-3}) {
    Tally here;
    for (int trial = 0; trial < 3; ++trial) {
      const Vec3 axis = glm::normalize(Vec3(gauss(rng), gauss(rng), 3.0 + gauss(rng)));
      const Vec3 move = 9.0 * glm::normalize(Vec3(1.0, across, 0.0));
      const Case c{"nearly along x", axis, move};
      for (const Tool& tool : tools) compareRays(tool, c, 0, rng, here);
    }
    std::printf("across %.0e: %d rays, %d hits, max end error %.3g mm, normals within %.3g\n",
                across, here.compared, here.hits, here.max_err, here.max_normal_err);
    EXPECT_LT(here.max_err, 1e-10) << "across " << across;
    tally.compared += here.compared;
    tally.hits += here.hits;
  }
  EXPECT_GT(tally.hits, tally.compared / 5);
}

// The cutter works row by row (intersectRow, with per-row invariants and reused spans); every ray
// must get what intersect() gives it (exactly, or to 1e-10 mm for the warm-started general method,
// which leaves normals zero at ends outside the ray), and no ray that intersect() hits may be
// skipped.
TEST(PartSweep, RowsGiveTheSameSpansAsSingleRays) {
  const std::vector<Case> cases = {
      {"planar", {0, 0, 1}, {12, 5, 0}},
      {"plunge", {0, 0, 1}, {0, 0, -6}},
      {"axis x", {1, 0, 0}, {0, 10, 3}},
      {"axis -y plunge", {0, -1, 0}, {0, 4, 0}},
      {"tilted", {0.3, -0.2, 0.93}, {6, 4, -3}},
      {"tilted, across", {0.3, -0.2, 0.93}, {6, 9, 0}},
      {"tilted, along y", {0.5, 0.0, 0.86}, {0, 9, 0}},
      // Leaning 20 degrees along the move: y rays across the axis (chords, the slab's rows),
      // x rays along the move, and the covered corner's lower half (bench_cut's along20).
      {"leaning along x", {0.34202014332566871, 0.0, 0.93969262078590843}, {19.4, 0, 0}},
  };
  auto frame = GridFrame::fit({Vec3(-20), Vec3(40)}, 0.37, Vec3(0.21, 0.5, 0.77), 1u << 30);
  ASSERT_TRUE(frame.ok());
  int rays = 0, hits = 0;
  testing::forEachPartSweep(
      allToolKinds(), cases, [&](const Tool& tool, const Case& c, const PartSweep& sweep, int k) {
        const int u = axisU(k), v = axisV(k);
        std::vector<RowRun> runs(static_cast<std::size_t>(frame->cells[u]));
        for (int iv = 0; iv < frame->cells[v]; iv += 3) {
          const int n_runs = sweep.intersectRow(*frame, iv, 0, frame->cells[u] - 1, runs.data());
          // The runs, ray by ray: in order, apart or with different spans.
          std::vector<RowHit> row;
          for (int r = 0; r < n_runs; ++r) {
            const RowRun& run = runs[static_cast<std::size_t>(r)];
            ASSERT_LE(run.iu0, run.iu1);
            if (r > 0) {
              const RowRun& before = runs[static_cast<std::size_t>(r - 1)];
              ASSERT_LT(before.iu1, run.iu0);
              EXPECT_TRUE(before.iu1 + 1 < run.iu0 || !(before.hit == run.hit));
            }
            for (int iu = run.iu0; iu <= run.iu1; ++iu) row.push_back({iu, run.hit});
          }
          const int n = static_cast<int>(row.size());
          int next = 0;
          for (int iu = 0; iu < frame->cells[u]; ++iu) {
            Vec3 p(0.0);
            p[u] = frame->node(iu);
            p[v] = frame->node(iv);
            SweepHit one;
            const bool got = sweep.intersect(p, one);
            ++rays;
            if (next < n && row[static_cast<std::size_t>(next)].iu == iu) {
              const SweepHit& h = row[static_cast<std::size_t>(next++)].hit;
              ASSERT_TRUE(got) << toolKindName(tool.kind) << " " << c.name;
              if (sweep.interpolates()) {
                // A row's rays start their searches from their neighbour's span, or are
                // interpolated on planes (positions are stored in steps of 3e-8 mm and more).
                testing::expectOwnSpan(h, one, frame->rayLength(k));
              } else {
                EXPECT_EQ(h.t0, one.t0);
                EXPECT_EQ(h.t1, one.t1);
                EXPECT_EQ(h.n0, one.n0);
                EXPECT_EQ(h.n1, one.n1);
              }
              ++hits;
            } else {
              EXPECT_FALSE(got) << toolKindName(tool.kind) << " " << c.name << " grid " << k
                                << " ray " << iu << "," << iv << " skipped by the row";
            }
          }
        }
      });
  EXPECT_GT(hits, rays / 50);
}

// The union of a ray's spans in sweeps, in order, merged where they overlap or touch; each end
// with the normal of the span that gave it.
std::vector<SweepHit> unionOf(std::vector<SweepHit> spans) {
  std::sort(spans.begin(), spans.end(),
            [](const SweepHit& a, const SweepHit& b) { return a.t0 < b.t0; });
  std::vector<SweepHit> out;
  for (const SweepHit& s : spans) {
    if (!out.empty() && s.t0 <= out.back().t1) {
      if (s.t1 > out.back().t1) {
        out.back().t1 = s.t1;
        out.back().n1 = s.n1;
      }
    } else {
      out.push_back(s);
    }
  }
  return out;
}

// A bull-nose corner covered above by its shank (ConvexPart::covered_above) cuts its spans to what
// the union with the shank's needs where the move has an axial part (torus_sweep.h); with the
// shank's, they make the same union as the whole corner's: the same intervals, ends to 1e-10 mm,
// the normals at the union's ends to 1e-9. Tilted axes with lead and ramp moves, random moves, a
// move in the corner's plane and a plunge, rays along every axis; many rays' corner spans differ
// (ends on the equator's sweep, or dropped inside the shank's), so the cut spans are compared.
TEST(PartSweep, CoveredCornerGivesTheSameToolSweep) {
  const Tool tool = makeBullNoseEndMill(3, 4, 1.5, 20);
  ASSERT_EQ(tool.parts.size(), 2u);
  ASSERT_TRUE(tool.parts[0].covered_above);
  ConvexPart whole = tool.parts[0];
  whole.covered_above = false;
  const double lead = 20 * std::numbers::pi / 180;
  std::vector<Case> cases = {
      {"lead 20, along x", {std::sin(lead), 0, std::cos(lead)}, {19.4, 0, 0}},
      {"lead 20, against x", {std::sin(lead), 0, std::cos(lead)}, {-19.4, 0, 0}},
      {"tilted, ramp", {0.3, -0.2, 0.93}, {6, 4, -3}},
      {"tilted, climbing", {0.3, -0.2, 0.93}, {6, 4, 3}},
      {"axis z, ramp", {0, 0, 1}, {8, 3, -2}},
      {"tilt 20 across, in the plane", {0, -std::sin(lead), std::cos(lead)}, {19.4, 0, 0}},
      {"axis z, plunge", {0, 0, 1}, {0, 0, -6}},
  };
  std::mt19937 rng(20261224);
  std::normal_distribution<double> gauss;
  for (int trial = 0; trial < 4; ++trial) {
    const Vec3 axis = glm::normalize(Vec3(gauss(rng), gauss(rng), 2.0 + gauss(rng)));
    cases.push_back({"random", axis, 8.0 * Vec3(gauss(rng), gauss(rng), gauss(rng))});
  }
  int compared = 0, differing = 0;
  for (const Case& c : cases) {
    const Mat3 rot = rotationFromZ(glm::normalize(c.axis));
    const Vec3 from = testing::kSweepFrom, to = from + c.move;
    for (int k = 0; k < 3; ++k) {
      const PartSweep covered(tool.parts[0], rot, from, to, k), plain(whole, rot, from, to, k),
          shank(tool.parts[1], rot, from, to, k);
      const Aabb box = plain.bounds().inflated(0.5);
      const int u = axisU(k), v = axisV(k);
      for (int r = 0; r < 300; ++r) {
        const Vec3 p = randomRay(box, k, rng);
        SweepHit hc, hp, hs;
        const bool gc = covered.intersect(p, hc), gp = plain.intersect(p, hp),
                   gs = shank.intersect(p, hs);
        if (gc != gp || (gc && (std::abs(hc.t0 - hp.t0) > 1e-6 || std::abs(hc.t1 - hp.t1) > 1e-6)))
          ++differing;
        std::vector<SweepHit> a, b;
        if (gs) {
          a.push_back(hs);
          b.push_back(hs);
        }
        if (gc) a.push_back(hc);
        if (gp) b.push_back(hp);
        const std::vector<SweepHit> ua = unionOf(a), ub = unionOf(b);
        const std::string what = std::string(c.name) + " / ray " + "xyz"[k] + " at " +
                                 std::to_string(p[u]) + ", " + std::to_string(p[v]);
        ASSERT_EQ(ua.size(), ub.size()) << what;
        for (std::size_t i = 0; i < ua.size(); ++i) {
          ++compared;
          EXPECT_NEAR(ua[i].t0, ub[i].t0, 1e-10) << what;
          EXPECT_NEAR(ua[i].t1, ub[i].t1, 1e-10) << what;
          EXPECT_LT(glm::length(ua[i].n0 - ub[i].n0), 1e-9) << what;
          EXPECT_LT(glm::length(ua[i].n1 - ub[i].n1), 1e-9) << what;
        }
      }
    }
  }
  std::printf("%d union spans compared, %d rays whose corner span differs\n", compared, differing);
  EXPECT_GT(compared, 3000);
  EXPECT_GT(differing, 500);
}

// A frustum cut back to a box (frustumWithin) sweeps the same spans inside the box as the whole
// part: a long flat end mill tilted 20 and 70 degrees, moving across and into a box that holds its
// lower few millimetres, seen along every axis.
TEST(PartSweep, FrustumCutBackToABoxSweepsTheSameInsideIt) {
  const Tool tool = makeFlatEndMill(1, 4, 40);
  const Aabb box{Vec3(-10, -10, -5), Vec3(30, 10, 3)};
  std::mt19937 rng(20261224);
  int compared = 0, cut_back = 0;
  for (const double degrees : {20.0, 70.0}) {
    const double theta = degrees * std::numbers::pi / 180;
    const Mat3 rot = rotationFromZ(Vec3(0, -std::sin(theta), std::cos(theta)));
    const Vec3 from(0, 0, -2), to(15, 2, -3);
    for (const ConvexPart& whole : tool.parts) {
      const auto& f0 = std::get<Frustum>(whole.shape);
      const auto within = frustumWithin(f0, rot, from, to, box);
      if (!within) continue;
      const ConvexPart cut{*within, whole.tooth_slot};
      const auto& f1 = *within;
      if (f1.z1 < f0.z1) ++cut_back;
      EXPECT_GE(f1.z0, f0.z0);
      for (int k = 0; k < 3; ++k) {
        const PartSweep a(whole, rot, from, to, k), b(cut, rot, from, to, k);
        for (int r = 0; r < 200; ++r) {
          const Vec3 p = randomRay(box, k, rng);
          SweepHit ha, hb;
          const bool ga = a.intersect(p, ha), gb = b.intersect(p, hb);
          // Clipped to the box along the ray, the spans agree.
          const double lo = box.lo[k], hi = box.hi[k];
          const bool ina = ga && ha.t1 > lo && ha.t0 < hi, inb = gb && hb.t1 > lo && hb.t0 < hi;
          ASSERT_EQ(ina, inb) << degrees << " deg, ray "
                              << "xyz"[k];
          if (!ina) continue;
          ++compared;
          EXPECT_NEAR(std::max(ha.t0, lo), std::max(hb.t0, lo), 1e-9);
          EXPECT_NEAR(std::min(ha.t1, hi), std::min(hb.t1, hi), 1e-9);
          if (ha.t0 > lo) {
            EXPECT_LT(glm::length(ha.n0 - hb.n0), 1e-9);
          }
          if (ha.t1 < hi) {
            EXPECT_LT(glm::length(ha.n1 - hb.n1), 1e-9);
          }
        }
      }
    }
  }
  EXPECT_GT(cut_back, 0);
  EXPECT_GT(compared, 300);
  // A part that cannot reach the box at all is dropped.
  EXPECT_FALSE(frustumWithin(std::get<Frustum>(tool.parts[0].shape), Mat3(1.0), Vec3(0, 0, 50),
                             Vec3(5, 0, 50), box));
}

TEST(PartSweep, RayTangentToBallTouchesAtOnePoint) {
  const Tool ball = makeBallEndMill(1, 5, 20);
  const ConvexPart& sphere = ball.parts[0];  // ball centre at z = 5 above the tip
  for (const Vec3& axis : {Vec3(0, 0, 1), Vec3(0.3, 0.4, 0.866)}) {
    const Mat3 rot = rotationFromZ(glm::normalize(axis));
    const Vec3 tip(10, 20, 30);
    const Vec3 centre = tip + rot * Vec3(0, 0, 5);
    // A ray along x passing exactly R from the centre, in +y.
    Vec3 p = centre + Vec3(0, 5, 0);
    const PartSweep sweep(sphere, rot, tip, tip, 0);
    SweepHit hit;
    if (sweep.intersect(p, hit)) {
      EXPECT_LT(hit.t1 - hit.t0, 2e-6);
      EXPECT_NEAR(0.5 * (hit.t0 + hit.t1), centre.x, 1e-6);
    }
    // Just inside: a chord of length 2 sqrt(R^2 - d^2).
    const double d = 5 - 1e-4;
    p = centre + Vec3(0, d, 0);
    ASSERT_TRUE(sweep.intersect(p, hit));
    EXPECT_NEAR(hit.t1 - hit.t0, 2 * std::sqrt(25 - d * d), 1e-6);
    // Just outside: nothing.
    p = centre + Vec3(0, 5 + 1e-7, 0);
    EXPECT_FALSE(sweep.intersect(p, hit) && hit.t1 - hit.t0 > 1e-6);
  }
}

TEST(PartSweep, FlatEndMillPlanarMoveIsExact) {
  // Closed form: a Z ray under the swept disk runs from the tip plane to the tool top.
  const Tool mill = makeFlatEndMill(1, 5, 20);
  const PartSweep sweep(mill.parts[0], Mat3(1.0), {0, 0, 40}, {60, 0, 40}, 2);
  SweepHit hit;
  ASSERT_TRUE(sweep.intersect({30, 4.999, 0}, hit));
  EXPECT_EQ(hit.t0, 40.0);
  EXPECT_EQ(hit.t1, 60.0);
  EXPECT_EQ(hit.n0, Vec3(0, 0, -1));
  EXPECT_FALSE(sweep.intersect({30, 5.001, 0}, hit));
  EXPECT_EQ(sweep.method(), PartSweep::Method::AxialPlanar);
  // An X ray at the tool's side: from the start circle to the end circle.
  const PartSweep side(mill.parts[0], Mat3(1.0), {0, 0, 40}, {60, 0, 40}, 0);
  ASSERT_TRUE(side.intersect({0, 3, 45}, hit));
  EXPECT_NEAR(hit.t0, -4.0, 1e-12);
  EXPECT_NEAR(hit.t1, 64.0, 1e-12);
  EXPECT_NEAR(hit.n0.x, -0.8, 1e-12);
  EXPECT_NEAR(hit.n0.y, 0.6, 1e-12);
}

}  // namespace
}  // namespace dextwin::sim
