#include "dextwin/sim/surface/removed_volume.h"

#include "dextwin/sim/core/stopwatch.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>
#include <vector>

namespace dextwin::sim {

double chunkVolume(const ChunkMesh& mesh, const Vec3& reference_mm) {
  const Vec3 shift = mesh.origin_mm - reference_mm;
  double six_volume = 0.0;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const Vec3 a = shift + Vec3(mesh.positions[mesh.indices[t]]);
    const Vec3 b = shift + Vec3(mesh.positions[mesh.indices[t + 1]]);
    const Vec3 c = shift + Vec3(mesh.positions[mesh.indices[t + 2]]);
    six_volume += glm::dot(a, glm::cross(b, c));
  }
  return six_volume / 6.0;
}

void addChunkAreas(const ChunkMesh& mesh, double sign, std::map<std::uint32_t, double>& out) {
  for (const TagRange& g : mesh.groups) {
    double area = 0;
    for (std::uint32_t t = g.first_index; t + 2 < g.first_index + g.index_count; t += 3) {
      const Vec3 a(mesh.positions[mesh.indices[t]]), b(mesh.positions[mesh.indices[t + 1]]),
          c(mesh.positions[mesh.indices[t + 2]]);
      area += 0.5 * glm::length(glm::cross(b - a, c - a));
    }
    out[g.tag] += sign * area;
  }
}

RemovedVolume measureRemovedVolume(const TriDexel& model, const ContourSettings& contour,
                                   int threads, const MeshSnapshot* current,
                                   PristineChunkCache* cache) {
  const auto t0 = std::chrono::steady_clock::now();
  RemovedVolume out;
  const std::vector<glm::ivec3> changed = model.chunks().changedChunks();
  out.chunks = changed.size();
  if (changed.empty()) return out;
  // The lattice's centre as the reference keeps the terms small wherever the part sits.
  const Vec3 reference =
      model.frame().origin_mm + 0.5 * Vec3(model.frame().cells) * model.frame().h_mm;

  // Per chunk, summed in chunk order afterwards: the same figures whatever the thread count.
  struct Sums {
    double model = 0, model_terms = 0, model_abs = 0;
    std::map<std::uint32_t, double> areas;  // the model's side
    PristineChunk pristine;
    bool reused = false, cached = false;
  };
  if (cache != nullptr) {
    const GridFrame& f = model.frame();
    if (cache->frame.origin_mm != f.origin_mm || cache->frame.h_mm != f.h_mm ||
        cache->frame.cells != f.cells || cache->chunk_cells != model.chunks().chunkCells()) {
      cache->frame = f;
      cache->chunk_cells = model.chunks().chunkCells();
      cache->chunks.clear();
    }
  }
  // The current mesh's chunk at a chunk coordinate (its chunks are in chunk index order), or null
  // when that chunk has no surface.
  const glm::ivec3 dims = model.chunks().dims();
  const auto indexOf = [&](const glm::ivec3& c) {
    return (static_cast<std::size_t>(c.z) * dims.y + c.y) * dims.x + c.x;
  };
  const auto currentChunk = [&](const glm::ivec3& c) -> const ChunkMesh* {
    const auto& list = current->chunks;
    const auto it = std::lower_bound(list.begin(), list.end(), indexOf(c),
                                     [&](const std::shared_ptr<const ChunkMesh>& m, std::size_t i) {
                                       return indexOf(m->chunk) < i;
                                     });
    return it != list.end() && (*it)->chunk == c ? it->get() : nullptr;
  };
  // The pristine lattice costs a slot per ray: set up only when a chunk is not in the cache.
  const bool all_cached =
      cache != nullptr && std::all_of(changed.begin(), changed.end(), [&](const glm::ivec3& c) {
        return cache->chunks.count(indexOf(c)) != 0;
      });
  const std::optional<TriDexel> stock =
      all_cached ? std::nullopt : std::optional<TriDexel>(model.pristine());
  std::vector<Sums> per_chunk(changed.size());
  const ChunkMesh no_surface;  // a changed chunk the current mesh has no surface in
  tbb::enumerable_thread_specific<ChunkContourer> contourers(
      [&] { return ChunkContourer(contour); });
  tbb::task_arena arena(std::max(1, threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, changed.size(), 1), [&](const auto& r) {
      ChunkContourer& contourer = contourers.local();
      ContourStats stats;
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        Sums& out_i = per_chunk[i];
        const PristineChunk* known = nullptr;
        if (cache != nullptr) {
          const auto hit = cache->chunks.find(indexOf(changed[i]));
          if (hit != cache->chunks.end()) known = &hit->second;
        }
        if (known != nullptr) {
          out_i.pristine = *known;
          out_i.cached = true;
        } else {
          const ChunkMesh before = contourer.contour(*stock, changed[i], stats);
          out_i.pristine.volume_mm3 = chunkVolume(before, reference);
          out_i.pristine.terms_mm3 = before.volume_gap_mm3 + before.volume_sag_mm3;
          out_i.pristine.terms_abs_mm3 = before.volume_terms_abs_mm3;
          addChunkAreas(before, 1.0, out_i.pristine.area_mm2);
        }
        ChunkMesh fresh;
        const ChunkMesh* after = current != nullptr ? currentChunk(changed[i]) : nullptr;
        if (current != nullptr && after == nullptr) after = &no_surface;
        if (after == nullptr) {
          fresh = contourer.contour(model, changed[i], stats);
          after = &fresh;
        }
        out_i.model = chunkVolume(*after, reference);
        out_i.model_terms = after->volume_gap_mm3 + after->volume_sag_mm3;
        out_i.model_abs = after->volume_terms_abs_mm3;
        addChunkAreas(*after, 1.0, out_i.areas);
        out_i.reused = current != nullptr;
      }
    });
  });
  double stock_terms = 0, model_terms = 0;
  for (std::size_t i = 0; i < per_chunk.size(); ++i) {
    Sums& s = per_chunk[i];
    out.stock_mesh_mm3 += s.pristine.volume_mm3;
    out.model_mesh_mm3 += s.model;
    stock_terms += s.pristine.terms_mm3;
    model_terms += s.model_terms;
    out.error_bound_mm3 += s.pristine.terms_abs_mm3 + s.model_abs;
    for (const auto& [tag, area] : s.pristine.area_mm2) out.area_change_mm2[tag] -= area;
    for (const auto& [tag, area] : s.areas) out.area_change_mm2[tag] += area;
    out.reused_chunks += s.reused ? 1 : 0;
    out.cached_chunks += s.cached ? 1 : 0;
    if (cache != nullptr && !s.cached)
      cache->chunks.emplace(indexOf(changed[i]), std::move(s.pristine));
  }
  out.mesh_removed_mm3 = out.stock_mesh_mm3 - out.model_mesh_mm3;
  out.removed_mm3 = (out.stock_mesh_mm3 - stock_terms) - (out.model_mesh_mm3 - model_terms);
  out.ms = msSince(t0);
  return out;
}

}  // namespace dextwin::sim
