#include "dextwin/sim/surface/surface_mesher.h"

#include "dextwin/sim/core/stopwatch.h"
#include "dextwin/sim/surface/cluster_lod.h"

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <chrono>

namespace dextwin::sim {
namespace {

std::size_t chunkIndex(const glm::ivec3& c, const glm::ivec3& dims) {
  return (static_cast<std::size_t>(c.z) * dims.y + c.y) * dims.x + c.x;
}

}  // namespace

std::size_t MeshSnapshot::triangleCount() const {
  std::size_t n = 0;
  for (const auto& c : chunks) n += c->triangleCount();
  return n;
}

std::size_t MeshSnapshot::vertexCount() const {
  std::size_t n = 0;
  for (const auto& c : chunks) n += c->vertexCount();
  return n;
}

MaterialKey materialKeyOf(const TriDexel& model) {
  return [&model](std::uint32_t tag) -> std::uint64_t {
    if (const CutRecord* r = model.cutRecord(tag)) {
      return (std::uint64_t{1} << 63) | (std::uint64_t{r->tool_id} << 32) | r->tooth_id;
    }
    return tag;
  };
}

std::vector<glm::ivec3> chunksWithEnds(const TriDexel& model) {
  const GridFrame& f = model.frame();
  const ChunkFlags& flags = model.chunks();
  const int S = flags.chunkCells();
  const glm::ivec3 dims = flags.dims();
  std::vector<std::uint8_t> hit(flags.size(), 0);
  const auto range = [&](int axis, int first, int last, int& c0, int& c1) {
    const int top = dims[axis] * S - 1;
    c0 = std::clamp(first, 0, top) / S;
    c1 = std::clamp(last, 0, top) / S;
  };
  for (int k = 0; k < 3; ++k) {
    const int u = axisU(k), v = axisV(k);
    const DexelGrid& grid = model.grid(k);
    DexelGrid::Scratch scratch;
    for (int iv = 0; iv < grid.countV(); ++iv) {
      int v0, v1;
      range(v, iv - kMeshHaloRays, iv + kMeshHaloRays, v0, v1);
      for (int iu = 0; iu < grid.countU(); ++iu) {
        const auto intervals = grid.ray(iu, iv, scratch);
        if (intervals.empty()) continue;
        int u0, u1;
        range(u, iu - kMeshHaloRays, iu + kMeshHaloRays, u0, u1);
        glm::ivec3 c;
        for (const DexelInterval& in : intervals) {
          for (std::uint32_t pos : {in.lo.pos, in.hi.pos}) {
            // The end lies between nodes n and n + 1; windows reading it reach it from
            // kMeshHaloAlong nodes away.
            const int n = static_cast<int>(std::floor(f.position(k, pos) / f.h_mm - 0.5));
            int k0, k1;
            range(k, n - kMeshHaloAlong, n + 1 + kMeshHaloAlong, k0, k1);
            for (c[v] = v0; c[v] <= v1; ++c[v]) {
              for (c[u] = u0; c[u] <= u1; ++c[u]) {
                for (c[k] = k0; c[k] <= k1; ++c[k]) hit[chunkIndex(c, dims)] = 1;
              }
            }
          }
        }
      }
    }
  }
  std::vector<glm::ivec3> out;
  for (int z = 0; z < dims.z; ++z) {
    for (int y = 0; y < dims.y; ++y) {
      for (int x = 0; x < dims.x; ++x) {
        if (hit[chunkIndex({x, y, z}, dims)]) out.emplace_back(x, y, z);
      }
    }
  }
  return out;
}

SurfaceMesher::SurfaceMesher(const MesherSettings& settings)
    : settings_(settings), published_(std::make_shared<const MeshSnapshot>()) {
  settings_.threads = std::max(1, settings_.threads);
}

MeshUpdateStats SurfaceMesher::rebuild(TriDexel& model) {
  dims_ = model.chunks().dims();
  chunks_.assign(model.chunks().size(), nullptr);
  clusters_.clear();
  model.takeDirtyChunks();  // a full mesh visits every chunk with ends
  return remesh(model, chunksWithEnds(model));
}

MeshUpdateStats SurfaceMesher::update(TriDexel& model) {
  if (version_ == 0 || dims_ != model.chunks().dims()) return rebuild(model);
  return remesh(model, model.takeDirtyChunks());
}

MeshUpdateStats SurfaceMesher::remesh(TriDexel& model, const std::vector<glm::ivec3>& list) {
  using Clock = std::chrono::steady_clock;
  MeshUpdateStats stats;
  const std::uint64_t version = ++version_;
  stats.version = version;
  stats.chunks_visited = list.size();

  struct Result {
    std::shared_ptr<const ChunkMesh> mesh;
    bool changed = false;
    double contour_ms = 0, lod_ms = 0;
  };
  std::vector<Result> results(list.size());
  const ContourSettings contour_settings = settings_.contour;
  tbb::enumerable_thread_specific<ChunkContourer> contourers(
      [&contour_settings] { return ChunkContourer(contour_settings); });
  tbb::enumerable_thread_specific<ContourStats> contour_stats;
  const MaterialKey material = materialKeyOf(model);
  const TriDexel& read_model = model;

  const auto t0 = Clock::now();
  tbb::task_arena arena(settings_.threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, list.size(), 1), [&](const auto& r) {
      ChunkContourer& contourer = contourers.local();
      ContourStats& cs = contour_stats.local();
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const auto tc = Clock::now();
        ChunkMesh mesh = contourer.contour(read_model, list[i], cs);
        results[i].contour_ms = msSince(tc);
        const auto& old = chunks_[chunkIndex(list[i], dims_)];
        if (mesh.empty()) {
          results[i].changed = old != nullptr;
          continue;
        }
        if (old && old->sameSurface(mesh)) {
          results[i].mesh = old;
          continue;
        }
        const auto tl = Clock::now();
        for (double e : settings_.lod_errors_mm) {
          mesh.lods.push_back(simplifyChunk(mesh, e, material));
        }
        results[i].lod_ms = msSince(tl);
        mesh.version = version;
        results[i].mesh = std::make_shared<const ChunkMesh>(std::move(mesh));
        results[i].changed = true;
      }
    });
  });
  stats.wall_ms = msSince(t0);

  for (std::size_t i = 0; i < list.size(); ++i) {
    chunks_[chunkIndex(list[i], dims_)] = std::move(results[i].mesh);
    stats.chunks_changed += results[i].changed;
    stats.contour_ms += results[i].contour_ms;
    stats.lod_ms += results[i].lod_ms;
  }
  for (const ContourStats& cs : contour_stats) stats.contour += cs;

  if (settings_.cluster_chunks.empty() || settings_.lod_errors_mm.empty()) {
    clusters_.clear();
  } else {
    const auto tk = Clock::now();
    std::vector<glm::ivec3> changed;
    for (std::size_t i = 0; i < list.size(); ++i)
      if (results[i].changed) changed.push_back(list[i]);
    clusters_.resize(settings_.cluster_chunks.size());
    arena.execute([&] {
      for (std::size_t tier = 0; tier < settings_.cluster_chunks.size(); ++tier)
        stats.clusters_built += recluster(tier, changed, material, version);
    });
    stats.cluster_ms = msSince(tk);
  }

  auto snap = std::make_shared<MeshSnapshot>();
  snap->version = version;
  snap->h_mm = model.frame().h_mm;
  snap->cells = model.frame().cells;
  snap->chunk_cells = model.chunks().chunkCells();
  snap->chunk_dims = dims_;
  for (const auto& c : chunks_) {
    if (c) snap->chunks.push_back(c);
  }
  if (!clusters_.empty()) snap->cluster_chunks = settings_.cluster_chunks;
  for (const auto& tier : clusters_)
    for (const auto& c : tier)
      if (c) snap->clusters.push_back(c);
  published_.store(std::move(snap));
  return stats;
}

std::uint64_t SurfaceMesher::recluster(std::size_t tier, const std::vector<glm::ivec3>& changed,
                                       const MaterialKey& material, std::uint64_t version) {
  const int k = settings_.cluster_chunks[tier];
  if (k <= 0) return 0;
  const glm::ivec3 dims = (dims_ + k - 1) / k;
  std::vector<std::shared_ptr<const ClusterMesh>>& slots = clusters_[tier];
  const std::size_t count =
      static_cast<std::size_t>(dims.x) * static_cast<std::size_t>(dims.y) * dims.z;
  std::vector<std::uint8_t> dirty(count, 0);
  if (slots.size() != count) {
    slots.assign(count, nullptr);
    std::fill(dirty.begin(), dirty.end(), 1);
  }
  for (const glm::ivec3& c : changed) dirty[chunkIndex(c / k, dims)] = 1;
  std::vector<glm::ivec3> todo;
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x)
        if (dirty[chunkIndex({x, y, z}, dims)]) todo.push_back({x, y, z});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, todo.size(), 1), [&](const auto& r) {
    std::vector<const ChunkMesh*> members;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      members.clear();
      const glm::ivec3 lo = todo[i] * k, hi = glm::min(lo + k, dims_);
      for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y)
          for (int x = lo.x; x < hi.x; ++x)
            if (const auto& c = chunks_[chunkIndex({x, y, z}, dims_)]) members.push_back(c.get());
      std::optional<ClusterMesh> built =
          buildCluster(members, todo[i], settings_.lod_errors_mm, material);
      std::shared_ptr<const ClusterMesh>& slot = slots[chunkIndex(todo[i], dims)];
      if (!built) {
        slot = nullptr;
        continue;
      }
      built->chunks_per_side = k;
      built->version = version;
      built->mesh.version = version;
      slot = std::make_shared<const ClusterMesh>(std::move(*built));
    }
  });
  return todo.size();
}

}  // namespace dextwin::sim
