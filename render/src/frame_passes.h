// frame_passes: the GL passes that draw a FramePlan (frame_plan.h) — forward; deferred, as the
// surface buffers and then each material's look over its own pixels; the normals overlay — and
// the uniform locations they look up.
//
// FrameRenderer::render runs them in that order on one FramePasses per frame. Needs the context
// current. Internal to dextwin_render.
#pragma once

#include "chunk_buffers.h"
#include "dextwin/render/frame_plan.h"
#include "dextwin/render/frame_renderer.h"
#include "gbuffer.h"
#include "gl_object.h"

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace dextwin::render {

// The uniform locations of the programs, looked up once each (glGetUniformLocation) by program
// and name. Cleared when a reload rebuilds programs (a name may then be reused).
class UniformCache {
 public:
  GLint location(GLuint program, const char* name);
  // The location of an annotated uniform where the program has it active with the parameter's
  // type, else -1 (compiled out, or a declaration that changed in a reload that failed, so the
  // last good program still has the old type).
  GLint parameterLocation(GLuint program, const ShaderParameter& parameter);
  void clear() {
    cache_.clear();
    typed_.clear();
  }

 private:
  std::unordered_map<GLuint, std::unordered_map<std::string, GLint>> cache_;
  std::unordered_map<GLuint, std::unordered_map<std::string, GLint>> typed_;
};

// An annotated uniform that no Material or FrameSettings field stands for, in one program: set
// from the uniform_values of its name, else to its shader default.
struct NamedUniform {
  std::string name;  // the parameter's: the uniform's without "u_"
  ParameterType type = ParameterType::Float;
  GLint location = -1;
  std::vector<float> default_value;
};

// The passes of one frame. Every pointer and reference given must outlive it; the passes add
// their triangles, draw calls and variants to `stats`.
class FramePasses {
 public:
  FramePasses(ShaderLibrary& shaders, UniformCache& uniforms, const FramePlan& plan,
              const ChunkBuffers& buffers, const SceneLook& look, const Camera& camera,
              const FrameSettings& settings, FrameStats& stats);

  // Forward: clears `target`, draws the backdrop and then, per variant, its materials' groups
  // of every visible chunk, each triangle shaded as it is drawn. `empty_vertex_array` is made on
  // first use.
  Status drawForward(const OffscreenTarget& target, VertexArray& empty_vertex_array);
  // Deferred, pass 1: every visible group once with the cheap surface-buffers program into
  // `gbuffer`, the material's stencil slot where a fragment wins the depth test.
  Status drawSurfaceBuffers(GBuffer& gbuffer);
  // Deferred, pass 2: into the target's resolved colour, the backdrop where the stencil is 0,
  // then per variant and material, a full-screen triangle scissored to the material's screen
  // rectangle where the stencil holds its slot, so each covered pixel runs the look once.
  // `empty_vertex_array` is made on first use.
  Status shadeSurfaceBuffers(GBuffer& gbuffer, VertexArray& empty_vertex_array,
                             const OffscreenTarget& target);
  // The normal lines (geometry shader) over the shaded frame, depth-tested against its surfaces.
  Status drawNormals();
  // What render() leaves: `target` bound for drawing, no program, vertex array, culling or depth
  // test.
  void finish(const OffscreenTarget& target);

 private:
  const ChunkGeometry::Level& levelOf(std::size_t i) const;
  // The frame's value of the parameter `name` (without "u_") of `spec`: FrameSettings'
  // uniform_values, else the shader's default, else 0.
  float frameParameter(const ProgramSpec& spec, const std::string& name) const;
  // The backdrop (FrameRenderer::backdropProgram) over a viewport of the size given, as far as
  // the current stencil state lets it; nothing where the frame's clear already is it.
  Status drawBackdrop(VertexArray& empty_vertex_array, int width_px, int height_px);
  // Binds a variant of `spec` with the frame's uniforms, and counts it.
  Result<GLuint> useVariant(const ProgramSpec& spec, const FeatureSet& features);
  // The program's annotated uniforms without a field, material and frame ones, into
  // material_uniforms_ and frame_uniforms_.
  void findNamedUniforms(const ProgramSpec& spec, GLuint p);
  void setFrameUniforms(GLuint p, const FeatureSet& features);
  void setMaterialUniforms(GLuint p, const FeatureSet& features, std::uint32_t m);
  // Sets a chunk's transform in `p` and binds its vertices.
  void setChunk(GLuint p, const GpuChunk& c);
  void drawGroup(const sim::TagRange& g);

  ShaderLibrary& shaders_;
  UniformCache& uniforms_;
  const FramePlan& plan_;
  const SceneLook& look_;
  const MaterialTable& materials_;
  const Camera& camera_;
  const FrameSettings& settings_;
  FrameStats& stats_;
  std::vector<const GpuChunk*> chunks_;  // plan_.visible's
  // The frame's uniforms.
  glm::dmat4 clip_from_target_;
  glm::vec3 eye_rel_;
  std::span<const Light> lights_;  // the look's or the tool view's (SceneLook)
  int light_count_ = 0;
  std::vector<glm::vec3> light_dirs_, light_colors_;
  std::vector<glm::vec3> source_dirs_, source_colors_;  // the environment's (Environment::sources)
  std::vector<float> source_radii_;
  // The program in use's (findNamedUniforms).
  std::vector<NamedUniform> material_uniforms_, frame_uniforms_;
};

}  // namespace dextwin::render
