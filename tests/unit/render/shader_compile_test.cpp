// shader_compile: a good program links; compile and link errors carry the driver's info log.
#include "shader_compile.h"

#include "gl_test.h"

#include <gtest/gtest.h>

#include <array>

namespace dextwin::render {
namespace {

class ShaderCompileGl : public test::GlTest {};

constexpr const char* kVertex = R"(#version 430 core
void main() { gl_Position = vec4(0.0, 0.0, 0.0, 1.0); }
)";

TEST_F(ShaderCompileGl, LinksAGoodProgram) {
  constexpr const char* fragment = R"(#version 430 core
out vec4 colour;
void main() { colour = vec4(1.0); }
)";
  const std::array<ShaderSource, 2> stages{
      {{GL_VERTEX_SHADER, kVertex}, {GL_FRAGMENT_SHADER, fragment}}};
  Result<Program> program = buildProgram(stages, "good");
  ASSERT_TRUE(program.ok()) << program.error().message;
  EXPECT_EQ(glIsProgram(program->get()), GL_TRUE);
  GLint attached = -1;
  glGetProgramiv(program->get(), GL_ATTACHED_SHADERS, &attached);
  EXPECT_EQ(attached, 0);  // detached (and deleted) after linking
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(ShaderCompileGl, ACompileErrorCarriesTheInfoLog) {
  constexpr const char* broken = R"(#version 430 core
out vec4 colour;
void main() { colour = vec4(1.0) +; }
)";
  const std::array<ShaderSource, 2> stages{
      {{GL_VERTEX_SHADER, kVertex}, {GL_FRAGMENT_SHADER, broken}}};
  Result<Program> program = buildProgram(stages, "broken");
  ASSERT_FALSE(program.ok());
  const std::string& message = program.error().message;
  EXPECT_NE(message.find("shader 'broken' (fragment): compile failed:\n"), std::string::npos)
      << message;
  // The driver's log follows, naming the line (Mesa: "0:3(35): error: syntax error, ...").
  EXPECT_GT(message.size(), std::string("shader 'broken' (fragment): compile failed:\n").size());
  EXPECT_NE(message.find("error"), message.rfind("compile failed")) << message;
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(ShaderCompileGl, ALinkErrorCarriesTheInfoLog) {
  // The fragment stage reads an input no vertex stage writes.
  constexpr const char* fragment = R"(#version 430 core
in vec3 never_written;
out vec4 colour;
void main() { colour = vec4(never_written, 1.0); }
)";
  const std::array<ShaderSource, 2> stages{
      {{GL_VERTEX_SHADER, kVertex}, {GL_FRAGMENT_SHADER, fragment}}};
  Result<Program> program = buildProgram(stages, "unlinked");
  ASSERT_FALSE(program.ok());
  const std::string& message = program.error().message;
  EXPECT_NE(message.find("program 'unlinked': link failed:\n"), std::string::npos) << message;
  EXPECT_NE(message.find("never_written"), std::string::npos) << message;
}

TEST_F(ShaderCompileGl, NamesStages) {
  EXPECT_EQ(shaderStageName(GL_VERTEX_SHADER), "vertex");
  EXPECT_EQ(shaderStageName(GL_COMPUTE_SHADER), "compute");
  EXPECT_EQ(shaderStageName(0x1234), "unknown stage 0x1234");
  Result<Shader> bad = compileShader(0x1234, "", "bad-stage");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("glCreateShader failed"), std::string::npos);
  glGetError();  // GL_INVALID_ENUM from glCreateShader: expected
}

}  // namespace
}  // namespace dextwin::render
