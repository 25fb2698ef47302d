// ViewSettings: how a viewer or a snapshot looks at a session's part — framing preset, look, size,
// zoom and an orbit about the framing — parsed from a query string or a JSON message, and the
// camera it gives over the part's stock. Internal to dextwin_server.
#pragma once

#include "service_error.h"

#include "dextwin/render/camera.h"
#include "dextwin/render/frame_settings.h"
#include "dextwin/sim/core/error.h"
#include "dextwin/sim/core/math.h"
#include "dextwin/sim/process/scene.h"

#include <boost/json/object.hpp>

#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace dextwin::server {

// Image sides a view may ask for, pixels.
inline constexpr int kMinViewPx = 16;
inline constexpr int kMaxViewPx = 4096;

struct ViewSettings {
  render::ViewPreset preset = render::ViewPreset::Iso;
  render::ViewMode mode = render::ViewMode::Metal;
  int width_px = 1280;
  int height_px = 720;
  double zoom = 1.0;           // >= 1: narrower field of view
  double azimuth_rad = 0.0;    // orbit about the world's z axis through the target
  double elevation_rad = 0.0;  // orbit up, about the camera's right axis
  // "view": "spindle": looking along the spindle axis (the preset's framing distance) instead
  // of from the preset's direction.
  bool along_spindle = false;
  // Pan: the camera and its target moved across the view, in half view heights at the target
  // (1: the target moves to the top edge), right and up.
  double pan_x = 0.0, pan_y = 0.0;

  bool operator==(const ViewSettings&) const = default;
};

// Applies the keys present (view, mode, width, height, zoom, azimuth_rad, elevation_rad, pan_x,
// pan_y) to
// `view`; errors name the key and the value ("width: 0 is outside 16 ... 4096").
sim::Status applyQuery(const std::map<std::string, std::string>& query, ViewSettings& view);
sim::Status applyJson(const boost::json::object& message, ViewSettings& view);

// A viewer's text message on /ws: a JSON object of the keys applyJson takes, perhaps with
// "params" (what PUT /params takes, for the whole session). What it asks for: the view it leaves
// (`current` with its keys applied; unchanged on an error), the parameters to set, the error to
// answer (bad_json: nothing else is taken; bad_view: the params still are).
struct ViewerMessage {
  ViewSettings view;
  std::optional<boost::json::value> params;
  std::optional<ServiceError> error;
};
ViewerMessage readViewerMessage(std::string_view text, const ViewSettings& current);

// The direction "along the spindle" looks from: the spindle axis of the scene's first turning or
// grinding process, else +z (a milling spindle's, looking down at the part).
sim::Vec3 spindleAxis(const sim::Scene& scene);

// The camera of `view` over the part whose stock spans `bounds`: the preset framing (or along
// `spindle_axis`), zoomed, orbited (the distance to the target kept), then panned.
render::Camera cameraFor(const ViewSettings& view, const sim::Aabb& bounds,
                         const sim::Vec3& spindle_axis = sim::Vec3(0, 0, 1));

}  // namespace dextwin::server
