#include "height_texture.h"

#include "dextwin/sim/core/format.h"
#include "pixel_store.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

bool finite(double v) {
  return std::isfinite(v);
}

std::string patchName(const sim::HeightPatch& p) {
  return p.name.empty() ? std::string("height patch") : "height patch '" + p.name + "'";
}

// Empty when the patch can be drawn; else the field, its value and what is wrong.
std::string problem(const sim::HeightPatch& p, GLint max_size) {
  const bool cylindrical = p.kind == sim::PatchParametrisation::Cylindrical;
  if (p.cols < 2) return "cols: " + std::to_string(p.cols) + " (at least 2 are needed)";
  const int min_rows = cylindrical ? 1 : 2;
  if (p.rows < min_rows) {
    return "rows: " + std::to_string(p.rows) + " (at least " + std::to_string(min_rows) +
           " are needed)";
  }
  if (p.cols > max_size) {
    return "cols: " + std::to_string(p.cols) + " exceeds GL_MAX_TEXTURE_SIZE " +
           std::to_string(max_size);
  }
  if (p.rows > max_size) {
    return "rows: " + std::to_string(p.rows) + " exceeds GL_MAX_TEXTURE_SIZE " +
           std::to_string(max_size);
  }
  const std::size_t cells = static_cast<std::size_t>(p.rows) * static_cast<std::size_t>(p.cols);
  if (p.offsets_um.size() != cells) {
    return "offsets_um: " + std::to_string(p.offsets_um.size()) +
           " values for rows x cols = " + std::to_string(p.rows) + " x " + std::to_string(p.cols) +
           " = " + std::to_string(cells);
  }
  for (std::size_t i = 0; i < cells; ++i) {
    if (!std::isfinite(p.offsets_um[i])) {
      return "offsets_um[" + std::to_string(i) + "] (row " + std::to_string(i / p.cols) + ", col " +
             std::to_string(i % static_cast<std::size_t>(p.cols)) +
             "): " + sim::formatNumber(static_cast<double>(p.offsets_um[i])) + " is not finite";
    }
  }
  if (!finite(p.u0_mm) || !finite(p.u1_mm) || !(p.u1_mm > p.u0_mm)) {
    return "u0_mm, u1_mm: " + sim::formatNumber(p.u0_mm) + ", " + sim::formatNumber(p.u1_mm) +
           " (must be finite with u1_mm > u0_mm)";
  }
  if (cylindrical) {
    if (!finite(p.nominal_radius_mm) || !(p.nominal_radius_mm > 0)) {
      return "nominal_radius_mm: " + sim::formatNumber(p.nominal_radius_mm) +
             " (must be finite and > 0)";
    }
    if (!sim::isFinite(p.axis) || std::abs(glm::length(p.axis) - 1.0) > 1e-6) {
      return "axis: " + sim::formatVector(p.axis) + " (must be a unit vector)";
    }
    if (!sim::isFinite(p.axis_point_mm))
      return "axis_point_mm: " + sim::formatVector(p.axis_point_mm);
    return {};
  }
  if (!finite(p.v0_mm) || !finite(p.v1_mm) || !(p.v1_mm > p.v0_mm)) {
    return "v0_mm, v1_mm: " + sim::formatNumber(p.v0_mm) + ", " + sim::formatNumber(p.v1_mm) +
           " (must be finite with v1_mm > v0_mm)";
  }
  if (p.contour_mm.size() < 2) {
    return "contour_mm: " + std::to_string(p.contour_mm.size()) + " points (at least 2 are needed)";
  }
  for (std::size_t i = 0; i < p.contour_mm.size(); ++i) {
    const sim::Vec2& c = p.contour_mm[i];
    if (!finite(c.x) || !finite(c.y)) {
      return "contour_mm[" + std::to_string(i) + "]: (" + sim::formatNumber(c.x) + ", " +
             sim::formatNumber(c.y) + ") is not finite";
    }
  }
  if (!sim::isFinite(p.origin_mm))
    return "origin_mm: " + sim::formatVector(p.origin_mm) + " is not finite";
  for (const auto& [name, v] : {std::pair<const char*, const sim::Vec3&>{"profile_x", p.profile_x},
                                {"profile_y", p.profile_y},
                                {"sweep_dir", p.sweep_dir}}) {
    if (!sim::isFinite(v) || std::abs(glm::length(v) - 1.0) > 1e-6) {
      return std::string(name) + ": " + sim::formatVector(v) + " (must be a unit vector)";
    }
  }
  const double volume = glm::dot(glm::cross(p.profile_x, p.profile_y), p.sweep_dir);
  if (std::abs(volume) < 1e-6) {
    return "profile_x, profile_y, sweep_dir: " + sim::formatVector(p.profile_x) + ", " +
           sim::formatVector(p.profile_y) + ", " + sim::formatVector(p.sweep_dir) +
           " do not span space";
  }
  return {};
}

// Level 0 of the slope moments: central differences (in index steps) divided by the cell size,
// um -> mm. Rows wrap on cylinders; columns (and planar rows) hold their ends.
std::vector<float> slopeMoments(const sim::HeightPatch& p, bool periodic_rows) {
  const int rows = p.rows, cols = p.cols;
  const double du_mm = p.colSpacingMm();
  const double dv_mm = periodic_rows ? kTwoPi * p.nominal_radius_mm / rows : p.rowSpacingMm();
  std::vector<float> out(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * 4);
  const auto row_of = [&](int r) {
    return p.offsets_um.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(cols);
  };
  const double col_scale = 1e-3 / (2.0 * du_mm);
  const double row_scale = rows > 1 ? 1e-3 / (2.0 * dv_mm) : 0.0;
  for (int r = 0; r < rows; ++r) {
    const float* prev = row_of(periodic_rows ? (r + rows - 1) % rows : std::max(r - 1, 0));
    const float* next = row_of(periodic_rows ? (r + 1) % rows : std::min(r + 1, rows - 1));
    const float* cur = row_of(r);
    float* m = out.data() + 4 * static_cast<std::size_t>(r) * static_cast<std::size_t>(cols);
    for (int c = 0; c < cols; ++c, m += 4) {
      const double s_col = col_scale * (static_cast<double>(cur[std::min(c + 1, cols - 1)]) -
                                        cur[std::max(c - 1, 0)]);
      const double s_row = row_scale * (static_cast<double>(next[c]) - prev[c]);
      m[0] = static_cast<float>(s_col);
      m[1] = static_cast<float>(s_row);
      m[2] = static_cast<float>(s_col * s_col);
      m[3] = static_cast<float>(s_row * s_row);
    }
  }
  return out;
}

// The 2x2 box mean of an RGBA level (w x h) into (max(w/2,1) x max(h/2,1)); an odd last source
// row or column joins the last box.
std::vector<float> downsample(const std::vector<float>& src, int w, int h, int& out_w, int& out_h) {
  out_w = std::max(w / 2, 1);
  out_h = std::max(h / 2, 1);
  std::vector<float> dst(static_cast<std::size_t>(out_w) * static_cast<std::size_t>(out_h) * 4);
  for (int y = 0; y < out_h; ++y) {
    const int y0 = std::min(2 * y, h - 1);
    const int y1 = y == out_h - 1 ? h : std::min(2 * y + 2, h);
    for (int x = 0; x < out_w; ++x) {
      const int x0 = std::min(2 * x, w - 1);
      const int x1 = x == out_w - 1 ? w : std::min(2 * x + 2, w);
      double sum[4] = {0, 0, 0, 0};
      for (int sy = y0; sy < y1; ++sy) {
        for (int sx = x0; sx < x1; ++sx) {
          const float* s =
              src.data() + 4 * (static_cast<std::size_t>(sy) * static_cast<std::size_t>(w) +
                                static_cast<std::size_t>(sx));
          for (int k = 0; k < 4; ++k) sum[k] += s[k];
        }
      }
      const double n = static_cast<double>((y1 - y0) * (x1 - x0));
      float* d = dst.data() + 4 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(out_w) +
                                   static_cast<std::size_t>(x));
      for (int k = 0; k < 4; ++k) d[k] = static_cast<float>(sum[k] / n);
    }
  }
  return dst;
}

void toFloat3(const sim::Vec3& v, float (&out)[3]) {
  out[0] = static_cast<float>(v.x);
  out[1] = static_cast<float>(v.y);
  out[2] = static_cast<float>(v.z);
}

}  // namespace

sim::Vec3 cylinderAngleZero(const sim::Vec3& axis) {
  int k = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(axis[i]) > std::abs(axis[k])) k = i;
  }
  const sim::Vec3 e = sim::axisVector((k + 1) % 3);
  return glm::normalize(e - axis * glm::dot(e, axis));
}

PlanarCoordinates planarCoordinates(const sim::HeightPatch& patch, const sim::Vec3& world_mm) {
  // world - origin = a profile_x + b profile_y + v sweep_dir.
  const sim::Mat3 frame(patch.profile_x, patch.profile_y, patch.sweep_dir);
  const sim::Vec3 abv = glm::inverse(frame) * (world_mm - patch.origin_mm);
  const sim::Vec2 q(abv.x, abv.y);
  PlanarCoordinates best;
  best.v_mm = abv.z;
  best.distance_mm = std::numeric_limits<double>::infinity();
  double arc_mm = 0;
  for (std::size_t i = 0; i + 1 < patch.contour_mm.size(); ++i) {
    const sim::Vec2 a = patch.contour_mm[i], b = patch.contour_mm[i + 1];
    const sim::Vec2 ab = b - a;
    const double len = glm::length(ab);
    if (len <= 0) continue;
    const double t = std::clamp(glm::dot(q - a, ab) / (len * len), 0.0, 1.0);
    const double d = glm::length(q - (a + t * ab));
    if (d < best.distance_mm) {
      best.distance_mm = d;
      best.u_mm = arc_mm + t * len;
      const sim::Vec2 dir = ab / len;
      best.tangent = glm::normalize(dir.x * patch.profile_x + dir.y * patch.profile_y);
    }
    arc_mm += len;
  }
  if (!std::isfinite(best.distance_mm)) best.distance_mm = glm::length(q - patch.contour_mm[0]);
  return best;
}

Result<HeightTexture> HeightTexture::create(const sim::HeightPatch& patch) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (const std::string p = problem(patch, max_size); !p.empty()) {
    return Error{patchName(patch) + ": " + p};
  }
  const bool cylindrical = patch.kind == sim::PatchParametrisation::Cylindrical;
  HeightTexture t;
  t.rows_ = patch.rows;
  t.cols_ = patch.cols;
  t.kind_ = cylindrical ? 1 : 2;  // HF_KIND_CYLINDRICAL, HF_KIND_PLANAR
  t.u_range_mm_[0] = static_cast<float>(patch.u0_mm);
  t.u_range_mm_[1] = static_cast<float>(patch.u1_mm);
  t.v_range_mm_[0] = static_cast<float>(patch.v0_mm);
  t.v_range_mm_[1] = static_cast<float>(patch.v1_mm);
  toFloat3(patch.axis_point_mm, t.axis_point_mm_);
  toFloat3(patch.axis, t.axis_);
  toFloat3(cylinderAngleZero(patch.axis), t.angle0_);
  t.radius_mm_ = static_cast<float>(patch.nominal_radius_mm);
  toFloat3(patch.sweep_dir, t.sweep_dir_);

  const GLint row_wrap = cylindrical ? GL_REPEAT : GL_CLAMP_TO_EDGE;
  const UnpackState unpack;

  // Level 0 is read with texelFetch (bicubic); the box-filtered levels give the mean height a
  // pixel covers (heightFieldHeight: the height view without moire).
  const int height_levels =
      1 + static_cast<int>(
              std::floor(std::log2(static_cast<double>(std::max(patch.cols, patch.rows)))));
  t.heights_ = Texture::create(GL_TEXTURE_2D);
  glTextureStorage2D(t.heights_.get(), height_levels, GL_R32F, patch.cols, patch.rows);
  glTextureSubImage2D(t.heights_.get(), 0, 0, 0, patch.cols, patch.rows, GL_RED, GL_FLOAT,
                      patch.offsets_um.data());
  glGenerateTextureMipmap(t.heights_.get());
  glTextureParameteri(t.heights_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(t.heights_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(t.heights_.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.heights_.get(), GL_TEXTURE_WRAP_T, row_wrap);

  int w = patch.cols, h = patch.rows;
  t.levels_ = 1 + static_cast<int>(std::floor(std::log2(static_cast<double>(std::max(w, h)))));
  t.moments_ = Texture::create(GL_TEXTURE_2D);
  glTextureStorage2D(t.moments_.get(), t.levels_, GL_RGBA32F, w, h);
  std::vector<float> level = slopeMoments(patch, cylindrical);
  for (int l = 0; l < t.levels_; ++l) {
    glTextureSubImage2D(t.moments_.get(), l, 0, 0, w, h, GL_RGBA, GL_FLOAT, level.data());
    if (l + 1 < t.levels_) {
      int nw = 0, nh = 0;
      level = downsample(level, w, h, nw, nh);
      w = nw;
      h = nh;
    }
  }
  glTextureParameteri(t.moments_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(t.moments_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(t.moments_.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.moments_.get(), GL_TEXTURE_WRAP_T, row_wrap);
  return t;
}

Status HeightTexture::setRoughnessMap(const sim::RoughnessMap& map) {
  const std::string who =
      "roughness map " + std::to_string(map.rows) + "x" + std::to_string(map.cols) + ": ";
  if (kind_ != 1) return Error{who + "the patch is planar; a roughness map is cylindrical"};
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (map.rows < 1 || map.rows > max_size)
    return Error{who + "rows: " + std::to_string(map.rows) + " must be in [1, " +
                 std::to_string(max_size) + "]"};
  if (map.cols < 2 || map.cols > max_size)
    return Error{who + "cols: " + std::to_string(map.cols) + " must be in [2, " +
                 std::to_string(max_size) + "]"};
  const std::size_t cells = static_cast<std::size_t>(map.rows) * static_cast<std::size_t>(map.cols);
  if (map.ra_um.size() != cells)
    return Error{who + "ra_um: " + std::to_string(map.ra_um.size()) + " values, rows x cols is " +
                 std::to_string(cells)};
  if (!(std::isfinite(map.u0_mm) && std::isfinite(map.u1_mm) && map.u1_mm > map.u0_mm))
    return Error{who + "u0_mm / u1_mm: " + sim::formatNumber(map.u0_mm) + " / " +
                 sim::formatNumber(map.u1_mm) + " must be finite and increasing"};
  for (std::size_t i = 0; i < cells; ++i) {
    if (!(std::isfinite(map.ra_um[i]) && map.ra_um[i] >= 0.0f))
      return Error{who + "ra_um[" + std::to_string(i) + "]: " + std::to_string(map.ra_um[i]) +
                   " must be finite and >= 0"};
  }
  const UnpackState unpack;
  const int levels =
      1 +
      static_cast<int>(std::floor(std::log2(static_cast<double>(std::max(map.cols, map.rows)))));
  Texture t = Texture::create(GL_TEXTURE_2D);
  glTextureStorage2D(t.get(), levels, GL_R32F, map.cols, map.rows);
  glTextureSubImage2D(t.get(), 0, 0, 0, map.cols, map.rows, GL_RED, GL_FLOAT, map.ra_um.data());
  glGenerateTextureMipmap(t.get());
  glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(t.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.get(), GL_TEXTURE_WRAP_T, GL_REPEAT);  // rows go round the axis
  ra_map_ = std::move(t);
  ra_map_rows_ = map.rows;
  ra_map_cols_ = map.cols;
  ra_map_u_range_mm_[0] = static_cast<float>(map.u0_mm);
  ra_map_u_range_mm_[1] = static_cast<float>(map.u1_mm);
  return {};
}

void HeightTexture::bind(GLuint program) const {
  glBindTextureUnit(kHeightUnit, heights_.get());
  glBindTextureUnit(kSlopeMomentsUnit, moments_.get());
  if (ra_map_) glBindTextureUnit(kRoughnessMapUnit, ra_map_.get());
  const auto at = [program](const char* name) { return glGetUniformLocation(program, name); };
  glProgramUniform1i(program, at("u_ra_map_present"), ra_map_ ? 1 : 0);
  glProgramUniform2i(program, at("u_ra_map_size"), ra_map_cols_, ra_map_rows_);
  glProgramUniform2fv(program, at("u_ra_map_u_range_mm"), 1, ra_map_u_range_mm_);
  glProgramUniform1i(program, at("u_hf_kind"), kind_);
  glProgramUniform2i(program, at("u_hf_size"), cols_, rows_);
  glProgramUniform2fv(program, at("u_hf_u_range_mm"), 1, u_range_mm_);
  glProgramUniform2fv(program, at("u_hf_v_range_mm"), 1, v_range_mm_);
  glProgramUniform3fv(program, at("u_hf_axis_point_mm"), 1, axis_point_mm_);
  glProgramUniform3fv(program, at("u_hf_axis"), 1, axis_);
  glProgramUniform3fv(program, at("u_hf_angle0_dir"), 1, angle0_);
  glProgramUniform1f(program, at("u_hf_radius_mm"), radius_mm_);
  glProgramUniform3fv(program, at("u_hf_sweep_dir"), 1, sweep_dir_);
  glProgramUniform1f(program, at("u_hf_exaggeration"), exaggeration_);
  glProgramUniform1f(program, at("u_hf_moment_lod_max"), static_cast<float>(levels_ - 1));
}

}  // namespace dextwin::render
