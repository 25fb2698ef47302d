#include "environment.h"

#include "dextwin/render/shader_library.h"
#include "dextwin/sim/core/format.h"
#include "environment_lights.h"
#include "environment_sources.h"
#include "equirect.h"
#include "pixel_store.h"
#include "shader_compile.h"

#include <OpenImageIO/imageio.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>

namespace dextwin::render {
namespace {

constexpr int kMaxSoftboxes = 8;  // the arrays of env_studio.comp
constexpr double kPi = equirect::kPi;

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  glFinish();  // the passes run asynchronously; the time is that of the work, not its issue
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// `name` from the built-in copies, its includes expanded by the shader library. (Environment
// passes run once per map, so they are not hot-reloaded; their log lines go nowhere.)
Result<Program> computeProgram(std::string_view name) {
  const ShaderLibrary builtin({}, nullptr);
  Result<std::string> source = builtin.expandedSource(std::string(name), {});
  if (!source) return source.error();
  const ShaderSource stage{GL_COMPUTE_SHADER, *source};
  return buildProgram({&stage, 1}, name);
}

GLint location(GLuint program, const char* name) {
  return glGetUniformLocation(program, name);
}

void dispatch(GLuint program, GLuint texture, GLint level, GLenum format, int width, int height) {
  glUseProgram(program);
  glBindImageTexture(0, texture, level, GL_FALSE, 0, GL_WRITE_ONLY, format);
  glDispatchCompute(static_cast<GLuint>((width + 7) / 8), static_cast<GLuint>((height + 7) / 8), 1);
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                  GL_TEXTURE_UPDATE_BARRIER_BIT);
  glBindImageTexture(0, 0, 0, GL_FALSE, 0, GL_WRITE_ONLY, format);
}

int fullLevels(int width, int height) {
  int levels = 1;
  while ((std::max(width, height) >> levels) > 0) ++levels;
  return levels;
}

// A source texture: RGBA16F, a full mip chain, filtered and wrapped as the radiance is read.
Texture makeSource(int width, int height) {
  Texture source = Texture::create(GL_TEXTURE_2D);
  glTextureStorage2D(source.get(), fullLevels(width, height), GL_RGBA16F, width, height);
  glTextureParameteri(source.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(source.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(source.get(), GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTextureParameteri(source.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return source;
}

Status checkFilter(const FilterSettings& f) {
  auto bad = [](const char* field, auto value, const char* why) {
    std::string text;
    if constexpr (std::is_floating_point_v<decltype(value)>) {
      text = sim::formatNumber(value);
    } else {
      text = std::to_string(value);
    }
    return Error{std::string("FilterSettings.") + field + " = " + text + ": " + why};
  };
  if (f.max_width_px < 8) return bad("max_width_px", f.max_width_px, "must be at least 8");
  if (f.levels < 1 || f.levels > 12) return bad("levels", f.levels, "must be in [1, 12]");
  if (f.prefilter_samples < 1 || f.prefilter_samples > 65536)
    return bad("prefilter_samples", f.prefilter_samples, "must be in [1, 65536]");
  if (f.dfg_size_px < 2 || f.dfg_size_px > 1024)
    return bad("dfg_size_px", f.dfg_size_px, "must be in [2, 1024]");
  if (f.dfg_samples < 1 || f.dfg_samples > 65536)
    return bad("dfg_samples", f.dfg_samples, "must be in [1, 65536]");
  if (!std::isfinite(f.intensity) || f.intensity < 0.0f)
    return bad("intensity", f.intensity, "must be finite and non-negative");
  return {};
}

Status checkSize(const char* what, int width, int height) {
  const std::string size = std::to_string(width) + " x " + std::to_string(height) + " px";
  if (width < 64) return Error{std::string(what) + ": " + size + " is under 64 px wide"};
  const double aspect = static_cast<double>(width) / std::max(height, 1);
  if (aspect < 1.9 || aspect > 2.1)
    return Error{std::string(what) + ": " + size +
                 " is not equirectangular (width must be 2 x height within 5 %)"};
  return {};
}

// Real SH basis, order (0,0), (1,-1), (1,0), (1,1), (2,-2), (2,-1), (2,0), (2,1), (2,2).
std::array<double, 9> shBasis(double x, double y, double z) {
  return {0.282095,
          0.488603 * y,
          0.488603 * z,
          0.488603 * x,
          1.092548 * x * y,
          1.092548 * y * z,
          0.315392 * (3.0 * z * z - 1.0),
          1.092548 * x * z,
          0.546274 * (x * x - y * y)};
}

// The clamped cosine's convolution over pi, per SH band (Ramamoorthi & Hanrahan).
constexpr std::array<double, 9> kShBand{1.0,  2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.25,
                                        0.25, 0.25,      0.25,      0.25};

// Projects an equirectangular RGBA image onto SH9 (exact solid angle per texel row) and
// convolves with the clamped cosine over pi (band factors 1, 2/3, 1/4: Ramamoorthi & Hanrahan).
std::array<glm::vec3, 9> projectIrradianceSh(const std::vector<float>& rgba, int width,
                                             int height) {
  std::array<std::array<double, 3>, 9> sum{};
  for (int row = 0; row < height; ++row) {
    const double texel_sr = equirect::texelSolidAngle(row, width, height);
    for (int col = 0; col < width; ++col) {
      const glm::dvec3 d = equirect::texelDirection(col, row, width, height);
      const std::array<double, 9> y = shBasis(d.x, d.y, d.z);
      const float* texel = &rgba[(static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                                  static_cast<std::size_t>(col)) *
                                 4];
      for (std::size_t i = 0; i < 9; ++i)
        for (std::size_t c = 0; c < 3; ++c) sum[i][c] += texel[c] * y[i] * texel_sr;
    }
  }
  std::array<glm::vec3, 9> sh{};
  for (std::size_t i = 0; i < 9; ++i)
    for (std::size_t c = 0; c < 3; ++c)
      sh[i][static_cast<glm::length_t>(c)] = static_cast<float>(sum[i][c] * kShBand[i]);
  return sh;
}

// Restores the current program when a build step returns.
class ProgramGuard {
 public:
  ProgramGuard() { glGetIntegerv(GL_CURRENT_PROGRAM, &program_); }
  ~ProgramGuard() { glUseProgram(static_cast<GLuint>(program_)); }
  ProgramGuard(const ProgramGuard&) = delete;
  ProgramGuard& operator=(const ProgramGuard&) = delete;

 private:
  GLint program_ = 0;
};

}  // namespace

float Environment::levelRoughness(int level) const {
  return levels_ > 1 ? static_cast<float>(level) / static_cast<float>(levels_ - 1) : 0.0f;
}

glm::vec3 Environment::irradiance(const glm::vec3& normal) const {
  const std::array<double, 9> y = shBasis(normal.x, normal.y, normal.z);
  glm::vec3 e(0.0f);
  for (std::size_t i = 0; i < 9; ++i) e += sh_[i] * static_cast<float>(y[i]);
  return glm::max(e, glm::vec3(0.0f)) * intensity_;
}

void Environment::bind(GLuint program) const {
  glBindTextureUnit(kRadianceUnit, radiance_.get());
  glBindTextureUnit(kDfgUnit, dfg_.get());
  if (const GLint l = location(program, "u_env_max_lod"); l >= 0)
    glProgramUniform1f(program, l, static_cast<float>(levels_ - 1));
  if (const GLint l = location(program, "u_env_intensity"); l >= 0)
    glProgramUniform1f(program, l, intensity_);
  if (const GLint l = location(program, "u_env_sh"); l >= 0)
    glProgramUniform3fv(program, l, 9, &sh_[0].x);
}

Result<Environment> Environment::studio(const StudioSettings& s) {
  if (Status ok = checkFilter(s.filter); !ok) return ok.error();
  if (s.width_px < 64 || s.width_px > 16384 || s.width_px % 2 != 0)
    return Error{"StudioSettings.width_px = " + std::to_string(s.width_px) +
                 ": must be even and in [64, 16384]"};
  if (s.softboxes.size() > static_cast<std::size_t>(kMaxSoftboxes))
    return Error{"StudioSettings.softboxes: " + std::to_string(s.softboxes.size()) +
                 " boxes, at most " + std::to_string(kMaxSoftboxes)};
  if (!(s.edge_softness > 0.0f && s.edge_softness <= 1.0f))
    return Error{"StudioSettings.edge_softness = " + sim::formatNumber(s.edge_softness) +
                 ": must be in (0, 1]"};
  if (!(s.horizon_blend_deg > 0.0f && s.horizon_blend_deg < 90.0f))
    return Error{"StudioSettings.horizon_blend_deg = " + sim::formatNumber(s.horizon_blend_deg) +
                 ": must be in (0, 90)"};

  std::vector<glm::vec3> centre, right, up, radiance;
  std::vector<float> half_tan;
  for (std::size_t i = 0; i < s.softboxes.size(); ++i) {
    const Softbox& b = s.softboxes[i];
    const std::string field = "StudioSettings.softboxes[" + std::to_string(i) + "].";
    if (!(b.width_deg > 0.0f && b.width_deg < 170.0f))
      return Error{field + "width_deg = " + sim::formatNumber(b.width_deg) +
                   ": must be in (0, 170)"};
    if (!(b.height_deg > 0.0f && b.height_deg < 170.0f))
      return Error{field + "height_deg = " + sim::formatNumber(b.height_deg) +
                   ": must be in (0, 170)"};
    if (!(b.elevation_deg >= -90.0f && b.elevation_deg <= 90.0f))
      return Error{field + "elevation_deg = " + sim::formatNumber(b.elevation_deg) +
                   ": must be in [-90, 90]"};
    const double az = b.azimuth_deg * kPi / 180.0;
    const double el = b.elevation_deg * kPi / 180.0;
    const glm::vec3 c(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    // Right is horizontal (the box stands upright); at the zenith it follows the azimuth.
    const glm::vec3 r(-std::sin(az), std::cos(az), 0.0);
    centre.push_back(c);
    right.push_back(r);
    up.push_back(glm::cross(r, c));
    half_tan.push_back(static_cast<float>(std::tan(b.width_deg * kPi / 360.0)));
    half_tan.push_back(static_cast<float>(std::tan(b.height_deg * kPi / 360.0)));
    radiance.push_back(b.radiance);
  }

  const ProgramGuard guard;
  const Clock::time_point start = Clock::now();
  Result<Program> program = computeProgram("env_studio.comp");
  if (!program) return program.error();
  const GLuint p = program->get();
  glProgramUniform3fv(p, location(p, "u_zenith"), 1, &s.zenith.x);
  glProgramUniform3fv(p, location(p, "u_horizon"), 1, &s.horizon.x);
  glProgramUniform3fv(p, location(p, "u_floor"), 1, &s.floor.x);
  glProgramUniform1f(p, location(p, "u_horizon_blend_rad"),
                     static_cast<float>(s.horizon_blend_deg * kPi / 180.0));
  glProgramUniform1f(p, location(p, "u_box_edge"), s.edge_softness);
  const auto count = static_cast<GLsizei>(centre.size());
  glProgramUniform1i(p, location(p, "u_box_count"), count);
  if (count > 0) {
    glProgramUniform3fv(p, location(p, "u_box_centre"), count, &centre[0].x);
    glProgramUniform3fv(p, location(p, "u_box_right"), count, &right[0].x);
    glProgramUniform3fv(p, location(p, "u_box_up"), count, &up[0].x);
    glProgramUniform2fv(p, location(p, "u_box_half_tan"), count, half_tan.data());
    glProgramUniform3fv(p, location(p, "u_box_radiance"), count, &radiance[0].x);
  }
  const int width = s.width_px;
  const int height = s.width_px / 2;
  Texture source = makeSource(width, height);
  dispatch(p, source.get(), 0, GL_RGBA16F, width, height);
  EnvironmentTimings timings;
  timings.generate_ms = msSince(start);
  return fromSource(std::move(source), width, height, s.filter, timings);
}

Result<Environment> Environment::fromImage(const EquirectImage& image,
                                           const FilterSettings& filter) {
  if (Status ok = checkFilter(filter); !ok) return ok.error();
  if (Status ok = checkSize("equirect image", image.width_px, image.height_px); !ok)
    return ok.error();
  const std::size_t expected =
      static_cast<std::size_t>(image.width_px) * static_cast<std::size_t>(image.height_px) * 3;
  if (image.rgb.size() != expected)
    return Error{"EquirectImage.rgb holds " + std::to_string(image.rgb.size()) + " floats; " +
                 std::to_string(image.width_px) + " x " + std::to_string(image.height_px) +
                 " px needs " + std::to_string(expected)};

  const ProgramGuard guard;
  const Clock::time_point start = Clock::now();
  std::vector<float> rgb;
  std::vector<Light> sources;
  if (filter.compact_sources) {
    rgb = image.rgb;
    sources = extractCompactSources(rgb, image.width_px, image.height_px);
  }
  Texture source = makeSource(image.width_px, image.height_px);
  {
    const UnpackState unpack;
    glTextureSubImage2D(source.get(), 0, 0, 0, image.width_px, image.height_px, GL_RGB, GL_FLOAT,
                        (filter.compact_sources ? rgb : image.rgb).data());
  }
  EnvironmentTimings timings;
  timings.generate_ms = msSince(start);
  Result<Environment> env =
      fromSource(std::move(source), image.width_px, image.height_px, filter, timings);
  if (env && !sources.empty()) env->addSources(std::move(sources));
  return env;
}

void Environment::addSources(std::vector<Light> sources) {
  // Their light still reaches diffuse surfaces: each adds its irradiance along its direction to
  // the SH (the projection of a delta, through the same band factors).
  for (const Light& l : sources) {
    const std::array<double, 9> y = shBasis(l.direction.x, l.direction.y, l.direction.z);
    for (std::size_t i = 0; i < 9; ++i) sh_[i] += l.color * static_cast<float>(y[i] * kShBand[i]);
  }
  // The metal view's lights: an area light of the rest that surrounds a source (what was left
  // of it under the cap) becomes that source, with both energies; the others stay.
  const auto cos_merge = static_cast<float>(std::cos(25.0 * kPi / 180.0));
  std::vector<Light> lights = sources;
  for (const Light& area : lights_) {
    auto near = std::find_if(lights.begin(), lights.end(), [&](const Light& s) {
      return glm::dot(glm::normalize(s.direction), glm::normalize(area.direction)) >= cos_merge;
    });
    if (near != lights.end() && near - lights.begin() < static_cast<std::ptrdiff_t>(sources.size()))
      near->color += area.color;
    else
      lights.push_back(area);
  }
  const auto power = [](const Light& l) {
    return glm::dot(l.color, glm::vec3(0.2126f, 0.7152f, 0.0722f));
  };
  std::stable_sort(lights.begin(), lights.end(),
                   [&](const Light& a, const Light& b) { return power(a) > power(b); });
  if (lights.size() > 2) lights.resize(2);
  for (Light& l : lights) l.angular_radius_rad = 0.0f;  // the metal view's are points
  lights_ = std::move(lights);
  sources_ = std::move(sources);
}

Result<Environment> Environment::fromFile(const std::filesystem::path& path,
                                          const FilterSettings& filter) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return Error{"environment file " + name + ": does not exist"};
  if (!std::filesystem::is_regular_file(path, ec))
    return Error{"environment file " + name + ": is not a regular file"};
  const Clock::time_point start = Clock::now();
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(name);
  if (!in) {
    std::string why = OIIO::geterror();
    if (why.empty()) why = "no OpenImageIO reader accepts it";
    return Error{"environment file " + name + ": cannot be read as an image (" + why + ")"};
  }
  const OIIO::ImageSpec& spec = in->spec();
  const int channels = std::min(spec.nchannels, 3);
  if (channels < 1) return Error{"environment file " + name + ": has no channels"};
  if (channels == 2)
    return Error{"environment file " + name + ": has 2 channels; 1 (grey) or 3+ (RGB) expected"};
  if (Status ok = checkSize(("environment file " + name).c_str(), spec.width, spec.height); !ok)
    return ok.error();
  EquirectImage image{spec.width, spec.height, {}};
  const std::size_t pixels =
      static_cast<std::size_t>(spec.width) * static_cast<std::size_t>(spec.height);
  std::vector<float> read(pixels * static_cast<std::size_t>(channels));
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, read.data())) {
    return Error{"environment file " + name + ": reading the pixels failed (" + in->geterror() +
                 ")"};
  }
  in->close();
  image.rgb.resize(pixels * 3);
  for (std::size_t i = 0; i < pixels; ++i)
    for (std::size_t c = 0; c < 3; ++c)
      image.rgb[i * 3 + c] = read[i * static_cast<std::size_t>(channels) + (channels == 1 ? 0 : c)];
  const double read_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  Result<Environment> env = fromImage(image, filter);
  if (!env) return Error{"environment file " + name + ": " + env.error().message};
  env->timings_.generate_ms += read_ms;
  return env;
}

Result<Environment> Environment::fromSource(Texture source, int width, int height,
                                            const FilterSettings& filter,
                                            EnvironmentTimings timings) {
  const ProgramGuard guard;
  Environment env;
  env.intensity_ = filter.intensity;
  env.levels_ = filter.levels;
  env.dfg_size_px_ = filter.dfg_size_px;
  int base = 0;
  while ((width >> base) > filter.max_width_px) ++base;
  env.width_px_ = std::max(1, width >> base);
  env.height_px_ = std::max(1, height >> base);
  if ((env.height_px_ >> (filter.levels - 1)) < 1)
    return Error{"FilterSettings.levels = " + std::to_string(filter.levels) +
                 " needs a map at least " + std::to_string(1 << (filter.levels - 1)) +
                 " px high; the radiance map is " + std::to_string(env.width_px_) + " x " +
                 std::to_string(env.height_px_) + " px"};

  Clock::time_point start = Clock::now();
  glGenerateTextureMipmap(source.get());
  timings.mipmap_ms = msSince(start);

  start = Clock::now();
  Result<Program> prefilter = computeProgram("env_prefilter.comp");
  if (!prefilter) return prefilter.error();
  env.radiance_ = Texture::create(GL_TEXTURE_2D);
  const GLuint radiance = env.radiance_.get();
  glTextureStorage2D(radiance, filter.levels, GL_RGBA16F, env.width_px_, env.height_px_);
  glTextureParameteri(radiance, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(radiance, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(radiance, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTextureParameteri(radiance, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTextureParameteri(radiance, GL_TEXTURE_MAX_LEVEL, filter.levels - 1);
  const GLuint p = prefilter->get();
  const float source_size[2] = {static_cast<float>(width), static_cast<float>(height)};
  glProgramUniform2fv(p, location(p, "u_source_size_px"), 1, source_size);
  glProgramUniform1f(p, location(p, "u_source_lod"), static_cast<float>(base));
  glProgramUniform1f(p, location(p, "u_source_max_lod"),
                     static_cast<float>(fullLevels(width, height) - 1));
  glProgramUniform1i(p, location(p, "u_samples"), filter.prefilter_samples);
  glBindTextureUnit(kRadianceUnit, source.get());
  for (int level = 0; level < filter.levels; ++level) {
    glProgramUniform1f(p, location(p, "u_roughness"), env.levelRoughness(level));
    dispatch(p, radiance, level, GL_RGBA16F, std::max(1, env.width_px_ >> level),
             std::max(1, env.height_px_ >> level));
  }
  glBindTextureUnit(kRadianceUnit, 0);
  timings.prefilter_ms = msSince(start);

  start = Clock::now();
  Result<Program> dfg = computeProgram("env_dfg.comp");
  if (!dfg) return dfg.error();
  env.dfg_ = Texture::create(GL_TEXTURE_2D);
  const GLuint table = env.dfg_.get();
  glTextureStorage2D(table, 1, GL_RG16F, filter.dfg_size_px, filter.dfg_size_px);
  glTextureParameteri(table, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(table, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(table, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(table, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glProgramUniform1i(dfg->get(), location(dfg->get(), "u_samples"), filter.dfg_samples);
  dispatch(dfg->get(), table, 0, GL_RG16F, filter.dfg_size_px, filter.dfg_size_px);
  timings.dfg_ms = msSince(start);

  // SH9 from a small level of the source: band 2 needs no more than 128 x 64 texels.
  start = Clock::now();
  int level = base;
  while ((width >> level) > 128 && (height >> (level + 1)) >= 1) ++level;
  const int w = std::max(1, width >> level);
  const int h = std::max(1, height >> level);
  std::vector<float> rgba(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  GLint pack_buffer = 0, alignment = 0;
  glGetIntegerv(GL_PIXEL_PACK_BUFFER_BINDING, &pack_buffer);
  glGetIntegerv(GL_PACK_ALIGNMENT, &alignment);
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glGetTextureImage(source.get(), level, GL_RGBA, GL_FLOAT,
                    static_cast<GLsizei>(rgba.size() * sizeof(float)), rgba.data());
  glPixelStorei(GL_PACK_ALIGNMENT, alignment);
  glBindBuffer(GL_PIXEL_PACK_BUFFER, static_cast<GLuint>(pack_buffer));
  env.sh_ = projectIrradianceSh(rgba, w, h);
  env.lights_ = dominantLights(rgba, w, h);
  timings.irradiance_ms = msSince(start);
  env.timings_ = timings;
  return env;
}

}  // namespace dextwin::render
