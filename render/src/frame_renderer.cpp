#include "dextwin/render/frame_renderer.h"

#include "dextwin/render/environment.h"
#include "dextwin/render/height_texture.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <chrono>
#include <map>
#include <unordered_set>

namespace dextwin::render {

namespace {

struct ModeInfo {
  ViewMode mode;
  std::string_view name;
  const char* define;
};
constexpr ModeInfo kModes[] = {
    {ViewMode::Metal, "metal", "VIEW_METAL"},
    {ViewMode::Tool, "tool", "VIEW_TOOL"},
    {ViewMode::Pbr, "pbr", "VIEW_PBR"},
    {ViewMode::Height, "height", "VIEW_HEIGHT"},
    {ViewMode::Normals, "normals", "VIEW_NORMALS"},
    {ViewMode::Roughness, "roughness", "VIEW_ROUGHNESS"},
};
const ModeInfo& modeInfo(ViewMode m) {
  for (const ModeInfo& i : kModes)
    if (i.mode == m) return i;
  return kModes[0];
}

glm::mat4 toFloat(const glm::dmat4& m) {
  return glm::mat4(m);
}

}  // namespace

std::string_view viewModeName(ViewMode mode) {
  return modeInfo(mode).name;
}

Result<ViewMode> parseViewMode(std::string_view name) {
  std::string choices;
  for (const ModeInfo& i : kModes) {
    if (i.name == name) return i.mode;
    choices += (choices.empty() ? "" : ", ") + std::string(i.name);
  }
  return Error{"mode \"" + std::string(name) + "\" is not one of " + choices};
}

std::string_view shadingPathName(ShadingPath path) {
  switch (path) {
    case ShadingPath::Auto:
      return "auto";
    case ShadingPath::Forward:
      return "forward";
    case ShadingPath::Deferred:
      return "deferred";
  }
  return "auto";
}

Result<ShadingPath> parseShadingPath(std::string_view name) {
  for (ShadingPath p : {ShadingPath::Auto, ShadingPath::Forward, ShadingPath::Deferred})
    if (shadingPathName(p) == name) return p;
  return Error{"shading \"" + std::string(name) + "\" is not one of auto, forward, deferred"};
}

std::vector<Light> studioLights() {
  const auto dir = [](float x, float y, float z) { return glm::normalize(glm::vec3(x, y, z)); };
  return {
      {dir(0.45f, -0.7f, 0.55f), glm::vec3(2.4f, 2.35f, 2.25f)},  // key, front right, above
      {dir(-0.8f, -0.4f, 0.25f), glm::vec3(0.55f, 0.6f, 0.7f)},   // fill, front left, low, cool
      {dir(-0.2f, 0.9f, 0.5f), glm::vec3(1.1f, 1.05f, 1.0f)},     // rim, behind
  };
}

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

const ProgramSpec& FrameRenderer::normalsProgram() {
  static const ProgramSpec spec{"normals", "normals_debug.vert", "normals_debug.frag",
                                "normals_debug.geom"};
  return spec;
}

FeatureSet FrameRenderer::featuresFor(ViewMode mode, const Material& material,
                                      bool has_environment) {
  FeatureSet f{modeInfo(mode).define};
  const bool shaded = mode == ViewMode::Metal || mode == ViewMode::Pbr;
  if (shaded && has_environment) f.insert("ENVIRONMENT");
  if ((shaded || mode == ViewMode::Normals) && material.noisy()) f.insert("NOISE");
  if ((shaded || mode == ViewMode::Normals || mode == ViewMode::Height ||
       mode == ViewMode::Roughness) &&
      material.patch >= 0)
    f.insert("HEIGHT_FIELD");
  return f;
}

GLint FrameRenderer::uniform(GLuint program, const char* name) {
  auto& cache = uniform_cache_[program];
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, glGetUniformLocation(program, name)).first;
  return it->second;
}

ReloadReport FrameRenderer::reloadShaders() {
  ReloadReport report = shaders_->reloadChanged();
  if (report.programs_rebuilt > 0) uniform_cache_.clear();
  return report;
}

Result<FrameStats> FrameRenderer::render(const sim::MeshSnapshot& snapshot, const SceneLook& look,
                                         const Camera& camera, const FrameSettings& settings,
                                         OffscreenTarget& target,
                                         const PatchCoordinatesFn& patch_coordinates) {
  const auto t0 = std::chrono::steady_clock::now();
  FrameStats stats;
  stats.upload = chunks_.sync(snapshot, patch_coordinates);
  const std::vector<const GpuChunk*>& chunks = chunks_.chunks();
  stats.chunks = chunks.size();

  // Clusters whose error projects within the pixel error stand in for their members; then the
  // other chunks are culled and their levels chosen.
  const Frustum frustum = camera.frustum();
  const auto pixelsPerMmAt = [&](const GpuChunk& c) {
    return camera.pixelsPerMm(glm::clamp(camera.eye_mm, c.bounds_mm.lo, c.bounds_mm.hi));
  };
  std::vector<const GpuChunk*> visible;
  std::vector<LodCandidate> candidates;
  std::unordered_set<std::uint64_t> in_cluster;
  // Largest tier first (the snapshot lists tiers ascending): a cluster some of whose members a
  // larger one already draws is skipped.
  const std::vector<const GpuChunk*>& clusters = chunks_.clusters();
  for (auto it = clusters.rbegin(); it != clusters.rend(); ++it) {
    const GpuChunk* c = *it;
    const double ppm = pixelsPerMmAt(*c);
    if (c->lod_levels.front().error_mm * ppm > settings.max_error_px) continue;
    if (std::any_of(c->members.begin(), c->members.end(), [&](const glm::ivec3& m) {
          return in_cluster.count(ChunkBuffers::key(m)) > 0;
        }))
      continue;
    for (const glm::ivec3& m : c->members) in_cluster.insert(ChunkBuffers::key(m));
    if (!frustum.intersects(c->bounds_mm)) continue;
    visible.push_back(c);
    candidates.push_back({c->lod_levels, ppm});
    ++stats.clusters_drawn;
  }
  for (const GpuChunk* c : chunks) {
    if (in_cluster.count(ChunkBuffers::key(c->chunk))) {
      ++stats.chunks_in_clusters;
      continue;
    }
    if (!frustum.intersects(c->bounds_mm)) {
      ++stats.chunks_culled;
      continue;
    }
    visible.push_back(c);
    candidates.push_back({c->lod_levels, pixelsPerMmAt(*c)});
  }
  const LodChoice lods = chooseLods(candidates, settings.max_error_px, settings.triangle_budget);
  stats.chunks_drawn = visible.size() - stats.clusters_drawn;
  stats.max_lod_error_px = lods.max_error_px;
  stats.budget_limited = lods.budget_limited;

  // Materials by feature set, only those with triangles in view: each variant is bound once and
  // draws its materials' groups, and no variant is built that the frame does not draw.
  if (!look.materials) return Error{"SceneLook.materials is null"};
  const MaterialTable& materials = *look.materials;
  const bool has_env = look.environment != nullptr;
  std::vector<bool> used(materials.materials().size(), false);
  for (std::size_t i = 0; i < visible.size(); ++i)
    for (const sim::TagRange& g :
         visible[i]->levels[static_cast<std::size_t>(lods.level[i])].groups)
      used[materials.materialOf(g.tag)] = true;
  std::map<FeatureSet, std::vector<std::uint32_t>> by_variant;
  std::size_t used_count = 0;
  for (std::uint32_t m = 0; m < materials.materials().size(); ++m) {
    if (!used[m]) continue;
    ++used_count;
    Material effective = materials.material(m);
    const bool patch_ok =
        effective.patch < 0 || (static_cast<std::size_t>(effective.patch) < look.patches.size() &&
                                look.patches[static_cast<std::size_t>(effective.patch)] != nullptr);
    if (!patch_ok) effective.patch = -1;
    by_variant[featuresFor(settings.mode, effective, has_env)].push_back(m);
  }

  // The stencil holds a material's slot (1...255) in the deferred path.
  constexpr std::size_t kMaxDeferredMaterials = 255;
  bool deferred = false;
  switch (settings.shading) {
    case ShadingPath::Forward:
      break;
    case ShadingPath::Deferred:
      if (target.samples() != 1) {
        return Error{"FrameSettings.shading deferred needs a 1-sample target; this one has " +
                     std::to_string(target.samples()) + " samples"};
      }
      if (used_count > kMaxDeferredMaterials) {
        return Error{"FrameSettings.shading deferred: " + std::to_string(used_count) +
                     " materials in view, more than the " + std::to_string(kMaxDeferredMaterials) +
                     " the stencil can tell apart"};
      }
      deferred = true;
      break;
    case ShadingPath::Auto: {
      // Where the look is costly: the lit looks, and any view that samples a height field or
      // noise. The tool view, and the others without a patch or noise, are faster forward.
      bool costly = settings.mode == ViewMode::Metal || settings.mode == ViewMode::Pbr;
      for (const auto& [features, members] : by_variant)
        costly = costly || features.count("HEIGHT_FIELD") > 0 || features.count("NOISE") > 0;
      deferred = target.samples() == 1 && used_count <= kMaxDeferredMaterials && costly;
      break;
    }
  }
  stats.deferred = deferred;

  const glm::dmat4 clip_from_target = camera.projection() * camera.viewFromTarget();
  const glm::vec3 eye_rel(camera.eye_mm - camera.target_mm);
  const int light_count = static_cast<int>(std::min<std::size_t>(look.lights.size(), 4));
  std::vector<glm::vec3> light_dirs, light_colors;
  for (int i = 0; i < light_count; ++i) {
    light_dirs.push_back(glm::normalize(look.lights[static_cast<std::size_t>(i)].direction));
    light_colors.push_back(look.lights[static_cast<std::size_t>(i)].color);
  }

  // The frame's uniforms of a look variant, and a material's.
  const auto setFrameUniforms = [&](GLuint p, const FeatureSet& features) {
    glProgramUniform3fv(p, uniform(p, "u_target_mm"), 1,
                        glm::value_ptr(glm::vec3(camera.target_mm)));
    glProgramUniform3fv(p, uniform(p, "u_eye_rel_mm"), 1, glm::value_ptr(eye_rel));
    glProgramUniform1f(p, uniform(p, "u_exposure"), settings.exposure);
    glProgramUniform1i(p, uniform(p, "u_light_count"), light_count);
    if (light_count > 0) {
      glProgramUniform3fv(p, uniform(p, "u_light_dir"), light_count, glm::value_ptr(light_dirs[0]));
      glProgramUniform3fv(p, uniform(p, "u_light_color"), light_count,
                          glm::value_ptr(light_colors[0]));
    }
    glProgramUniform2fv(p, uniform(p, "u_height_range_um"), 1,
                        glm::value_ptr(settings.height_range_um));
    glProgramUniform2fv(p, uniform(p, "u_ra_range_um"), 1, glm::value_ptr(settings.ra_range_um));
    if (has_env && features.count("ENVIRONMENT")) look.environment->bind(p);
  };
  const auto setMaterialUniforms = [&](GLuint p, const FeatureSet& features, std::uint32_t m) {
    const Material& mat = materials.material(m);
    glProgramUniform3fv(p, uniform(p, "u_base_color"), 1, glm::value_ptr(mat.base_color));
    glProgramUniform3fv(p, uniform(p, "u_tag_color"), 1, glm::value_ptr(mat.tag_color));
    glProgramUniform1f(p, uniform(p, "u_ambient"), mat.ambient);
    glProgramUniform1f(p, uniform(p, "u_diffuse"), mat.diffuse);
    glProgramUniform1f(p, uniform(p, "u_specular"), mat.specular);
    glProgramUniform1f(p, uniform(p, "u_shininess"), mat.shininess);
    glProgramUniform1f(p, uniform(p, "u_reflection"), mat.reflection);
    glProgramUniform3fv(p, uniform(p, "u_f0"), 1, glm::value_ptr(mat.f0));
    glProgramUniform1f(p, uniform(p, "u_roughness"), mat.roughness);
    glProgramUniform3fv(p, uniform(p, "u_noise_wavelength_mm"), 1,
                        glm::value_ptr(mat.noise_wavelength_mm));
    glProgramUniform1f(p, uniform(p, "u_noise_amplitude"), mat.noise_amplitude);
    glProgramUniform1i(p, uniform(p, "u_noise_octaves"), mat.noise_octaves);
    glProgramUniform1i(p, uniform(p, "u_noise_seed"), static_cast<GLint>(m));
    glProgramUniform1f(p, uniform(p, "u_ra_um"), mat.ra_um);
    if (features.count("HEIGHT_FIELD")) look.patches[static_cast<std::size_t>(mat.patch)]->bind(p);
  };
  // Sets a chunk's transform in `p` and binds its vertices.
  const auto setChunk = [&](GLuint p, const GpuChunk& c) {
    const glm::dvec3 offset = c.origin_mm - camera.target_mm;
    const glm::mat4 clip = toFloat(clip_from_target * glm::translate(glm::dmat4(1.0), offset));
    glProgramUniformMatrix4fv(p, uniform(p, "u_clip_from_chunk"), 1, GL_FALSE,
                              glm::value_ptr(clip));
    glProgramUniform3fv(p, uniform(p, "u_chunk_offset_mm"), 1, glm::value_ptr(glm::vec3(offset)));
    glBindVertexArray(c.vertex_array.get());
  };
  const auto drawGroup = [&](const sim::TagRange& g) {
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(g.index_count), GL_UNSIGNED_INT,
                   reinterpret_cast<const void*>(static_cast<std::uintptr_t>(g.first_index) *
                                                 sizeof(std::uint32_t)));
    stats.triangles_drawn += g.index_count / 3;
    ++stats.draw_calls;
  };
  const auto levelOf = [&](std::size_t i) -> const GpuChunk::Level& {
    return visible[i]->levels[static_cast<std::size_t>(lods.level[i])];
  };
  // The solid's surfaces: nearest wins, back faces culled (the mesh is closed and outward).
  const auto depthTestSurfaces = [] {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
  };
  // Binds a look variant of `spec` with the frame's uniforms.
  const auto useVariant = [&](const ProgramSpec& spec,
                              const FeatureSet& features) -> Result<GLuint> {
    auto program = shaders_->program(spec, features);
    if (!program) return program.error();
    stats.variants.push_back(features);
    glUseProgram(*program);
    setFrameUniforms(*program, features);
    return *program;
  };

  if (deferred) {
    // Pass 1: the surfaces, one cheap program for every material, the material's slot into the
    // stencil where a fragment wins the depth test. Each material's pixels lie within the
    // screen rectangle of its chunks, which bounds pass 2's draw.
    if (!gbuffer_ || gbuffer_->width() != target.width() || gbuffer_->height() != target.height()) {
      gbuffer_.reset();
      auto g = GBuffer::create(target.width(), target.height());
      if (!g) return g.error();
      gbuffer_.emplace(std::move(g).value());
    }
    // Patch coordinates only where a planar patch is in view (cylindrical ones need none).
    bool planar_in_view = false;
    for (const auto& [features, members] : by_variant)
      if (features.count("HEIGHT_FIELD"))
        for (std::uint32_t m : members)
          if (look.patches[static_cast<std::size_t>(materials.material(m).patch)]->planar())
            planar_in_view = true;
    auto surfaces = shaders_->program(
        surfaceBuffersProgram(), planar_in_view ? FeatureSet{"PATCH_COORDINATES"} : FeatureSet{});
    if (!surfaces) return surfaces.error();
    std::vector<GLint> slot(materials.materials().size(), 0);
    std::vector<PixelRect> rect(materials.materials().size());
    {
      GLint next = 1;
      for (std::uint32_t m = 0; m < materials.materials().size(); ++m)
        if (used[m]) slot[m] = next++;
    }
    if (Status s = gbuffer_->bindForSurfaces(planar_in_view); !s) return s.error();
    glClearDepth(1.0);
    glClearStencil(0);
    glStencilMask(0xFF);
    glClear(GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    depthTestSurfaces();
    glEnable(GL_STENCIL_TEST);
    glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    const GLuint sp = *surfaces;
    glUseProgram(sp);
    GLint stencil_ref = -1;
    for (std::size_t i = 0; i < visible.size(); ++i) {
      bool chunk_set = false;
      PixelRect chunk_rect;
      for (const sim::TagRange& g : levelOf(i).groups) {
        if (g.index_count == 0) continue;
        const std::uint32_t m = materials.materialOf(g.tag);
        if (!chunk_set) {
          setChunk(sp, *visible[i]);
          chunk_rect = screenRect(camera, visible[i]->bounds_mm);
          chunk_set = true;
        }
        if (slot[m] != stencil_ref) {
          glStencilFunc(GL_ALWAYS, slot[m], 0xFF);
          stencil_ref = slot[m];
        }
        rect[m] = unite(rect[m], chunk_rect);
        drawGroup(g);
      }
    }

    // Pass 2: into the target's colour, each material's variant over its rectangle where the
    // stencil holds its slot: every covered pixel shaded once.
    if (Status s = gbuffer_->bindForShading(target.resolvedColorTexture()); !s) return s.error();
    glClearColor(settings.background_srgb.r, settings.background_srgb.g, settings.background_srgb.b,
                 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    glStencilMask(0);
    glEnable(GL_SCISSOR_TEST);
    gbuffer_->bindTextures();
    if (!empty_vertex_array_) empty_vertex_array_ = VertexArray::create();
    glBindVertexArray(empty_vertex_array_.get());
    for (const auto& [features, members] : by_variant) {
      auto program = useVariant(deferredProgram(), features);
      if (!program) return program.error();
      const GLuint p = *program;
      for (std::uint32_t m : members) {
        if (rect[m].empty()) continue;
        setMaterialUniforms(p, features, m);
        glStencilFunc(GL_EQUAL, slot[m], 0xFF);
        glScissor(rect[m].x, rect[m].y, rect[m].width, rect[m].height);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        ++stats.draw_calls;
      }
    }
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_STENCIL_TEST);
    glStencilMask(0xFF);
  } else {
    target.bindForDrawing();
    glClearColor(settings.background_srgb.r, settings.background_srgb.g, settings.background_srgb.b,
                 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    depthTestSurfaces();
    for (const auto& [features, members] : by_variant) {
      auto program = useVariant(surfaceProgram(), features);
      if (!program) return program.error();
      const GLuint p = *program;
      std::vector<bool> in_variant(materials.materials().size(), false);
      for (std::uint32_t m : members) in_variant[m] = true;
      std::uint32_t bound_material = ~0u;
      for (std::size_t i = 0; i < visible.size(); ++i) {
        bool chunk_set = false;
        for (const sim::TagRange& g : levelOf(i).groups) {
          const std::uint32_t m = materials.materialOf(g.tag);
          if (!in_variant[m] || g.index_count == 0) continue;
          if (!chunk_set) {
            setChunk(p, *visible[i]);
            chunk_set = true;
          }
          if (m != bound_material) {
            setMaterialUniforms(p, features, m);
            bound_material = m;
          }
          drawGroup(g);
        }
      }
    }
  }
  for (std::size_t i = 0; i < visible.size(); ++i)
    stats.triangles_full += visible[i]->full_triangles;

  if (settings.show_normals) {
    // Over the shaded frame, depth-tested against its surfaces.
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    auto program = shaders_->program(normalsProgram(), {});
    if (!program) return program.error();
    const GLuint p = *program;
    glUseProgram(p);
    glProgramUniform1f(p, uniform(p, "u_normal_length_mm"), settings.normal_length_mm);
    for (std::size_t i = 0; i < visible.size(); ++i) {
      setChunk(p, *visible[i]);
      for (const sim::TagRange& g : levelOf(i).groups) {
        glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(g.index_count), GL_UNSIGNED_INT,
                       reinterpret_cast<const void*>(static_cast<std::uintptr_t>(g.first_index) *
                                                     sizeof(std::uint32_t)));
        ++stats.draw_calls;
      }
    }
  }
  if (deferred) target.bindForDrawing();  // as the forward path leaves it
  glBindVertexArray(0);
  glUseProgram(0);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  stats.submit_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace dextwin::render
