#include "dextwin/sim/surface/cluster_lod.h"

#include <algorithm>
#include <iterator>
#include <map>
#include <unordered_map>

namespace dextwin::sim {
namespace {

struct WeldKey {
  glm::ivec3 cell{0};  // global dual-contouring cell
  std::uint32_t sheet = 0;
  std::uint32_t normal = 0;
  bool operator==(const WeldKey&) const = default;
};
struct WeldKeyHash {
  std::size_t operator()(const WeldKey& k) const {
    std::uint64_t h = static_cast<std::uint32_t>(k.cell.x);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.cell.y);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.cell.z);
    h = h * 0x9E3779B97F4A7C15ull ^ (std::uint64_t{k.normal} << 2 | k.sheet);
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

// The global cell and the sheet of vertex v of m (the decoding of ChunkMesh::vertex_cells).
WeldKey weldKey(const ChunkMesh& m, std::uint32_t v) {
  const std::uint32_t k = m.vertex_cells[v], local = k / 4;
  const auto n = static_cast<std::uint32_t>(m.cell_stride);
  const glm::ivec3 cell = m.first_cell + glm::ivec3(local % n, (local / n) % n, local / (n * n));
  return {cell, k % 4, m.normals[v]};
}

// The members' full-resolution triangles over welded vertices, grouped by tag (ascending), with
// welding keys local to the block (first_cell, cell_stride) so that mergeChunks can weld the
// cluster to its neighbours as it welds chunks.
ChunkMesh weld(std::span<const ChunkMesh* const> members) {
  ChunkMesh u;
  u.origin_mm = members.front()->origin_mm;
  glm::ivec3 lo = members.front()->first_cell, hi = lo;
  for (const ChunkMesh* m : members) {
    lo = glm::min(lo, m->first_cell);
    hi = glm::max(hi, m->first_cell + glm::ivec3(m->cell_stride));
  }
  u.first_cell = lo;
  u.cell_stride = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const auto n = static_cast<std::uint32_t>(u.cell_stride);
  // The keys are 32-bit (cell index * 4 + sheet): a block of more than 1625 cells per side
  // does not fit, and is left without a cluster.
  if (4ull * n * n * n > 0xFFFFFFFFull) return {};
  std::unordered_map<WeldKey, std::uint32_t, WeldKeyHash> index_of;
  std::map<std::uint32_t, std::vector<std::uint32_t>> by_tag;
  std::vector<std::uint32_t> remap;
  for (const ChunkMesh* m : members) {
    remap.resize(m->vertexCount());
    const glm::vec3 shift(m->origin_mm - u.origin_mm);
    for (std::uint32_t v = 0; v < m->vertexCount(); ++v) {
      const WeldKey key = weldKey(*m, v);
      const auto [it, inserted] =
          index_of.try_emplace(key, static_cast<std::uint32_t>(u.positions.size()));
      if (inserted) {
        const glm::uvec3 local(key.cell - lo);
        u.positions.push_back(m->positions[v] + shift);
        u.normals.push_back(m->normals[v]);
        u.vertex_cells.push_back(((local.z * n + local.y) * n + local.x) * 4 + key.sheet);
      }
      remap[v] = it->second;
    }
    for (const TagRange& g : m->groups) {
      std::vector<std::uint32_t>& out = by_tag[g.tag];
      for (std::uint32_t i = g.first_index; i < g.first_index + g.index_count; ++i)
        out.push_back(remap[m->indices[i]]);
    }
  }
  for (const auto& [tag, indices] : by_tag) {
    u.groups.push_back({tag, static_cast<std::uint32_t>(u.indices.size()),
                        static_cast<std::uint32_t>(indices.size())});
    u.indices.insert(u.indices.end(), indices.begin(), indices.end());
  }
  return u;
}

}  // namespace

std::optional<ClusterMesh> buildCluster(std::span<const ChunkMesh* const> members,
                                        const glm::ivec3& cluster,
                                        std::span<const double> errors_mm,
                                        const MaterialKey& material) {
  if (members.empty() || errors_mm.empty()) return std::nullopt;
  ClusterMesh c;
  c.cluster = cluster;
  for (const ChunkMesh* m : members) {
    c.members.push_back(m->chunk);
    c.full_triangles += m->triangleCount();
    c.version = std::max(c.version, m->version);
  }
  const ChunkMesh united = weld(members);
  if (united.empty()) return std::nullopt;
  std::vector<MeshLod> levels;
  for (std::size_t i = 0; i < errors_mm.size(); ++i) {
    // The members' own levels at this error (or their full resolution where they have none):
    // a cluster level with as many triangles would save nothing over drawing them.
    std::size_t members_triangles = 0;
    for (const ChunkMesh* m : members) {
      members_triangles += i < m->lods.size() ? m->lods[i].triangleCount() : m->triangleCount();
    }
    MeshLod lod = simplifyChunk(united, errors_mm[i], material, members_triangles);
    if (lod.attempts > kLodAttempts) {
      if (levels.empty()) return std::nullopt;
      continue;
    }
    levels.push_back(std::move(lod));
  }
  c.error_mm = levels.front().target_error_mm;

  // Only the vertices the levels use, in first-use order.
  std::vector<std::uint32_t> compact(united.vertexCount(), ~0u);
  c.mesh.chunk = cluster;
  c.mesh.version = c.version;
  c.mesh.origin_mm = united.origin_mm;
  c.mesh.first_cell = united.first_cell;
  c.mesh.cell_stride = united.cell_stride;
  for (MeshLod& lod : levels) {
    for (std::uint32_t& v : lod.indices) {
      if (compact[v] == ~0u) {
        compact[v] = static_cast<std::uint32_t>(c.mesh.positions.size());
        c.mesh.positions.push_back(united.positions[v]);
        c.mesh.normals.push_back(united.normals[v]);
        c.mesh.vertex_cells.push_back(united.vertex_cells[v]);
      }
      v = compact[v];
    }
  }
  c.mesh.indices = std::move(levels.front().indices);
  c.mesh.groups = std::move(levels.front().groups);
  c.mesh.lods.assign(std::make_move_iterator(levels.begin() + 1),
                     std::make_move_iterator(levels.end()));
  return c;
}

}  // namespace dextwin::sim
