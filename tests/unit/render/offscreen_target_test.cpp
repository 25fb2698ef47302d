// OffscreenTarget: exact clears in every format, a triangle's coverage against its exact area,
// row order, limits and the GL state a readback leaves.
#include "dextwin/render/offscreen_target.h"

#include "gl_test.h"
#include "shader_compile.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace dextwin::render {
namespace {

constexpr int kWidth = 64;
constexpr int kHeight = 48;

class OffscreenTargetGl : public test::GlTest {};

OffscreenTarget makeTarget(int samples, ColorFormat color = ColorFormat::Rgba8) {
  Result<OffscreenTarget> target = OffscreenTarget::create({kWidth, kHeight, samples, color});
  EXPECT_TRUE(target.ok()) << target.error().message;
  return std::move(target).value();
}

TEST_F(OffscreenTargetGl, ClearsToAKnownColourExactly) {
  const OffscreenTarget target = makeTarget(4);
  EXPECT_EQ(target.width(), kWidth);
  EXPECT_EQ(target.height(), kHeight);
  EXPECT_GE(target.samples(), 4);
  target.bindForDrawing();
  glClearColor(51 / 255.0f, 102 / 255.0f, 153 / 255.0f, 204 / 255.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  std::vector<std::uint8_t> pixels;
  target.readRgba8(pixels);
  ASSERT_EQ(pixels.size(), static_cast<std::size_t>(kWidth * kHeight * 4));
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < pixels.size(); i += 4) {
    wrong +=
        pixels[i] != 51 || pixels[i + 1] != 102 || pixels[i + 2] != 153 || pixels[i + 3] != 204;
  }
  EXPECT_EQ(wrong, 0u);

  std::vector<float> floats;
  target.readRgbaFloat(floats);
  ASSERT_EQ(floats.size(), static_cast<std::size_t>(kWidth * kHeight * 4));
  EXPECT_FLOAT_EQ(floats[0], 51 / 255.0f);
  EXPECT_FLOAT_EQ(floats[3], 204 / 255.0f);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(OffscreenTargetGl, FloatTargetsKeepValuesBeyondOne) {
  for (const ColorFormat format : {ColorFormat::Rgba16F, ColorFormat::Rgba32F}) {
    const OffscreenTarget target = makeTarget(4, format);
    target.bindForDrawing();
    // All four are exact in half floats; 1.5 and -0.25 survive a float target only.
    glClearColor(0.25f, 1.5f, -0.25f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    std::vector<float> floats;
    target.readRgbaFloat(floats);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < floats.size(); i += 4) {
      wrong += floats[i] != 0.25f || floats[i + 1] != 1.5f || floats[i + 2] != -0.25f ||
               floats[i + 3] != 1.0f;
    }
    EXPECT_EQ(wrong, 0u) << colorFormatName(format) << " first pixel " << floats[0] << " "
                         << floats[1] << " " << floats[2] << " " << floats[3];
    std::vector<std::uint8_t> bytes;
    target.readRgba8(bytes);  // clamped to [0, 1]
    EXPECT_EQ(bytes[0], 64);  // 0.25 * 255 = 63.75
    EXPECT_EQ(bytes[1], 255);
    EXPECT_EQ(bytes[2], 0);
    EXPECT_EQ(bytes[3], 255);
  }
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

// The triangle (0,0), (W,0), (0,H) in window coordinates: half the target, below its diagonal.
constexpr const char* kVertexShader = R"(#version 430 core
const vec2 corners[3] = vec2[3](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0));
void main() { gl_Position = vec4(corners[gl_VertexID], 0.0, 1.0); }
)";
constexpr const char* kFragmentShader = R"(#version 430 core
out vec4 colour;
void main() { colour = vec4(1.0, 0.2, 0.0, 1.0); }
)";

struct Coverage {
  std::size_t inside_wrong = 0;   // pixels wholly inside that are not exactly the triangle's colour
  std::size_t outside_wrong = 0;  // pixels wholly outside that are not exactly the clear colour
  std::size_t edge_wrong = 0;     // edge pixels whose colour is no blend of the two
  std::size_t inside = 0;
  std::size_t edge = 0;
  double covered = 0;  // sum of red / 255: the resolved coverage in pixels
};

// Classifies each pixel by where its square lies against the edge x/W + y/H = 1 (GL window
// coordinates, y up; the image's row r is window row H-1-r).
Coverage measure(const std::vector<std::uint8_t>& pixels) {
  Coverage c;
  for (int row = 0; row < kHeight; ++row) {
    const int y = kHeight - 1 - row;
    for (int x = 0; x < kWidth; ++x) {
      const std::uint8_t* p = &pixels[(static_cast<std::size_t>(row) * kWidth + x) * 4];
      const double near = double(x) / kWidth + double(y) / kHeight;
      const double far = double(x + 1) / kWidth + double(y + 1) / kHeight;
      c.covered += p[0] / 255.0;
      if (far <= 1.0) {
        ++c.inside;
        c.inside_wrong += p[0] != 255 || p[1] != 51 || p[2] != 0 || p[3] != 255;
      } else if (near >= 1.0) {
        c.outside_wrong += p[0] != 0 || p[1] != 0 || p[2] != 0 || p[3] != 255;
      } else {
        ++c.edge;
        // A blend f * (255, 51, 0) + (1 - f) * (0, 0, 0): green is a fifth of red (+-1 rounding).
        c.edge_wrong += std::abs(int(p[1]) * 5 - int(p[0])) > 5 || p[2] != 0 || p[3] != 255;
      }
    }
  }
  return c;
}

std::vector<std::uint8_t> drawHalfTriangle(const OffscreenTarget& target) {
  const std::array<ShaderSource, 2> stages{
      {{GL_VERTEX_SHADER, kVertexShader}, {GL_FRAGMENT_SHADER, kFragmentShader}}};
  Result<Program> program = buildProgram(stages, "half-triangle");
  EXPECT_TRUE(program.ok()) << program.error().message;
  if (!program.ok()) return {};
  const VertexArray vao = VertexArray::create();  // core profile draws need one bound
  target.bindForDrawing();
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(program->get());
  glBindVertexArray(vao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glUseProgram(0);
  std::vector<std::uint8_t> pixels;
  target.readRgba8(pixels);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
  return pixels;
}

TEST_F(OffscreenTargetGl, ATriangleCoversHalfTheTargetAt4xMsaa) {
  const OffscreenTarget target = makeTarget(4);
  const std::vector<std::uint8_t> pixels = drawHalfTriangle(target);
  ASSERT_EQ(pixels.size(), static_cast<std::size_t>(kWidth * kHeight * 4));
  const Coverage c = measure(pixels);
  const double half = kWidth * kHeight / 2.0;  // 1536 pixels exactly
  EXPECT_EQ(c.inside_wrong, 0u) << "of " << c.inside;
  EXPECT_EQ(c.outside_wrong, 0u);
  EXPECT_EQ(c.edge_wrong, 0u) << "of " << c.edge;
  EXPECT_EQ(c.inside, 1488u);  // pixels wholly below the diagonal (and 96 on it)
  EXPECT_EQ(c.edge, 96u);
  // Each of the 96 edge pixels quantises its coverage to quarters: an error of at most 1/8 px
  // each, mostly cancelling (llvmpipe: 1536.06 px). 0.5 % is 7.7 px.
  EXPECT_NEAR(c.covered, half, 0.005 * half);
  std::printf("4x MSAA: coverage %.3f px (exact %.0f)\n", c.covered, half);
  // Multisampling resolved: some edge pixels are partly covered.
  std::size_t partial = 0;
  for (std::size_t i = 0; i < pixels.size(); i += 4) partial += pixels[i] > 0 && pixels[i] < 255;
  EXPECT_GT(partial, 0u);
}

TEST_F(OffscreenTargetGl, ATriangleCoversHalfTheTargetWithOneSample) {
  const OffscreenTarget target = makeTarget(1);
  EXPECT_EQ(target.drawFramebuffer(), target.resolvedFramebuffer());
  const std::vector<std::uint8_t> pixels = drawHalfTriangle(target);
  ASSERT_EQ(pixels.size(), static_cast<std::size_t>(kWidth * kHeight * 4));
  const Coverage c = measure(pixels);
  const double half = kWidth * kHeight / 2.0;
  EXPECT_EQ(c.inside_wrong, 0u);
  EXPECT_EQ(c.outside_wrong, 0u);
  EXPECT_NEAR(c.covered, half, 0.01 * half);  // a pixel is in when its centre is
  std::printf("1 sample: coverage %.0f px (exact %.0f)\n", c.covered, half);
  for (std::size_t i = 0; i < pixels.size(); i += 4) {  // one sample: all or nothing
    ASSERT_TRUE(pixels[i] == 0 || pixels[i] == 255) << int(pixels[i]);
  }
}

TEST_F(OffscreenTargetGl, ReadbackLeavesTheStateItFound) {
  const OffscreenTarget target = makeTarget(4);
  const OffscreenTarget other = makeTarget(1);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, other.resolvedFramebuffer());
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glPixelStorei(GL_PACK_ALIGNMENT, 8);
  glEnable(GL_SCISSOR_TEST);
  glScissor(0, 0, 1, 1);  // a resolve ignores it: the whole frame is blitted
  target.bindForDrawing();
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0, 1, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glEnable(GL_SCISSOR_TEST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, other.resolvedFramebuffer());

  std::vector<std::uint8_t> pixels;
  target.readRgba8(pixels);
  EXPECT_EQ(pixels[pixels.size() - 3], 255);  // the last pixel is resolved too

  GLint read = 0;
  GLint draw = 0;
  GLint alignment = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read);
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw);
  glGetIntegerv(GL_PACK_ALIGNMENT, &alignment);
  EXPECT_EQ(static_cast<GLuint>(read), other.resolvedFramebuffer());
  EXPECT_EQ(static_cast<GLuint>(draw), target.drawFramebuffer());
  EXPECT_EQ(alignment, 8);
  EXPECT_EQ(glIsEnabled(GL_SCISSOR_TEST), GL_TRUE);
  glDisable(GL_SCISSOR_TEST);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(OffscreenTargetGl, RefusesSettingsBeyondTheContextsLimits) {
  Result<OffscreenTarget> empty = OffscreenTarget::create({0, 48, 4, ColorFormat::Rgba8});
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().message.find("width_px"), std::string::npos);

  Result<OffscreenTarget> samples = OffscreenTarget::create({64, 48, 1024, ColorFormat::Rgba8});
  ASSERT_FALSE(samples.ok());
  EXPECT_NE(samples.error().message.find("samples above this context's limit of"),
            std::string::npos)
      << samples.error().message;

  Result<OffscreenTarget> huge = OffscreenTarget::create({1 << 20, 48, 1, ColorFormat::Rgba8});
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.error().message.find("larger than this context allows"), std::string::npos)
      << huge.error().message;
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST(OffscreenTarget, NamesFramebufferStatuses) {
  EXPECT_EQ(framebufferStatusName(GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE),
            "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE");
  EXPECT_EQ(framebufferStatusName(GL_FRAMEBUFFER_UNSUPPORTED), "GL_FRAMEBUFFER_UNSUPPORTED");
  EXPECT_EQ(framebufferStatusName(0x1234), "framebuffer status 0x1234");
}

}  // namespace
}  // namespace dextwin::render
