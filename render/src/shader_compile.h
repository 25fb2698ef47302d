// shader_compile: GLSL source to a linked program, with the driver's info log in every Error.
//
// The primitive the shader library (files, variants, hot reload) builds on. Needs the context
// current (egl_context.h); the objects returned belong to it.
#pragma once

#include "dextwin/render/error.h"
#include "gl_object.h"

#include <span>
#include <string>
#include <string_view>

namespace dextwin::render {

// One stage of a program: GL_VERTEX_SHADER, GL_FRAGMENT_SHADER, GL_GEOMETRY_SHADER,
// GL_TESS_CONTROL_SHADER, GL_TESS_EVALUATION_SHADER or GL_COMPUTE_SHADER, and its source.
struct ShaderSource {
  GLenum stage = 0;
  std::string_view source;
};

// The driver's info log of a shader object or a program ("" when it has none).
std::string shaderInfoLog(GLuint shader);
std::string programInfoLog(GLuint program);

// "vertex", "fragment", ... ("unknown stage 0x....").
std::string shaderStageName(GLenum stage);

// Compiles one stage. The Error names `label` and the stage and holds the compile info log
// (whose "0:LINE(COLUMN)" prefixes, on Mesa, give the line in `source`).
Result<Shader> compileShader(GLenum stage, std::string_view source, std::string_view label);

// Compiles every stage and links them into a program; the shaders are detached and deleted after
// linking. The Error names `label` and holds the failing stage's compile log or the link log.
Result<Program> buildProgram(std::span<const ShaderSource> stages, std::string_view label);

}  // namespace dextwin::render
