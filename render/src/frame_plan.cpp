#include "dextwin/render/frame_plan.h"

#include <algorithm>
#include <map>
#include <string>
#include <unordered_set>

namespace dextwin::render {

namespace {

// The chunks in view: clusters standing in for their members, then the other chunks the frustum
// does not cull, each with its candidate levels for chooseLods.
struct Visibility {
  std::vector<PlannedChunk> visible;
  std::vector<LodCandidate> candidates;
};

Visibility findVisible(std::span<const ChunkGeometry* const> chunks,
                       std::span<const ChunkGeometry* const> clusters, const Camera& camera,
                       double max_error_px, FrameStats& stats) {
  const Frustum frustum = camera.frustum();
  const auto pixelsPerMmAt = [&](const ChunkGeometry& c) {
    return camera.pixelsPerMm(glm::clamp(camera.eye_mm, c.bounds_mm.lo, c.bounds_mm.hi));
  };
  Visibility v;
  std::unordered_set<std::uint64_t> in_cluster;
  // Largest tier first (the snapshot lists tiers ascending): a cluster some of whose members a
  // larger one already draws is skipped.
  for (std::size_t k = clusters.size(); k-- > 0;) {
    const ChunkGeometry* c = clusters[k];
    const double ppm = pixelsPerMmAt(*c);
    if (c->lod_levels.front().error_mm * ppm > max_error_px) continue;
    if (std::any_of(c->members.begin(), c->members.end(),
                    [&](const glm::ivec3& m) { return in_cluster.count(chunkKey(m)) > 0; }))
      continue;
    for (const glm::ivec3& m : c->members) in_cluster.insert(chunkKey(m));
    if (!frustum.intersects(c->bounds_mm)) continue;
    v.visible.push_back({k, true, 0});
    v.candidates.push_back({c->lod_levels, ppm});
    ++stats.clusters_drawn;
  }
  for (std::size_t k = 0; k < chunks.size(); ++k) {
    const ChunkGeometry* c = chunks[k];
    if (in_cluster.count(chunkKey(c->chunk))) {
      ++stats.chunks_in_clusters;
      continue;
    }
    if (!frustum.intersects(c->bounds_mm)) {
      ++stats.chunks_culled;
      continue;
    }
    v.visible.push_back({k, false, 0});
    v.candidates.push_back({c->lod_levels, pixelsPerMmAt(*c)});
  }
  return v;
}

// Whether each material has a triangle group in the chunks' chosen levels.
std::vector<bool> materialsInView(const FramePlan& plan,
                                  std::span<const ChunkGeometry* const> chunks,
                                  std::span<const ChunkGeometry* const> clusters,
                                  const MaterialTable& materials) {
  std::vector<bool> used(materials.materials().size(), false);
  for (const PlannedChunk& p : plan.visible) {
    const ChunkGeometry& c = *(p.cluster ? clusters : chunks)[p.index];
    for (const sim::TagRange& g : c.levels[static_cast<std::size_t>(p.level)].groups)
      used[materials.materialOf(g.tag)] = true;
  }
  return used;
}

// The materials in view by feature set. A material whose patch the look lacks is drawn without
// one.
std::vector<VariantGroup> groupByVariant(const std::vector<bool>& used, const PlanLook& look,
                                         ViewMode mode) {
  const MaterialTable& materials = *look.materials;
  std::map<FeatureSet, std::vector<std::uint32_t>> by_variant;
  for (std::uint32_t m = 0; m < materials.materials().size(); ++m) {
    if (!used[m]) continue;
    Material effective = materials.material(m);
    const bool patch_ok =
        effective.patch < 0 ||
        (static_cast<std::size_t>(effective.patch) < look.patches.size() &&
         look.patches[static_cast<std::size_t>(effective.patch)] != PatchShape::Missing);
    if (!patch_ok) effective.patch = -1;
    by_variant[featuresFor(mode, effective, look.has_environment)].push_back(m);
  }
  std::vector<VariantGroup> groups;
  groups.reserve(by_variant.size());
  for (auto& [features, members] : by_variant) groups.push_back({features, std::move(members)});
  return groups;
}

// ShadingPath's decision; Deferred is refused where the frame cannot be deferred.
Result<bool> shadeDeferred(const FrameSettings& settings, const std::vector<VariantGroup>& variants,
                           std::size_t materials_in_view, int target_samples) {
  switch (settings.shading) {
    case ShadingPath::Forward:
      return false;
    case ShadingPath::Deferred:
      if (target_samples != 1) {
        return Error{"FrameSettings.shading deferred needs a 1-sample target; this one has " +
                     std::to_string(target_samples) + " samples"};
      }
      if (materials_in_view > kMaxDeferredMaterials) {
        return Error{"FrameSettings.shading deferred: " + std::to_string(materials_in_view) +
                     " materials in view, more than the " + std::to_string(kMaxDeferredMaterials) +
                     " the stencil can tell apart"};
      }
      return true;
    case ShadingPath::Auto: {
      // Where the look is costly: the lit looks, and any view that samples a height field or
      // noise. The tool view, and the others without a patch or noise, are faster forward.
      bool costly = settings.mode == ViewMode::Metal || settings.mode == ViewMode::Pbr;
      for (const VariantGroup& v : variants)
        costly = costly || v.features.count("HEIGHT_FIELD") > 0 || v.features.count("NOISE") > 0;
      return target_samples == 1 && materials_in_view <= kMaxDeferredMaterials && costly;
    }
  }
  return false;
}

// The deferred path's stencil slots and each material's screen rectangle.
void placeDeferredMaterials(FramePlan& plan, const std::vector<bool>& used,
                            std::span<const ChunkGeometry* const> chunks,
                            std::span<const ChunkGeometry* const> clusters,
                            const MaterialTable& materials, const Camera& camera) {
  const std::size_t count = materials.materials().size();
  plan.stencil_slot.assign(count, 0);
  plan.screen_rect.assign(count, PixelRect{});
  int next = 1;
  for (std::size_t m = 0; m < count; ++m)
    if (used[m]) plan.stencil_slot[m] = next++;
  for (const PlannedChunk& p : plan.visible) {
    const ChunkGeometry& c = *(p.cluster ? clusters : chunks)[p.index];
    bool rect_known = false;
    PixelRect chunk_rect;
    for (const sim::TagRange& g : c.levels[static_cast<std::size_t>(p.level)].groups) {
      if (g.index_count == 0) continue;
      if (!rect_known) {
        chunk_rect = screenRect(camera, c.bounds_mm);
        rect_known = true;
      }
      PixelRect& r = plan.screen_rect[materials.materialOf(g.tag)];
      r = unite(r, chunk_rect);
    }
  }
}

}  // namespace

std::uint64_t chunkKey(const glm::ivec3& c) {
  const auto u = [](int v) {
    return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v)) & 0x1FFFFFu;
  };
  return u(c.x) | (u(c.y) << 21) | (u(c.z) << 42);
}

FeatureSet featuresFor(ViewMode mode, const Material& material, bool has_environment) {
  FeatureSet f{viewModeDefine(mode)};
  const bool shaded = mode == ViewMode::Metal || mode == ViewMode::Pbr;
  if (shaded && has_environment) f.insert("ENVIRONMENT");
  if ((shaded || mode == ViewMode::Normals) && material.noisy()) f.insert("NOISE");
  if ((shaded || mode == ViewMode::Normals || mode == ViewMode::Height ||
       mode == ViewMode::Roughness) &&
      material.patch >= 0)
    f.insert("HEIGHT_FIELD");
  return f;
}

Result<FramePlan> planFrame(std::span<const ChunkGeometry* const> chunks,
                            std::span<const ChunkGeometry* const> clusters, const PlanLook& look,
                            const Camera& camera, const FrameSettings& settings,
                            int target_samples) {
  FramePlan plan;
  FrameStats& stats = plan.stats;
  stats.chunks = chunks.size();
  for (const ChunkGeometry* c : chunks) plan.part_bounds_mm.extend(c->bounds_mm);
  Visibility v = findVisible(chunks, clusters, camera, settings.max_error_px, stats);
  const LodChoice lods = chooseLods(v.candidates, settings.max_error_px, settings.triangle_budget);
  plan.visible = std::move(v.visible);
  for (std::size_t i = 0; i < plan.visible.size(); ++i) plan.visible[i].level = lods.level[i];
  stats.chunks_drawn = plan.visible.size() - stats.clusters_drawn;
  stats.max_lod_error_px = lods.max_error_px;
  stats.budget_limited = lods.budget_limited;
  for (const PlannedChunk& p : plan.visible)
    stats.triangles_full += (p.cluster ? clusters : chunks)[p.index]->full_triangles;

  if (!look.materials) return Error{"PlanLook.materials is null"};
  const MaterialTable& materials = *look.materials;
  const std::vector<bool> used = materialsInView(plan, chunks, clusters, materials);
  plan.materials_in_view = static_cast<std::size_t>(std::count(used.begin(), used.end(), true));
  plan.variants = groupByVariant(used, look, settings.mode);

  Result<bool> deferred =
      shadeDeferred(settings, plan.variants, plan.materials_in_view, target_samples);
  if (!deferred) return deferred.error();
  plan.deferred = *deferred;
  stats.deferred = plan.deferred;
  if (plan.deferred) placeDeferredMaterials(plan, used, chunks, clusters, materials, camera);

  // Patch coordinates only where a planar patch is in view (cylindrical ones need none).
  for (const VariantGroup& g : plan.variants)
    if (g.features.count("HEIGHT_FIELD"))
      for (std::uint32_t m : g.materials)
        if (look.patches[static_cast<std::size_t>(materials.material(m).patch)] ==
            PatchShape::Planar)
          plan.planar_patch_in_view = true;
  return plan;
}

}  // namespace dextwin::render
