#include "shader_compile.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <vector>

namespace dextwin::render {

std::string shaderInfoLog(GLuint shader) {
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
  GLsizei written = 0;
  glGetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), &written, log.data());
  log.resize(static_cast<std::size_t>(written));
  return log;
}

std::string programInfoLog(GLuint program) {
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
  GLsizei written = 0;
  glGetProgramInfoLog(program, static_cast<GLsizei>(log.size()), &written, log.data());
  log.resize(static_cast<std::size_t>(written));
  return log;
}

std::string shaderStageName(GLenum stage) {
  switch (stage) {
    case GL_VERTEX_SHADER:
      return "vertex";
    case GL_FRAGMENT_SHADER:
      return "fragment";
    case GL_GEOMETRY_SHADER:
      return "geometry";
    case GL_TESS_CONTROL_SHADER:
      return "tessellation control";
    case GL_TESS_EVALUATION_SHADER:
      return "tessellation evaluation";
    case GL_COMPUTE_SHADER:
      return "compute";
    default:
      break;
  }
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "unknown stage 0x%04x", stage);
  return buf.data();
}

Result<Shader> compileShader(GLenum stage, std::string_view source, std::string_view label) {
  const std::string who = "shader '" + std::string(label) + "' (" + shaderStageName(stage) + ")";
  Shader shader = Shader::create(stage);
  if (!shader) return Error{who + ": glCreateShader failed (not a stage this context supports)"};
  const GLchar* text = source.data();
  const auto length = static_cast<GLint>(source.size());
  glShaderSource(shader.get(), 1, &text, &length);
  glCompileShader(shader.get());
  GLint compiled = GL_FALSE;
  glGetShaderiv(shader.get(), GL_COMPILE_STATUS, &compiled);
  if (compiled != GL_TRUE) return Error{who + ": compile failed:\n" + shaderInfoLog(shader.get())};
  return shader;
}

Result<Program> buildProgram(std::span<const ShaderSource> stages, std::string_view label) {
  const std::string who = "program '" + std::string(label) + "'";
  if (stages.empty()) return Error{who + ": no shader stages"};
  std::vector<Shader> shaders;
  shaders.reserve(stages.size());
  for (const ShaderSource& s : stages) {
    Result<Shader> shader = compileShader(s.stage, s.source, label);
    if (!shader) return shader.error();
    shaders.push_back(std::move(shader).value());
  }
  Program program = Program::create();
  if (!program) return Error{who + ": glCreateProgram failed"};
  for (const Shader& s : shaders) glAttachShader(program.get(), s.get());
  glLinkProgram(program.get());
  for (const Shader& s : shaders) glDetachShader(program.get(), s.get());
  GLint linked = GL_FALSE;
  glGetProgramiv(program.get(), GL_LINK_STATUS, &linked);
  if (linked != GL_TRUE) return Error{who + ": link failed:\n" + programInfoLog(program.get())};
  return program;
}

}  // namespace dextwin::render
