#include "dextwin/render/camera.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace dextwin::render {

namespace {

struct PresetInfo {
  ViewPreset preset;
  std::string_view name;
  sim::Vec3 from;  // direction from the target to the eye
  sim::Vec3 up;
};

// Front looks along +y (the eye at -y), as a machine operator stands; iso from the front right.
constexpr PresetInfo kPresets[] = {
    {ViewPreset::Iso, "iso", {1.0, -1.0, 0.8}, {0.0, 0.0, 1.0}},
    {ViewPreset::Front, "front", {0.0, -1.0, 0.0}, {0.0, 0.0, 1.0}},
    {ViewPreset::Back, "back", {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}},
    {ViewPreset::Left, "left", {-1.0, 0.0, 0.0}, {0.0, 0.0, 1.0}},
    {ViewPreset::Right, "right", {1.0, 0.0, 0.0}, {0.0, 0.0, 1.0}},
    {ViewPreset::Top, "top", {0.0, 0.0, 1.0}, {0.0, 1.0, 0.0}},
    {ViewPreset::Bottom, "bottom", {0.0, 0.0, -1.0}, {0.0, -1.0, 0.0}},
};

const PresetInfo& info(ViewPreset p) {
  for (const PresetInfo& i : kPresets)
    if (i.preset == p) return i;
  return kPresets[0];
}

}  // namespace

std::string_view viewPresetName(ViewPreset preset) {
  return info(preset).name;
}

Result<ViewPreset> parseViewPreset(std::string_view name) {
  std::string choices;
  for (const PresetInfo& i : kPresets) {
    if (i.name == name) return i.preset;
    choices += (choices.empty() ? "" : ", ") + std::string(i.name);
  }
  return Error{"view \"" + std::string(name) + "\" is not one of " + choices};
}

bool Frustum::intersects(const sim::Aabb& box) const {
  for (const glm::dvec4& p : planes) {
    // The box corner furthest along the plane normal.
    const sim::Vec3 c{p.x >= 0 ? box.hi.x : box.lo.x, p.y >= 0 ? box.hi.y : box.lo.y,
                      p.z >= 0 ? box.hi.z : box.lo.z};
    if (p.x * c.x + p.y * c.y + p.z * c.z + p.w < 0) return false;
  }
  return true;
}

glm::dmat4 Camera::view() const {
  return glm::lookAt(eye_mm, target_mm, up);
}

glm::dmat4 Camera::viewFromTarget() const {
  return glm::lookAt(eye_mm - target_mm, sim::Vec3(0.0), up);
}

glm::dmat4 Camera::projection() const {
  return glm::perspective(vertical_fov_rad, aspect(), near_mm, far_mm);
}

Frustum Camera::frustum() const {
  // Gribb & Hartmann: the planes are sums and differences of the clip matrix's rows.
  const glm::dmat4 m = viewProjection();
  const auto row = [&m](int r) { return glm::dvec4(m[0][r], m[1][r], m[2][r], m[3][r]); };
  Frustum f;
  f.planes = {row(3) + row(0), row(3) - row(0), row(3) + row(1),
              row(3) - row(1), row(3) + row(2), row(3) - row(2)};
  for (glm::dvec4& p : f.planes) p /= glm::length(glm::dvec3(p));
  return f;
}

double Camera::pixelsPerMm(const sim::Vec3& point_mm) const {
  const double depth = std::max(glm::dot(point_mm - eye_mm, viewDirection()), near_mm);
  const double view_height_mm = 2.0 * depth * std::tan(0.5 * vertical_fov_rad);
  return height_px / view_height_mm;
}

Camera frameBox(const sim::Aabb& box, ViewPreset preset, int width_px, int height_px,
                double margin) {
  const PresetInfo& p = info(preset);
  Camera c;
  c.width_px = std::max(width_px, 1);
  c.height_px = std::max(height_px, 1);
  c.up = p.up;
  c.target_mm = 0.5 * (box.lo + box.hi);
  const double radius = std::max(0.5 * glm::length(box.hi - box.lo), 1e-3);
  // The narrower of the two fields of view has to hold the sphere.
  const double half_v = 0.5 * c.vertical_fov_rad;
  const double half_h = std::atan(std::tan(half_v) * c.aspect());
  const double half = std::min(half_v, half_h);
  const double distance = radius * (1.0 + margin) / std::sin(half);
  c.eye_mm = c.target_mm + glm::normalize(p.from) * distance;
  c.near_mm = std::max(distance - radius * 1.5, distance * 1e-3);
  c.far_mm = distance + radius * 1.5;
  return c;
}

Camera zoomed(const Camera& camera, double factor) {
  if (!(factor > 0)) return camera;
  Camera c = camera;
  c.vertical_fov_rad = 2.0 * std::atan(std::tan(0.5 * camera.vertical_fov_rad) / factor);
  return c;
}

PixelRect screenRect(const Camera& camera, const sim::Aabb& box) {
  const PixelRect viewport{0, 0, camera.width_px, camera.height_px};
  const glm::dmat4 clip_from_target = camera.projection() * camera.viewFromTarget();
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int corner = 0; corner < 8; ++corner) {
    const sim::Vec3 p((corner & 1) ? box.hi.x : box.lo.x, (corner & 2) ? box.hi.y : box.lo.y,
                      (corner & 4) ? box.hi.z : box.lo.z);
    const glm::dvec4 clip = clip_from_target * glm::dvec4(p - camera.target_mm, 1.0);
    if (!(clip.w >= camera.near_mm)) return viewport;  // at or behind the near plane (or NaN)
    const double x = (clip.x / clip.w * 0.5 + 0.5) * camera.width_px;
    const double y = (clip.y / clip.w * 0.5 + 0.5) * camera.height_px;
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
  const auto clampTo = [](double v, int hi) {
    return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(hi)));
  };
  const int left = clampTo(std::floor(x0) - 1.0, camera.width_px);
  const int bottom = clampTo(std::floor(y0) - 1.0, camera.height_px);
  const int right = clampTo(std::ceil(x1) + 1.0, camera.width_px);
  const int top = clampTo(std::ceil(y1) + 1.0, camera.height_px);
  return {left, bottom, right - left, top - bottom};
}

PixelRect unite(const PixelRect& a, const PixelRect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  const int left = std::min(a.x, b.x), bottom = std::min(a.y, b.y);
  const int right = std::max(a.x + a.width, b.x + b.width);
  const int top = std::max(a.y + a.height, b.y + b.height);
  return {left, bottom, right - left, top - bottom};
}

}  // namespace dextwin::render
