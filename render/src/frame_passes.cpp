#include "frame_passes.h"

#include "dextwin/render/parameter_schema.h"
#include "dextwin/render/parameter_values.h"
#include "environment.h"
#include "height_texture.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace dextwin::render {

namespace {

glm::mat4 toFloat(const glm::dmat4& m) {
  return glm::mat4(m);
}

// The solid's surfaces: nearest wins, back faces culled (the mesh is closed and outward).
void depthTestSurfaces() {
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
}

void drawElements(const sim::TagRange& g) {
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(g.index_count), GL_UNSIGNED_INT,
                 reinterpret_cast<const void*>(static_cast<std::uintptr_t>(g.first_index) *
                                               sizeof(std::uint32_t)));
}

GLenum glTypeOf(ParameterType type) {
  switch (type) {
    case ParameterType::Float:
      return GL_FLOAT;
    case ParameterType::Vec2:
      return GL_FLOAT_VEC2;
    case ParameterType::Vec3:
    case ParameterType::Color3:
      return GL_FLOAT_VEC3;
    case ParameterType::Vec4:
    case ParameterType::Color4:
      return GL_FLOAT_VEC4;
    case ParameterType::Int:
      return GL_INT;
    case ParameterType::Bool:
      return GL_BOOL;
  }
  return GL_FLOAT;
}

// The first component of the frame's value for the parameter `name`, else `fallback`.
float frameValue(const FrameSettings& settings, const std::string& name, float fallback) {
  const auto it = settings.uniform_values.find(name);
  return it != settings.uniform_values.end() && !it->second.empty() ? it->second[0] : fallback;
}

// Sets `u` from `values` (its uniform_values), else to its default.
void setNamedUniform(GLuint p, const NamedUniform& u,
                     const std::map<std::string, std::vector<float>>& values) {
  const auto it = values.find(u.name);
  const std::vector<float>& v = it != values.end() && it->second.size() == u.default_value.size()
                                    ? it->second
                                    : u.default_value;
  switch (u.type) {
    case ParameterType::Float:
      glProgramUniform1f(p, u.location, v[0]);
      break;
    case ParameterType::Vec2:
      glProgramUniform2fv(p, u.location, 1, v.data());
      break;
    case ParameterType::Vec3:
    case ParameterType::Color3:
      glProgramUniform3fv(p, u.location, 1, v.data());
      break;
    case ParameterType::Vec4:
    case ParameterType::Color4:
      glProgramUniform4fv(p, u.location, 1, v.data());
      break;
    case ParameterType::Int:
    case ParameterType::Bool:
      glProgramUniform1i(p, u.location, static_cast<GLint>(std::lround(v[0])));
      break;
  }
}

}  // namespace

GLint UniformCache::parameterLocation(GLuint program, const ShaderParameter& parameter) {
  auto& cache = typed_[program];
  auto it = cache.find(parameter.name);
  if (it != cache.end()) return it->second;
  GLint location = -1;
  const GLuint index = glGetProgramResourceIndex(program, GL_UNIFORM, parameter.name.c_str());
  if (index != GL_INVALID_INDEX) {
    constexpr std::array<GLenum, 3> props{GL_TYPE, GL_LOCATION, GL_ARRAY_SIZE};
    std::array<GLint, 3> values{};
    glGetProgramResourceiv(program, GL_UNIFORM, index, static_cast<GLsizei>(props.size()),
                           props.data(), static_cast<GLsizei>(values.size()), nullptr,
                           values.data());
    if (static_cast<GLenum>(values[0]) == glTypeOf(parameter.type) && values[2] == 1)
      location = values[1];
  }
  return cache.emplace(parameter.name, location).first->second;
}

GLint UniformCache::location(GLuint program, const char* name) {
  auto& cache = cache_[program];
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, glGetUniformLocation(program, name)).first;
  return it->second;
}

FramePasses::FramePasses(ShaderLibrary& shaders, UniformCache& uniforms, const FramePlan& plan,
                         const ChunkBuffers& buffers, const SceneLook& look, const Camera& camera,
                         const FrameSettings& settings, FrameStats& stats)
    : shaders_(shaders),
      uniforms_(uniforms),
      plan_(plan),
      look_(look),
      materials_(*look.materials),
      camera_(camera),
      settings_(settings),
      stats_(stats),
      clip_from_target_(camera.projection() * camera.viewFromTarget()),
      eye_rel_(camera.eye_mm - camera.target_mm),
      lights_(settings.mode == ViewMode::Tool && !look.tool_lights.empty() ? look.tool_lights
                                                                           : look.lights),
      light_count_(static_cast<int>(std::min<std::size_t>(lights_.size(), 4))) {
  chunks_.reserve(plan.visible.size());
  for (const PlannedChunk& p : plan.visible)
    chunks_.push_back((p.cluster ? buffers.clusters() : buffers.chunks())[p.index]);
  // An environment's lights and compact sources turn and scale with it (environment.glsl: the
  // world direction d reads the map at Rz(rotation) d, so a map direction m lies at
  // Rz(-rotation) m). The tool view's studio lights do not.
  const float rotation_rad = glm::radians(frameValue(settings, "env_rotation_deg", 0.0f));
  const float env_scale = frameValue(settings, "env_strength", 1.0f) *
                          (look.environment ? look.environment->intensity() : 1.0f);
  const float c = std::cos(rotation_rad), s = std::sin(rotation_rad);
  const auto inFrame = [&](const glm::vec3& map_direction) {
    const glm::vec3 m = glm::normalize(map_direction);
    return glm::vec3(c * m.x + s * m.y, -s * m.x + c * m.y, m.z);
  };
  const bool turned = look.lights_in_environment_frame && lights_.data() == look.lights.data();
  for (int i = 0; i < light_count_; ++i) {
    const Light& l = lights_[static_cast<std::size_t>(i)];
    light_dirs_.push_back(turned ? inFrame(l.direction) : glm::normalize(l.direction));
    light_colors_.push_back(l.color * (turned ? env_scale : 1.0f));
  }
  if (look.environment) {
    for (const Light& l : look.environment->sources()) {
      if (source_dirs_.size() == 2) break;  // surface_shading.glsl's kMaxSources
      source_dirs_.push_back(inFrame(l.direction));
      source_colors_.push_back(l.color * env_scale);
      source_radii_.push_back(l.angular_radius_rad);
    }
  }
}

const ChunkGeometry::Level& FramePasses::levelOf(std::size_t i) const {
  return chunks_[i]->levels[static_cast<std::size_t>(plan_.visible[i].level)];
}

void FramePasses::findNamedUniforms(const ProgramSpec& spec, GLuint p) {
  material_uniforms_.clear();
  frame_uniforms_.clear();
  // The declarations were read when the program was; an error here left the list empty.
  Result<std::vector<ShaderParameter>> declared = shaders_.declaredParameters(spec);
  if (!declared) return;
  for (const ShaderParameter& d : *declared) {
    const std::string name = paramName(d.name);
    const bool frame = d.scope == ParameterScope::Frame;
    if (frame ? isFrameField(name) : isMaterialField(name)) continue;  // set from the field
    const GLint location = uniforms_.parameterLocation(p, d);
    if (location < 0) continue;
    (frame ? frame_uniforms_ : material_uniforms_)
        .push_back({name, d.type, location, d.default_value});
  }
}

void FramePasses::setFrameUniforms(GLuint p, const FeatureSet& features) {
  const auto u = [&](const char* name) { return uniforms_.location(p, name); };
  glProgramUniform3fv(p, u("u_target_mm"), 1, glm::value_ptr(glm::vec3(camera_.target_mm)));
  glProgramUniform3fv(p, u("u_eye_rel_mm"), 1, glm::value_ptr(eye_rel_));
  glProgramUniform1f(p, u("u_exposure"), settings_.exposure);
  glProgramUniform1i(p, u("u_light_count"), light_count_);
  if (light_count_ > 0) {
    glProgramUniform3fv(p, u("u_light_dir"), light_count_, glm::value_ptr(light_dirs_[0]));
    glProgramUniform3fv(p, u("u_light_color"), light_count_, glm::value_ptr(light_colors_[0]));
  }
  // Ambient occlusion (the deferred pass): a mm's pixels at unit depth, and the view axis.
  glProgramUniform1f(
      p, u("u_ao_pixels_per_mm"),
      static_cast<float>(camera_.height_px / (2.0 * std::tan(0.5 * camera_.vertical_fov_rad))));
  glProgramUniform3fv(p, u("u_ao_view_axis"), 1,
                      glm::value_ptr(glm::vec3(camera_.viewDirection())));
  glProgramUniform2fv(p, u("u_height_range_um"), 1, glm::value_ptr(settings_.height_range_um));
  glProgramUniform2fv(p, u("u_ra_range_um"), 1, glm::value_ptr(settings_.ra_range_um));
  if (look_.environment && features.count("ENVIRONMENT")) {
    look_.environment->bind(p);
    const auto sources = static_cast<GLint>(source_dirs_.size());
    glProgramUniform1i(p, u("u_source_count"), sources);
    if (sources > 0) {
      glProgramUniform3fv(p, u("u_source_dir"), sources, glm::value_ptr(source_dirs_[0]));
      glProgramUniform3fv(p, u("u_source_color"), sources, glm::value_ptr(source_colors_[0]));
      glProgramUniform1fv(p, u("u_source_radius"), sources, source_radii_.data());
    }
  }
  for (const NamedUniform& named : frame_uniforms_)
    setNamedUniform(p, named, settings_.uniform_values);
}

void FramePasses::setMaterialUniforms(GLuint p, const FeatureSet& features, std::uint32_t m) {
  const auto u = [&](const char* name) { return uniforms_.location(p, name); };
  const Material& mat = materials_.material(m);
  glProgramUniform3fv(p, u("u_base_color"), 1, glm::value_ptr(mat.base_color));
  glProgramUniform3fv(p, u("u_tag_color"), 1, glm::value_ptr(mat.tag_color));
  glProgramUniform1f(p, u("u_ambient"), mat.ambient);
  glProgramUniform1f(p, u("u_diffuse"), mat.diffuse);
  glProgramUniform1f(p, u("u_specular"), mat.specular);
  glProgramUniform1f(p, u("u_shininess"), mat.shininess);
  glProgramUniform1f(p, u("u_reflection"), mat.reflection);
  glProgramUniform3fv(p, u("u_f0"), 1, glm::value_ptr(mat.f0));
  glProgramUniform1f(p, u("u_roughness"), mat.roughness);
  glProgramUniform3fv(p, u("u_noise_wavelength_mm"), 1, glm::value_ptr(mat.noise_wavelength_mm));
  glProgramUniform1f(p, u("u_noise_amplitude"), mat.noise_amplitude);
  glProgramUniform1i(p, u("u_noise_octaves"), mat.noise_octaves);
  glProgramUniform1i(p, u("u_noise_seed"), static_cast<GLint>(m));
  glProgramUniform1f(p, u("u_ra_um"), mat.ra_um);
  if (features.count("HEIGHT_FIELD")) look_.patches[static_cast<std::size_t>(mat.patch)]->bind(p);
  for (const NamedUniform& named : material_uniforms_)
    setNamedUniform(p, named, mat.uniform_values);
}

void FramePasses::setChunk(GLuint p, const GpuChunk& c) {
  const glm::dvec3 offset = c.origin_mm - camera_.target_mm;
  const glm::mat4 clip = toFloat(clip_from_target_ * glm::translate(glm::dmat4(1.0), offset));
  glProgramUniformMatrix4fv(p, uniforms_.location(p, "u_clip_from_chunk"), 1, GL_FALSE,
                            glm::value_ptr(clip));
  glProgramUniform3fv(p, uniforms_.location(p, "u_chunk_offset_mm"), 1,
                      glm::value_ptr(glm::vec3(offset)));
  glBindVertexArray(c.vertex_array.get());
}

void FramePasses::drawGroup(const sim::TagRange& g) {
  drawElements(g);
  stats_.triangles_drawn += g.index_count / 3;
  ++stats_.draw_calls;
}

Result<GLuint> FramePasses::useVariant(const ProgramSpec& spec, const FeatureSet& features) {
  auto program = shaders_.program(spec, features);
  if (!program) return program.error();
  stats_.variants.push_back(features);
  glUseProgram(*program);
  findNamedUniforms(spec, *program);
  setFrameUniforms(*program, features);
  return *program;
}

float FramePasses::frameParameter(const ProgramSpec& spec, const std::string& name) const {
  const auto it = settings_.uniform_values.find(name);
  if (it != settings_.uniform_values.end() && !it->second.empty()) return it->second[0];
  Result<std::vector<ShaderParameter>> declared = shaders_.declaredParameters(spec);
  if (declared) {
    for (const ShaderParameter& d : *declared)
      if (paramName(d.name) == name && !d.default_value.empty()) return d.default_value[0];
  }
  return 0.0f;
}

Status FramePasses::drawBackdrop(VertexArray& empty_vertex_array, int width_px, int height_px) {
  const ProgramSpec& spec = FrameRenderer::backdropProgram();
  const int background = static_cast<int>(std::lround(frameParameter(spec, "background")));
  const float shadow = frameParameter(spec, "contact_shadow");
  // The clear is the plain background: the pass only runs for more.
  if (background == 0 && (shadow <= 0.0f || plan_.part_bounds_mm.empty())) return {};
  // The shadow fades out this far beyond the part's bounds: softer for a taller part, as a sky's
  // light would leave it.
  const sim::Aabb& part = plan_.part_bounds_mm;
  const double soft_mm = part.empty() ? 1.0
                                      : 0.15 * glm::length(glm::dvec2(part.hi - part.lo) * 0.5) +
                                            0.5 * (part.hi.z - part.lo.z) + 0.5;
  // Over the plain background only the shadow is drawn: only where the ground under the part
  // can be.
  PixelRect rect{0, 0, width_px, height_px};
  if (background == 0) {
    const sim::Aabb ground{{part.lo.x - soft_mm, part.lo.y - soft_mm, part.lo.z},
                           {part.hi.x + soft_mm, part.hi.y + soft_mm, part.lo.z}};
    rect = screenRect(camera_, ground);
    if (rect.empty()) return {};
  }
  FeatureSet features;
  if (background == 1 && look_.environment) features.insert("ENVIRONMENT");
  auto program = shaders_.program(spec, features);
  if (!program) return program.error();
  const GLuint p = *program;
  glUseProgram(p);
  findNamedUniforms(spec, p);
  setFrameUniforms(p, features);
  const auto u = [&](const char* name) { return uniforms_.location(p, name); };
  glProgramUniform3fv(p, u("u_background_srgb"), 1, glm::value_ptr(settings_.background_srgb));
  glProgramUniformMatrix4fv(p, u("u_target_from_clip"), 1, GL_FALSE,
                            glm::value_ptr(toFloat(glm::inverse(clip_from_target_))));
  glProgramUniform3fv(p, u("u_part_lo_mm"), 1, glm::value_ptr(glm::vec3(plan_.part_bounds_mm.lo)));
  glProgramUniform3fv(p, u("u_part_hi_mm"), 1, glm::value_ptr(glm::vec3(plan_.part_bounds_mm.hi)));
  glProgramUniform2f(p, u("u_viewport_px"), static_cast<float>(width_px),
                     static_cast<float>(height_px));
  glProgramUniform1f(p, u("u_shadow_soft_mm"), static_cast<float>(soft_mm));
  if (!empty_vertex_array) empty_vertex_array = VertexArray::create();
  glBindVertexArray(empty_vertex_array.get());
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_SCISSOR_TEST);
  glScissor(rect.x, rect.y, rect.width, rect.height);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_SCISSOR_TEST);
  ++stats_.draw_calls;
  return {};
}

Status FramePasses::drawForward(const OffscreenTarget& target, VertexArray& empty_vertex_array) {
  target.bindForDrawing();
  const glm::vec3& bg = settings_.background_srgb;
  glClearColor(bg.r, bg.g, bg.b, 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (Status s = drawBackdrop(empty_vertex_array, target.width(), target.height()); !s)
    return s.error();
  depthTestSurfaces();
  for (const VariantGroup& variant : plan_.variants) {
    auto program = useVariant(FrameRenderer::surfaceProgram(), variant.features);
    if (!program) return program.error();
    const GLuint p = *program;
    std::vector<bool> in_variant(materials_.materials().size(), false);
    for (std::uint32_t m : variant.materials) in_variant[m] = true;
    std::uint32_t bound_material = ~0u;
    for (std::size_t i = 0; i < chunks_.size(); ++i) {
      bool chunk_set = false;
      for (const sim::TagRange& g : levelOf(i).groups) {
        const std::uint32_t m = materials_.materialOf(g.tag);
        if (!in_variant[m] || g.index_count == 0) continue;
        if (!chunk_set) {
          setChunk(p, *chunks_[i]);
          chunk_set = true;
        }
        if (m != bound_material) {
          setMaterialUniforms(p, variant.features, m);
          bound_material = m;
        }
        drawGroup(g);
      }
    }
  }
  return {};
}

Status FramePasses::drawSurfaceBuffers(GBuffer& gbuffer) {
  const bool planar = plan_.planar_patch_in_view;
  auto surfaces = shaders_.program(FrameRenderer::surfaceBuffersProgram(),
                                   planar ? FeatureSet{"PATCH_COORDINATES"} : FeatureSet{});
  if (!surfaces) return surfaces.error();
  if (Status s = gbuffer.bindForSurfaces(planar); !s) return s.error();
  glClearDepth(1.0);
  glClearStencil(0);
  glStencilMask(0xFF);
  glClear(GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  // Ambient occlusion reads the neighbours' positions: where no surface is, a footprint of 0.
  if (frameParameter(FrameRenderer::deferredProgram(), "ao_radius_mm") > 0.0f &&
      frameParameter(FrameRenderer::deferredProgram(), "ao_strength") > 0.0f) {
    constexpr std::array<GLfloat, 4> none{0.0f, 0.0f, 0.0f, 0.0f};
    glClearBufferfv(GL_COLOR, 0, none.data());
  }
  depthTestSurfaces();
  glEnable(GL_STENCIL_TEST);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  const GLuint sp = *surfaces;
  glUseProgram(sp);
  // The surface buffers hold no look: only an annotated frame uniform there gets a value.
  findNamedUniforms(FrameRenderer::surfaceBuffersProgram(), sp);
  for (const NamedUniform& named : frame_uniforms_)
    setNamedUniform(sp, named, settings_.uniform_values);
  GLint stencil_ref = -1;
  for (std::size_t i = 0; i < chunks_.size(); ++i) {
    bool chunk_set = false;
    for (const sim::TagRange& g : levelOf(i).groups) {
      if (g.index_count == 0) continue;
      const GLint slot = plan_.stencil_slot[materials_.materialOf(g.tag)];
      if (!chunk_set) {
        setChunk(sp, *chunks_[i]);
        chunk_set = true;
      }
      if (slot != stencil_ref) {
        glStencilFunc(GL_ALWAYS, slot, 0xFF);
        stencil_ref = slot;
      }
      drawGroup(g);
    }
  }
  return {};
}

Status FramePasses::shadeSurfaceBuffers(GBuffer& gbuffer, VertexArray& empty_vertex_array,
                                        const OffscreenTarget& target) {
  if (Status s = gbuffer.bindForShading(target.resolvedColorTexture()); !s) return s.error();
  const glm::vec3& bg = settings_.background_srgb;
  glClearColor(bg.r, bg.g, bg.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
  glStencilMask(0);
  glStencilFunc(GL_EQUAL, 0, 0xFF);  // the backdrop where no surface is
  if (Status s = drawBackdrop(empty_vertex_array, gbuffer.width(), gbuffer.height()); !s)
    return s.error();
  glEnable(GL_SCISSOR_TEST);
  gbuffer.bindTextures();
  if (!empty_vertex_array) empty_vertex_array = VertexArray::create();
  glBindVertexArray(empty_vertex_array.get());
  for (const VariantGroup& variant : plan_.variants) {
    auto program = useVariant(FrameRenderer::deferredProgram(), variant.features);
    if (!program) return program.error();
    const GLuint p = *program;
    for (std::uint32_t m : variant.materials) {
      const PixelRect& rect = plan_.screen_rect[m];
      if (rect.empty()) continue;
      setMaterialUniforms(p, variant.features, m);
      glStencilFunc(GL_EQUAL, plan_.stencil_slot[m], 0xFF);
      glScissor(rect.x, rect.y, rect.width, rect.height);
      glDrawArrays(GL_TRIANGLES, 0, 3);
      ++stats_.draw_calls;
    }
  }
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_STENCIL_TEST);
  glStencilMask(0xFF);
  return {};
}

Status FramePasses::drawNormals() {
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  auto program = shaders_.program(FrameRenderer::normalsProgram(), {});
  if (!program) return program.error();
  const GLuint p = *program;
  glUseProgram(p);
  glProgramUniform1f(p, uniforms_.location(p, "u_normal_length_mm"), settings_.normal_length_mm);
  findNamedUniforms(FrameRenderer::normalsProgram(), p);
  for (const NamedUniform& named : frame_uniforms_)
    setNamedUniform(p, named, settings_.uniform_values);
  for (std::size_t i = 0; i < chunks_.size(); ++i) {
    setChunk(p, *chunks_[i]);
    for (const sim::TagRange& g : levelOf(i).groups) {
      drawElements(g);
      ++stats_.draw_calls;
    }
  }
  return {};
}

void FramePasses::finish(const OffscreenTarget& target) {
  if (plan_.deferred) target.bindForDrawing();  // as the forward path leaves it
  glBindVertexArray(0);
  glUseProgram(0);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
}

}  // namespace dextwin::render
