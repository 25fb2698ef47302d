#include "view.h"

#include "dextwin/sim/core/format.h"

#include <boost/json/parse.hpp>

#include <charconv>
#include <cmath>
#include <numbers>

namespace dextwin::server {
namespace {

sim::Status setInt(const std::string& key, const std::string& text, int lo, int hi, int& out) {
  int v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) {
    return sim::Error{key + ": \"" + text + "\" is not an integer"};
  }
  if (v < lo || v > hi) {
    return sim::Error{key + ": " + std::to_string(v) + " is outside " + std::to_string(lo) +
                      " ... " + std::to_string(hi)};
  }
  out = v;
  return {};
}

sim::Status setNumber(const std::string& key, double v, double lo, double hi, double& out) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    return sim::Error{key + ": " + sim::formatNumber(v) + " is outside " + sim::formatNumber(lo) +
                      " ... " + sim::formatNumber(hi)};
  }
  out = v;
  return {};
}

sim::Status setNumber(const std::string& key, const std::string& text, double lo, double hi,
                      double& out) {
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) {
    return sim::Error{key + ": \"" + text + "\" is not a number"};
  }
  return setNumber(key, v, lo, hi, out);
}

constexpr double kPi = std::numbers::pi;
constexpr double kMaxPan = 20.0;  // half view heights

}  // namespace

sim::Status applyQuery(const std::map<std::string, std::string>& query, ViewSettings& view) {
  ViewSettings next = view;
  for (const auto& [key, value] : query) {
    if (key == "view") {
      next.along_spindle = value == "spindle";
      if (!next.along_spindle) {
        auto p = render::parseViewPreset(value);
        if (!p) return sim::Error{"view: " + p.error().message + " or spindle"};
        next.preset = *p;
      }
    } else if (key == "mode") {
      auto m = render::parseViewMode(value);
      if (!m) return sim::Error{"mode: " + m.error().message};
      next.mode = *m;
    } else if (key == "width") {
      if (auto s = setInt(key, value, kMinViewPx, kMaxViewPx, next.width_px); !s) return s;
    } else if (key == "height") {
      if (auto s = setInt(key, value, kMinViewPx, kMaxViewPx, next.height_px); !s) return s;
    } else if (key == "zoom") {
      if (auto s = setNumber(key, value, 1.0, 1000.0, next.zoom); !s) return s;
    } else if (key == "azimuth_rad") {
      if (auto s = setNumber(key, value, -100 * kPi, 100 * kPi, next.azimuth_rad); !s) return s;
    } else if (key == "elevation_rad") {
      if (auto s = setNumber(key, value, -0.49 * kPi, 0.49 * kPi, next.elevation_rad); !s) return s;
    } else if (key == "pan_x") {
      if (auto s = setNumber(key, value, -kMaxPan, kMaxPan, next.pan_x); !s) return s;
    } else if (key == "pan_y") {
      if (auto s = setNumber(key, value, -kMaxPan, kMaxPan, next.pan_y); !s) return s;
    }
  }
  view = next;
  return {};
}

sim::Status applyJson(const boost::json::object& message, ViewSettings& view) {
  std::map<std::string, std::string> query;
  ViewSettings next = view;
  for (const auto& [key, value] : message) {
    const std::string k(key);
    if (value.is_string()) {
      query[k] = std::string(value.as_string());
    } else if (value.is_number()) {
      const double v = value.to_number<double>();
      if (k == "width" || k == "height") {
        if (v != std::floor(v)) {
          return sim::Error{k + ": " + sim::formatNumber(v) + " is not an integer"};
        }
        if (v < kMinViewPx || v > kMaxViewPx) {  // (before the conversion: 1e300 has no int)
          return sim::Error{k + ": " + sim::formatNumber(v) + " is outside " +
                            std::to_string(kMinViewPx) + " ... " + std::to_string(kMaxViewPx)};
        }
        query[k] = std::to_string(static_cast<int>(v));
      } else {
        query[k] = sim::formatNumber(v);
      }
    } else if (k == "view" || k == "mode" || k == "width" || k == "height" || k == "zoom" ||
               k == "azimuth_rad" || k == "elevation_rad" || k == "pan_x" || k == "pan_y") {
      return sim::Error{k + ": must be a " +
                        std::string(k == "view" || k == "mode" ? "string" : "number")};
    }
  }
  if (auto s = applyQuery(query, next); !s) return s;
  view = next;
  return {};
}

sim::Vec3 spindleAxis(const sim::Scene& scene) {
  for (const sim::Process& p : scene.processes) {
    const sim::RevolvingPass* pass = p.turning    ? &p.turning->pass
                                     : p.grinding ? &p.grinding->pass
                                                  : nullptr;
    if (pass && pass->axis >= 0 && pass->axis < 3) {
      sim::Vec3 axis(0.0);
      axis[pass->axis] = 1.0;
      return axis;
    }
  }
  return sim::Vec3(0, 0, 1);
}

render::Camera cameraFor(const ViewSettings& view, const sim::Aabb& bounds,
                         const sim::Vec3& spindle_axis) {
  render::Camera c = render::frameBox(bounds, view.preset, view.width_px, view.height_px);
  if (view.along_spindle) {
    const double distance = glm::length(c.eye_mm - c.target_mm);
    const sim::Vec3 axis = glm::normalize(spindle_axis);
    c.eye_mm = c.target_mm + distance * axis;
    // Up: the world's z where the axis is not close to it, else +y.
    c.up = std::abs(axis.z) < 0.9 ? sim::Vec3(0, 0, 1) : sim::Vec3(0, 1, 0);
  }
  c = render::zoomed(c, view.zoom);
  if (view.azimuth_rad != 0.0 || view.elevation_rad != 0.0) {
    const sim::Vec3 offset = c.eye_mm - c.target_mm;
    // Azimuth about +z, then elevation about the camera's right axis (clamped short of the
    // pole).
    const double ca = std::cos(view.azimuth_rad), sa = std::sin(view.azimuth_rad);
    sim::Vec3 o(ca * offset.x - sa * offset.y, sa * offset.x + ca * offset.y, offset.z);
    const double r = glm::length(o);
    const double horizontal = std::hypot(o.x, o.y);
    double elevation = std::atan2(o.z, horizontal) + view.elevation_rad;
    elevation = std::clamp(elevation, -0.49 * kPi, 0.49 * kPi);
    const double heading = std::atan2(o.y, o.x);
    o = r * sim::Vec3(std::cos(elevation) * std::cos(heading),
                      std::cos(elevation) * std::sin(heading), std::sin(elevation));
    c.eye_mm = c.target_mm + o;
    c.up = sim::Vec3(0, 0, 1);
  }
  if (view.pan_x != 0.0 || view.pan_y != 0.0) {
    const sim::Vec3 forward = c.viewDirection();
    const sim::Vec3 right = glm::normalize(glm::cross(forward, c.up));
    const sim::Vec3 up = glm::cross(right, forward);
    const double half_height =
        glm::length(c.target_mm - c.eye_mm) * std::tan(0.5 * c.vertical_fov_rad);
    const sim::Vec3 shift = half_height * (view.pan_x * right + view.pan_y * up);
    c.eye_mm += shift;
    c.target_mm += shift;
  }
  return c;
}

ViewerMessage readViewerMessage(std::string_view text, const ViewSettings& current) {
  ViewerMessage out{current, std::nullopt, std::nullopt};
  boost::system::error_code ec;
  const boost::json::value message = boost::json::parse(text, ec);
  if (ec || !message.is_object()) {
    out.error = ServiceError{
        400, "bad_json",
        "a viewer message must be a JSON object: " + (ec ? ec.message() : "not an object"), ""};
    return out;
  }
  boost::json::object keys = message.as_object();
  if (const boost::json::value* params = keys.if_contains("params")) {
    out.params = *params;
    keys.erase("params");
  }
  ViewSettings view = current;
  if (auto s = applyJson(keys, view); !s) {
    const std::string& m = s.error().message;
    out.error = ServiceError{400, "bad_view", m, m.substr(0, m.find(':'))};
    return out;
  }
  out.view = view;
  return out;
}

}  // namespace dextwin::server
