// Scene loading: a dextwin.v1.Scene (JSON file, JSON text or message) checked field by field and
// turned into the kernel's Scene. The only part of the kernel that knows protobuf.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/process/scene.h"

#include <string>
#include <string_view>

namespace dextwin::v1 {
class Scene;
}

namespace dextwin::sim {

// Largest coordinate or length accepted, mm (keeps every later sum finite).
inline constexpr double kMaxLengthMm = 1e6;
// Smallest tool or stock dimension accepted, mm (keeps squared lengths far from underflow).
inline constexpr double kMinLengthMm = 1e-6;

// Errors name the field by its path and the value at fault, e.g.
// "tools[1].ball_end_mill.radius_mm: -5 must be > 0".
Result<Scene> sceneFromProto(const dextwin::v1::Scene& message);
Result<Scene> loadSceneJson(std::string_view json);
// As loadSceneJson; errors start with the file's path.
Result<Scene> loadSceneFile(const std::string& path);

}  // namespace dextwin::sim
