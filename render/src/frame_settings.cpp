#include "dextwin/render/frame_settings.h"

#include <glm/geometric.hpp>

#include <string>

namespace dextwin::render {

namespace {

struct ModeInfo {
  ViewMode mode;
  std::string_view name;
  const char* define;
};
constexpr ModeInfo kModes[] = {
    {ViewMode::Metal, "metal", "VIEW_METAL"},
    {ViewMode::Tool, "tool", "VIEW_TOOL"},
    {ViewMode::Pbr, "pbr", "VIEW_PBR"},
    {ViewMode::Height, "height", "VIEW_HEIGHT"},
    {ViewMode::Normals, "normals", "VIEW_NORMALS"},
    {ViewMode::Roughness, "roughness", "VIEW_ROUGHNESS"},
};
const ModeInfo& modeInfo(ViewMode m) {
  for (const ModeInfo& i : kModes)
    if (i.mode == m) return i;
  return kModes[0];
}

}  // namespace

std::string_view viewModeName(ViewMode mode) {
  return modeInfo(mode).name;
}

const char* viewModeDefine(ViewMode mode) {
  return modeInfo(mode).define;
}

Result<ViewMode> parseViewMode(std::string_view name) {
  std::string choices;
  for (const ModeInfo& i : kModes) {
    if (i.name == name) return i.mode;
    choices += (choices.empty() ? "" : ", ") + std::string(i.name);
  }
  return Error{"mode \"" + std::string(name) + "\" is not one of " + choices};
}

std::string_view shadingPathName(ShadingPath path) {
  switch (path) {
    case ShadingPath::Auto:
      return "auto";
    case ShadingPath::Forward:
      return "forward";
    case ShadingPath::Deferred:
      return "deferred";
  }
  return "auto";
}

Result<ShadingPath> parseShadingPath(std::string_view name) {
  for (ShadingPath p : {ShadingPath::Auto, ShadingPath::Forward, ShadingPath::Deferred})
    if (shadingPathName(p) == name) return p;
  return Error{"shading \"" + std::string(name) + "\" is not one of auto, forward, deferred"};
}

std::vector<Light> studioLights() {
  const auto dir = [](float x, float y, float z) { return glm::normalize(glm::vec3(x, y, z)); };
  return {
      {dir(0.45f, -0.7f, 0.55f), glm::vec3(2.4f, 2.35f, 2.25f)},  // key, front right, above
      {dir(-0.8f, -0.4f, 0.25f), glm::vec3(0.55f, 0.6f, 0.7f)},   // fill, front left, low, cool
      {dir(-0.2f, 0.9f, 0.5f), glm::vec3(1.1f, 1.05f, 1.0f)},     // rim, behind
  };
}

}  // namespace dextwin::render
