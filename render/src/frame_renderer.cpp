#include "dextwin/render/frame_renderer.h"

#include "chunk_buffers.h"
#include "dextwin/render/frame_plan.h"
#include "frame_passes.h"
#include "gbuffer.h"
#include "height_texture.h"

#include <array>
#include <chrono>
#include <optional>
#include <utility>
#include <vector>

namespace dextwin::render {

struct FrameRenderer::Impl {
  ShaderLibrary* shaders;
  ChunkBuffers chunks;
  std::optional<GBuffer> gbuffer;  // sized to the last deferred frame's target
  VertexArray empty_vertex_array;  // the full-screen pass's (core profile draws need one)
  UniformCache uniforms;

  // The surface buffers at the target's size, made or remade when it changed.
  Result<GBuffer*> surfaceBuffers(const OffscreenTarget& target) {
    if (!gbuffer || gbuffer->width() != target.width() || gbuffer->height() != target.height()) {
      gbuffer.reset();
      auto g = GBuffer::create(target.width(), target.height());
      if (!g) return g.error();
      gbuffer.emplace(std::move(g).value());
    }
    return &*gbuffer;
  }
};

namespace {

// What the planner needs of the patches: which exist and which are planar.
std::vector<PatchShape> patchShapes(std::span<const HeightTexture* const> patches) {
  std::vector<PatchShape> shapes;
  shapes.reserve(patches.size());
  for (const HeightTexture* p : patches)
    shapes.push_back(!p            ? PatchShape::Missing
                     : p->planar() ? PatchShape::Planar
                                   : PatchShape::Cylindrical);
  return shapes;
}

}  // namespace

const ProgramSpec& FrameRenderer::surfaceProgram() {
  static const ProgramSpec spec{"surface", "surface.vert", "surface.frag", ""};
  return spec;
}

const ProgramSpec& FrameRenderer::surfaceBuffersProgram() {
  static const ProgramSpec spec{"surface_buffers", "surface.vert", "gbuffer.frag", ""};
  return spec;
}

const ProgramSpec& FrameRenderer::deferredProgram() {
  static const ProgramSpec spec{"surface_deferred", "fullscreen.vert", "surface_deferred.frag", ""};
  return spec;
}

const ProgramSpec& FrameRenderer::backdropProgram() {
  static const ProgramSpec spec{"backdrop", "fullscreen.vert", "backdrop.frag", ""};
  return spec;
}

const ProgramSpec& FrameRenderer::normalsProgram() {
  static const ProgramSpec spec{"normals", "normals_debug.vert", "normals_debug.frag",
                                "normals_debug.geom"};
  return spec;
}

FrameRenderer::FrameRenderer(ShaderLibrary& shaders) : impl_(std::make_unique<Impl>()) {
  impl_->shaders = &shaders;
}
FrameRenderer::~FrameRenderer() = default;
FrameRenderer::FrameRenderer(FrameRenderer&&) noexcept = default;
FrameRenderer& FrameRenderer::operator=(FrameRenderer&&) noexcept = default;

ReloadReport FrameRenderer::reloadShaders() {
  ReloadReport report = impl_->shaders->reloadChanged();
  if (report.programs_rebuilt > 0) impl_->uniforms.clear();
  return report;
}

void FrameRenderer::shadersReloaded() {
  impl_->uniforms.clear();
}

std::span<const ProgramSpec> FrameRenderer::programs() {
  static const std::array<ProgramSpec, 5> all{surfaceProgram(), deferredProgram(),
                                              surfaceBuffersProgram(), normalsProgram(),
                                              backdropProgram()};
  return all;
}

Result<ParameterSchema> FrameRenderer::parameterSchema(ShaderLibrary& shaders) {
  return ParameterSchema::of(shaders, programs());
}

void FrameRenderer::finish() const {
  glFinish();
}

Result<FrameStats> FrameRenderer::render(const sim::MeshSnapshot& snapshot, const SceneLook& look,
                                         const Camera& camera, const FrameSettings& settings,
                                         OffscreenTarget& target,
                                         const PatchCoordinatesFn& patch_coordinates) {
  const auto t0 = std::chrono::steady_clock::now();
  const ChunkSyncStats upload = impl_->chunks.sync(snapshot, patch_coordinates);
  if (!look.materials) return Error{"SceneLook.materials is null"};
  const std::vector<PatchShape> shapes = patchShapes(look.patches);
  const PlanLook plan_look{look.materials, shapes, look.environment != nullptr};
  Result<FramePlan> plan = planFrame(impl_->chunks.chunkGeometry(), impl_->chunks.clusterGeometry(),
                                     plan_look, camera, settings, target.samples());
  if (!plan) return plan.error();

  FrameStats stats = std::move(plan->stats);
  stats.upload = upload;
  FramePasses passes(*impl_->shaders, impl_->uniforms, *plan, impl_->chunks, look, camera, settings,
                     stats);
  if (plan->deferred) {
    Result<GBuffer*> gbuffer = impl_->surfaceBuffers(target);
    if (!gbuffer) return gbuffer.error();
    if (Status s = passes.drawSurfaceBuffers(**gbuffer); !s) return s.error();
    if (Status s = passes.shadeSurfaceBuffers(**gbuffer, impl_->empty_vertex_array, target); !s)
      return s.error();
  } else {
    if (Status s = passes.drawForward(target, impl_->empty_vertex_array); !s) return s.error();
  }
  if (settings.show_normals) {
    if (Status s = passes.drawNormals(); !s) return s.error();
  }
  passes.finish(target);
  stats.submit_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace dextwin::render
