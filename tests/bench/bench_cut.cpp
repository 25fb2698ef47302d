// Cutting benchmarks: run time together with the error reached, against DESIGN.md's exact answers.
//
// For the pocket and scallops scenes at h = 0.5 ... 0.05 mm, one and two threads: stock set-up
// and cut time, moves and dexel-interval updates per second, model memory, and the removed
// volume's relative error (mean of the three grids). Scallops also report the cusp height error
// as the Z dexels give it, with rays through the cusps (lattice offset 0.5 here) and half a cell
// from them (offset 0, the worst case), both by sampling the ray tops and by intersecting the
// tangents that the stored normals give at the two rays beside each cusp. BM_SpanMerge cuts both
// at h = 0.125 with a batch's spans merged per ray and subtracted sweep by sweep.
//
//   build/release/tests/bench/bench_cut [--benchmark_filter=Pocket]
#include "dextwin/sim/kernel/cutter.h"
#include "dextwin/sim/kernel/normal_codec.h"
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/process/motion_plan.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/sim/surface/removed_volume.h"
#include "exact_solid.h"
#include "swept_tool_volume.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

namespace dextwin::sim {
namespace {

const double kResolutions[] = {0.5, 0.25, 0.125, 0.1, 0.05};
const double kCuspMm = kScallopHeightMm;

const Scene& scene(const std::string& name) {
  static Scene pocket, scallops;
  Scene& s = name == "pocket" ? pocket : scallops;
  if (s.processes.empty()) {
    auto loaded = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/" + name + ".json");
    if (!loaded) {
      std::fprintf(stderr, "%s\n", loaded.error().message.c_str());
      std::exit(1);
    }
    s = std::move(loaded).value();
  }
  return s;
}

double ms(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

struct CutRun {
  double setup_ms = 0, cut_ms = 0;
  std::size_t moves = 0;
  CutStats stats;
};

// Set-up and cut only (no measuring), as a live model would see them.
CutRun cutScene(const Scene& sc, double h, int threads, double offset, TriDexel* out,
                bool merge_spans = true) {
  using Clock = std::chrono::steady_clock;
  CutRun r;
  MotionPlanOptions plan;
  plan.merge_tolerance_mm = h / 20;
  plan.axis_tolerance_mm = h / 20;
  const std::vector<ToolMove> moves = planMoves(sc, plan);
  r.moves = moves.size();
  auto t0 = Clock::now();
  auto model = TriDexel::create(sc.stock, {.resolution_mm = h, .grid_offset_cells = Vec3(offset)});
  r.setup_ms = ms(Clock::now() - t0);
  std::vector<PlacedMove> placed;
  for (const ToolMove& m : moves) {
    const Tool& tool = sc.tools[m.tool_index];
    const std::uint32_t tag =
        model->addCutRecord({tool.id, 0, m.process, m.first_move, m.last_move});
    placed.push_back({&tool, rotationFromZ(m.axis), m.from_mm, m.to_mm, tag});
  }
  t0 = Clock::now();
  CutterOptions co;
  co.threads = threads;
  co.merge_spans = merge_spans;
  r.stats = Cutter(co).cut(*model, placed);
  r.cut_ms = ms(Clock::now() - t0);
  if (out != nullptr) *out = std::move(model).value();
  return r;
}

// The removed volume as the report gives it (removed_volume.h) ...
double removedVolume(const TriDexel& model) {
  return measureRemovedVolume(model).removed_mm3;
}

// ... and as it gave it before: the mean of the three grids' midpoint rules.
double dexelMeanRemoved(const TriDexel& model) {
  return measureVolume(model.pristine()).mean_mm3 - measureVolume(model).mean_mm3;
}

// Set-up and cut times are the means over the benchmark's iterations.
void report(benchmark::State& state, const CutRun& r, const TriDexel& model, double removed,
            double exact) {
  state.counters["setup_ms"] = r.setup_ms;
  state.counters["cut_ms"] = r.cut_ms;
  state.counters["moves_per_s"] = static_cast<double>(r.moves) / (r.cut_ms * 1e-3);
  state.counters["updates_per_s"] =
      static_cast<double>(r.stats.interval_updates) / (r.cut_ms * 1e-3);
  state.counters["updates"] = static_cast<double>(r.stats.interval_updates);
  state.counters["MiB"] = static_cast<double>(model.bytes()) / (1 << 20);
  state.counters["B_per_dexel"] =
      static_cast<double>(model.bytes()) / static_cast<double>(model.dexelCount());
  state.counters["vol_err"] = (removed - exact) / exact;
  state.counters["dexel_mean_vol_err"] = (dexelMeanRemoved(model) - exact) / exact;
}

// Cuts the scene once per benchmark iteration; the model of the last run is left in `model`,
// set-up and cut times are the means.
CutRun meanOfRuns(benchmark::State& state, const Scene& sc, double h, int threads, TriDexel& model,
                  bool merge_spans = true) {
  CutRun last, sum;
  int runs = 0;
  for (auto _ : state) {
    last = cutScene(sc, h, threads, 0.0, &model, merge_spans);
    sum.setup_ms += last.setup_ms;
    sum.cut_ms += last.cut_ms;
    ++runs;
  }
  last.setup_ms = sum.setup_ms / runs;
  last.cut_ms = sum.cut_ms / runs;
  return last;
}

void BM_Pocket(benchmark::State& state) {
  const double h = kResolutions[state.range(0)];
  const int threads = static_cast<int>(state.range(1));
  const Scene& sc = scene("pocket");
  TriDexel model = TriDexel::create(sc.stock, {.resolution_mm = h}).value();
  const CutRun last = meanOfRuns(state, sc, h, threads, model);
  report(state, last, model, removedVolume(model), kPocketRemovedMm3);
  state.SetLabel("h=" + std::to_string(h).substr(0, 5) + " threads=" + std::to_string(threads));
}

// The cusp height between passes k and k + 1 at x = 50 from the Z dexels: the highest ray top
// (sampled), and the crossing of the tangents of the two rays beside the cusp (hermite).
void cuspErrors(const TriDexel& model, double& sampled_err, double& hermite_err) {
  const GridFrame& f = model.frame();
  const DexelGrid& g = model.grid(2);
  const int i = static_cast<int>((50.0 - f.origin_mm.x) / f.h_mm);
  DexelGrid::Scratch scratch;
  const auto top = [&](int j, Vec3& n) {
    const auto ray = g.ray(i, j, scratch);
    n = decodeNormal(ray.back().hi.normal);
    return f.origin_mm.z + f.position(2, ray.back().hi.pos) - 45.0;
  };
  sampled_err = hermite_err = 0;
  for (int k = 0; k < 20; ++k) {
    const double y_cusp = 11.0 + 2 * k;
    const int j0 = static_cast<int>(std::floor((y_cusp - f.origin_mm.y) / f.h_mm - 0.5));
    double best = 0;
    Vec3 n;
    for (int j = j0 - 3; j <= j0 + 4; ++j) best = std::max(best, top(j, n));
    sampled_err = std::max(sampled_err, std::abs(best - kCuspMm));
    // Tangent lines z = z_a - (n_a.y / n_a.z) (y - y_a) from the rays at j0 and j0 + 1.
    Vec3 na, nb;
    const double za = top(j0, na), zb = top(j0 + 1, nb);
    const double ya = f.origin_mm.y + f.node(j0), yb = f.origin_mm.y + f.node(j0 + 1);
    const double sa = -na.y / na.z, sb = -nb.y / nb.z;
    double zc = std::max(za, zb);
    if (std::abs(sa - sb) > 1e-12) {
      const double y = (zb - za + sa * ya - sb * yb) / (sa - sb);
      if (y >= ya - 1e-9 && y <= yb + 1e-9) zc = za + sa * (y - ya);
    }
    hermite_err = std::max(hermite_err, std::abs(zc - kCuspMm));
  }
}

void BM_Scallops(benchmark::State& state) {
  const double h = kResolutions[state.range(0)];
  const int threads = static_cast<int>(state.range(1));
  const Scene& sc = scene("scallops");
  TriDexel model = TriDexel::create(sc.stock, {.resolution_mm = h}).value();
  const CutRun last = meanOfRuns(state, sc, h, threads, model);
  report(state, last, model, removedVolume(model), scallopsRemovedMm3());
  double sampled, hermite;
  cuspErrors(model, sampled, hermite);  // offset 0: rays half a cell beside the cusps
  state.counters["cusp_err_um"] = sampled * 1e3;
  state.counters["cusp_hermite_err_um"] = hermite * 1e3;
  TriDexel through = TriDexel::create(sc.stock, {.resolution_mm = h}).value();
  cutScene(sc, h, threads, 0.5, &through);  // offset 0.5: rays through the cusps
  cuspErrors(through, sampled, hermite);
  state.counters["cusp_on_ray_err_um"] = sampled * 1e3;
  state.SetLabel("h=" + std::to_string(h).substr(0, 5) + " threads=" + std::to_string(threads));
}

void resolutionsAndThreads(benchmark::internal::Benchmark* b) {
  for (int i = 0; i < 5; ++i) {
    for (int t : {1, 2}) b->Args({i, t});
  }
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_Pocket)->Apply(resolutionsAndThreads);

// The pocket and the scallops at h = 0.125, one thread, with each ray's spans merged before they
// are subtracted (merge = 1, the default) and subtracted one sweep at a time (merge = 0).
void BM_SpanMerge(benchmark::State& state) {
  const double h = kResolutions[2];
  const bool pocket = state.range(0) == 0;
  const bool merge = state.range(1) != 0;
  const Scene& sc = scene(pocket ? "pocket" : "scallops");
  TriDexel model = TriDexel::create(sc.stock, {.resolution_mm = h}).value();
  const CutRun last = meanOfRuns(state, sc, h, 1, model, merge);
  report(state, last, model, removedVolume(model),
         pocket ? kPocketRemovedMm3 : scallopsRemovedMm3());
  state.counters["ray_hits"] = static_cast<double>(last.stats.ray_hits);
  state.SetLabel(std::string(pocket ? "pocket" : "scallops") + (merge ? " merged" : " unmerged"));
}
BENCHMARK(BM_SpanMerge)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Scallops)->Apply(resolutionsAndThreads);

// A ramp: a flat end mill R5 from the stock's top (20, 50, 50) down to (80, 50, 40) in the
// pocket's stock (closed form). Removed volume = integral over the stadium of the depth, which
// grows linearly to 10 mm over the ramp: 3000 + 250 pi mm^3.
double cutOnce(const Scene& sc, double h, const std::vector<PlacedMove>& placed, TriDexel& model,
               CutStats& stats) {
  model = TriDexel::create(sc.stock, {.resolution_mm = h}).value();
  const auto t0 = std::chrono::steady_clock::now();
  stats = Cutter().cut(model, placed);
  return ms(std::chrono::steady_clock::now() - t0);
}

void BM_Ramp(benchmark::State& state) {
  const double h = kResolutions[state.range(0)];
  const Scene& sc = scene("pocket");
  const Tool& tool = sc.tools[0];
  const std::vector<PlacedMove> placed = {
      {&tool, Mat3(1.0), Vec3(20, 50, 50), Vec3(80, 50, 40), kFirstCutTag}};
  double cut_ms = 0;
  int runs = 0;
  CutStats stats;
  TriDexel model = TriDexel::create(sc.stock, {.resolution_mm = h}).value();
  for (auto _ : state) {
    cut_ms += cutOnce(sc, h, placed, model, stats);
    ++runs;
  }
  const double exact = 3000 + 250 * std::numbers::pi;
  state.counters["cut_ms"] = cut_ms / runs;
  state.counters["ray_tests_per_s"] = static_cast<double>(stats.ray_tests) / (cut_ms / runs * 1e-3);
  state.counters["vol_err"] = (removedVolume(model) - exact) / exact;
  state.SetLabel("h=" + std::to_string(h).substr(0, 5));
}
BENCHMARK(BM_Ramp)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();

// The general method: a flat end mill R4 tilted 30 degrees about y slotting along x, its lowest
// point 1.5 mm deep. Seen along x its bottom is an ellipse of semi-axes R and R/2, so two moves
// 50 and 20 mm long differ by 30 mm times that ellipse's segment (the ends cancel): the error
// reported is that difference's.
void BM_TiltedGeneralMethod(benchmark::State& state) {
  const double h = kResolutions[state.range(0)];
  const double R = 4, depth = 1.5, theta = std::numbers::pi / 6;
  const Vec3 axis(std::sin(theta), 0, std::cos(theta));
  const double tip_z = 20 - depth + R * std::sin(theta);
  Scene sc;
  sc.stock = Stock(BoxShape{Vec3(0), Vec3(80, 40, 20)});
  const Tool tool = makeFlatEndMill(1, R, 20);
  const auto placed = [&](double length) {
    return std::vector<PlacedMove>{{&tool, rotationFromZ(axis), Vec3(10, 20, tip_z),
                                    Vec3(10 + length, 20, tip_z), kFirstCutTag}};
  };
  double cut_ms = 0;
  int runs = 0;
  CutStats stats;
  TriDexel model = TriDexel::create(sc.stock, {.resolution_mm = h}).value();
  for (auto _ : state) {
    cut_ms += cutOnce(sc, h, placed(50), model, stats);
    ++runs;
  }
  const double long_removed = removedVolume(model);
  CutStats short_stats;
  cutOnce(sc, h, placed(20), model, short_stats);
  const double a = R, b = R * std::sin(theta), c = 1 - depth / b;
  const double exact = 30 * a * b * (std::acos(c) - c * std::sqrt(1 - c * c));
  state.counters["cut_ms"] = cut_ms / runs;
  state.counters["general_rays_per_s"] =
      static_cast<double>(stats.general_rays) / (cut_ms / runs * 1e-3);
  state.counters["vol_err"] = (long_removed - removedVolume(model) - exact) / exact;
  state.SetLabel("h=" + std::to_string(h).substr(0, 5));
}
BENCHMARK(BM_TiltedGeneralMethod)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();

// Wherever the part sits: each end-mill kind slotting 19.4 mm along x across the top of a box
// whose faces lie at no multiple of h, 3.173 mm deep, straight or tilted 20 degrees across the
// move (y-z plane) or along it (x-z, a lead angle: the tool's sweep has an axial part), at
// lattice offsets 0, 0.25, 0.5 and 0.75 (h = 0.1). The exact answer is swept_tool_volume.h's;
// vol_err is the report's estimator, dexel_mean_vol_err the old one; searched counts the
// general_rays searched (the others lie on planes with searched neighbours, interpolated).
void BM_OffsetTilt(benchmark::State& state) {
  const double h = 0.1, depth = 3.173, from_x = 12.3, to_x = 31.7, y = 14.77, length = 20;
  const double offset = 0.25 * static_cast<double>(state.range(2));
  const int lean = static_cast<int>(state.range(1));  // 0 straight, 1 across the move, 2 along
  const double theta = lean != 0 ? 20 * std::numbers::pi / 180 : 0.0;
  const double taper = 10 * std::numbers::pi / 180;
  const Tool tools[] = {makeFlatEndMill(1, 4, length), makeBallEndMill(1, 4, length),
                        makeBullNoseEndMill(1, 4, 1.5, length),
                        makeTaperedEndMill(1, 1.5, taper, length)};
  const RevolvedProfile profiles[] = {flatProfile(4, length), ballProfile(4, length),
                                      bullNoseProfile(4, 1.5, length),
                                      taperedProfile(1.5, taper, length)};
  const auto kind = static_cast<std::size_t>(state.range(0));
  const Stock stock(BoxShape{Vec3(1.37, 2.113, 0.71), Vec3(41.93, 27.457, 17.289)});
  const Vec3 axis = lean == 2 ? Vec3(std::sin(theta), 0, std::cos(theta))
                              : Vec3(0, -std::sin(theta), std::cos(theta));
  const double tip_z = 17.289 - depth;
  const std::vector<PlacedMove> placed = {{&tools[kind], rotationFromZ(axis),
                                           Vec3(from_x, y, tip_z), Vec3(to_x, y, tip_z),
                                           kFirstCutTag}};
  double cut_ms = 0;
  int runs = 0;
  CutStats stats;
  TriDexel model =
      TriDexel::create(stock, {.resolution_mm = h, .grid_offset_cells = Vec3(offset)}).value();
  for (auto _ : state) {
    model =
        TriDexel::create(stock, {.resolution_mm = h, .grid_offset_cells = Vec3(offset)}).value();
    const auto t0 = std::chrono::steady_clock::now();
    stats = Cutter().cut(model, placed);
    cut_ms += ms(std::chrono::steady_clock::now() - t0);
    ++runs;
  }
  const double exact = lean == 2 ? sweptRemovedLeadMm3(profiles[kind], theta, depth, to_x - from_x)
                                 : sweptRemovedMm3(profiles[kind], theta, depth, to_x - from_x);
  const RemovedVolume removed = measureRemovedVolume(model);
  state.counters["cut_ms"] = cut_ms / runs;
  state.counters["general_rays"] = static_cast<double>(stats.general_rays);
  state.counters["searched"] = static_cast<double>(stats.general_searched);
  state.counters["ray_tests"] = static_cast<double>(stats.ray_tests);
  state.counters["ray_hits"] = static_cast<double>(stats.ray_hits);
  state.counters["vol_err"] = (removed.removed_mm3 - exact) / exact;
  state.counters["vol_bound"] = removed.error_bound_mm3 / exact;
  state.counters["measure_ms"] = removed.ms;
  state.counters["dexel_mean_vol_err"] = (dexelMeanRemoved(model) - exact) / exact;
  static const char* const kNames[] = {"flat", "ball", "bull-nose", "tapered"};
  static const char* const kLeans[] = {"straight", "across20", "along20"};
  state.SetLabel(std::string(kNames[kind]) + " " + kLeans[lean] +
                 " offset=" + std::to_string(offset).substr(0, 4));
}
BENCHMARK(BM_OffsetTilt)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Moves that cut nothing: 10^4 short moves 10 mm above the pocket's stock.
void BM_EmptyMoves(benchmark::State& state) {
  const Scene& sc = scene("pocket");
  const Tool& tool = sc.tools[0];
  std::vector<PlacedMove> placed;
  for (int i = 0; i < 10000; ++i) {
    const Vec3 a(10 + 0.008 * i, 50, 60), b(10 + 0.008 * (i + 1), 50, 60);
    placed.push_back({&tool, Mat3(1.0), a, b, kFirstCutTag});
  }
  TriDexel model = TriDexel::create(sc.stock, {.resolution_mm = 0.1}).value();
  for (auto _ : state) benchmark::DoNotOptimize(Cutter().cut(model, placed));
  state.counters["moves_per_s"] = benchmark::Counter(static_cast<double>(placed.size()),
                                                     benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_EmptyMoves)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dextwin::sim

BENCHMARK_MAIN();
