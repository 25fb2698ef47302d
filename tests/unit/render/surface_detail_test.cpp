// surface_detail: gradient noise (analytic gradient, periodicity, range, filtering) and
// height-field normals (sine patches on a plane and a cylinder against analytic normals; the
// slope-moment filtering against the analytic slope variance), drawn into RGBA32F targets.
#include "dextwin/render/offscreen_target.h"
#include "height_texture.h"
#include "shader_compile.h"

#include "gl_test.h"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegPerRad = 180.0 / kPi;

// A full-screen triangle from gl_VertexID.
constexpr const char* kFullScreenVertex = R"(#version 430 core
void main() {
  const vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

Program build(const char* vertex, const std::string& fragment, const char* label) {
  const std::array<ShaderSource, 2> stages{
      {{GL_VERTEX_SHADER, vertex}, {GL_FRAGMENT_SHADER, fragment}}};
  Result<Program> p = buildProgram(stages, label);
  EXPECT_TRUE(p.ok()) << p.error().message;
  return p.ok() ? std::move(p).value() : Program{};
}

OffscreenTarget target(int w, int h) {
  Result<OffscreenTarget> t = OffscreenTarget::create({w, h, 1, ColorFormat::Rgba32F});
  EXPECT_TRUE(t.ok()) << t.error().message;
  return std::move(t).value();
}

// Draws a full-screen triangle with `program` into `t` and reads it (rows top-first).
std::vector<float> drawFullScreen(const OffscreenTarget& t, GLuint program) {
  const VertexArray vao = VertexArray::create();
  t.bindForDrawing();
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_DEPTH_TEST);
  glUseProgram(program);
  glBindVertexArray(vao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glUseProgram(0);
  std::vector<float> out;
  t.readRgbaFloat(out);
  return out;
}

double angleDeg(const sim::Vec3& a, const sim::Vec3& b) {
  const double c = glm::dot(glm::normalize(a), glm::normalize(b));
  const double s = glm::length(glm::cross(glm::normalize(a), glm::normalize(b)));
  return std::atan2(s, c) * kDegPerRad;
}

// ------------------------------------------------------------------------------------------
// Noise

// Each pixel (x, y) evaluates the noise at u_origin + x u_dx + y u_dy + u_offset. u_mode 0:
// gradientNoise; 1: fbmNoise (4 octaves, lacunarity 2, gain 0.5); 2: fbmNoiseFiltered of the same
// at u_footprint (value, gradient); 3: its gradient_variance (in .x).
constexpr const char* kNoiseMain = R"(
uniform vec3 u_origin, u_dx, u_dy, u_offset;
uniform ivec3 u_period;
uniform int u_mode;
uniform float u_footprint;
out vec4 colour;
void main() {
  const vec2 px = floor(gl_FragCoord.xy);
  const vec3 p = (u_origin + px.x * u_dx + px.y * u_dy) + u_offset;
  if (u_mode == 0) {
    colour = gradientNoise(p, u_period, 7u);
  } else if (u_mode == 1) {
    colour = fbmNoise(p, u_period, 7u, 4, 2.0, 0.5);
  } else {
    float variance;
    const vec4 n = fbmNoiseFiltered(p, u_period, 7u, 4, 2.0, 0.5, u_footprint, variance);
    colour = u_mode == 2 ? n : vec4(variance, 0.0, 0.0, 0.0);
  }
}
)";

class NoiseGl : public test::GlTest {
 protected:
  static constexpr int kSize = 64;
  void SetUp() override {
    test::GlTest::SetUp();
    if (HasFatalFailure()) return;
    program_ = build(kFullScreenVertex, test::builtinLibrarySource({"noise.glsl"}) + kNoiseMain,
                     "noise test");
    ASSERT_TRUE(program_);
    target_.emplace(target(kSize, kSize));
    // Dyadic steps (exact in float) through all three axes.
    set3("u_origin", 0.25f, -3.5f, 1.125f);
    set3("u_dx", 37.0f / 1024, 11.0f / 1024, 23.0f / 1024);
    set3("u_dy", 5.0f / 1024, 29.0f / 1024, -41.0f / 1024);
    set3("u_offset", 0, 0, 0);
    glProgramUniform3i(program_.get(), loc("u_period"), 8, 4, 16);
    mode(0);
  }
  GLint loc(const char* n) const { return glGetUniformLocation(program_.get(), n); }
  void set3(const char* n, float x, float y, float z) const {
    glProgramUniform3f(program_.get(), loc(n), x, y, z);
  }
  void mode(int m) const { glProgramUniform1i(program_.get(), loc("u_mode"), m); }
  std::vector<float> draw() const { return drawFullScreen(*target_, program_.get()); }

  // Max |analytic - central difference| over all pixels and components, for step h.
  double gradientError(float h, double& max_gradient) const {
    set3("u_offset", 0, 0, 0);
    const std::vector<float> centre = draw();
    std::array<std::vector<float>, 6> side;
    for (int axis = 0; axis < 3; ++axis) {
      for (int s = 0; s < 2; ++s) {
        float o[3] = {0, 0, 0};
        o[axis] = s == 0 ? h : -h;
        set3("u_offset", o[0], o[1], o[2]);
        side[static_cast<std::size_t>(2 * axis + s)] = draw();
      }
    }
    set3("u_offset", 0, 0, 0);
    double err = 0;
    max_gradient = 0;
    for (std::size_t i = 0; i < centre.size(); i += 4) {
      for (std::size_t axis = 0; axis < 3; ++axis) {
        const double fd =
            (static_cast<double>(side[2 * axis][i]) - side[2 * axis + 1][i]) / (2.0 * h);
        err = std::max(err, std::abs(fd - centre[i + 1 + axis]));
        max_gradient = std::max(max_gradient, std::abs(static_cast<double>(centre[i + 1 + axis])));
      }
    }
    return err;
  }

  Program program_;
  std::optional<OffscreenTarget> target_;
};

TEST_F(NoiseGl, AnalyticGradientMatchesCentralDifferences) {
  // One octave, h = 2^-9 lattice cells: truncation ~h^2 |f'''| / 6 and float rounding
  // ~1e-7 / h are both below 1e-4; a wrong derivative term is off by ~0.1 or more.
  double max_gradient = 0;
  const double err = gradientError(1.0f / 512, max_gradient);
  std::printf("noise: max |gradient - central difference| = %.2e (max |gradient| %.2f)\n", err,
              max_gradient);
  EXPECT_LT(err, 1e-3);
  EXPECT_GT(max_gradient, 0.5);
  // The fBm (frequencies to 8): h = 2^-11.
  mode(1);
  const double fbm_err = gradientError(1.0f / 2048, max_gradient);
  std::printf("fbm: max |gradient - central difference| = %.2e (max |gradient| %.2f)\n", fbm_err,
              max_gradient);
  EXPECT_LT(fbm_err, 5e-3);
  EXPECT_GT(max_gradient, 2.0);
}

TEST_F(NoiseGl, IsExactlyPeriodic) {
  for (int m = 0; m < 2; ++m) {
    mode(m);
    const std::vector<float> base = draw();
    // One period per axis, and a combination (8, 4, 16) * (1, -2, 1).
    const std::array<std::array<float, 3>, 4> shifts{
        {{8, 0, 0}, {0, 4, 0}, {0, 0, 16}, {8, -8, 16}}};
    for (const auto& s : shifts) {
      set3("u_offset", s[0], s[1], s[2]);
      const std::vector<float> shifted = draw();
      ASSERT_EQ(shifted.size(), base.size());
      std::size_t mismatches = 0;
      for (std::size_t i = 0; i < base.size(); ++i) mismatches += shifted[i] != base[i];
      EXPECT_EQ(mismatches, 0u) << "mode " << m << " shift " << s[0] << "," << s[1] << "," << s[2];
    }
    // Not a trivially periodic field: half a period changes it.
    set3("u_offset", 4, 0, 0);
    const std::vector<float> half = draw();
    double diff = 0;
    for (std::size_t i = 0; i < base.size(); i += 4) diff += std::abs(half[i] - base[i]);
    EXPECT_GT(diff / static_cast<double>(base.size() / 4), 0.05);
    set3("u_offset", 0, 0, 0);
  }
}

// The expectation of (d noise / dx)^2 and of noise^2 over the twelve gradients (independent,
// equally likely: E[g g^T] = 2/3 I) and over the cell, by midpoint quadrature (24^3 points).
void noiseMoments(double& gradient_variance, double& value_variance) {
  const auto fade = [](double f) { return f * f * f * (f * (f * 6 - 15) + 10); };
  const auto dfade = [](double f) { return 30 * f * f * (f * (f - 2) + 1); };
  constexpr int n = 24;
  double g = 0, v = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        const double f[3] = {(i + 0.5) / n, (j + 0.5) / n, (k + 0.5) / n};
        for (int corner = 0; corner < 8; ++corner) {
          double w[3], d[3];
          for (int a = 0; a < 3; ++a) {
            const bool one = (corner >> a) & 1;
            w[a] = one ? fade(f[a]) : 1 - fade(f[a]);
            d[a] = f[a] - (one ? 1.0 : 0.0);
          }
          const double dwx = ((corner & 1) ? 1.0 : -1.0) * dfade(f[0]) * w[1] * w[2];
          const double ww = w[0] * w[1] * w[2];
          const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
          g += dwx * dwx * d2 + 2 * dwx * ww * d[0] + ww * ww;
          v += ww * ww * d2;
        }
      }
    }
  }
  gradient_variance = 2.0 / 3.0 * g / (n * n * n);
  value_variance = 2.0 / 3.0 * v / (n * n * n);
}

// Samples the whole period box (8 x 4 x 16 cells, 64 x 64 x 32 points); sums value and
// gradient^2 per axis.
struct NoiseStats {
  double max_abs = 0, mean = 0, variance = 0;
  std::array<double, 3> gradient_variance{0, 0, 0};
};

TEST_F(NoiseGl, RangeIsBoundedAndGradientVarianceMatchesTheAnalyticOne) {
  set3("u_origin", 0.0371f, 0.0113f, 0.0057f);
  set3("u_dx", 0.127f, 0.0f, 0.0031f);
  set3("u_dy", 0.0021f, 0.0631f, 0.0f);
  NoiseStats s;
  std::size_t n = 0;
  double sum = 0, sum2 = 0;
  for (int slice = 0; slice < 32; ++slice) {
    set3("u_offset", 0.0f, 0.0f, 0.5f * static_cast<float>(slice));
    const std::vector<float> v = draw();
    for (std::size_t i = 0; i < v.size(); i += 4, ++n) {
      s.max_abs = std::max(s.max_abs, std::abs(static_cast<double>(v[i])));
      sum += v[i];
      sum2 += static_cast<double>(v[i]) * v[i];
      for (std::size_t k = 0; k < 3; ++k) {
        s.gradient_variance[k] += static_cast<double>(v[i + 1 + k]) * v[i + 1 + k];
      }
    }
  }
  const double count = static_cast<double>(n);
  s.mean = sum / count;
  s.variance = sum2 / count;
  for (double& g : s.gradient_variance) g /= count;
  double analytic_gradient = 0, analytic_value = 0;
  noiseMoments(analytic_gradient, analytic_value);
  std::printf(
      "noise: %zu points, max |value| %.3f, mean %.4f, E[n^2] %.4f (analytic %.4f), E[g^2] %.3f "
      "%.3f %.3f (analytic %.4f)\n",
      n, s.max_abs, s.mean, s.variance, analytic_value, s.gradient_variance[0],
      s.gradient_variance[1], s.gradient_variance[2], analytic_gradient);
  // The value is a blend of dot(g, f - corner) with |g| = sqrt 2: it stays inside [-1, 1]
  // (its rms is 0.27); a lost fade or a scaled gradient breaks the bound or the moments.
  EXPECT_LT(s.max_abs, 1.0);
  EXPECT_LT(std::abs(s.mean), 0.02);
  // 512 cells of random gradients: the sample moments scatter by a few percent.
  EXPECT_NEAR(s.variance, analytic_value, 0.1 * analytic_value);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.gradient_variance[k], analytic_gradient, 0.1 * analytic_gradient) << k;
  }
  // What noise.glsl's kNoiseGradientVariance holds.
  EXPECT_NEAR(analytic_gradient, 0.4962, 5e-4);
}

TEST_F(NoiseGl, FilteredFbmFadesFineOctavesAndReturnsTheirVariance) {
  // Tiny footprint: the plain fBm exactly, no variance.
  mode(1);
  const std::vector<float> full = draw();
  glProgramUniform1f(program_.get(), loc("u_footprint"), 1e-4f);
  mode(2);
  const std::vector<float> fine = draw();
  double diff = 0;
  for (std::size_t i = 0; i < full.size(); ++i) {
    diff = std::max(diff, static_cast<double>(std::abs(full[i] - fine[i])));
  }
  EXPECT_EQ(diff, 0.0);
  mode(3);
  EXPECT_EQ(draw()[0], 0.0f);

  // Huge footprint: nothing left, and the variance is the fBm's whole gradient variance per
  // component, sum_i (0.5^i 2^i)^2 K = 4 K (K = 0.4962), which the fBm's measured gradients
  // must reproduce (octaves independent: different seeds).
  glProgramUniform1f(program_.get(), loc("u_footprint"), 100.0f);
  mode(2);
  const std::vector<float> coarse = draw();
  double max_left = 0;
  for (float v : coarse) max_left = std::max(max_left, static_cast<double>(std::abs(v)));
  EXPECT_EQ(max_left, 0.0);
  mode(3);
  const double returned = draw()[0];
  EXPECT_NEAR(returned, 4 * 0.4962, 1e-5);
  set3("u_origin", 0.0371f, 0.0113f, 0.0057f);
  set3("u_dx", 0.127f, 0.0f, 0.0031f);
  set3("u_dy", 0.0021f, 0.0631f, 0.0f);
  mode(1);
  double measured = 0;
  std::size_t n = 0;
  for (int slice = 0; slice < 32; ++slice) {
    set3("u_offset", 0.0f, 0.0f, 0.5f * static_cast<float>(slice));
    const std::vector<float> v = draw();
    for (std::size_t i = 0; i < v.size(); i += 4, ++n) {
      for (std::size_t k = 0; k < 3; ++k) {
        measured += static_cast<double>(v[i + 1 + k]) * v[i + 1 + k];
      }
    }
  }
  measured /= 3.0 * static_cast<double>(n);
  std::printf("fbm: gradient variance per component measured %.3f, filtered returns %.3f\n",
              measured, returned);
  EXPECT_NEAR(returned, measured, 0.1 * measured);

  // Footprint 0.2 lattice cells: octave 0 (f * 0.2 = 0.2) kept, octave 1 (0.4) partly, octaves
  // 2 and 3 (0.8, 1.6) gone; every octave's gradient scale 0.5^i 2^i is 1, so the variance is
  // ((1 - w1^2) + 2) K with w1 = 1 - smoothstep(0.25, 0.5, 0.4).
  set3("u_offset", 0, 0, 0);
  glProgramUniform1f(program_.get(), loc("u_footprint"), 0.2f);
  mode(3);
  const double x = (0.4 - 0.25) / 0.25, w1 = 1 - x * x * (3 - 2 * x);
  EXPECT_NEAR(draw()[0], ((1 - w1 * w1) + 2) * 0.4962, 1e-4);
}

// perturbNormal tilts by the tangential gradient only.
constexpr const char* kPerturbMain = R"(
out vec4 colour;
void main() { colour = vec4(perturbNormal(vec3(0.0, 0.0, 1.0), vec3(0.3, -0.2, 5.0), 0.5), 0.0); }
)";

TEST_F(NoiseGl, PerturbNormalTiltsByTheTangentialGradient) {
  const Program p = build(kFullScreenVertex,
                          test::builtinLibrarySource({"noise.glsl"}) + kPerturbMain, "perturb");
  ASSERT_TRUE(p);
  const OffscreenTarget t = target(1, 1);
  const std::vector<float> v = drawFullScreen(t, p.get());
  const sim::Vec3 expected = glm::normalize(sim::Vec3(-0.15, 0.1, 1.0));
  EXPECT_NEAR(v[0], expected.x, 1e-6);
  EXPECT_NEAR(v[1], expected.y, 1e-6);
  EXPECT_NEAR(v[2], expected.z, 1e-6);
}

// ------------------------------------------------------------------------------------------
// Height fields

// Planar: a quad with per-vertex world position, planar (u, v) and tangent.
constexpr const char* kQuadVertex = R"(#version 430 core
layout(location = 0) in vec2 a_ndc;
layout(location = 1) in vec3 a_world_mm;
layout(location = 2) in vec2 a_uv_mm;
layout(location = 3) in vec3 a_tangent;
out vec3 v_world_mm;
out vec2 v_uv_mm;
out vec3 v_tangent;
void main() {
  v_world_mm = a_world_mm;
  v_uv_mm = a_uv_mm;
  v_tangent = a_tangent;
  gl_Position = vec4(a_ndc, 0.0, 1.0);
}
)";

constexpr const char* kQuadMain = R"(
in vec3 v_world_mm;
in vec2 v_uv_mm;
in vec3 v_tangent;
uniform vec3 u_geometric_normal;
uniform float u_footprint_mm;
out vec4 colour;
void main() {
  float variance;
  const vec3 n = heightFieldNormal(v_world_mm, u_geometric_normal, v_uv_mm, normalize(v_tangent),
                                   u_footprint_mm, variance);
  colour = vec4(n, variance);
}
)";

// Cylindrical: ray-cast the nominal cylinder about +x through u_axis_point_mm, seen along -z, so
// every pixel's position and radial normal are known exactly.
constexpr const char* kCylinderMain = R"(
uniform vec2 u_size_px;
uniform float u_half_length_mm, u_half_height_mm, u_radius_mm;
uniform vec3 u_axis_point_mm;
uniform float u_footprint_mm;
out vec4 colour;
void main() {
  const vec2 ndc = gl_FragCoord.xy / u_size_px * 2.0 - 1.0;
  const float y = ndc.y * u_half_height_mm;
  const vec3 rel = vec3(ndc.x * u_half_length_mm, y, sqrt(u_radius_mm * u_radius_mm - y * y));
  const vec3 radial = vec3(0.0, rel.yz) / u_radius_mm;
  float variance;
  const vec3 n = heightFieldNormal(u_axis_point_mm + rel, radial, vec2(0.0), vec3(0.0),
                                   u_footprint_mm, variance);
  colour = vec4(n, variance);
}
)";

struct PlanarFrame {
  sim::Vec3 origin{1.0, 2.0, 3.0};
  sim::Vec3 px{0.6, 0.8, 0.0}, py{0.0, 0.0, 1.0}, sweep{0.8, -0.6, 0.0};
  sim::Vec2 c0{0.2, 0.1};  // contour start (profile coordinates); the contour runs along +px
};

// A flat planar patch of the frame, heights f(u_mm, v_mm).
template <class F>
sim::HeightPatch planarPatch(const PlanarFrame& fr, int cols, int rows, double du, double dv, F f) {
  sim::HeightPatch p;
  p.name = "planar sine";
  p.kind = sim::PatchParametrisation::Planar;
  p.cols = cols;
  p.rows = rows;
  p.u0_mm = 0;
  p.u1_mm = du * (cols - 1);
  p.v0_mm = 0;
  p.v1_mm = dv * (rows - 1);
  p.contour_mm = {fr.c0, fr.c0 + sim::Vec2(p.u1_mm, 0.0)};
  p.origin_mm = fr.origin;
  p.profile_x = fr.px;
  p.profile_y = fr.py;
  p.sweep_dir = fr.sweep;
  p.offsets_um.resize(static_cast<std::size_t>(rows * cols));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      p.offsets_um[static_cast<std::size_t>(r * cols + c)] = static_cast<float>(f(c * du, r * dv));
    }
  }
  return p;
}

sim::Vec3 planarWorld(const PlanarFrame& fr, double u, double v) {
  const sim::Vec2 c = fr.c0 + sim::Vec2(u, 0.0);
  return fr.origin + c.x * fr.px + c.y * fr.py + v * fr.sweep;
}

class HeightFieldGl : public test::GlTest {
 protected:
  static constexpr int kSize = 128;

  // Draws the quad over u in [ua, ub], v in [va, vb] of the planar patch (vertex (u, v) and
  // tangent from planarCoordinates of the world corners) and returns the RGBA32F frame.
  std::vector<float> drawPlanar(const HeightTexture& tex, const sim::HeightPatch& patch,
                                const PlanarFrame& fr, double ua, double ub, double va, double vb,
                                float footprint_mm) {
    const Program program = build(
        kQuadVertex, test::builtinLibrarySource({"height_field.glsl"}) + kQuadMain, "planar test");
    EXPECT_TRUE(program);
    tex.bind(program.get());
    const GLint n_loc = glGetUniformLocation(program.get(), "u_geometric_normal");
    glProgramUniform3f(program.get(), n_loc, static_cast<float>(fr.py.x),
                       static_cast<float>(fr.py.y), static_cast<float>(fr.py.z));
    glProgramUniform1f(program.get(), glGetUniformLocation(program.get(), "u_footprint_mm"),
                       footprint_mm);
    std::vector<float> vertices;
    const std::array<std::array<double, 2>, 4> corners{{{0, 0}, {1, 0}, {0, 1}, {1, 1}}};
    for (const auto& c : corners) {
      const double u = ua + c[0] * (ub - ua), v = va + c[1] * (vb - va);
      const sim::Vec3 w = planarWorld(fr, u, v);
      const PlanarCoordinates pc = planarCoordinates(patch, w);
      for (double x : {2 * c[0] - 1, 2 * c[1] - 1, w.x, w.y, w.z, pc.u_mm, pc.v_mm, pc.tangent.x,
                       pc.tangent.y, pc.tangent.z}) {
        vertices.push_back(static_cast<float>(x));
      }
    }
    const Buffer vbo = Buffer::create();
    glNamedBufferStorage(vbo.get(), static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
                         vertices.data(), 0);
    const VertexArray vao = VertexArray::create();
    glVertexArrayVertexBuffer(vao.get(), 0, vbo.get(), 0, static_cast<GLsizei>(10 * sizeof(float)));
    const std::array<std::array<GLuint, 2>, 4> attribs{{{2, 0}, {3, 2}, {2, 5}, {3, 7}}};
    for (GLuint a = 0; a < 4; ++a) {
      glEnableVertexArrayAttrib(vao.get(), a);
      glVertexArrayAttribFormat(vao.get(), a, static_cast<GLint>(attribs[a][0]), GL_FLOAT, GL_FALSE,
                                static_cast<GLuint>(attribs[a][1] * sizeof(float)));
      glVertexArrayAttribBinding(vao.get(), a, 0);
    }
    const OffscreenTarget t = target(kSize, kSize);
    t.bindForDrawing();
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(program.get());
    glBindVertexArray(vao.get());
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glBindVertexArray(0);
    glUseProgram(0);
    std::vector<float> out;
    t.readRgbaFloat(out);
    EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
    return out;
  }
};

// The exact normal of a flat face displaced by exaggeration * h along its normal n, with unit
// orthogonal tangent t (along u) and b (along v): n - e h_u t - e h_v b (h in mm).
sim::Vec3 planarNormal(const PlanarFrame& fr, double hu_mm, double hv_mm) {
  return glm::normalize(fr.py - hu_mm * fr.px - hv_mm * fr.sweep);
}

TEST_F(HeightFieldGl, PlanarSineNormalsWithinHalfADegree) {
  // Feed-mark-like sine along u (0.14 mm, 3 um: slope 0.135) plus a 0.5 mm, 8 um sine along v
  // (slope 0.10), both 20 samples per wavelength, shown with exaggeration 2.
  const PlanarFrame fr;
  const double lu = 0.14, au = 3.0, lv = 0.5, av = 8.0, phase = 0.3, e = 2.0;
  const auto h = [&](double u, double v) {
    return au * std::sin(2 * kPi * u / lu) + av * std::sin(2 * kPi * v / lv + phase);
  };
  const sim::HeightPatch patch = planarPatch(fr, 161, 81, lu / 20, lv / 20, h);
  Result<HeightTexture> tex = HeightTexture::create(patch);
  ASSERT_TRUE(tex.ok()) << tex.error().message;
  tex->setExaggeration(static_cast<float>(e));
  const double ua = 0.1, ub = 1.0, va = 0.2, vb = 1.8;
  const std::vector<float> frame = drawPlanar(*tex, patch, fr, ua, ub, va, vb, 1e-5f);
  double max_deg = 0, max_tilt_deg = 0, max_variance = 0;
  for (int j = 0; j < kSize; ++j) {
    for (int i = 0; i < kSize; ++i) {
      const float* px = &frame[static_cast<std::size_t>((j * kSize + i) * 4)];
      const double u = ua + (i + 0.5) / kSize * (ub - ua);
      const double v = va + (1.0 - (j + 0.5) / kSize) * (vb - va);
      const double hu = e * 1e-3 * au * 2 * kPi / lu * std::cos(2 * kPi * u / lu);
      const double hv = e * 1e-3 * av * 2 * kPi / lv * std::cos(2 * kPi * v / lv + phase);
      const sim::Vec3 expected = planarNormal(fr, hu, hv);
      max_deg = std::max(max_deg, angleDeg(sim::Vec3(px[0], px[1], px[2]), expected));
      max_tilt_deg = std::max(max_tilt_deg, angleDeg(expected, fr.py));
      max_variance = std::max(max_variance, static_cast<double>(px[3]));
    }
  }
  std::printf("planar sine: max angle to analytic %.3f deg (tilts up to %.1f deg)\n", max_deg,
              max_tilt_deg);
  EXPECT_LT(max_deg, 0.5);
  EXPECT_GT(max_tilt_deg, 12.0);  // the test would see a missing or halved slope
  EXPECT_EQ(max_variance, 0.0);   // cells far larger than the pixels: no filtering
}

TEST_F(HeightFieldGl, CylindricalSineNormalsWithinHalfADegree) {
  // Axis +x through (0, 0.5, -0.25), radius 1 mm: angle = atan2(z, y) about the axis (sim's
  // convention for a spindle along x). 24 waves of 5 um around (slope 0.12 at 1 mm), phase 0.7 so
  // a mirrored or rotated angle is wrong, plus a 0.14 mm, 3 um sine along the axis.
  const double radius = 1.0, aa = 5.0, m = 24, phase = 0.7, lu = 0.14, au = 3.0;
  const sim::Vec3 axis_point(0.0, 0.5, -0.25);
  sim::HeightPatch patch;
  patch.name = "cylinder sine";
  patch.kind = sim::PatchParametrisation::Cylindrical;
  patch.rows = 480;
  patch.cols = 101;
  patch.u0_mm = -0.35;
  patch.u1_mm = 0.35;
  patch.axis_point_mm = axis_point;
  patch.axis = {1, 0, 0};
  patch.nominal_radius_mm = radius;
  const auto h = [&](double theta, double u) {
    return aa * std::sin(m * theta + phase) + au * std::sin(2 * kPi * (u - patch.u0_mm) / lu);
  };
  patch.offsets_um.resize(static_cast<std::size_t>(patch.rows * patch.cols));
  for (int r = 0; r < patch.rows; ++r) {
    for (int c = 0; c < patch.cols; ++c) {
      patch.offsets_um[static_cast<std::size_t>(r * patch.cols + c)] =
          static_cast<float>(h(2 * kPi * r / patch.rows, patch.u0_mm + c * patch.colSpacingMm()));
    }
  }
  Result<HeightTexture> tex = HeightTexture::create(patch);
  ASSERT_TRUE(tex.ok()) << tex.error().message;
  const Program program =
      build(kFullScreenVertex, test::builtinLibrarySource({"height_field.glsl"}) + kCylinderMain,
            "cylinder test");
  ASSERT_TRUE(program);
  tex->bind(program.get());
  const double half_length = 0.3, half_height = 0.95 * radius;
  const auto loc = [&](const char* n) { return glGetUniformLocation(program.get(), n); };
  glProgramUniform2f(program.get(), loc("u_size_px"), kSize, kSize);
  glProgramUniform1f(program.get(), loc("u_half_length_mm"), static_cast<float>(half_length));
  glProgramUniform1f(program.get(), loc("u_half_height_mm"), static_cast<float>(half_height));
  glProgramUniform1f(program.get(), loc("u_radius_mm"), static_cast<float>(radius));
  glProgramUniform3f(program.get(), loc("u_axis_point_mm"), 0.0f, 0.5f, -0.25f);
  glProgramUniform1f(program.get(), loc("u_footprint_mm"), 1e-5f);
  const OffscreenTarget t = target(kSize, kSize);
  const std::vector<float> frame = drawFullScreen(t, program.get());
  double max_deg = 0, max_tilt_deg = 0;
  for (int j = 0; j < kSize; ++j) {
    for (int i = 0; i < kSize; ++i) {
      const float* px = &frame[static_cast<std::size_t>((j * kSize + i) * 4)];
      const double nx = (i + 0.5) / kSize * 2 - 1, ny = (kSize - 1 - j + 0.5) / kSize * 2 - 1;
      const double u = nx * half_length, y = ny * half_height;
      const double z = std::sqrt(radius * radius - y * y);
      const double theta = std::atan2(z, y);
      const sim::Vec3 radial(0, y / radius, z / radius);
      const sim::Vec3 tangent = glm::cross(patch.axis, radial);  // increasing angle
      // Exact normal of (R + h) r(theta) + u axis: r - h_theta / (R + h) t - h_u axis.
      const double hmm = 1e-3 * h(theta, u);
      const double h_theta = 1e-3 * aa * m * std::cos(m * theta + phase);
      const double h_u = 1e-3 * au * 2 * kPi / lu * std::cos(2 * kPi * (u - patch.u0_mm) / lu);
      const sim::Vec3 expected =
          glm::normalize(radial - h_theta / (radius + hmm) * tangent - h_u * patch.axis);
      max_deg = std::max(max_deg, angleDeg(sim::Vec3(px[0], px[1], px[2]), expected));
      max_tilt_deg = std::max(max_tilt_deg, angleDeg(expected, radial));
    }
  }
  std::printf("cylinder sine: max angle to analytic %.3f deg (tilts up to %.1f deg)\n", max_deg,
              max_tilt_deg);
  EXPECT_LT(max_deg, 0.5);
  EXPECT_GT(max_tilt_deg, 8.0);
}

TEST_F(HeightFieldGl, FilteringGivesTheSineSlopeVarianceAtCoarseFootprints) {
  // A sine along u of 32 cells per wavelength (0.14 mm, 3 um), 1024 x 64 cells, exaggeration 2.
  const PlanarFrame fr;
  const int cols = 1024, rows = 64;
  const double lu = 0.14, du = lu / 32, au = 3.0, e = 2.0;
  const sim::HeightPatch patch = planarPatch(
      fr, cols, rows, du, du, [&](double u, double) { return au * std::sin(2 * kPi * u / lu); });
  Result<HeightTexture> tex = HeightTexture::create(patch);
  ASSERT_TRUE(tex.ok()) << tex.error().message;
  EXPECT_EQ(tex->momentLevels(), 11);
  tex->setExaggeration(static_cast<float>(e));
  const double k = 2 * kPi / lu;
  // The analytic variance of the slope e A k cos(k u): e^2 A^2 k^2 / 2 (A in mm). The moments are
  // central differences, whose amplitude is sin(k du) / (k du) = 0.9936 of the derivative's:
  // 1.3 % less variance; 2 % tolerance.
  const double analytic = e * e * (1e-3 * au) * (1e-3 * au) * k * k / 2;
  const double ua = 0.1 * patch.u1_mm, ub = 0.9 * patch.u1_mm, va = 0.02, vb = 0.25;
  struct Case {
    double footprint_cells;
    double min_fraction, max_fraction;  // of the analytic variance, every pixel
  };
  for (const Case c : {Case{256, 0.98, 1.0}, Case{64, 0.98, 1.0}}) {
    const std::vector<float> frame =
        drawPlanar(*tex, patch, fr, ua, ub, va, vb, static_cast<float>(c.footprint_cells * du));
    double lo = 1e30, hi = 0, max_deg = 0;
    for (std::size_t i = 0; i < frame.size(); i += 4) {
      max_deg = std::max(max_deg, angleDeg(sim::Vec3(frame[i], frame[i + 1], frame[i + 2]), fr.py));
      lo = std::min(lo, static_cast<double>(frame[i + 3]));
      hi = std::max(hi, static_cast<double>(frame[i + 3]));
    }
    std::printf(
        "filtered sine, footprint %g cells: variance %.5f..%.5f (analytic %.5f), mean normal "
        "within %.4f deg\n",
        c.footprint_cells, lo, hi, analytic, max_deg);
    EXPECT_GT(lo, c.min_fraction * analytic) << c.footprint_cells;
    EXPECT_LT(hi, c.max_fraction * analytic) << c.footprint_cells;
    EXPECT_LT(max_deg, 0.05) << c.footprint_cells;
  }
  // Footprint of a quarter cell: the bicubic normal alone, no variance.
  const std::vector<float> fine =
      drawPlanar(*tex, patch, fr, ua, ub, va, vb, static_cast<float>(0.25 * du));
  double hi = 0, max_tilt = 0;
  for (std::size_t i = 0; i < fine.size(); i += 4) {
    hi = std::max(hi, static_cast<double>(fine[i + 3]));
    max_tilt = std::max(max_tilt, angleDeg(sim::Vec3(fine[i], fine[i + 1], fine[i + 2]), fr.py));
  }
  EXPECT_EQ(hi, 0.0);
  EXPECT_GT(max_tilt, 14.0);  // atan(2 * 0.135) = 15.1 deg at the steepest
  // Footprint of 4 cells (an eighth of the wavelength): some variance, not all of it.
  const std::vector<float> mid =
      drawPlanar(*tex, patch, fr, ua, ub, va, vb, static_cast<float>(4 * du));
  double mid_mean = 0;
  for (std::size_t i = 0; i < mid.size(); i += 4) mid_mean += mid[i + 3];
  mid_mean /= static_cast<double>(mid.size() / 4);
  std::printf("filtered sine, footprint 4 cells: mean variance %.5f\n", mid_mean);
  EXPECT_GT(mid_mean, 0.0);
  EXPECT_LT(mid_mean, 0.2 * analytic);
}

TEST_F(HeightFieldGl, MeanSquareSlopeIsKeptAtEveryFraming) {
  // What the filtered frame must keep at any footprint for it to converge to its supersampled
  // reference: the mean square slope the pixels see, E[s]^2 + variance, averaged over the frame,
  // equal to the true mean square slope e^2 A^2 k^2 / 2 of the sine (both directions summed; the
  // sine runs along u only). The pixels sample 16 whole wavelengths evenly. Tolerance 3 %: the
  // mips hold central differences (1.3 % less, see above).
  const PlanarFrame fr;
  const int cols = 1024, rows = 64;
  const double lu = 0.14, du = lu / 32, au = 3.0, e = 1.5;
  const sim::HeightPatch patch = planarPatch(
      fr, cols, rows, du, du, [&](double u, double) { return au * std::sin(2 * kPi * u / lu); });
  Result<HeightTexture> tex = HeightTexture::create(patch);
  ASSERT_TRUE(tex.ok()) << tex.error().message;
  tex->setExaggeration(static_cast<float>(e));
  const double k = 2 * kPi / lu;
  const double analytic = e * e * (1e-3 * au) * (1e-3 * au) * k * k / 2;
  // Pixel centres 0.37 cells off the samples, so the bicubic path is seen between them.
  const double ua = (256.37 * du) - 0.5 * (16 * lu) / kSize, ub = ua + 16 * lu, va = 0.02,
               vb = 0.25;
  for (const double cells : {0.25, 0.7, 1.0, 2.0, 8.0, 32.0, 128.0, 512.0}) {
    const std::vector<float> frame =
        drawPlanar(*tex, patch, fr, ua, ub, va, vb, static_cast<float>(cells * du));
    double sum = 0;
    for (std::size_t i = 0; i < frame.size(); i += 4) {
      // The slope the normal shows: its tilt's tangent, along u (the frame's px).
      const sim::Vec3 n(frame[i], frame[i + 1], frame[i + 2]);
      const double s = -glm::dot(n, fr.px) / glm::dot(n, fr.py);
      sum += s * s + frame[i + 3];
    }
    const double mean_square = sum / static_cast<double>(frame.size() / 4);
    std::printf("footprint %6.2f cells: mean square slope %.5f, analytic %.5f (ratio %.4f)\n",
                cells, mean_square, analytic, mean_square / analytic);
    EXPECT_NEAR(mean_square, analytic, 0.03 * analytic) << cells;
  }
}

TEST_F(HeightFieldGl, EndFacesKeepTheirNormal) {
  // A cylindrical patch applied to a fragment whose normal is along the axis (an end face).
  sim::HeightPatch patch;
  patch.kind = sim::PatchParametrisation::Cylindrical;
  patch.rows = 16;
  patch.cols = 8;
  patch.u0_mm = -1;
  patch.u1_mm = 1;
  patch.nominal_radius_mm = 1;
  patch.axis = {0, 0, 1};
  patch.offsets_um.resize(16 * 8);
  for (std::size_t i = 0; i < patch.offsets_um.size(); ++i) {
    patch.offsets_um[i] = static_cast<float>(10.0 * std::sin(static_cast<double>(i)));
  }
  Result<HeightTexture> tex = HeightTexture::create(patch);
  ASSERT_TRUE(tex.ok()) << tex.error().message;
  const std::string main = R"(
out vec4 colour;
void main() {
  float variance;
  colour = vec4(heightFieldNormal(vec3(0.3, 0.2, 0.1), vec3(0.0, 0.0, 1.0), vec2(0.0), vec3(0.0),
                                  1e-5, variance), variance);
}
)";
  const Program program = build(
      kFullScreenVertex, test::builtinLibrarySource({"height_field.glsl"}) + main, "end face");
  ASSERT_TRUE(program);
  tex->bind(program.get());
  const OffscreenTarget t = target(1, 1);
  const std::vector<float> v = drawFullScreen(t, program.get());
  EXPECT_EQ(v[0], 0.0f);
  EXPECT_EQ(v[1], 0.0f);
  EXPECT_EQ(v[2], 1.0f);
  EXPECT_EQ(v[3], 0.0f);
}

// ------------------------------------------------------------------------------------------
// Patches: errors, coordinates, cost

sim::HeightPatch goodCylinder(int rows, int cols) {
  sim::HeightPatch p;
  p.name = "turned";
  p.kind = sim::PatchParametrisation::Cylindrical;
  p.rows = rows;
  p.cols = cols;
  p.u0_mm = 0;
  p.u1_mm = 10;
  p.nominal_radius_mm = 25;
  p.offsets_um.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), 0.0f);
  return p;
}

class HeightPatchGl : public test::GlTest {};

void expectError(const sim::HeightPatch& p, const std::string& expected) {
  Result<HeightTexture> t = HeightTexture::create(p);
  ASSERT_FALSE(t.ok()) << expected;
  EXPECT_NE(t.error().message.find(expected), std::string::npos) << t.error().message;
}

TEST_F(HeightPatchGl, BadPatchesGiveErrorsNamingTheField) {
  sim::HeightPatch empty;
  expectError(empty, "cols: 0");
  sim::HeightPatch p = goodCylinder(4, 5);
  p.offsets_um.pop_back();
  expectError(p, "offsets_um: 19 values for rows x cols = 4 x 5 = 20");
  p = goodCylinder(4, 5);
  p.offsets_um[7] = std::nanf("");
  expectError(p, "offsets_um[7] (row 1, col 2): nan is not finite");
  p = goodCylinder(4, 5);
  p.offsets_um[3] = INFINITY;
  expectError(p, "offsets_um[3] (row 0, col 3): inf is not finite");
  p = goodCylinder(4, 5);
  p.nominal_radius_mm = 0;
  expectError(p, "height patch 'turned': nominal_radius_mm: 0");
  p = goodCylinder(4, 5);
  p.axis = {0, 0, 2};
  expectError(p, "axis: (0, 0, 2)");
  p = goodCylinder(4, 5);
  p.u1_mm = p.u0_mm;
  expectError(p, "u0_mm, u1_mm: 0, 0");
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  p = goodCylinder(1, max_size + 1);
  expectError(p, "cols: " + std::to_string(max_size + 1) + " exceeds GL_MAX_TEXTURE_SIZE");

  sim::HeightPatch planar =
      planarPatch(PlanarFrame{}, 4, 3, 0.1, 0.1, [](double, double) { return 0.0; });
  planar.contour_mm.resize(1);
  expectError(planar, "contour_mm: 1 points");
  planar = planarPatch(PlanarFrame{}, 4, 1, 0.1, 0.1, [](double, double) { return 0.0; });
  expectError(planar, "rows: 1 (at least 2");
  planar = planarPatch(PlanarFrame{}, 4, 3, 0.1, 0.1, [](double, double) { return 0.0; });
  planar.sweep_dir = planar.profile_x;
  expectError(planar, "do not span space");
  planar = planarPatch(PlanarFrame{}, 4, 3, 0.1, 0.1, [](double, double) { return 0.0; });
  planar.v1_mm = -1;
  expectError(planar, "v0_mm, v1_mm: 0, -1");
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST(PlanarCoordinates, ClosestPointOnTheContourPolyline) {
  sim::HeightPatch p;
  p.kind = sim::PatchParametrisation::Planar;
  p.contour_mm = {{0, 0}, {1, 0}, {1, 2}};  // an L: lengths 1 and 2
  p.origin_mm = {10, 0, 0};
  p.profile_x = {1, 0, 0};
  p.profile_y = {0, 1, 0};
  p.sweep_dir = {0, 0, 1};
  PlanarCoordinates c = planarCoordinates(p, {11.3, 0.5, 4.0});
  EXPECT_NEAR(c.u_mm, 1.5, 1e-12);
  EXPECT_NEAR(c.v_mm, 4.0, 1e-12);
  EXPECT_NEAR(c.distance_mm, 0.3, 1e-12);
  EXPECT_NEAR(glm::length(c.tangent - sim::Vec3(0, 1, 0)), 0.0, 1e-12);
  c = planarCoordinates(p, {10.4, -0.2, -1.0});
  EXPECT_NEAR(c.u_mm, 0.4, 1e-12);
  EXPECT_NEAR(c.v_mm, -1.0, 1e-12);
  EXPECT_NEAR(c.distance_mm, 0.2, 1e-12);
  EXPECT_NEAR(glm::length(c.tangent - sim::Vec3(1, 0, 0)), 0.0, 1e-12);
  // An oblique sweep: the point is carried along sweep_dir onto the profile plane.
  p.sweep_dir = glm::normalize(sim::Vec3(1, 0, 1));
  c = planarCoordinates(p, sim::Vec3(10.5, -0.1, 0) + 2.0 * p.sweep_dir);
  EXPECT_NEAR(c.u_mm, 0.5, 1e-12);
  EXPECT_NEAR(c.v_mm, 2.0, 1e-12);
  EXPECT_NEAR(c.distance_mm, 0.1, 1e-12);
}

TEST(CylinderAngleZero, IsTheNextLatticeAxis) {
  EXPECT_EQ(cylinderAngleZero({0, 0, 1}), sim::Vec3(1, 0, 0));
  EXPECT_EQ(cylinderAngleZero({1, 0, 0}), sim::Vec3(0, 1, 0));
  EXPECT_EQ(cylinderAngleZero({0, 1, 0}), sim::Vec3(0, 0, 1));
  EXPECT_EQ(cylinderAngleZero({0, 0, -1}), sim::Vec3(1, 0, 0));
  const sim::Vec3 tilted = glm::normalize(sim::Vec3(0.1, 0.2, 1.0));
  EXPECT_NEAR(glm::dot(cylinderAngleZero(tilted), tilted), 0.0, 1e-15);
}

// The turning patch's size: 359 angles x 1000 axial points. Prints the cost (no assertion on
// time); checks the mip chain. DISABLED_LargePatchCost does 4000 x 2000.
void createAndReport(int rows, int cols) {
  sim::HeightPatch p = goodCylinder(rows, cols);
  for (std::size_t i = 0; i < p.offsets_um.size(); ++i) {
    p.offsets_um[i] = static_cast<float>(3.0 * std::sin(0.3 * static_cast<double>(i % 1000)));
  }
  glFinish();
  const auto t0 = std::chrono::steady_clock::now();
  Result<HeightTexture> t = HeightTexture::create(p);
  glFinish();
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(t.ok()) << t.error().message;
  const int expected_levels =
      1 + static_cast<int>(std::floor(std::log2(static_cast<double>(std::max(rows, cols)))));
  EXPECT_EQ(t->momentLevels(), expected_levels);
  GLint w = 0, h = 0;
  glGetTextureLevelParameteriv(t->slopeMomentsTexture(), expected_levels - 1, GL_TEXTURE_WIDTH, &w);
  glGetTextureLevelParameteriv(t->slopeMomentsTexture(), expected_levels - 1, GL_TEXTURE_HEIGHT,
                               &h);
  EXPECT_EQ(w, 1);
  EXPECT_EQ(h, 1);
  std::printf("HeightTexture::create %d x %d: %.1f ms (heights + %d moment levels)\n", rows, cols,
              ms, expected_levels);
}

TEST_F(HeightPatchGl, TurningSizedPatchBuildsItsMipChain) {
  createAndReport(359, 1000);
}
TEST_F(HeightPatchGl, DISABLED_LargePatchCost) {
  createAndReport(4000, 2000);
}

}  // namespace
}  // namespace dextwin::render
