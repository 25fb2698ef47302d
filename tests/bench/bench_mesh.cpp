// Surface benchmarks: run time together with the error reached, against DESIGN.md's exact answers.
//
//   Full      the whole surface of pocket / scallops at h = 0.5 ... 0.05 mm, one and two
//             threads: mesh time, triangles, the vertices' distance to the exact solid (RMS on
//             smooth faces, max everywhere), the mesh volume's error, non-manifold edges, and for
//             scallops the scallop height measured on the mesh (at lattice offsets 0 and 0.5).
//   Lod       simplification of every chunk within 0.5 h: time, triangle ratio, the sampled
//             deviation between full and simplified meshes and the simplifier's estimate.
//   Move      re-meshing after each small move of the pocket's R5 end mill (a new pass 2 mm below
//             the floor), and after every 10 moves (frame-paced), per move.
//   Live      10 000 moves of 0.02 mm at h = 0.1 mm (four passes, each 0.5 mm deeper), re-meshed
//             after each move and after every 33 (a 30 Hz frame at 1 kHz samples), per move.
//
//   build/release/tests/bench/bench_mesh [--benchmark_filter=Full]
#include "dextwin/sim/kernel/cutter.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/sim/surface/mesh_deviation.h"
#include "dextwin/sim/surface/mesh_topology.h"
#include "dextwin/sim/surface/surface_mesher.h"
#include "dextwin/sim/surface/triangle_mesh.h"
#include "exact_solid.h"
#include "mesh_probe.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

namespace dextwin::sim {
namespace {

const double kResolutions[] = {0.5, 0.25, 0.125, 0.1, 0.05};

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

const Scene& scene(const std::string& name) {
  static std::map<std::string, Scene> scenes;
  auto it = scenes.find(name);
  if (it == scenes.end()) {
    auto loaded = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/" + name + ".json");
    if (!loaded) {
      std::fprintf(stderr, "%s\n", loaded.error().message.c_str());
      std::exit(1);
    }
    it = scenes.emplace(name, std::move(loaded).value()).first;
  }
  return it->second;
}

Simulation simulated(const std::string& name, double h, double offset = 0.0) {
  SimulationOptions o;
  o.resolution_mm = h;
  o.grid_offset_cells = Vec3(offset);
  auto sim = simulate(scene(name), o);
  if (!sim) {
    std::fprintf(stderr, "%s\n", sim.error().message.c_str());
    std::exit(1);
  }
  return std::move(sim).value();
}

ExactSolid exactSolid(const std::string& name) {
  return name == "pocket" ? ExactSolid(scene(name), ExactSolid::Kind::Flat, 5.0, 25.0)
                          : ExactSolid(scene(name), ExactSolid::Kind::Ball, 5.0, 20.0);
}

double exactRemainingMm3(const std::string& name) {
  return name == "pocket" ? 500000.0 - kPocketRemovedMm3 : 300000.0 - scallopsRemovedMm3();
}

// Distance of the vertices to the exact solid: RMS over vertices alone in their cell (smooth
// faces), max over all.
struct VertexError {
  double rms_smooth_mm = 0, max_mm = 0;
};
VertexError vertexError(const MeshSnapshot& snap, const ExactSolid& solid) {
  VertexError e;
  double sum2 = 0;
  std::size_t smooth = 0;
  for (const auto& c : snap.chunks) {
    for (std::uint32_t v = 0; v < c->vertexCount(); ++v) {
      const double d = std::abs(solid.sdf(c->worldPosition(v)));
      e.max_mm = std::max(e.max_mm, d);
      const bool alone =
          (v == 0 || c->vertex_cells[v - 1] != c->vertex_cells[v]) &&
          (v + 1 == c->vertexCount() || c->vertex_cells[v + 1] != c->vertex_cells[v]);
      if (alone) {
        sum2 += d * d;
        ++smooth;
      }
    }
  }
  e.rms_smooth_mm = smooth ? std::sqrt(sum2 / static_cast<double>(smooth)) : 0.0;
  return e;
}

// Scallop height between the passes y = 30 and 32 at x = 50, measured on the mesh, mm.
double scallopHeightOnMesh(const TriangleMesh& mesh, double h) {
  const TopProfile profile(mesh, 50.0, 29.9, 32.1);
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
  for (double y = 30.0; y <= 32.0 + 1e-12; y += h / 50) {
    const double z = profile.z(y);
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
  }
  return std::max(zmax, profile.z(31.0)) - zmin;
}

void BM_Full(benchmark::State& state, const std::string& name) {
  const double h = kResolutions[state.range(0)];
  const int threads = static_cast<int>(state.range(1));
  Simulation sim = simulated(name, h);
  MesherSettings settings;
  settings.threads = threads;
  std::shared_ptr<const MeshSnapshot> snap;
  MeshUpdateStats st;
  for (auto _ : state) {
    SurfaceMesher mesher(settings);
    const auto t0 = Clock::now();
    st = mesher.rebuild(sim.model);
    state.SetIterationTime(msSince(t0) * 1e-3);
    snap = mesher.snapshot();
  }
  const TriangleMesh mesh = mergeChunks(*snap);
  const VertexError err = vertexError(*snap, exactSolid(name));
  const MeshTopology topo = analyzeTopology(mesh);
  const double exact = exactRemainingMm3(name);
  state.counters["triangles"] = static_cast<double>(mesh.triangleCount());
  state.counters["chunks"] = static_cast<double>(snap->chunks.size());
  state.counters["Mtri_per_s"] =
      benchmark::Counter(static_cast<double>(mesh.triangleCount()) * 1e-6,
                         benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rms_smooth_per_h"] = err.rms_smooth_mm / h;
  state.counters["max_per_h"] = err.max_mm / h;
  state.counters["vol_err"] = (meshVolume(mesh) - exact) / exact;
  state.counters["non_manifold"] = static_cast<double>(topo.non_manifold_edges);
  state.counters["watertight"] = topo.watertight;
  if (name == "scallops") {
    state.counters["cusp_err_per_h"] = (scallopHeightOnMesh(mesh, h) - kScallopHeightMm) / h;
    // Half a cell off: rays through the cusps, the cusp on a cell face.
    Simulation shifted = simulated(name, h, 0.5);
    SurfaceMesher mesher(settings);
    mesher.rebuild(shifted.model);
    state.counters["cusp_err_half_per_h"] =
        (scallopHeightOnMesh(mergeChunks(*mesher.snapshot()), h) - kScallopHeightMm) / h;
  }
  state.SetLabel(name + " h=" + std::to_string(h).substr(0, 5) +
                 " threads=" + std::to_string(threads));
}

void BM_Lod(benchmark::State& state, const std::string& name) {
  const double h = kResolutions[state.range(0)];
  Simulation sim = simulated(name, h);
  SurfaceMesher mesher;
  mesher.rebuild(sim.model);
  const auto snap = mesher.snapshot();
  const MaterialKey material = materialKeyOf(sim.model);
  std::vector<ChunkMesh> with_lod;
  for (auto _ : state) {
    with_lod.clear();
    const auto t0 = Clock::now();
    for (const auto& c : snap->chunks) {
      ChunkMesh m = *c;
      m.lods.push_back(simplifyChunk(m, 0.5 * h, material));
      with_lod.push_back(std::move(m));
    }
    state.SetIterationTime(msSince(t0) * 1e-3);
  }
  std::size_t full = 0, lod = 0;
  double deviation = 0, estimate = 0;
  const std::size_t stride = h >= 0.125 ? 1 : 4;  // deviation sampled on every stride-th chunk
  for (std::size_t i = 0; i < with_lod.size(); ++i) {
    full += with_lod[i].triangleCount();
    lod += with_lod[i].lods[0].triangleCount();
    estimate = std::max(estimate, with_lod[i].lods[0].estimated_error_mm);
    if (i % stride == 0) deviation = std::max(deviation, lodDeviation(with_lod[i], 0).maxMm());
  }
  state.counters["full_tri"] = static_cast<double>(full);
  state.counters["lod_tri"] = static_cast<double>(lod);
  state.counters["ratio_pct"] = 100.0 * static_cast<double>(lod) / static_cast<double>(full);
  state.counters["deviation_per_h"] = deviation / h;
  state.counters["estimate_per_h"] = estimate / h;
  state.SetLabel(name + " h=" + std::to_string(h).substr(0, 5) + " error bound 0.5 h");
}

// Small moves of the pocket's R5 flat end mill along y = y_mm from x = 25 to 75 at z = 38 (2 mm
// below the floor), each further pass 0.5 mm deeper, cut and re-meshed every `pace` moves; times
// per move.
struct MoveRun {
  double cut_ms = 0, mesh_ms = 0, chunks = 0;
  int moves = 0;
};
MoveRun smallMoves(Simulation& sim, SurfaceMesher& mesher, double step_mm, int moves, int pace,
                   double y_mm) {
  const Tool& tool = scene("pocket").tools[0];
  Cutter cutter;
  MoveRun r;
  double x = 25.0, z = 38.0;
  for (int i = 0; i < moves; ++i) {
    const double x1 = x + step_mm;
    const PlacedMove m{&tool, Mat3(1.0), Vec3(x, y_mm, z), Vec3(x1, y_mm, z),
                       sim.model.addCutRecord({1, 0, 1, 0, 0})};
    auto t0 = Clock::now();
    cutter.cut(sim.model, std::span<const PlacedMove>(&m, 1));
    r.cut_ms += msSince(t0);
    if ((i + 1) % pace == 0 || i + 1 == moves) {
      t0 = Clock::now();
      r.chunks += static_cast<double>(mesher.update(sim.model).chunks_visited);
      r.mesh_ms += msSince(t0);
    }
    if (x1 > 75.0) {  // the next pass 0.5 mm deeper: every move cuts new material
      x = 25.0;
      z -= 0.5;
    } else {
      x = x1;
    }
  }
  r.moves = moves;
  return r;
}

void reportMoves(benchmark::State& state, const MoveRun& r, int pace) {
  state.counters["cut_ms_per_move"] = r.cut_ms / r.moves;
  state.counters["mesh_ms_per_move"] = r.mesh_ms / r.moves;
  state.counters["chunks_per_update"] = r.chunks / std::ceil(static_cast<double>(r.moves) / pace);
}

void BM_Move(benchmark::State& state) {
  const double h = kResolutions[state.range(0)];
  const int pace = static_cast<int>(state.range(1));
  Simulation sim = simulated("pocket", h);
  SurfaceMesher mesher;
  mesher.update(sim.model);
  MoveRun total;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const MoveRun r = smallMoves(sim, mesher, 0.5, 40, pace, 50.0);
    state.SetIterationTime(msSince(t0) * 1e-3);
    total.cut_ms += r.cut_ms;
    total.mesh_ms += r.mesh_ms;
    total.chunks += r.chunks;
    total.moves += r.moves;
  }
  reportMoves(state, total, pace);
  // The incremental mesh equals a fresh one (asserted in the tests; counted here).
  SurfaceMesher fresh;
  fresh.rebuild(sim.model);
  std::size_t differ = 0;
  const auto a = mesher.snapshot(), b = fresh.snapshot();
  if (a->chunks.size() != b->chunks.size()) {
    differ = std::max(a->chunks.size(), b->chunks.size());
  } else {
    for (std::size_t i = 0; i < a->chunks.size(); ++i)
      differ += !a->chunks[i]->sameSurface(*b->chunks[i]);
  }
  state.counters["chunks_differing"] = static_cast<double>(differ);
  state.SetLabel("pocket h=" + std::to_string(h).substr(0, 5) + " 0.5 mm moves, re-mesh every " +
                 std::to_string(pace));
}

void BM_Live(benchmark::State& state) {
  const double h = 0.1;
  const int pace = static_cast<int>(state.range(0));
  Simulation sim = simulated("pocket", h);
  SurfaceMesher mesher;
  mesher.update(sim.model);
  MoveRun r;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    r = smallMoves(sim, mesher, 0.02, 10000, pace, 60.0);
    state.SetIterationTime(msSince(t0) * 1e-3);
  }
  reportMoves(state, r, pace);
  state.SetLabel("pocket h=0.1 10000 moves of 0.02 mm, re-mesh every " + std::to_string(pace));
}

void fullArgs(benchmark::internal::Benchmark* b) {
  for (int i = 0; i < 5; ++i) b->Args({i, 1});
  b->Args({3, 2});
  b->Args({4, 2});
}

BENCHMARK_CAPTURE(BM_Full, pocket, std::string("pocket"))
    ->Apply(fullArgs)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Full, scallops, std::string("scallops"))
    ->Apply(fullArgs)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Lod, pocket, std::string("pocket"))
    ->DenseRange(0, 3)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Lod, scallops, std::string("scallops"))
    ->DenseRange(0, 3)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_Move)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {1, 10}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_Live)->Arg(1)->Arg(33)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace dextwin::sim

BENCHMARK_MAIN();
