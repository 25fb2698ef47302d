#include "dextwin/sim/surface/triangle_mesh.h"

#include <algorithm>

namespace dextwin::sim {

TriangleMesh mergeChunks(const MeshSnapshot& snapshot, const MergeOptions& options) {
  TriangleMesh out;
  // The index buffer and groups of each chunk at the level asked for.
  struct Source {
    const ChunkMesh* mesh;
    const std::vector<std::uint32_t>* indices;
    const std::vector<TagRange>* groups;
    std::uint32_t first_ref;  // of its vertices in the running count over all chunks
  };
  std::vector<Source> sources;
  std::uint32_t refs = 0;
  for (const auto& c : snapshot.chunks) {
    Source s{c.get(), &c->indices, &c->groups, refs};
    if (options.lod >= 0 && static_cast<std::size_t>(options.lod) < c->lods.size()) {
      s.indices = &c->lods[static_cast<std::size_t>(options.lod)].indices;
      s.groups = &c->lods[static_cast<std::size_t>(options.lod)].groups;
    }
    sources.push_back(s);
    refs += static_cast<std::uint32_t>(c->vertexCount());
  }
  // (cell, ref) of every vertex the chosen triangles use; sorting groups each cell's copies,
  // first chunk first.
  std::vector<std::uint8_t> used(refs, 0);
  for (const Source& s : sources) {
    for (std::uint32_t i : *s.indices) used[s.first_ref + i] = 1;
  }
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys;
  keys.reserve(refs);
  for (std::size_t si = 0; si < sources.size(); ++si) {
    const Source& s = sources[si];
    for (std::uint32_t i = 0; i < s.mesh->vertexCount(); ++i) {
      if (used[s.first_ref + i]) {
        keys.emplace_back(s.mesh->globalVertexKey(i, snapshot.cells), s.first_ref + i);
      }
    }
  }
  std::sort(keys.begin(), keys.end());
  // Chunk of a ref: sources are in ref order.
  const auto sourceOf = [&](std::uint32_t ref) -> const Source& {
    auto it = std::upper_bound(sources.begin(), sources.end(), ref,
                               [](std::uint32_t r, const Source& s) { return r < s.first_ref; });
    return *(it - 1);
  };
  std::vector<std::uint32_t> merged(refs, 0);
  out.positions_mm.reserve(keys.size());
  out.normals.reserve(keys.size());
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    const Source& first = sourceOf(keys[i].second);
    Vec3 normal_sum(0.0);
    const auto id = static_cast<std::uint32_t>(out.positions_mm.size());
    out.positions_mm.push_back(first.mesh->worldPosition(keys[i].second - first.first_ref));
    for (; j < keys.size() && keys[j].first == keys[i].first; ++j) {
      const std::uint32_t ref = keys[j].second;
      merged[ref] = id;
      // Split copies within the first chunk: their normals together make the cell's normal.
      if (ref - first.first_ref < first.mesh->vertexCount() && ref >= first.first_ref) {
        normal_sum += Vec3(first.mesh->normal(ref - first.first_ref));
      }
    }
    const double len = glm::length(normal_sum);
    out.normals.emplace_back(len > 0 ? normal_sum / len : Vec3(0.0, 0.0, 1.0));
    i = j;
  }
  std::size_t index_count = 0;
  for (const Source& s : sources) index_count += s.indices->size();
  out.indices.reserve(index_count);
  out.triangle_tags.reserve(index_count / 3);
  for (const Source& s : sources) {
    for (const TagRange& g : *s.groups) {
      for (std::uint32_t i = g.first_index; i < g.first_index + g.index_count; ++i) {
        out.indices.push_back(merged[s.first_ref + (*s.indices)[i]]);
      }
      out.triangle_tags.insert(out.triangle_tags.end(), g.index_count / 3, g.tag);
    }
  }
  return out;
}

}  // namespace dextwin::sim
