// Micro-topography benchmarks: run time together with the error reached, against DESIGN.md's
// exact answers for the `turning` scene (Rt = 3.068 µm, Ra = 0.787 µm without vibration).
//
//   Patch      the display height field (angles x axial points over 100 mm) with the paper's two
//              0.5 µm modes, against resolution; the paper's case is 359 x 1000.
//   TurningScene  the standard scene end to end at h = 0.1 mm: machining time over simulation time.
//   TurningDexels its dexel part alone (stock lattice, stock volume, revolved cut) on 1 and 2
//              threads: wall time of each phase and the volume error.
//   LiveTurning  the same pass streamed as 1 kHz samples in batches of 33 (30 frames a second):
//              time per batch, machining time over simulation time, and the largest difference
//              of the rays between z = 1 and 99 mm from the process description's dexels.
//   SectorCut  one such batch's sector cut alone, per span of the turn: time against rays changed.
//   BroachPatch  the standard broaching scene's patch (rows along the stroke x columns along the
//              contour) against resolution: time, samples per 180 Hz vibration mark (below 2
//              the patch aliases them), and cells no tooth reached (0 expected).
//   Roughness  a roughness profile (5 cut-offs of 0.8 mm plus run-out) of the vibration-free cut
//              against samples per feed mark: time, and the Rt and Ra errors reached.
//
//   build/release/tests/bench/bench_topography
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/process/live_turning.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/process/turning_analysis.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/sim/topography/broach_topography.h"
#include "dextwin/sim/topography/roughness.h"
#include "dextwin/sim/topography/turning_topography.h"
#include "standard_turning.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>

namespace dextwin::sim {
namespace {

using Clock = std::chrono::steady_clock;

void BM_Patch(benchmark::State& state) {
  const int angles = static_cast<int>(state.range(0)), points = static_cast<int>(state.range(1));
  const auto v = Vibration::fromModes({{0, 91.93, 0.5, 0.0}, {0, 117.83, 0.5, 1.0}});
  const auto t = TurningTopography::create(standardTurningCut(), *v);
  HeightPatch p;
  for (auto _ : state) {
    p = t->patch("turned", angles, points, 0.0, 100.0);
    benchmark::DoNotOptimize(p.offsets_um.data());
  }
  state.counters["samples_per_feed"] = t->sampling(p).samples_per_feed;
  state.counters["aliased"] = t->sampling(p).aliased;
  state.counters["Mpoints_per_s"] = benchmark::Counter(
      static_cast<double>(angles) * points * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Roughness(benchmark::State& state) {
  const int per_feed = static_cast<int>(state.range(0));
  const auto t = TurningTopography::create(standardTurningCut(), Vibration());
  const double spacing = 0.14 / per_feed;
  const int n = 6 * static_cast<int>(std::lround(0.8 / spacing));  // whole samples a cut-off
  ProfileRoughness r{};
  for (auto _ : state) {
    std::vector<double> mm = t->axialProfileUm(0.3, 40.0, spacing, n);
    for (double& h : mm) h *= 1e-3;
    r = profileRoughness(mm, spacing, {}).value();
    benchmark::DoNotOptimize(r);
  }
  state.counters["Rt_err"] = (r.Rt_um - kTurningRt0Um) / kTurningRt0Um;
  state.counters["Ra_err"] = (r.Ra_um - kTurningRaUm) / kTurningRaUm;  // DESIGN.md, 3 digits
  state.counters["samples"] = n;
}

// The standard `turning` scene end to end at h = 0.1 mm: the dexels' revolved cut plus the
// micro-topography (the 359 x 1000 patch, roughness profiles, areal patch, chatter), against the
// 30.6 s the machine takes to cut it.
void BM_TurningScene(benchmark::State& state) {
  auto scene = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/turning.json");
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  SimulationOptions o;
  o.resolution_mm = 0.1;
  double sim_ms = 0, topo_ms = 0, volume_err = 0, ra = 0, cutting_s = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    auto sim = simulate(*scene, o);
    sim_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    t0 = Clock::now();
    auto a = analyzeTurning(*scene->processes[0].turning);
    topo_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const double exact = std::numbers::pi * 2500.0 * 100.0;
    volume_err = (measureVolume(sim->model).mean_mm3 - exact) / exact;
    ra = a->roughness.Ra_um;
    cutting_s = a->cutting_time_s;
  }
  state.counters["sim_ms"] = sim_ms;
  state.counters["topography_ms"] = topo_ms;
  state.counters["machining_over_sim"] = cutting_s * 1e3 / (sim_ms + topo_ms);
  state.counters["vol_err"] = volume_err;
  state.counters["Ra_err"] = (ra - kTurningRaUm) / kTurningRaUm;
}

// The dexel part of the `turning` scene on its own, per thread count: the stock as a lattice and
// its volume measured (every stock ray's spans built and encoded), then the revolved cut.
void BM_TurningDexels(benchmark::State& state) {
  auto scene = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/turning.json");
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  SimulationOptions o;
  o.resolution_mm = 0.1;
  o.threads = static_cast<int>(state.range(0));
  double sim_ms = 0, measure_ms = 0, cut_ms = 0, volume_err = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    auto sim = simulate(*scene, o);
    sim_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    state.SetIterationTime(sim_ms * 1e-3);  // the volume check below is not the simulation's
    measure_ms = sim->timings.measure_ms;
    cut_ms = sim->timings.cut_ms;
    const double exact = std::numbers::pi * 2500.0 * 100.0;
    volume_err = (measureVolume(sim->model).mean_mm3 - exact) / exact;
  }
  state.counters["sim_ms"] = sim_ms;
  state.counters["stock_measure_ms"] = measure_ms;
  state.counters["cut_ms"] = cut_ms;
  state.counters["vol_err"] = volume_err;
}

void BM_LiveTurning(benchmark::State& state) {
  auto scene = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/turning.json");
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  const double h = 0.1;
  const int threads = static_cast<int>(state.range(0));
  SimulationOptions o;
  o.resolution_mm = h;
  const auto reference = simulate(*scene, o);
  const TurningProcess& t = *scene->processes[0].turning;
  TurningCut cut = standardTurningCut();
  cut.z_start_mm = t.pass.start_mm;
  cut.z_end_mm = t.pass.end_mm;
  const std::vector<TurningSample> samples = turningSamples(cut, Vibration(), 1000.0);
  double total_ms = 0, worst_batch_ms = 0, deviation_mm = 0;
  std::size_t batches = 0;
  for (auto _ : state) {
    TriDexelSettings settings;
    settings.resolution_mm = h;
    auto model = TriDexel::create(scene->stock, settings);
    LiveTurningSetup setup;
    setup.tool_id = t.tool_id;
    setup.nose_radius_mm = t.nose_radius_mm;
    auto live = LiveTurning::create(setup);
    total_ms = worst_batch_ms = 0;
    batches = 0;
    for (std::size_t i = 0; i < samples.size(); i += 33) {
      const std::size_t n = std::min<std::size_t>(33, samples.size() - i);
      const auto t0 = Clock::now();
      auto r = live->append(*model, std::span<const TurningSample>(samples.data() + i, n), threads);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      if (!r) {
        state.SkipWithError(r.error().message.c_str());
        return;
      }
      total_ms += ms;
      worst_batch_ms = std::max(worst_batch_ms, ms);
      ++batches;
    }
    state.SetIterationTime(total_ms / 1e3);
    // Against the process description: the rays across the axis away from the pass's ends.
    deviation_mm = 0;
    const GridFrame& f = model->frame();
    DexelGrid::Scratch sa, sb;
    for (int k = 0; k < 2; ++k) {
      for (int iv = 0; iv < model->grid(k).countV(); ++iv) {
        for (int iu = 0; iu < model->grid(k).countU(); ++iu) {
          // z is v for the x rays, u for the y rays.
          const double z = f.origin_mm.z + f.node(k == 0 ? iv : iu);
          if (z < 1 || z > 99) continue;
          const auto a = model->grid(k).ray(iu, iv, sa);
          const auto b = reference->model.grid(k).ray(iu, iv, sb);
          if (a.size() != b.size()) {
            deviation_mm = std::max(deviation_mm, 1e9);  // a topology difference
            continue;
          }
          for (std::size_t j = 0; j < a.size(); ++j) {
            deviation_mm = std::max(
                {deviation_mm, std::abs(f.position(k, a[j].lo.pos) - f.position(k, b[j].lo.pos)),
                 std::abs(f.position(k, a[j].hi.pos) - f.position(k, b[j].hi.pos))});
          }
        }
      }
    }
  }
  state.counters["batches"] = static_cast<double>(batches);
  state.counters["ms_per_batch"] = total_ms / static_cast<double>(batches);
  state.counters["worst_batch_ms"] = worst_batch_ms;
  state.counters["machining_over_sim"] = cut.cuttingTimeS() * 1e3 / total_ms;
  state.counters["max_dev_mm"] = deviation_mm;
}

// One batch's sector cut on its own, as the live stream cuts it: the standard scene's pass, a
// span of per mille of a revolution at a time from one revolution back, down from z = 100: time
// per cut against rays changed per cut (what it touches).
void BM_SectorCut(benchmark::State& state) {
  auto scene = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/turning.json");
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  const double turns = static_cast<double>(state.range(0)) / 1000.0, feed = 0.14;
  TriDexelSettings settings;
  settings.resolution_mm = 0.1;
  auto model = TriDexel::create(scene->stock, settings);
  double z = 100, angle = 0, updates = 0, cuts = 0;
  for (auto _ : state) {
    RevolvedCut c;
    c.radius_mm = 50;
    c.nose_radius_mm = 0.8;
    c.start_mm = z - feed * turns;
    c.end_mm = z + feed;
    c.angle0_rad = angle - turns * kFullTurnRad;
    c.angle1_rad = angle;
    updates += static_cast<double>(
        cutRevolved(*model, c, static_cast<int>(state.range(1)))->interval_updates);
    ++cuts;
    z -= feed * turns;
    angle -= turns * kFullTurnRad;
  }
  state.counters["rays_changed_per_cut"] = updates / cuts;
}

void BM_BroachPatch(benchmark::State& state) {
  auto scene = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/broaching.json");
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  const BroachingProcess& b = *scene->processes[0].broaching;
  auto topo =
      BroachTopography::create(b.teeth, b.motion, broachStockSection(scene->stock, b.motion.start));
  if (!topo) {
    state.SkipWithError(topo.error().message.c_str());
    return;
  }
  const int rows = static_cast<int>(state.range(0)), cols = static_cast<int>(state.range(1));
  std::int64_t uncut = 0;
  double spacing = 0;
  for (auto _ : state) {
    auto p = topo->patch("slot", rows, cols);
    if (!p) {
      state.SkipWithError(p.error().message.c_str());
      return;
    }
    uncut = p->uncut_cells;
    spacing = p->patch.rowSpacingMm();
    benchmark::DoNotOptimize(p->patch.offsets_um.data());
  }
  // The 180 Hz mode at the cutting speed leaves marks speed / 180 apart along the stroke.
  state.counters["samples_per_mark"] = b.motion.speed_mm_per_s / 180.0 / spacing;
  state.counters["uncut_cells"] = static_cast<double>(uncut);
  state.counters["Mcells_per_s"] = benchmark::Counter(
      static_cast<double>(rows) * cols * static_cast<double>(state.iterations()) / 1e6,
      benchmark::Counter::kIsRate);
}

BENCHMARK(BM_TurningScene)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_SectorCut)
    ->Args({770, 1})
    ->Args({770, 2})
    ->Args({100, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BroachPatch)
    ->Args({200, 1000})
    ->Args({1000, 1000})
    ->Args({4000, 2000})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LiveTurning)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(1);
BENCHMARK(BM_TurningDexels)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(5);
BENCHMARK(BM_Patch)
    ->Args({90, 250})
    ->Args({180, 500})
    ->Args({359, 1000})
    ->Args({359, 10000})
    ->Args({720, 20000})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Roughness)
    ->Arg(10)
    ->Arg(50)
    ->Arg(100)
    ->Arg(500)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dextwin::sim

BENCHMARK_MAIN();
