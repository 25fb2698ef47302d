// Render's public API is free of GL and EGL: this file includes every public header of
// render/include/dextwin/render/ and fails to compile if any of them, directly or through another
// header, brought in OpenGL or EGL declarations. Its executable does not link
// dextwin_render_internals (render/src/ is not on its include path), as a client such as the
// server would not.
#include "dextwin/render/builtin_shaders.h"
#include "dextwin/render/camera.h"
#include "dextwin/render/driver_pin.h"
#include "dextwin/render/egl_context.h"
#include "dextwin/render/environment_settings.h"
#include "dextwin/render/error.h"
#include "dextwin/render/frame_encode.h"
#include "dextwin/render/frame_plan.h"
#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/frame_settings.h"
#include "dextwin/render/legend_ranges.h"
#include "dextwin/render/lod_select.h"
#include "dextwin/render/material.h"
#include "dextwin/render/offscreen_target.h"
#include "dextwin/render/parameter_schema.h"
#include "dextwin/render/parameter_values.h"
#include "dextwin/render/readback_pool.h"
#include "dextwin/render/scene_resources.h"
#include "dextwin/render/shader_library.h"

#include <gtest/gtest.h>

#include <type_traits>

// What glcorearb.h, gl.h, glext.h, egl.h, eglext.h, eglplatform.h and khrplatform.h define.
#if defined(__gl_glcorearb_h_) || defined(__gl_h_) || defined(__gl_glext_h_) || \
    defined(GL_VERSION_1_0) || defined(GL_GLEXT_PROTOTYPES)
#error "a public render header includes OpenGL (GL lives in render/src/)"
#endif
#if defined(__egl_h_) || defined(__eglext_h_) || defined(__eglplatform_h_) || \
    defined(EGL_VERSION_1_0) || defined(__khrplatform_h_)
#error "a public render header includes EGL or KHR (EGL lives in render/src/egl_context.cpp)"
#endif

namespace dextwin::render {
namespace {

TEST(GlFreeApi, ThePublicHeadersDeclareNoGlTypes) {
  // What a client handles stands on its own: the GL owners hide their objects, and what is left
  // of GL is a name as a plain unsigned int.
  static_assert(std::is_move_constructible_v<FrameRenderer>);
  static_assert(!std::is_copy_constructible_v<OffscreenTarget>);
  static_assert(std::is_same_v<decltype(std::declval<OffscreenTarget&>().resolvedColorTexture()),
                               unsigned int>);
  static_assert(std::is_same_v<decltype(std::declval<ShaderLibrary&>().program({}, {})),
                               Result<unsigned int>>);
  // And the plain values work without a context.
  SceneResourcesOptions options;
  EXPECT_EQ(options.studio.softboxes.size(), 5u);
  EXPECT_EQ(viewModeName(ViewMode::Roughness), "roughness");
  EXPECT_STREQ(viewModeDefine(ViewMode::Tool), "VIEW_TOOL");
  EXPECT_EQ(parseShadingPath("deferred").value(), ShadingPath::Deferred);
  EXPECT_EQ(framebufferStatusName(0x8CDD), "GL_FRAMEBUFFER_UNSUPPORTED");
}

}  // namespace
}  // namespace dextwin::render
