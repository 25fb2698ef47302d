// libFuzzer target: a viewer's text message on /ws (readViewerMessage), then what the server does
// with what it asks for: the camera of the view it leaves over a part, and the shader parameters
// it sets, validated against a session's materials and the shipped shaders' parameters
// (MaterialSettings::update).
#include "material_settings.h"
#include "view.h"

#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/shader_library.h"
#include "dextwin/sim/scene/scene_load.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

namespace {

constexpr const char* kScene = R"({"name": "block",
  "stock": {"box": {"min_mm": {"x": 0, "y": 0, "z": 0}, "max_mm": {"x": 20, "y": 20, "z": 10}}},
  "tools": [{"id": 1, "flat_end_mill": {"radius_mm": 2, "length_mm": 30}}],
  "settings": {"resolution_mm": 1}})";

// The parameters of the built-in shaders (read without GL).
dextwin::server::ShaderParameters shippedParameters() {
  dextwin::render::ShaderLibrary library({}, nullptr);
  auto schema = dextwin::render::FrameRenderer::parameterSchema(library);
  if (!schema) std::abort();
  return {std::move(schema).value(), 1};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dextwin;
  static const sim::Scene scene = *sim::loadSceneJson(kScene);
  static const server::ShaderParameters parameters = shippedParameters();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const server::ViewSettings current;
  const server::ViewerMessage message = server::readViewerMessage(text, current);
  if (message.error && message.error->message.empty()) std::abort();
  if (message.error && !(message.view == current)) std::abort();  // a refused view is not taken
  const render::Camera camera = server::cameraFor(message.view, sim::Aabb{{0, 0, 0}, {20, 20, 10}});
  if (!std::isfinite(camera.eye_mm.x + camera.eye_mm.y + camera.eye_mm.z) ||
      !std::isfinite(camera.vertical_fov_rad)) {
    std::abort();
  }
  if (message.params) {
    server::MaterialSettings materials;
    const auto refused = materials.update(*message.params, parameters, scene, {});
    if (refused && refused->message.empty()) std::abort();
  }
  return 0;
}
