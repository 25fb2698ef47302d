// Camera: a perspective view of the workpiece (world = workpiece frame, mm, z up), its named
// framings, the view frustum and the size of a millimetre on screen.
//
// Matrices are float (GLM, right-handed, depth 0..1 is not assumed: GL's -1..1 clip depth), built
// from double inputs relative to the camera's target so large coordinates keep their precision.
#pragma once

#include "dextwin/render/error.h"
#include "dextwin/sim/core/math.h"

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include <array>
#include <string>
#include <string_view>

namespace dextwin::render {

// The named framings of `dextwin simulate --view`: where the eye sits, seen from the box centre.
enum class ViewPreset { Iso, Front, Back, Left, Right, Top, Bottom };

// "iso", "front", ...; parse errors name the value and list the choices.
std::string_view viewPresetName(ViewPreset preset);
Result<ViewPreset> parseViewPreset(std::string_view name);

// The six planes of a frustum, each (normal, offset) with dot(normal, p) + offset >= 0 inside.
struct Frustum {
  std::array<glm::dvec4, 6> planes{};
  // False only when the box lies wholly outside one plane (conservative: a box near a corner
  // outside the frustum may still count as visible).
  bool intersects(const sim::Aabb& box) const;
};

struct Camera {
  sim::Vec3 eye_mm{0.0, -100.0, 0.0};
  sim::Vec3 target_mm{0.0};
  sim::Vec3 up{0.0, 0.0, 1.0};
  double vertical_fov_rad = 0.6;  // about 34 degrees
  double near_mm = 1.0, far_mm = 1000.0;
  int width_px = 1280, height_px = 720;

  double aspect() const { return static_cast<double>(width_px) / height_px; }
  // World to view and view to clip (double). viewFromTarget() takes positions relative to
  // target_mm: a chunk's matrix is projection * viewFromTarget * translate(origin - target),
  // formed in double and only then rounded to float, so no large coordinate meets float.
  glm::dmat4 view() const;
  glm::dmat4 viewFromTarget() const;
  glm::dmat4 projection() const;
  glm::dmat4 viewProjection() const { return projection() * view(); }
  Frustum frustum() const;
  // Pixels covered by one mm at `point_mm`, measured across the view direction: the factor that
  // turns a geometric error (mm) into a screen error (px). Points behind the eye get the value at
  // the near plane.
  double pixelsPerMm(const sim::Vec3& point_mm) const;
  sim::Vec3 viewDirection() const { return glm::normalize(target_mm - eye_mm); }
};

// A rectangle of pixels in GL window coordinates (x right, y up from the bottom row).
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
  bool empty() const { return width <= 0 || height <= 0; }
};
// The pixels `box` can cover: the bounding rectangle of its projected corners, a pixel wider on
// each side, clamped to the viewport; the whole viewport where a corner is not in front of the
// near plane; empty where it lies wholly outside the viewport.
PixelRect screenRect(const Camera& camera, const sim::Aabb& box);
// The smallest rectangle holding both (an empty one adds nothing).
PixelRect unite(const PixelRect& a, const PixelRect& b);

// A camera that looks at `box` from the preset's direction with the whole box in view (its
// bounding sphere fits the narrower field of view with `margin` (0.1 = 10 %) to spare), and near
// and far planes around it.
Camera frameBox(const sim::Aabb& box, ViewPreset preset, int width_px, int height_px,
                double margin = 0.08);

// The camera with its field of view narrowed `factor` times (2: the part twice as large on
// screen), the eye where it was — so a close-up never puts the eye inside the part.
// `factor` <= 0 returns it unchanged.
Camera zoomed(const Camera& camera, double factor);

}  // namespace dextwin::render
