// Live session benchmarks: what one batch of samples costs a sim::Session on one core — applying
// it (validation, motion planning, cutting) and re-meshing what it changed — as the server's
// writer pays it, with the error reached.
//
// The pocket scene recorded at 2 kHz and 3000 mm/min, in batches of 2 samples (1 ms of
// machining), 100 (50 ms) and 10 000 (5 s), at h = 0.1 mm (the scene's) and 0.25 mm (the demo's).
// A batch's cost is counted from a point where the tool is in the material (the first 20 % of
// the path are applied untimed), over a fixed number of batches. Counters:
//   apply_ms, mesh_ms     mean per batch (wall); batch_ms their sum; target for 2-sample
//                         batches at h = 0.1: <= 2 ms (issue 12). mesh_every:40 re-meshes once
//                         every 40 batches, as the server does (its 40 ms mesh interval):
//                         mesh_ms is then the re-mesh cost shared out per batch
//   samples_per_s         trajectory samples applied (and meshed) per second of wall time
//   chunks_per_batch      mesh chunks contoured again per batch
//   removed_rel_err       the 10 000-sample runs go through the whole pocket: their removed
//                         volume against DESIGN.md's exact 48 655.23 mm^3 (the others stop early
//                         and report the difference to the same batches applied in one go,
//                         which must be 0: incremental equals batch)
//
// ChordFit/bounded:0|1: the motion planner's merge test alone over the same samples (tolerance
// h / 20 at h = 0.1), the exact test of every point against the bounds that decide most points
// in O(1); ns_per_point, exact_tests, and differing_answers against the exact run (must be 0).
//
//   build/release/tests/bench/bench_session [--benchmark_filter=Live]
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/process/chord_fit.h"
#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/process/session.h"
#include "dextwin/sim/scene/scene_load.h"
#include "exact_solid.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace dextwin::sim {
namespace {

using Clock = std::chrono::steady_clock;

Scene pocket(double h) {
  auto loaded = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/pocket.json");
  if (!loaded) {
    std::fprintf(stderr, "%s\n", loaded.error().message.c_str());
    std::exit(1);
  }
  loaded->settings.resolution_mm = h;
  return std::move(loaded).value();
}

std::vector<SampleBatch> recordPocket(const Scene& scene, std::size_t batch_samples) {
  RecordOptions options;
  options.batch_samples = batch_samples;
  auto batches = recordScene(scene, options);
  if (!batches) {
    std::fprintf(stderr, "%s\n", batches.error().message.c_str());
    std::exit(1);
  }
  return std::move(batches).value();
}

double removedMm3(const Session& s) {
  return s.simulation().stock_volume.mean_mm3 - measureVolume(s.model()).mean_mm3;
}

double ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// args: batch samples, h in µm, mesh chunk edge in cells, batches per re-mesh (1: every batch;
// 40: the server's cadence for 1 ms batches, SessionHost's 40 ms mesh_interval).
void BM_LiveBatch(benchmark::State& state) {
  const auto batch_samples = static_cast<std::size_t>(state.range(0));
  const double h = 1e-3 * static_cast<double>(state.range(1));
  const int chunk_cells = static_cast<int>(state.range(2));
  const auto mesh_every = static_cast<std::size_t>(state.range(3));
  const Scene scene = pocket(h);
  const std::vector<SampleBatch> batches = recordPocket(scene, batch_samples);
  const bool whole = batch_samples >= 10'000;
  const std::size_t warm = whole ? 0 : batches.size() / 5;
  const std::size_t timed =
      whole ? batches.size() : std::min<std::size_t>(400, batches.size() - warm);

  double apply_ms = 0, mesh_ms = 0, removed = 0, reference = 0;
  std::uint64_t chunks = 0, samples = 0;
  for (auto _ : state) {
    state.PauseTiming();
    SessionOptions options;
    options.threads = 1;
    options.chunk_cells = chunk_cells;
    auto session = Session::create(scene, options);
    if (!session) {
      state.SkipWithError(session.error().message.c_str());
      return;
    }
    for (std::size_t i = 0; i < warm; ++i) (void)session->apply(batches[i]);
    (void)session->updateMesh();
    apply_ms = mesh_ms = 0;
    chunks = samples = 0;
    state.ResumeTiming();
    for (std::size_t i = warm; i < warm + timed; ++i) {
      const Clock::time_point t0 = Clock::now();
      const BatchOutcome o = session->apply(batches[i]);
      const Clock::time_point t1 = Clock::now();
      const bool mesh = (i - warm + 1) % mesh_every == 0 || i + 1 == warm + timed;
      const MeshUpdateStats m = mesh ? session->updateMesh() : MeshUpdateStats{};
      const Clock::time_point t2 = Clock::now();
      if (!o.accepted) {
        state.SkipWithError(o.reason.c_str());
        return;
      }
      apply_ms += ms(t1 - t0);
      mesh_ms += ms(t2 - t1);
      chunks += m.chunks_visited;
      samples += batches[i].trajectory.size();
    }
    state.PauseTiming();
    removed = removedMm3(*session);
    if (!whole) {  // the same batches in one session without meshing in between
      auto once = Session::create(scene, options);
      for (std::size_t i = 0; i < warm + timed; ++i) (void)once->apply(batches[i]);
      reference = removedMm3(*once);
    }
    state.ResumeTiming();
  }
  const double n = static_cast<double>(timed);
  state.counters["apply_ms"] = apply_ms / n;
  state.counters["mesh_ms"] = mesh_ms / n;
  state.counters["batch_ms"] = (apply_ms + mesh_ms) / n;
  state.counters["samples_per_s"] = static_cast<double>(samples) / (1e-3 * (apply_ms + mesh_ms));
  state.counters["chunks_per_batch"] = static_cast<double>(chunks) / n;
  state.counters["removed_rel_err"] =
      whole ? std::abs(removed - kPocketRemovedMm3) / kPocketRemovedMm3
            : std::abs(removed - reference) / std::max(reference, 1e-300);
}
BENCHMARK(BM_LiveBatch)
    ->ArgsProduct({{2, 100, 10'000}, {100, 250}, {16, 24, 48}, {1}})
    ->Args({2, 100, 48, 40})
    ->Args({2, 250, 48, 40})
    ->ArgNames({"samples", "h_um", "chunk", "mesh_every"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

// The merge decisions over a path as the planner makes them (a point that does not fit ends the
// chord at the one before; chords hold at most 1024 points).
std::vector<char> mergeAnswers(const std::vector<Vec3>& path, double tol, bool bounded,
                               std::size_t& exact_tests) {
  ChordFit fit(tol, bounded);
  fit.start(path[0]);
  fit.add(path[1]);
  std::vector<char> answers;
  answers.reserve(path.size());
  exact_tests = 0;
  for (std::size_t i = 2; i < path.size(); ++i) {
    const bool fits = fit.points().size() < 1024 && fit.fits(path[i]);
    answers.push_back(fits ? 1 : 0);
    if (!fits) {
      exact_tests += fit.exactTests();
      const Vec3 end = fit.points().back();
      fit = ChordFit(tol, bounded);
      fit.start(end);
    }
    fit.add(path[i]);
  }
  exact_tests += fit.exactTests();
  return answers;
}

void BM_ChordFit(benchmark::State& state) {
  const bool bounded = state.range(0) != 0;
  const Scene scene = pocket(0.1);
  std::vector<Vec3> path;
  for (const SampleBatch& b : recordPocket(scene, 10'000))
    for (const TrajectorySample& t : b.trajectory) path.push_back(t.position_mm);
  const double tol = 0.1 / 20;
  std::size_t exact_tests = 0, reference_tests = 0;
  const std::vector<char> reference = mergeAnswers(path, tol, false, reference_tests);
  std::vector<char> answers;
  for (auto _ : state) answers = mergeAnswers(path, tol, bounded, exact_tests);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < answers.size(); ++i) differing += answers[i] != reference[i];
  state.counters["ns_per_point"] = benchmark::Counter(
      static_cast<double>(path.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["exact_tests"] = static_cast<double>(exact_tests);
  state.counters["differing_answers"] = static_cast<double>(differing);
}
BENCHMARK(BM_ChordFit)->Arg(0)->Arg(1)->ArgName("bounded")->Unit(benchmark::kMillisecond);

// The service's own cost per sample: the pocket's samples lifted 20 mm above the stock (no
// material: validation, planning and the cutter's per-move work only), whole recording in batches
// of `samples`. samples_per_s is the ingest ceiling of one session.
void BM_AirSamples(benchmark::State& state) {
  const auto batch_samples = static_cast<std::size_t>(state.range(0));
  const Scene scene = pocket(0.25);
  std::vector<SampleBatch> batches = recordPocket(scene, batch_samples);
  if (batches.size() > 2000) batches.resize(2000);
  for (auto& b : batches) {
    for (auto& s : b.trajectory) s.position_mm.z += 20.0;
  }
  std::size_t samples = 0;
  for (const auto& b : batches) samples += b.trajectory.size();
  double seconds = 0;
  for (auto _ : state) {
    state.PauseTiming();
    SessionOptions options;
    auto session = Session::create(scene, options);
    state.ResumeTiming();
    const Clock::time_point t0 = Clock::now();
    for (const auto& b : batches) {
      if (!session->apply(b).accepted) state.SkipWithError("refused");
    }
    seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    state.PauseTiming();
    state.counters["removed_mm3"] = removedMm3(*session);  // must be 0: nothing is touched
    state.ResumeTiming();
  }
  state.counters["samples_per_s"] = static_cast<double>(samples) / seconds;
  state.counters["us_per_batch"] = 1e6 * seconds / static_cast<double>(batches.size());
}
BENCHMARK(BM_AirSamples)
    ->Arg(1)
    ->Arg(100)
    ->Arg(10'000)
    ->ArgName("samples")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace dextwin::sim

BENCHMARK_MAIN();
