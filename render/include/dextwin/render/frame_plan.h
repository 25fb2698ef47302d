// frame_plan: what a frame draws, decided without GL — the chunks in view (clusters standing in
// for their members), the level of detail of each, the materials in view grouped by shader
// variant, and whether the frame is shaded forward or deferred.
//
// FrameRenderer::render brings the chunks to the GPU, calls planFrame on what they hold, then runs
// the passes that draw the plan (render/src/frame_passes.h), after Filament's split of its frame
// graph from its backend. The plan reads only plain values, so it is tested without a context.
#pragma once

#include "dextwin/render/camera.h"
#include "dextwin/render/frame_settings.h"
#include "dextwin/render/lod_select.h"
#include "dextwin/render/material.h"
#include "dextwin/sim/surface/chunk_mesh.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace dextwin::render {

// A chunk (or a cluster) as the planner sees it: the GL-free part of what ChunkBuffers keeps on
// the GPU for it.
struct ChunkGeometry {
  glm::ivec3 chunk{0};
  std::uint64_t version = 0;
  sim::Vec3 origin_mm{0.0};
  sim::Aabb bounds_mm;  // of its vertices, world
  // Level 0 is full resolution; groups' first_index are offsets into the chunk's element buffer.
  struct Level {
    std::vector<sim::TagRange> groups;
  };
  std::vector<Level> levels;
  std::vector<LodLevel> lod_levels;  // the same levels for chooseLods
  std::size_t full_triangles = 0;    // at full resolution (a cluster: its members')
  // A cluster (sim/cluster_lod.h) has one level, whose error is its checked bound against its
  // members' full resolution, and stands in for all its members at once.
  bool is_cluster = false;
  std::vector<glm::ivec3> members;
};

// A chunk's (or a cluster's) block coordinates as one key (21 bits per axis).
std::uint64_t chunkKey(const glm::ivec3& c);

// A height patch of the look, as far as planning cares (SceneLook::patches without the textures).
enum class PatchShape { Missing, Cylindrical, Planar };

// What the planner needs of a SceneLook.
struct PlanLook {
  const MaterialTable* materials = nullptr;
  std::span<const PatchShape> patches;  // by Material::patch
  bool has_environment = false;
};

// The feature set a material gets in a view: the view's define, and only the features the view
// uses of those the material has (ENVIRONMENT, NOISE, HEIGHT_FIELD).
FeatureSet featuresFor(ViewMode mode, const Material& material, bool has_environment);

// One chunk or cluster to draw.
struct PlannedChunk {
  std::size_t index = 0;  // into planFrame's `clusters` where `cluster`, else into its `chunks`
  bool cluster = false;
  int level = 0;  // into its levels, chosen by chooseLods
};

// The materials that draw with one shader variant.
struct VariantGroup {
  FeatureSet features;
  std::vector<std::uint32_t> materials;  // ascending
};

struct FramePlan {
  // Clusters standing in for their members (largest tier first), then the other chunks in view,
  // in the order given.
  std::vector<PlannedChunk> visible;
  // Only materials with a triangle group in view (at the chosen levels), by feature set (the
  // order of std::set's comparison): each variant is bound once and none is built that the frame
  // does not draw.
  std::vector<VariantGroup> variants;
  std::size_t materials_in_view = 0;
  bool deferred = false;
  // Deferred only (else empty), per material of the table: its stencil slot, 1...255 in material
  // order for the materials in view, 0 for the others; and the screen rectangle its chunks can
  // cover (empty where none of its groups has an index), which bounds its shading pass.
  std::vector<int> stencil_slot;
  std::vector<PixelRect> screen_rect;
  // A material in view samples a planar height patch: the surface buffers carry patch
  // coordinates.
  bool planar_patch_in_view = false;
  // The whole part's bounds (every chunk's, in view or not): where the backdrop's ground and the
  // part's contact shadow lie, so they do not move as the view crops the part.
  sim::Aabb part_bounds_mm;
  // Its fields chunks, chunks_culled, chunks_drawn, clusters_drawn, chunks_in_clusters,
  // triangles_full, max_lod_error_px, budget_limited and deferred; the rest is the passes'.
  FrameStats stats;
};

// The stencil holds a material's slot in the deferred path: at most this many materials in view.
inline constexpr std::size_t kMaxDeferredMaterials = 255;

// Plans a frame of `chunks` and `clusters` (the tiers ascending, as a snapshot lists them) seen
// by `camera` into a target of `target_samples` samples per pixel:
// - each cluster whose finest level, projected at its point nearest the eye, is within
//   settings.max_error_px takes the place of its members, largest tier first (a cluster some of
//   whose members a larger one already covers is skipped); its members are then neither culled
//   nor drawn, even where the cluster itself lies outside the frustum;
// - the other chunks outside the frustum are culled;
// - chooseLods picks each one's level under settings.triangle_budget;
// - ShadingPath::Auto defers the lit looks (metal, PBR) and any view with a HEIGHT_FIELD or NOISE
//   variant, on a 1-sample target with at most kMaxDeferredMaterials materials in view.
// Errors: look.materials is null; ShadingPath::Deferred on a multisampled target, or with more
// materials in view than the stencil tells apart (the message gives the number).
Result<FramePlan> planFrame(std::span<const ChunkGeometry* const> chunks,
                            std::span<const ChunkGeometry* const> clusters, const PlanLook& look,
                            const Camera& camera, const FrameSettings& settings,
                            int target_samples);

}  // namespace dextwin::render
