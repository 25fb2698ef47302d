// Environment: the DFG table against a CPU integration, prefiltering (a constant stays constant,
// a spot's lobe widens with roughness), a seam-free lookup across the azimuth wrap, SH9
// irradiance against the analytic answer, the lobe's reads against the whole lobe's mean in a
// room lit from above, the studio's known radiances, and files through
// OpenImageIO (a written EXR read back; missing and non-image files named in the error).
#include "environment.h"
#include "environment_lights.h"
#include "environment_sources.h"

#include "dextwin/render/offscreen_target.h"
#include "gl_test.h"
#include "shader_compile.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

class EnvironmentGl : public test::GlTest {};

// The direction of (u, v) in the mapping of shaders/environment.glsl.
glm::dvec3 direction(double u, double v) {
  const double phi = (0.5 - u) * 2.0 * kPi;
  const double theta = v * kPi;
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

EquirectImage makeImage(int width, int height,
                        const std::function<glm::vec3(const glm::dvec3&)>& radiance) {
  EquirectImage image{width, height, {}};
  image.rgb.reserve(static_cast<std::size_t>(width * height * 3));
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const glm::vec3 c = radiance(direction((col + 0.5) / width, (row + 0.5) / height));
      image.rgb.insert(image.rgb.end(), {c.x, c.y, c.z});
    }
  }
  return image;
}

Environment make(const EquirectImage& image, const FilterSettings& filter = {}) {
  Result<Environment> env = Environment::fromImage(image, filter);
  EXPECT_TRUE(env.ok()) << env.error().message;
  return std::move(env).value();
}

// Level `level` of a texture as floats, `channels` per texel (rows as stored: top-first).
std::vector<float> readLevel(GLuint texture, int level, int width, int height, int channels) {
  std::vector<float> out(static_cast<std::size_t>(width * height * channels));
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glGetTextureImage(texture, level, channels == 2 ? GL_RG : GL_RGBA, GL_FLOAT,
                    static_cast<GLsizei>(out.size() * sizeof(float)), out.data());
  return out;
}

// ---- DFG ------------------------------------------------------------------------------------

double smithVisibility(double n_dot_v, double n_dot_l, double alpha) {
  const double a2 = alpha * alpha;
  const double gv = n_dot_l * std::sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
  const double gl = n_dot_v * std::sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
  return 0.5 / (gv + gl);
}

// The split-sum integrals (scale, bias) = integral of D Vis {(1 - Fc), Fc} n.l over l, in doubles,
// by the midpoint rule on an n x n grid of the visible-normal GGX parametrisation (Heitz 2018):
// with that change of variables the integrand is G2 / G1(v) (bounded), so the grid converges at
// grazing N.V too (300 x 300 is within 2e-4 of 4000 x 4000 direct quadrature at the points used).
std::array<double, 2> cpuDfg(double n_dot_v, double roughness, int n) {
  const double alpha = std::max(roughness * roughness, 1e-4);
  const glm::dvec3 v(std::sqrt(1.0 - n_dot_v * n_dot_v), 0.0, n_dot_v);
  const double g1 =
      2.0 * n_dot_v /
      (n_dot_v + std::sqrt(alpha * alpha + (1.0 - alpha * alpha) * n_dot_v * n_dot_v));
  const glm::dvec3 vh = glm::normalize(glm::dvec3(alpha * v.x, 0.0, v.z));
  const glm::dvec3 t1(0.0, 1.0, 0.0);
  const glm::dvec3 t2 = glm::cross(vh, t1);
  double scale = 0.0, bias = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double r = std::sqrt((i + 0.5) / n), phi = 2.0 * kPi * (j + 0.5) / n;
      const double p1 = r * std::cos(phi), s = 0.5 * (1.0 + vh.z);
      const double p2 = (1.0 - s) * std::sqrt(1.0 - p1 * p1) + s * r * std::sin(phi);
      const glm::dvec3 nh =
          p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
      const glm::dvec3 h =
          glm::normalize(glm::dvec3(alpha * nh.x, alpha * nh.y, std::max(nh.z, 0.0)));
      const double v_dot_h = glm::dot(v, h);
      const glm::dvec3 l = 2.0 * v_dot_h * h - v;
      if (l.z <= 0.0 || v_dot_h <= 0.0) continue;
      const double g = 4.0 * smithVisibility(n_dot_v, l.z, alpha) * l.z * n_dot_v / g1;
      const double fc = std::pow(1.0 - v_dot_h, 5.0);
      scale += (1.0 - fc) * g;
      bias += fc * g;
    }
  }
  const double count = static_cast<double>(n) * n;
  return {scale / count, bias / count};
}

// The same integrals by direct quadrature over l (a grid in cos theta_l and phi_l): independent of
// any sampling of h, but only accurate where the lobe is broad (roughness >= 0.5).
std::array<double, 2> cpuDfgDirect(double n_dot_v, double roughness, int n) {
  const double alpha = roughness * roughness, a2 = alpha * alpha;
  const glm::dvec3 v(std::sqrt(1.0 - n_dot_v * n_dot_v), 0.0, n_dot_v);
  double scale = 0.0, bias = 0.0;
  for (int i = 0; i < n; ++i) {
    const double cos_l = (i + 0.5) / n, sin_l = std::sqrt(1.0 - cos_l * cos_l);
    for (int j = 0; j < n; ++j) {
      const double phi = 2.0 * kPi * (j + 0.5) / n;
      const glm::dvec3 l(sin_l * std::cos(phi), sin_l * std::sin(phi), cos_l);
      const glm::dvec3 h = glm::normalize(l + v);
      const double d = h.z * h.z * (a2 - 1.0) + 1.0;
      const double f = a2 / (kPi * d * d) * smithVisibility(n_dot_v, cos_l, alpha) * cos_l;
      const double fc = std::pow(1.0 - glm::dot(v, h), 5.0);
      scale += (1.0 - fc) * f;
      bias += fc * f;
    }
  }
  const double cell_sr = (1.0 / n) * (2.0 * kPi / n);
  return {scale * cell_sr, bias * cell_sr};
}

TEST_F(EnvironmentGl, DfgTableMatchesCpuIntegration) {
  const Environment env = make(makeImage(64, 32, [](const glm::dvec3&) { return glm::vec3(1); }));
  const int size = env.dfgSize();
  ASSERT_EQ(size, 64);
  std::printf("DFG %d x %d, 512 samples: %.2f ms\n", size, size, env.timings().dfg_ms);
  const std::vector<float> table = readLevel(env.dfgTexture(), 0, size, size, 2);
  auto at = [&](int i, int j) {
    const std::size_t k = static_cast<std::size_t>((j * size + i) * 2);
    return std::array<double, 2>{table[k], table[k + 1]};
  };
  double worst = 0.0;
  for (int i : {0, 3, 13, 32, 63}) {
    for (int j : {6, 16, 32, 48, 63}) {
      const double n_dot_v = std::max(i / 63.0, 1.0 / 1024.0), roughness = j / 63.0;
      const std::array<double, 2> want = cpuDfg(n_dot_v, roughness, 300);
      if (j >= 32) {  // the reference against an independent quadrature where that one is good
        const std::array<double, 2> direct = cpuDfgDirect(n_dot_v, roughness, 400);
        EXPECT_NEAR(want[0], direct[0], 0.003) << "N.V " << n_dot_v << " roughness " << roughness;
        EXPECT_NEAR(want[1], direct[1], 0.003) << "N.V " << n_dot_v << " roughness " << roughness;
      }
      const std::array<double, 2> got = at(i, j);
      EXPECT_NEAR(got[0], want[0], 0.01)
          << "scale at N.V " << n_dot_v << " roughness " << roughness;
      EXPECT_NEAR(got[1], want[1], 0.01) << "bias at N.V " << n_dot_v << " roughness " << roughness;
      worst = std::max({worst, std::abs(got[0] - want[0]), std::abs(got[1] - want[1])});
    }
  }
  std::printf("DFG: largest |table - CPU| over 25 points: %.5f\n", worst);
  // Roughness 0 is a mirror: the integral is Schlick's F itself, scale = 1 - (1 - N.V)^5 and
  // bias = (1 - N.V)^5, so scale + bias = 1 (F0 = 1 reflects everything).
  for (int i = 1; i < size; i += 7) {
    const double n_dot_v = i / 63.0;
    const double fc = std::pow(1.0 - n_dot_v, 5.0);
    EXPECT_NEAR(at(i, 0)[0], 1.0 - fc, 0.002) << "N.V " << n_dot_v;
    EXPECT_NEAR(at(i, 0)[1], fc, 0.002) << "N.V " << n_dot_v;
  }
  // Single scattering never reflects more than comes in: scale + bias <= 1 everywhere (fp16).
  double most = 0.0;
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) most = std::max(most, at(i, j)[0] + at(i, j)[1]);
  EXPECT_LE(most, 1.002);
}

// ---- prefiltering ---------------------------------------------------------------------------

TEST_F(EnvironmentGl, ConstantEnvironmentStaysConstantAtEveryLevel) {
  const glm::vec3 c(0.7f, 0.35f, 0.2f);
  const Environment env = make(makeImage(256, 128, [&](const glm::dvec3&) { return c; }));
  ASSERT_EQ(env.radianceLevels(), 6);
  std::printf("256 x 128, 6 levels, 64 samples: prefilter %.2f ms (mips %.2f ms)\n",
              env.timings().prefilter_ms, env.timings().mipmap_ms);
  for (int level = 0; level < env.radianceLevels(); ++level) {
    const int w = env.radianceWidth() >> level, h = env.radianceHeight() >> level;
    const std::vector<float> texels = readLevel(env.radianceTexture(), level, w, h, 4);
    double worst = 0.0;
    for (std::size_t k = 0; k < texels.size(); k += 4)
      for (int ch = 0; ch < 3; ++ch)
        worst = std::max(worst, std::abs(texels[k + static_cast<std::size_t>(ch)] / c[ch] - 1.0));
    EXPECT_LT(worst, 0.01) << "level " << level << " (roughness " << env.levelRoughness(level)
                           << ")";
  }
  for (const glm::vec3& n : {glm::vec3(0, 0, 1), glm::vec3(1, 0, 0), glm::vec3(0, -0.6f, -0.8f)}) {
    const glm::vec3 e = env.irradiance(n);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(e[ch] / c[ch], 1.0, 0.01);
  }
}

// Angular RMS radius (rad) of a level's radiance about `axis`, weighted by solid angle.
double lobeRadius(const std::vector<float>& rgba, int w, int h, const glm::dvec3& axis) {
  double sum = 0.0, moment = 0.0;
  for (int row = 0; row < h; ++row) {
    const double sr = (2.0 * kPi / w) * (std::cos(kPi * row / h) - std::cos(kPi * (row + 1) / h));
    for (int col = 0; col < w; ++col) {
      const double angle = std::acos(
          std::clamp(glm::dot(direction((col + 0.5) / w, (row + 0.5) / h), axis), -1.0, 1.0));
      const double value = rgba[static_cast<std::size_t>((row * w + col) * 4)] * sr;
      sum += value;
      moment += value * angle * angle;
    }
  }
  return std::sqrt(moment / sum);
}

TEST_F(EnvironmentGl, BrightSpotSpreadsWithRoughness) {
  // A spot of about 1.4 degrees (2 x 2 texels of 256 x 128) on +x, black elsewhere; kept in the
  // map (it is what the prefilter is tested on, not a source to take out).
  const glm::dvec3 axis(1, 0, 0);
  FilterSettings keep;
  keep.compact_sources = false;
  const Environment env = make(makeImage(256, 128,
                                         [&](const glm::dvec3& d) {
                                           return glm::dot(d, axis) > std::cos(1.5 * kPi / 128.0)
                                                      ? glm::vec3(100.0f)
                                                      : glm::vec3(0.0f);
                                         }),
                               keep);
  double previous = 0.0;
  for (int level = 0; level < env.radianceLevels(); ++level) {
    const int w = env.radianceWidth() >> level, h = env.radianceHeight() >> level;
    const std::vector<float> texels = readLevel(env.radianceTexture(), level, w, h, 4);
    const double radius = lobeRadius(texels, w, h, axis);
    // The brightest texel stays on the spot: within one texel's diagonal of +x.
    std::size_t brightest = 0;
    for (std::size_t k = 0; k < texels.size(); k += 4)
      if (texels[k] > texels[brightest]) brightest = k;
    const int col = static_cast<int>(brightest / 4) % w, row = static_cast<int>(brightest / 4) / w;
    const double off = std::acos(glm::dot(direction((col + 0.5) / w, (row + 0.5) / h), axis));
    std::printf(
        "level %d (roughness %.2f, %d x %d): RMS radius %.2f deg, peak %.3g, %.2f deg off\n", level,
        env.levelRoughness(level), w, h, radius * 180.0 / kPi, texels[brightest],
        off * 180.0 / kPi);
    EXPECT_LE(off, 1.5 * kPi / h) << "level " << level;
    if (level == 0) {
      EXPECT_LT(radius, 2.0 * kPi / 128.0);  // the spot itself: under two texels
    } else {
      EXPECT_GT(radius, previous * 1.05)
          << "level " << level << " is not wider than level " << level - 1;
    }
    previous = radius;
  }
}

// ---- lookups in GLSL ------------------------------------------------------------------------

// Runs `program` once per pixel of `target` (a full-screen triangle) and reads the result back
// as floats, RGBA, top row first.
std::vector<float> drawFullScreen(const OffscreenTarget& target, GLuint program) {
  target.bindForDrawing();
  VertexArray vao = VertexArray::create();
  glBindVertexArray(vao.get());
  glUseProgram(program);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  std::vector<float> pixels;
  target.readRgbaFloat(pixels);
  return pixels;
}

// A full-screen program of `fragment` (a complete fragment shader).
Program fullScreenProgram(const std::string& fragment) {
  const std::array<ShaderSource, 2> stages{
      ShaderSource{GL_VERTEX_SHADER, test::kFullScreenTriangleVertex},
      ShaderSource{GL_FRAGMENT_SHADER, fragment}};
  Result<Program> program = buildProgram(stages, "environment lookup test");
  EXPECT_TRUE(program.ok()) << program.error().message;
  return std::move(program).value();
}

// environment.glsl and `body`.
Program lookupProgram(const std::string& body) {
  return fullScreenProgram(test::builtinLibrarySource({"environment.glsl"}) + body);
}

// Each pixel (x, y) of a 64 x 8 target looks at azimuth pi + (x + 0.5 - 33) * u_step_rad (the
// wrap between x = 32 and 33, inside one 2 x 2 fragment quad, where derivatives are taken) and
// polar angle pi/2 + (y - 4) * 0.02.
constexpr const char* kSeamBody = R"(
uniform float u_roughness;
uniform float u_step_rad;
uniform int u_naive;
out vec4 colour;
void main() {
  float phi = kPi + (gl_FragCoord.x - 33.0) * u_step_rad;
  float theta = 0.5 * kPi + (floor(gl_FragCoord.y) - 4.0) * 0.02;
  vec3 d = vec3(sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta));
  if (u_naive != 0) {
    colour = vec4(texture(u_env_radiance, environmentUv(d)).rgb, 1.0);  // implicit derivatives
  } else {
    colour = vec4(environmentRadiance(d, u_roughness), 1.0);
  }
}
)";

struct SeamJump {
  double across = 0.0;     // largest |difference| between the two columns either side of the wrap
  double elsewhere = 0.0;  // largest between any other horizontal neighbours
};

SeamJump measureSeam(const OffscreenTarget& target, GLuint program, const Environment& env,
                     float roughness, bool naive) {
  env.bind(program);
  glProgramUniform1f(program, glGetUniformLocation(program, "u_roughness"), roughness);
  glProgramUniform1f(program, glGetUniformLocation(program, "u_step_rad"),
                     static_cast<float>(kPi / env.radianceWidth()));  // half a texel
  glProgramUniform1i(program, glGetUniformLocation(program, "u_naive"), naive ? 1 : 0);
  const std::vector<float> pixels = drawFullScreen(target, program);
  SeamJump jump;
  for (int row = 0; row < target.height(); ++row) {
    for (int x = 0; x + 1 < target.width(); ++x) {
      const std::size_t k = static_cast<std::size_t>((row * target.width() + x) * 4);
      double diff = 0.0;
      for (std::size_t ch = 0; ch < 3; ++ch)
        diff = std::max(diff, static_cast<double>(std::abs(pixels[k + 4 + ch] - pixels[k + ch])));
      double& worst = (x >= 31 && x <= 33) ? jump.across : jump.elsewhere;
      worst = std::max(worst, diff);
    }
  }
  return jump;
}

TEST_F(EnvironmentGl, RadianceHasNoSeamWhereTheAzimuthWraps) {
  // Smooth across the wrap and steep there (sin 3 phi), with detail that differs between levels.
  const Environment env = make(makeImage(256, 128, [](const glm::dvec3& d) {
    const double phi = std::atan2(d.y, d.x);
    return glm::vec3(static_cast<float>(1.0 + 0.5 * std::cos(phi) + 0.3 * std::sin(3.0 * phi)),
                     static_cast<float>(1.0 + 0.5 * d.z), 1.0f);
  }));
  Result<OffscreenTarget> target = OffscreenTarget::create({64, 8, 1, ColorFormat::Rgba32F});
  ASSERT_TRUE(target.ok()) << target.error().message;
  const Program program = lookupProgram(kSeamBody);
  for (const float roughness : {0.0f, 0.3f, 0.6f, 1.0f}) {
    const SeamJump jump = measureSeam(*target, program.get(), env, roughness, false);
    std::printf("roughness %.1f: across the wrap %.5f, elsewhere at most %.5f\n", roughness,
                jump.across, jump.elsewhere);
    EXPECT_LE(jump.across, 1.5 * jump.elsewhere + 2e-3) << "roughness " << roughness;
  }
  // The control: implicit derivatives do show the seam, so the measure above can fail.
  const SeamJump naive = measureSeam(*target, program.get(), env, 0.0f, true);
  std::printf("implicit-derivative lookup: across the wrap %.5f, elsewhere at most %.5f\n",
              naive.across, naive.elsewhere);
  EXPECT_GT(naive.across, 3.0 * naive.elsewhere + 2e-3);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

constexpr const char* kIrradianceBody = R"(
uniform vec3 u_normals[6];
out vec4 colour;
void main() { colour = vec4(environmentIrradiance(u_normals[int(gl_FragCoord.x)]), 1.0); }
)";

// A map marked by pixel position, as Blender and Poly Haven lay one out: +x at the centre column,
// +y at a quarter of the width, -y at three quarters, -x at the edges, +z on the top rows. Each
// direction looks up its mark, and the irradiance (SH9, projected on the CPU) leans the same way.
constexpr const char* kMarksBody = R"(
out vec4 colour;
void main() {
  const vec3 d[6] = vec3[6](vec3(1, 0, 0), vec3(0, 1, 0), vec3(0, -1, 0), vec3(-1, 0, 0),
                            vec3(0, 0, 1), vec3(0.7071, 0.7071, 0));
  int i = int(gl_FragCoord.x);
  colour = gl_FragCoord.y < 1.0 ? vec4(environmentIrradiance(d[i]), 1.0)
                                : vec4(environmentRadiance(d[i], 0.0), 1.0);
}
)";

TEST_F(EnvironmentGl, MarkedDirectionsReadAsBlenderAndPolyHavenLayThemOut) {
  const int w = 256, h = 128;
  EquirectImage image{w, h, {}};
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const double u = (col + 0.5) / w, v = (row + 0.5) / h;
      glm::vec3 c(0.0f);
      const auto near = [&](double u0) {
        return std::abs(u - u0) < 0.06 && std::abs(v - 0.5) < 0.1;
      };
      if (near(0.5)) c = {1, 0, 0};                                               // +x: red
      if (near(0.25)) c = {0, 1, 0};                                              // +y: green
      if (near(0.75)) c = {0, 0, 1};                                              // -y: blue
      if (near(0.0) || near(1.0)) c = {1, 1, 0};                                  // -x: yellow
      if (v < 0.08) c = {1, 1, 1};                                                // +z: white
      if (std::abs(u - 0.375) < 0.03 && std::abs(v - 0.5) < 0.05) c = {0, 1, 1};  // +x+y: cyan
      image.rgb.insert(image.rgb.end(), {c.x, c.y, c.z});
    }
  }
  const Environment env = make(image);
  Result<OffscreenTarget> target = OffscreenTarget::create({6, 2, 1, ColorFormat::Rgba32F});
  ASSERT_TRUE(target.ok()) << target.error().message;
  const Program program = lookupProgram(kMarksBody);
  env.bind(program.get());
  const std::vector<float> pixels = drawFullScreen(*target, program.get());
  const auto at = [&](int x, int y) {
    const std::size_t k = static_cast<std::size_t>((y * 6 + x) * 4);
    return glm::vec3(pixels[k], pixels[k + 1], pixels[k + 2]);
  };
  // Read back top row first. Row 0: the mirror lookups, the marks themselves (level 0, bilinear
  // inside a mark).
  const glm::vec3 expected[6] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}};
  const char* names[6] = {"+x", "+y", "-y", "-x", "+z", "+x+y"};
  for (int i = 0; i < 6; ++i) {
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(at(i, 0)[c], expected[i][c], 1e-3) << names[i] << " channel " << c;
  }
  // Row 1: irradiance. Facing +y gathers the green mark, facing -y the blue one.
  const glm::vec3 east = at(1, 1), west = at(2, 1);
  std::printf("irradiance facing +y (%.4f, %.4f, %.4f), facing -y (%.4f, %.4f, %.4f)\n", east.x,
              east.y, east.z, west.x, west.y, west.z);
  EXPECT_GT(east.y, 2.0f * west.y);
  EXPECT_GT(west.z, 2.0f * east.z);

  // Turned by u_env_rotation_deg = 90 (Blender's Mapping Z): the world direction d reads the map
  // at Rz(90) d, so +x shows the map's +y (green), +y its -x (yellow), -y its +x (red), -x its
  // -y (blue); +z stays; +x+y reads the map at (-1, 1, 0), where nothing is marked.
  glProgramUniform1f(program.get(), glGetUniformLocation(program.get(), "u_env_rotation_deg"),
                     90.0f);
  const std::vector<float> turned = drawFullScreen(*target, program.get());
  const auto turned_at = [&](int x, int y) {
    const std::size_t k = static_cast<std::size_t>((y * 6 + x) * 4);
    return glm::vec3(turned[k], turned[k + 1], turned[k + 2]);
  };
  const glm::vec3 rotated[6] = {{0, 1, 0}, {1, 1, 0}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}, {0, 0, 0}};
  for (int i = 0; i < 6; ++i) {
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(turned_at(i, 0)[c], rotated[i][c], 1e-3) << names[i] << " turned, channel " << c;
  }
  // The irradiance turns with it: facing +x now gathers the green mark.
  EXPECT_GT(turned_at(0, 1).y, 2.0f * turned_at(0, 1).x);
}

// The environment's bright areas become its lights: a small sun and a broad window over a dim
// room give two lights, the brightest seed first, each along its area's centre and delivering what
// the area does at normal incidence (radiance times solid angle); a uniform map gives none.
TEST(EnvironmentLights, ASunAndAWindowBecomeTwoLightsWithTheirIrradiance) {
  const int w = 128, h = 64;
  constexpr double kPiD = 3.14159265358979323846;
  std::vector<float> rgba(static_cast<std::size_t>(w * h * 4));
  double sun_irradiance = 0.0, window_irradiance = 0.0;
  for (int row = 0; row < h; ++row) {
    const double sr =
        (2.0 * kPiD / w) * (std::cos(kPiD * row / h) - std::cos(kPiD * (row + 1) / h));
    for (int col = 0; col < w; ++col) {
      float* px = &rgba[static_cast<std::size_t>((row * w + col) * 4)];
      float value = 0.1f;
      // The sun: 2 x 2 texels about u = 0.375 (azimuth +45 degrees), v = 0.25 (45 degrees up).
      if ((col == 47 || col == 48) && (row == 15 || row == 16)) {
        value = 400.0f;
        sun_irradiance += value * sr;
      }
      // The window: 12 x 8 texels about u = 0.75 (azimuth -90), at the horizon.
      if (col >= 90 && col < 102 && row >= 28 && row < 36) {
        value = 20.0f;
        window_irradiance += value * sr;
      }
      px[0] = px[1] = px[2] = value;
      px[3] = 1.0f;
    }
  }
  const std::vector<Light> lights = dominantLights(rgba, w, h);
  ASSERT_EQ(lights.size(), 2u);
  const glm::vec3 sun_dir = glm::normalize(glm::vec3(0.5f, 0.5f, 0.70710678f));
  std::printf("sun: (%.3f, %.3f, %.3f) x %.3f; window: (%.3f, %.3f, %.3f) x %.3f\n",
              lights[0].direction.x, lights[0].direction.y, lights[0].direction.z,
              lights[0].color.x, lights[1].direction.x, lights[1].direction.y,
              lights[1].direction.z, lights[1].color.x);
  EXPECT_GT(glm::dot(lights[0].direction, sun_dir), std::cos(2.0 * kPiD / 180.0));
  EXPECT_NEAR(lights[0].color.x, sun_irradiance, 0.01 * sun_irradiance);
  EXPECT_GT(glm::dot(lights[1].direction, glm::vec3(0, -1, 0)), std::cos(3.0 * kPiD / 180.0));
  EXPECT_NEAR(lights[1].color.x, window_irradiance, 0.01 * window_irradiance);

  std::fill(rgba.begin(), rgba.end(), 1.0f);
  EXPECT_TRUE(dominantLights(rgba, w, h).empty()) << "a uniform map has no bright area";
}

// A lamp of a few texels far brighter than the room leaves the map as a disc light: along its
// centre, delivering what it removed, of its angular size; the map keeps the rest (capped at 64
// times its mean) and every other texel as it was. A bright but wide area stays in the map.
TEST(EnvironmentSources, ALampLeavesTheMapAsADiscLightOfItsSizeAndEnergy) {
  const int w = 256, h = 128;
  constexpr double kPiD = 3.14159265358979323846;
  const glm::dvec3 lamp_dir = glm::normalize(glm::dvec3(-0.3, 0.6, 0.7));
  const double lamp_radius = 2.0 * kPiD / 180.0;  // 2 degrees
  const glm::dvec3 sky_dir(0, 0, 1);
  std::vector<float> rgb(static_cast<std::size_t>(w * h * 3));
  double lamp_energy = 0.0, lamp_sr = 0.0, total = 0.0;
  for (int row = 0; row < h; ++row) {
    const double theta0 = kPiD * row / h, theta1 = kPiD * (row + 1) / h;
    const double sr = (2.0 * kPiD / w) * (std::cos(theta0) - std::cos(theta1));
    const double theta = 0.5 * (theta0 + theta1);
    for (int col = 0; col < w; ++col) {
      const double phi = (0.5 - (col + 0.5) / w) * 2.0 * kPiD;
      const glm::dvec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                         std::cos(theta));
      float value = 0.2f;
      if (glm::dot(d, sky_dir) > std::cos(30.0 * kPiD / 180.0)) value = 30.0f;  // wide, bright
      if (glm::dot(d, lamp_dir) > std::cos(lamp_radius)) {
        value = 2.0e4f;
        lamp_energy += value * sr;
        lamp_sr += sr;
      }
      total += value * sr;
      for (int c = 0; c < 3; ++c) rgb[static_cast<std::size_t>((row * w + col) * 3 + c)] = value;
    }
  }
  const std::vector<float> before = rgb;
  const std::vector<Light> sources = extractCompactSources(rgb, w, h);
  ASSERT_EQ(sources.size(), 1u) << "the wide sky is not a compact source";
  const Light& lamp = sources[0];
  const double mean = total / (4.0 * kPiD);
  std::printf(
      "lamp: %.2f deg off, radius %.2f deg (true %.2f), irradiance %.1f (removed from "
      "%.1f over a cap of %.1f)\n",
      std::acos(std::min(1.0, glm::dot(glm::dvec3(lamp.direction), lamp_dir))) * 180.0 / kPiD,
      lamp.angular_radius_rad * 180.0 / kPiD, lamp_radius * 180.0 / kPiD, lamp.color.x, lamp_energy,
      64.0 * mean);
  EXPECT_GT(glm::dot(glm::dvec3(lamp.direction), lamp_dir), std::cos(0.5 * kPiD / 180.0));
  EXPECT_NEAR(lamp.angular_radius_rad, lamp_radius, 0.25 * lamp_radius);
  // What left the map is what the light carries, and the map is capped where the lamp was.
  const double cap = 64.0 * mean;
  EXPECT_NEAR(lamp.color.x, lamp_energy - cap * lamp_sr, 0.01 * lamp_energy);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    if (rgb[i] != before[i]) {
      ++changed;
      EXPECT_NEAR(rgb[i], cap, 1e-3 * cap);
    }
  }
  EXPECT_GT(changed, 0u);
  EXPECT_LT(changed, static_cast<std::size_t>(w * h * 3) / 100) << "only the lamp's texels";

  // A map without such a lamp is left as it is.
  std::vector<float> plain(rgb.size(), 1.0f);
  EXPECT_TRUE(extractCompactSources(plain, w, h).empty());
  EXPECT_EQ(plain, std::vector<float>(rgb.size(), 1.0f));
}

// With the lamp out of the map, an environment's irradiance is what it was (the lamp's enters the
// SH along its direction) and the lamp is the metal view's key light.
TEST_F(EnvironmentGl, ALampTakenOutStillLightsDiffuseFacesAndIsTheKeyLight) {
  const glm::dvec3 lamp_dir = glm::normalize(glm::dvec3(0.5, -0.5, 0.7));
  const auto image = makeImage(256, 128, [&](const glm::dvec3& d) {
    return glm::dot(d, lamp_dir) > std::cos(3.0 * kPi / 180.0) ? glm::vec3(5.0e3f)
                                                               : glm::vec3(0.5f);
  });
  FilterSettings keep;
  keep.compact_sources = false;
  const Environment with = make(image), without = make(image, keep);
  ASSERT_EQ(with.sources().size(), 1u);
  EXPECT_TRUE(without.sources().empty());
  for (const glm::vec3& n : {glm::vec3(0, 0, 1), glm::vec3(1, 0, 0), glm::vec3(0, -1, 0),
                             glm::vec3(glm::normalize(lamp_dir)), glm::vec3(0, 0, -1)}) {
    const glm::vec3 a = with.irradiance(n), b = without.irradiance(n);
    EXPECT_NEAR(a.x, b.x, 0.02 * b.x + 1e-3) << n.x << " " << n.y << " " << n.z;
  }
  ASSERT_FALSE(with.lights().empty());
  EXPECT_GT(glm::dot(with.lights()[0].direction, glm::vec3(lamp_dir)), std::cos(1.0 * kPi / 180.0));
  EXPECT_NEAR(with.lights()[0].color.x, without.lights()[0].color.x,
              0.05 * without.lights()[0].color.x);
}

// blender-data's interior.exr (the shipped default): its bare lamps are compact sources, under a
// degree across, that deliver a good part of what an upward face receives.
TEST_F(EnvironmentGl, TheInteriorMapsLampsAreCompactSources) {
  const std::filesystem::path file = "/usr/share/blender/datafiles/studiolights/world/interior.exr";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is not installed (blender-data)";
  Result<Environment> env = Environment::fromFile(file);
  ASSERT_TRUE(env.ok()) << env.error().message;
  FilterSettings keep;
  keep.compact_sources = false;
  Result<Environment> whole = Environment::fromFile(file, keep);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  const double up = whole->irradiance({0, 0, 1}).y * kPi;
  double from_sources = 0.0;
  for (const Light& l : env->sources()) {
    std::printf("source (%.3f, %.3f, %.3f), radius %.2f deg, irradiance (%.2f, %.2f, %.2f)\n",
                l.direction.x, l.direction.y, l.direction.z, l.angular_radius_rad * 180.0 / kPi,
                l.color.x, l.color.y, l.color.z);
    EXPECT_LT(l.angular_radius_rad, 2.0 * kPi / 180.0);
    EXPECT_GT(l.direction.z, 0.0f);  // ceiling lamps
    from_sources += l.color.y * std::max(l.direction.z, 0.0f);
  }
  std::printf("an upward face receives %.2f, %.2f of it from the sources\n", up, from_sources);
  ASSERT_FALSE(env->sources().empty());
  EXPECT_GT(from_sources, 0.2 * up);
  // The irradiance stays what it was (the sources enter the SH).
  EXPECT_NEAR(env->irradiance({0, 0, 1}).y * kPi, up, 0.03 * up);
}

TEST_F(EnvironmentGl, IrradianceOfALinearSkyIsAnalytic) {
  // L(d) = 1 + d.z: the cosine-weighted mean about n is 1 + (2/3) n.z (band 1 of SH, exact).
  Environment env = make(makeImage(
      256, 128, [](const glm::dvec3& d) { return glm::vec3(static_cast<float>(1.0 + d.z)); }));
  env.setIntensity(2.0f);
  const std::array<glm::vec3, 6> normals{glm::vec3(0, 0, 1),         glm::vec3(0, 0, -1),
                                         glm::vec3(1, 0, 0),         glm::vec3(0, 0.6f, 0.8f),
                                         glm::vec3(-0.8f, 0, -0.6f), glm::vec3(0.48f, 0.6f, 0.64f)};
  Result<OffscreenTarget> target = OffscreenTarget::create({6, 1, 1, ColorFormat::Rgba32F});
  ASSERT_TRUE(target.ok()) << target.error().message;
  const Program program = lookupProgram(kIrradianceBody);
  env.bind(program.get());
  glProgramUniform3fv(program.get(), glGetUniformLocation(program.get(), "u_normals"), 6,
                      &normals[0].x);
  const std::vector<float> pixels = drawFullScreen(*target, program.get());
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const double want = 2.0 * (1.0 + (2.0 / 3.0) * normals[i].z);
    EXPECT_NEAR(env.irradiance(normals[i]).x, want, 0.01 * want) << "normal " << i << " (CPU)";
    EXPECT_NEAR(pixels[i * 4], want, 0.01 * want) << "normal " << i << " (GLSL)";
  }
}

constexpr const char* kSpecularBody = R"(
uniform vec3 u_views[4];
uniform float u_roughness[4];
out vec4 colour;
void main() {
  int i = int(gl_FragCoord.x);
  colour = vec4(environmentSpecular(vec3(0.0, 0.0, 1.0), u_views[i], vec3(0.56, 0.57, 0.58),
                                    u_roughness[i]), 1.0);
}
)";

TEST_F(EnvironmentGl, SpecularOfAConstantEnvironmentIsF0ScalePlusBias) {
  // Under a constant sky L the split sum is L (F0 scale + bias): this checks the table lookup
  // (between texel centres too) and environmentSpecular's wiring, for steel's F0.
  const glm::vec3 sky(0.8f);
  const Environment env = make(makeImage(128, 64, [&](const glm::dvec3&) { return sky; }));
  const std::array<double, 4> n_dot_v{0.9, 0.5, 0.23, 0.07};
  const std::array<float, 4> roughness{0.1f, 0.35f, 0.62f, 0.9f};
  std::array<glm::vec3, 4> views{};
  for (std::size_t i = 0; i < 4; ++i)
    views[i] = glm::vec3(static_cast<float>(std::sqrt(1.0 - n_dot_v[i] * n_dot_v[i])), 0.0f,
                         static_cast<float>(n_dot_v[i]));
  Result<OffscreenTarget> target = OffscreenTarget::create({4, 1, 1, ColorFormat::Rgba32F});
  ASSERT_TRUE(target.ok()) << target.error().message;
  const Program program = lookupProgram(kSpecularBody);
  env.bind(program.get());
  glProgramUniform3fv(program.get(), glGetUniformLocation(program.get(), "u_views"), 4,
                      &views[0].x);
  glProgramUniform1fv(program.get(), glGetUniformLocation(program.get(), "u_roughness"), 4,
                      roughness.data());
  const std::vector<float> pixels = drawFullScreen(*target, program.get());
  const std::array<double, 3> f0{0.56, 0.57, 0.58};
  for (std::size_t i = 0; i < 4; ++i) {
    const std::array<double, 2> dfg = cpuDfg(n_dot_v[i], roughness[i], 300);
    for (std::size_t c = 0; c < 3; ++c) {
      const double want = sky.x * (f0[c] * dfg[0] + dfg[1]);
      EXPECT_NEAR(pixels[i * 4 + c], want, 0.01 * sky.x)
          << "N.V " << n_dot_v[i] << " roughness " << roughness[i] << " channel " << c;
    }
  }
}

// ---- the lobe (environment_lobe.glsl) -----------------------------------------------------------

// A room whose light changes fast with elevation, as interior.exr's does: a dim floor, walls
// brightening upwards, a bright ceiling, and a tall window towards +y.
glm::dvec3 roomRadiance(const glm::dvec3& d) {
  const double up = std::clamp((d.z - 0.15) / 0.45, 0.0, 1.0);
  const double window = (d.y > 0.9 * std::sqrt(d.x * d.x + d.y * d.y) && d.z > -0.05) ? 3.0 : 0.0;
  return glm::dvec3(0.2 + 2.5 * up * up * (3.0 - 2.0 * up) + window);
}

// The mean radiance over the GGX lobe of `roughness` about n = +z seen from v (F = 1): the
// integral of L D Vis n.l over l divided by that of D Vis n.l, by the midpoint rule on an n x n
// grid of the visible-normal parametrisation (Heitz 2018), where the integrand is G2 / G1(v).
double cpuLobeMean(const glm::dvec3& v, double roughness, int n) {
  const double alpha = roughness * roughness;
  const glm::dvec3 vh = glm::normalize(glm::dvec3(alpha * v.x, alpha * v.y, v.z));
  const double len2 = vh.x * vh.x + vh.y * vh.y;
  const glm::dvec3 t1 =
      len2 > 1e-12 ? glm::dvec3(-vh.y, vh.x, 0.0) / std::sqrt(len2) : glm::dvec3(1, 0, 0);
  const glm::dvec3 t2 = glm::cross(vh, t1);
  const auto lambda = [alpha](const glm::dvec3& w) {
    const double a2t2 = alpha * alpha * (w.x * w.x + w.y * w.y) / (w.z * w.z);
    return 0.5 * (std::sqrt(1.0 + a2t2) - 1.0);
  };
  const double lambda_v = lambda(v);
  double sum = 0.0, weight = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double r = std::sqrt((i + 0.5) / n), phi = 2.0 * kPi * (j + 0.5) / n;
      const double s = 0.5 * (1.0 + vh.z);
      const double p1 = r * std::cos(phi);
      const double p2 = (1.0 - s) * std::sqrt(1.0 - p1 * p1) + s * r * std::sin(phi);
      const glm::dvec3 nh =
          p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
      const glm::dvec3 h =
          glm::normalize(glm::dvec3(alpha * nh.x, alpha * nh.y, std::max(nh.z, 1e-9)));
      const glm::dvec3 l = 2.0 * glm::dot(v, h) * h - v;
      if (l.z <= 0.0) continue;
      const double w = (1.0 + lambda_v) / (1.0 + lambda_v + lambda(l));
      sum += w * roomRadiance(l).x;
      weight += w;
    }
  }
  return sum / weight;
}

constexpr const char* kLobeBody = R"(
uniform vec3 u_views[6];
uniform float u_roughness[6];
out vec4 colour;
void main() {
  int i = int(gl_FragCoord.x);
  vec3 n = vec3(0.0, 0.0, 1.0), v = u_views[i];
  colour = vec4(environmentLobeRadiance(v, n, u_roughness[i]).r,
                environmentRadiance(reflect(-v, n), u_roughness[i]).r, 0.0, 1.0);
}
)";

TEST_F(EnvironmentGl, TheLobeReadsTheRoomAsTheWholeLobeDoes) {
  // A face seen away from its normal reflects a lobe narrower across the plane of incidence
  // than along it and cut by the horizon: one read of the round prefiltered lobe along the
  // mirror direction sees too much of what lies beside it (here the window) and below it.
  const Environment env = make(makeImage(512, 256, [](const glm::dvec3& d) {
    return glm::vec3(static_cast<float>(roomRadiance(d).x));
  }));
  // (N.V, azimuth of v from +x, roughness): a milled floor and the part's walls as an iso view
  // sees them, steeper and closer to the normal.
  struct Case {
    double n_dot_v, azimuth_deg;
    float roughness;
  };
  const std::array<Case, 6> cases{Case{0.45, -90.0, 0.32f},  Case{0.45, -60.0, 0.32f},
                                  Case{0.45, -90.0, 0.55f},  Case{0.25, -75.0, 0.45f},
                                  Case{0.70, -120.0, 0.40f}, Case{0.95, -90.0, 0.32f}};
  std::array<glm::vec3, 6> views{};
  std::array<float, 6> roughness{};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const double s = std::sqrt(1.0 - cases[i].n_dot_v * cases[i].n_dot_v);
    const double a = cases[i].azimuth_deg * kPi / 180.0;
    views[i] = glm::vec3(static_cast<float>(s * std::cos(a)), static_cast<float>(s * std::sin(a)),
                         static_cast<float>(cases[i].n_dot_v));
    roughness[i] = cases[i].roughness;
  }
  Result<OffscreenTarget> target = OffscreenTarget::create({6, 1, 1, ColorFormat::Rgba32F});
  ASSERT_TRUE(target.ok()) << target.error().message;
  const Program program = fullScreenProgram(
      test::builtinLibrarySource({"environment.glsl", "environment_lobe.glsl"}) + kLobeBody);
  env.bind(program.get());
  glProgramUniform3fv(program.get(), glGetUniformLocation(program.get(), "u_views"), 6,
                      &views[0].x);
  glProgramUniform1fv(program.get(), glGetUniformLocation(program.get(), "u_roughness"), 6,
                      roughness.data());
  const std::vector<float> pixels = drawFullScreen(*target, program.get());
  double lobe_error = 0.0, single_error = 0.0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const double want = cpuLobeMean(glm::dvec3(views[i]), roughness[i], 600);
    const double lobe = pixels[i * 4], single = pixels[i * 4 + 1];
    std::printf(
        "N.V %.2f azimuth %4.0f roughness %.2f: lobe mean %.3f, taps %.3f (%+.1f %%), "
        "one read %.3f (%+.1f %%)\n",
        cases[i].n_dot_v, cases[i].azimuth_deg, roughness[i], want, lobe,
        100.0 * (lobe / want - 1.0), single, 100.0 * (single / want - 1.0));
    EXPECT_NEAR(lobe, want, 0.15 * want) << "case " << i;
    lobe_error += std::abs(lobe / want - 1.0);
    single_error += std::abs(single / want - 1.0);
  }
  std::printf("mean relative error: taps %.1f %%, one read %.1f %%\n", 100.0 * lobe_error / 6.0,
              100.0 * single_error / 6.0);
  EXPECT_LT(lobe_error, 0.7 * single_error);
}

// ---- studio ---------------------------------------------------------------------------------

TEST_F(EnvironmentGl, StudioHasItsBackdropFloorAndBoxes) {
  StudioSettings settings;
  Result<Environment> made = Environment::studio(settings);
  ASSERT_TRUE(made.ok()) << made.error().message;
  const Environment& env = *made;
  const EnvironmentTimings& t = env.timings();
  std::printf(
      "studio 512 x 256: generate %.2f ms, mips %.2f ms, prefilter %.2f ms, DFG %.2f ms, "
      "SH9 %.2f ms\n",
      t.generate_ms, t.mipmap_ms, t.prefilter_ms, t.dfg_ms, t.irradiance_ms);
  const int w = env.radianceWidth(), h = env.radianceHeight();
  ASSERT_EQ(w, 512);
  const std::vector<float> level0 = readLevel(env.radianceTexture(), 0, w, h, 4);
  auto at = [&](double u, double v) {
    const int col = std::clamp(static_cast<int>(u * w), 0, w - 1);
    const int row = std::clamp(static_cast<int>(v * h), 0, h - 1);
    return level0[static_cast<std::size_t>((row * w + col) * 4)];
  };
  EXPECT_NEAR(at(0.3, 0.001), settings.zenith.x, 0.02);  // the top row: zenith
  EXPECT_NEAR(at(0.3, 0.999), settings.floor.x, 0.002);  // the nadir: floor
  // Elevation 30 degrees at azimuth -90 (no box there): the backdrop's grade, sqrt(sin 30).
  const float grade = static_cast<float>(std::sqrt(0.5));
  EXPECT_NEAR(at(0.75, 60.0 / 180.0),
              settings.horizon.x + (settings.zenith.x - settings.horizon.x) * grade, 0.01);
  // The key box's centre (azimuth 35, elevation 40 degrees) has its radiance (the diffuser dims
  // only towards the rim).
  const Softbox& key = settings.softboxes[0];
  EXPECT_NEAR(at(0.5 - key.azimuth_deg / 360.0, (90.0 - key.elevation_deg) / 180.0), key.radiance.x,
              0.02 * key.radiance.x);
  // Deterministic: the same settings give the same texels.
  Result<Environment> again = Environment::studio(settings);
  ASSERT_TRUE(again.ok());
  const EnvironmentTimings& t2 = again->timings();
  std::printf(
      "again in the same context: generate %.2f ms, mips %.2f ms, prefilter %.2f ms, DFG "
      "%.2f ms, SH9 %.2f ms\n",
      t2.generate_ms, t2.mipmap_ms, t2.prefilter_ms, t2.dfg_ms, t2.irradiance_ms);
  EXPECT_EQ(readLevel(again->radianceTexture(), 0, w, h, 4), level0);
  // Errors name the field and value.
  settings.softboxes[1].width_deg = 200.0f;
  Result<Environment> bad = Environment::studio(settings);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("softboxes[1].width_deg = 200"), std::string::npos)
      << bad.error().message;
}

// ---- files ----------------------------------------------------------------------------------

class TempDir {
 public:
  TempDir() {
    std::random_device seed;
    path_ = std::filesystem::temp_directory_path() /
            ("dextwin-environment-test-" + std::to_string(seed()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

TEST_F(EnvironmentGl, LoadsAnExrAndNamesBadFiles) {
  const TempDir dir;
  const EquirectImage image = makeImage(64, 32, [](const glm::dvec3& d) {
    return glm::vec3(static_cast<float>(2.0 + d.x), static_cast<float>(1.0 + 0.5 * d.y),
                     static_cast<float>(0.5 + 0.25 * d.z));
  });
  const std::filesystem::path exr = dir.path() / "probe.exr";
  {
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(exr.string());
    ASSERT_TRUE(out) << OIIO::geterror();
    const OIIO::ImageSpec spec(64, 32, 3, OIIO::TypeDesc::FLOAT);
    ASSERT_TRUE(out->open(exr.string(), spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, image.rgb.data())) << out->geterror();
    ASSERT_TRUE(out->close());
  }
  Result<Environment> env = Environment::fromFile(exr);
  ASSERT_TRUE(env.ok()) << env.error().message;
  ASSERT_EQ(env->radianceWidth(), 64);
  ASSERT_EQ(env->radianceHeight(), 32);
  const std::vector<float> level0 = readLevel(env->radianceTexture(), 0, 64, 32, 4);
  double worst = 0.0;
  for (std::size_t i = 0; i < 64 * 32; ++i)
    for (std::size_t c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(level0[i * 4 + c] / image.rgb[i * 3 + c] - 1.0));
  EXPECT_LT(worst, 1.0 / 1024.0);  // half floats: 11 significant bits

  const std::filesystem::path missing = dir.path() / "missing.hdr";
  Result<Environment> none = Environment::fromFile(missing);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find(missing.string()), std::string::npos) << none.error().message;
  EXPECT_NE(none.error().message.find("does not exist"), std::string::npos) << none.error().message;
  std::printf("missing: %s\n", none.error().message.c_str());

  const std::filesystem::path text = dir.path() / "notes.exr";
  std::ofstream(text) << "not an image\n";
  Result<Environment> garbage = Environment::fromFile(text);
  ASSERT_FALSE(garbage.ok());
  EXPECT_NE(garbage.error().message.find(text.string()), std::string::npos)
      << garbage.error().message;
  std::printf("not an image: %s\n", garbage.error().message.c_str());

  Result<Environment> square = Environment::fromImage({64, 64, std::vector<float>(64 * 64 * 3)});
  ASSERT_FALSE(square.ok());
  EXPECT_NE(square.error().message.find("64 x 64 px"), std::string::npos) << square.error().message;
}

}  // namespace
}  // namespace dextwin::render
