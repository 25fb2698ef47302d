// drawFrame: one frame as the pixel tests draw it — a fresh FrameRenderer on `shaders`, a target
// of the camera's size and `samples`, the resources' legends applied to `settings` — read back as
// RGBA8, rows top first. A failure is the test's (with the log) and gives an empty frame.
#pragma once

#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/scene_resources.h"
#include "gl_test.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace dextwin::render::test {

inline std::vector<std::uint8_t> drawFrame(ShaderLibrary& shaders,
                                           const sim::MeshSnapshot& snapshot,
                                           const SceneResources& resources, FrameSettings settings,
                                           const Camera& camera, const CapturedLog& log,
                                           int samples = 1) {
  FrameRenderer renderer(shaders);
  auto target =
      OffscreenTarget::create({camera.width_px, camera.height_px, samples, ColorFormat::Rgba8});
  EXPECT_TRUE(target.ok()) << target.error().message;
  if (!target.ok()) return {};
  resources.applyLegends(settings);
  auto stats = renderer.render(snapshot, resources.look(), camera, settings, *target,
                               resources.patchCoordinates());
  EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.error().message) << "\n" << log.text();
  std::vector<std::uint8_t> px;
  target->readRgba8(px);
  return px;
}

}  // namespace dextwin::render::test
