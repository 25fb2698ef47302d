#include "chunk_buffers.h"

#include "dextwin/sim/core/stopwatch.h"

#include <algorithm>
#include <cstring>
#include <unordered_set>

namespace dextwin::render {

GpuChunk ChunkBuffers::upload(const sim::ChunkMesh& mesh,
                              const PatchCoordinatesFn& patch_coordinates,
                              std::size_t& bytes) const {
  GpuChunk g;
  g.chunk = mesh.chunk;
  g.version = mesh.version;
  g.origin_mm = mesh.origin_mm;
  for (const glm::vec3& p : mesh.positions) g.bounds_mm.extend(mesh.origin_mm + sim::Vec3(p));

  // Planar patch coordinates, per vertex, from the first tag group that uses it.
  const std::size_t n = mesh.positions.size();
  std::vector<glm::vec2> uv;
  std::vector<std::uint32_t> tangents;
  if (patch_coordinates) {
    std::vector<std::uint32_t> vertex_tag(n, 0);
    std::vector<bool> seen(n, false);
    for (const sim::TagRange& r : mesh.groups) {
      for (std::uint32_t k = r.first_index; k < r.first_index + r.index_count; ++k) {
        const std::uint32_t v = mesh.indices[k];
        if (!seen[v]) seen[v] = true, vertex_tag[v] = r.tag;
      }
    }
    for (std::size_t v = 0; v < n && !g.has_patch_coordinates; ++v)
      if (seen[v] &&
          patch_coordinates(vertex_tag[v], mesh.worldPosition(static_cast<std::uint32_t>(v))))
        g.has_patch_coordinates = true;
    if (g.has_patch_coordinates) {
      uv.resize(n);
      tangents.resize(n, sim::packNormal({1.0f, 0.0f, 0.0f}));
      for (std::size_t v = 0; v < n; ++v) {
        if (!seen[v]) continue;
        const auto pc =
            patch_coordinates(vertex_tag[v], mesh.worldPosition(static_cast<std::uint32_t>(v)));
        if (!pc) continue;
        uv[v] = pc->uv_mm;
        tangents[v] = sim::packNormal(pc->tangent_u);
      }
    }
  }

  const std::size_t pos_bytes = n * sizeof(glm::vec3), normal_bytes = n * sizeof(std::uint32_t);
  const std::size_t uv_bytes = uv.size() * sizeof(glm::vec2);
  const std::size_t tangent_bytes = tangents.size() * sizeof(std::uint32_t);
  std::vector<std::byte> vdata(pos_bytes + normal_bytes + uv_bytes + tangent_bytes);
  std::memcpy(vdata.data(), mesh.positions.data(), pos_bytes);
  std::memcpy(vdata.data() + pos_bytes, mesh.normals.data(), normal_bytes);
  if (uv_bytes) {
    std::memcpy(vdata.data() + pos_bytes + normal_bytes, uv.data(), uv_bytes);
    std::memcpy(vdata.data() + pos_bytes + normal_bytes + uv_bytes, tangents.data(), tangent_bytes);
  }

  // Full-resolution indices, then each level's; group offsets rebased onto the element buffer.
  std::vector<std::uint32_t> idata(mesh.indices);
  g.levels.push_back({mesh.groups});
  g.lod_levels.push_back({0.0, mesh.triangleCount()});
  g.full_triangles = mesh.triangleCount();
  for (const sim::MeshLod& lod : mesh.lods) {
    if (lod.attempts > sim::kLodAttempts) continue;  // full resolution kept: nothing to gain
    const auto base = static_cast<std::uint32_t>(idata.size());
    idata.insert(idata.end(), lod.indices.begin(), lod.indices.end());
    ChunkGeometry::Level level{lod.groups};
    for (sim::TagRange& r : level.groups) r.first_index += base;
    g.levels.push_back(std::move(level));
    g.lod_levels.push_back({lod.target_error_mm, lod.triangleCount()});
  }

  g.vertices = Buffer::create();
  glNamedBufferStorage(g.vertices.get(),
                       static_cast<GLsizeiptr>(std::max<std::size_t>(vdata.size(), 4)),
                       vdata.data(), 0);
  g.indices = Buffer::create();
  glNamedBufferStorage(g.indices.get(),
                       static_cast<GLsizeiptr>(std::max<std::size_t>(idata.size() * 4, 4)),
                       idata.data(), 0);
  bytes = vdata.size() + idata.size() * 4;

  g.vertex_array = VertexArray::create();
  const GLuint vao = g.vertex_array.get();
  glVertexArrayElementBuffer(vao, g.indices.get());
  glVertexArrayVertexBuffer(vao, 0, g.vertices.get(), 0, sizeof(glm::vec3));
  glVertexArrayAttribFormat(vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(vao, 0, 0);
  glEnableVertexArrayAttrib(vao, 0);
  glVertexArrayVertexBuffer(vao, 1, g.vertices.get(), static_cast<GLintptr>(pos_bytes), 4);
  glVertexArrayAttribFormat(vao, 1, 4, GL_INT_2_10_10_10_REV, GL_TRUE, 0);
  glVertexArrayAttribBinding(vao, 1, 1);
  glEnableVertexArrayAttrib(vao, 1);
  if (g.has_patch_coordinates) {
    glVertexArrayVertexBuffer(vao, 2, g.vertices.get(),
                              static_cast<GLintptr>(pos_bytes + normal_bytes), sizeof(glm::vec2));
    glVertexArrayAttribFormat(vao, 2, 2, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao, 2, 2);
    glEnableVertexArrayAttrib(vao, 2);
    glVertexArrayVertexBuffer(vao, 3, g.vertices.get(),
                              static_cast<GLintptr>(pos_bytes + normal_bytes + uv_bytes), 4);
    glVertexArrayAttribFormat(vao, 3, 4, GL_INT_2_10_10_10_REV, GL_TRUE, 0);
    glVertexArrayAttribBinding(vao, 3, 3);
    glEnableVertexArrayAttrib(vao, 3);
  }
  return g;
}

ChunkSyncStats ChunkBuffers::sync(const sim::MeshSnapshot& snapshot,
                                  const PatchCoordinatesFn& patch_coordinates) {
  const auto t0 = std::chrono::steady_clock::now();
  ChunkSyncStats stats;
  std::unordered_set<std::uint64_t> present;
  // Clusters share the map with chunks: their keys carry the top bit and their tier (chunks per
  // side, 1 ... 32) in bits 57 ... 62, above z (cluster coordinates stay below 2^15).
  constexpr std::uint64_t kClusterBit = std::uint64_t{1} << 63;
  const auto clusterKey = [&](const sim::ClusterMesh& c) {
    return key(c.cluster) ^ (static_cast<std::uint64_t>(c.chunks_per_side & 63) << 57) ^
           kClusterBit;
  };
  const auto place = [&](const sim::ChunkMesh& mesh, std::uint64_t k,
                         const sim::ClusterMesh* cluster) {
    present.insert(k);
    auto it = resident_.find(k);
    if (it != resident_.end() && it->second.version == mesh.version) {
      ++stats.kept;
      return;
    }
    std::size_t bytes = 0;
    GpuChunk g = upload(mesh, patch_coordinates, bytes);
    if (cluster) {
      g.is_cluster = true;
      g.members = cluster->members;
      g.full_triangles = cluster->full_triangles;
      g.lod_levels.front().error_mm = cluster->error_mm;
    }
    resident_bytes_ += bytes;
    if (it != resident_.end()) {
      resident_bytes_ -= bytes_[k];
      it->second = std::move(g);
    } else {
      resident_.emplace(k, std::move(g));
    }
    bytes_[k] = bytes;
    stats.bytes_uploaded += bytes;
    ++stats.uploaded;
  };
  for (const auto& mesh : snapshot.chunks)
    if (mesh && !mesh->empty()) place(*mesh, key(mesh->chunk), nullptr);
  for (const auto& cluster : snapshot.clusters)
    if (cluster && !cluster->mesh.empty())
      place(cluster->mesh, clusterKey(*cluster), cluster.get());
  for (auto it = resident_.begin(); it != resident_.end();) {
    if (present.count(it->first)) {
      ++it;
      continue;
    }
    resident_bytes_ -= bytes_[it->first];
    bytes_.erase(it->first);
    it = resident_.erase(it);
    ++stats.dropped;
  }
  order_.clear();
  for (const auto& mesh : snapshot.chunks)
    if (mesh && !mesh->empty()) order_.push_back(&resident_.at(key(mesh->chunk)));
  cluster_order_.clear();
  for (const auto& cluster : snapshot.clusters)
    if (cluster && !cluster->mesh.empty())
      cluster_order_.push_back(&resident_.at(clusterKey(*cluster)));
  geometry_order_.assign(order_.begin(), order_.end());
  cluster_geometry_order_.assign(cluster_order_.begin(), cluster_order_.end());
  snapshot_version_ = snapshot.version;
  stats.ms = sim::msSince(t0);
  return stats;
}

}  // namespace dextwin::render
