#include "view_args.h"

#include "dextwin/render/camera.h"
#include "dextwin/render/frame_settings.h"
#include "dextwin/sim/core/format.h"

#include <cmath>
#include <tuple>

namespace dextwin::cli {

void addViewOptions(CLI::App& cmd, ViewArgs& args) {
  const std::string range = std::to_string(kMinViewPx) + " ... " + std::to_string(kMaxViewPx);
  cmd.add_option("--width", args.width_px, "Image width in pixels, " + range + " (default 1280)");
  cmd.add_option("--height", args.height_px, "Image height in pixels, " + range + " (default 720)");
  cmd.add_option("--view", args.view,
                 "Framing: iso, front, back, left, right, top, bottom, or spindle (along the "
                 "first turning or grinding spindle, else down z; default iso)");
  cmd.add_option("--mode", args.mode,
                 "Look: metal, tool, pbr, height, normals, roughness (default metal)");
  cmd.add_option("--zoom", args.zoom, "Magnification over the whole-part framing, >= 1");
  cmd.add_option("--azimuth-rad", args.azimuth_rad,
                 "Orbit about the world's z axis from the framing, radians");
  cmd.add_option("--elevation-rad", args.elevation_rad, "Orbit up from the framing, radians");
}

sim::Result<std::string> viewQuery(const ViewArgs& args) {
  std::string query;
  for (const auto& [option, key, value] : {std::tuple{"--width", "width", args.width_px},
                                           std::tuple{"--height", "height", args.height_px}}) {
    if (!value) continue;
    if (*value < kMinViewPx || *value > kMaxViewPx) {
      return sim::Error{std::string(option) + " " + std::to_string(*value) + ": outside " +
                        std::to_string(kMinViewPx) + " ... " + std::to_string(kMaxViewPx) +
                        " pixels"};
    }
    query += std::string("&") + key + "=" + std::to_string(*value);
  }
  if (!args.view.empty()) {
    if (auto p = render::parseViewPreset(args.view); !p && args.view != "spindle") {
      return sim::Error{"--view: " + p.error().message + " or spindle"};
    }
    query += "&view=" + args.view;
  }
  if (!args.mode.empty()) {
    if (auto m = render::parseViewMode(args.mode); !m) {
      return sim::Error{"--mode: " + m.error().message};
    }
    query += "&mode=" + args.mode;
  }
  if (args.zoom) {
    if (!std::isfinite(*args.zoom) || *args.zoom < 1 || *args.zoom > 1000) {
      return sim::Error{"--zoom " + sim::formatNumber(*args.zoom) + ": outside 1 ... 1000"};
    }
    query += "&zoom=" + sim::formatNumber(*args.zoom);
  }
  // The server's ranges (server/src/view.cpp).
  constexpr double kPi = 3.14159265358979323846;
  for (const auto& [option, key, value, limit] :
       {std::tuple{"--azimuth-rad", "azimuth_rad", args.azimuth_rad, 100 * kPi},
        std::tuple{"--elevation-rad", "elevation_rad", args.elevation_rad, 0.49 * kPi}}) {
    if (!value) continue;
    if (!std::isfinite(*value) || std::abs(*value) > limit) {
      return sim::Error{std::string(option) + " " + sim::formatNumber(*value) + ": outside " +
                        sim::formatNumber(-limit, 6) + " ... " + sim::formatNumber(limit, 6)};
    }
    query += std::string("&") + key + "=" + sim::formatNumber(*value);
  }
  return query;
}

}  // namespace dextwin::cli
